//! The engineer's workbench over plain HTTP against the app on port 0 with a fresh
//! database per test: versions and release, the forms' refusals, optimistic concurrency,
//! import and export, the drawing, and a run that keeps its version.

use crate::common;
use crate::common::http::Reply;
use crate::common::people::{robot_token, station};
use crate::common::{Hmi, Robot, spawn_app};
use tandem::capability::generate;
use tandem::core::jobfile;
use tandem::core::policy::Policy;
use tandem::core::status::RunStatus;
use tandem::db::states::{RunOutcome, VersionStatus};
use tandem::planner::{Instance, Objective, Options, solve};
use tandem::protocol::{FromRobot, ToRobot};

const EXAMPLES: [(&str, &str); 3] = [
    (
        "Connector box",
        include_str!("../examples/connector-box.toml"),
    ),
    (
        "Connector box x2",
        include_str!("../examples/connector-box-x2.toml"),
    ),
    (
        "Gearbox cover",
        include_str!("../examples/gearbox-cover.toml"),
    ),
];

/// Uploads a job file on the jobs page, as the import form does.
pub async fn upload(app: &common::TestApp, text: &str) -> Reply {
    app.engineer
        .post_multipart("/jobs/import", &[("file", "job.toml", text)])
        .await
}

/// Uploads a job file whose job exists, answering the question it asks: the next version.
pub async fn upload_as_next_version(app: &common::TestApp, text: &str) -> Reply {
    app.engineer
        .post_multipart(
            "/jobs/import",
            &[("file", "job.toml", text), ("as", "", "version")],
        )
        .await
}

/// The revision the job page was opened at, as its forms send it back.
pub async fn opened(app: &common::TestApp, job: i64) -> String {
    let Reply {
        status, body: page, ..
    } = app.engineer.get(&format!("/jobs/{job}")).await;
    assert_eq!(status, 200, "the job page opens");
    let at = page
        .find("name=\"opened\" value=\"")
        .expect("a form with its revision")
        + 21;
    page[at..].split('"').next().unwrap_or_default().to_string()
}

pub async fn job_named(app: &common::TestApp, name: &str) -> i64 {
    let jobs = app.db.job_names().await.expect("jobs");
    jobs.iter().find(|j| j.name == name).expect("the job").id
}

/// The job the page edits now (its draft, or its newest version).
pub async fn working_job(app: &common::TestApp, job: i64) -> tandem::core::job::Job {
    let row = app
        .db
        .working_version(job)
        .await
        .expect("db")
        .expect("a version");
    jobfile::read_draft(&row.source)
        .expect("a readable version")
        .0
}

pub fn task<'a>(id: &'a str, actor: &'a str, precedence: &'a str) -> Vec<(&'a str, &'a str)> {
    vec![
        ("id", id),
        ("description", "A task"),
        ("actor", actor),
        ("precedence", precedence),
        ("level", "1"),
        ("duration", "2"),
    ]
}

/// Sets one field of a form, replacing its value.
pub fn set<'a>(fields: &mut Vec<(&'a str, &'a str)>, key: &'a str, value: &'a str) {
    fields.retain(|(k, _)| *k != key);
    fields.push((key, value));
}

pub async fn add_task(app: &common::TestApp, job: i64, fields: &[(&str, &str)]) -> Reply {
    let opened = opened(app, job).await;
    let mut all = vec![("opened", opened.as_str())];
    all.extend_from_slice(fields);
    app.engineer
        .post_form(&format!("/jobs/{job}/tasks"), &all)
        .await
}

pub async fn new_job(app: &common::TestApp, name: &str) -> i64 {
    let reply = app.engineer.post_form("/jobs", &[("name", name)]).await;
    assert_eq!(reply.status, 303, "a new job is created: {}", reply.body);
    job_named(app, name).await
}

#[tokio::test]
async fn every_example_job_downloaded_and_imported_again_is_the_same_job() {
    let app = spawn_app().await;
    for (name, text) in EXAMPLES {
        let expected = jobfile::read(text).expect("a valid example");
        let job = job_named(&app, name).await;
        let Reply {
            status, body: v1, ..
        } = app
            .engineer
            .get(&format!("/jobs/{job}/versions/1/job.toml"))
            .await;
        assert_eq!(status, 200);
        assert_eq!(jobfile::read(&v1).expect("the download reads"), expected);
        let reply = upload_as_next_version(&app, &v1).await;
        assert_eq!(reply.status, 303, "{name} imports: {}", reply.body);
        let v2 = app
            .engineer
            .get(&format!("/jobs/{job}/versions/2/job.toml"))
            .await
            .body;
        assert_eq!(
            jobfile::read(&v2).expect("the re-import reads"),
            expected,
            "{name}"
        );
    }
}

#[tokio::test]
async fn a_job_built_in_the_forms_downloads_as_a_file_that_imports_as_the_same_job() {
    let app = spawn_app().await;
    let job = new_job(&app, "Two steps").await;
    assert_eq!(
        add_task(&app, job, &task("A", "operator", "")).await.status,
        303
    );
    let mut last = task("B", "panda", "A");
    last.push(("final", "on"));
    last.push(("skill", "move_home"));
    assert_eq!(add_task(&app, job, &last).await.status, 303);
    let text = app
        .engineer
        .get(&format!("/jobs/{job}/versions/1/job.toml"))
        .await
        .body;
    let built = jobfile::read(&text).expect("the built job is a valid job file");
    assert_eq!(built, working_job(&app, job).await);
    assert_eq!(upload_as_next_version(&app, &text).await.status, 303);
    assert_eq!(working_job(&app, job).await, built);
}

#[tokio::test]
async fn an_invalid_upload_lists_every_problem_with_its_line_and_stores_nothing() {
    let app = spawn_app().await;
    let before = app.db.job_names().await.expect("jobs").len();
    let text = "name = \"Broken\"\n\n[[actors]]\nid = \"operator\"\nkind = \"human\"\n\n[[tasks]]\nid = \"A\"\ndescription = \"a\"\nactor = \"nobody\"\nprecedence = \"B &\"\n";
    let reply = upload(&app, text).await;
    assert_eq!(reply.status, 422);
    assert!(reply.body.contains("Not imported"), "{}", reply.body);
    assert!(
        reply.body.contains("line 10"),
        "the unknown actor's line: {}",
        reply.body
    );
    assert!(
        reply.body.contains("line 11"),
        "the formula's line: {}",
        reply.body
    );
    assert!(reply.body.contains("no task is final"), "{}", reply.body);
    assert_eq!(app.db.job_names().await.expect("jobs").len(), before);
    let reply = upload(&app, "name = [").await;
    assert_eq!(reply.status, 422);
    assert!(reply.body.contains("line 1"), "{}", reply.body);
}

#[tokio::test]
async fn a_second_save_of_the_same_revision_is_refused_and_shows_the_first_change() {
    let app = spawn_app().await;
    let job = new_job(&app, "Shared").await;
    let opened = opened(&app, job).await;
    let path = format!("/jobs/{job}/tasks");
    let mut first = vec![("opened", opened.as_str())];
    first.extend(task("Alice", "operator", ""));
    assert_eq!(app.engineer.post_form(&path, &first).await.status, 303);
    let mut second = vec![("opened", opened.as_str())];
    second.extend(task("Bob", "operator", ""));
    let reply = app.engineer.post_form(&path, &second).await;
    assert_eq!(reply.status, 409);
    assert!(
        reply.body.contains("changed since you opened it"),
        "{}",
        reply.body
    );
    assert!(
        reply.body.contains("added Alice"),
        "the other's change: {}",
        reply.body
    );
    assert!(
        reply.body.contains("value=\"Bob\""),
        "the refused entry is kept"
    );
    let stored = working_job(&app, job).await;
    let ids: Vec<&str> = stored.tasks.iter().map(|t| t.id.as_str()).collect();
    assert_eq!(ids, ["Alice"]);
}

#[tokio::test]
async fn deleting_a_task_others_depend_on_asks_and_then_takes_it_out_of_their_precedence() {
    let app = spawn_app().await;
    let job = job_named(&app, "Connector box").await;
    let opened = opened(&app, job).await;
    let path = format!("/jobs/{job}/tasks/T9/delete");
    let reply = app.engineer.post_form(&path, &[("opened", &opened)]).await;
    assert_eq!(reply.status, 200);
    assert!(
        reply.body.contains("T10, T14 wait for T9"),
        "{}",
        reply.body
    );
    let outcome = "T10: &#39;T6 | T9&#39; becomes &#39;T6&#39;";
    assert!(
        reply.body.contains(outcome),
        "what T10 becomes: {}",
        reply.body
    );
    assert_eq!(
        app.db.versions(job).await.expect("versions").len(),
        1,
        "nothing saved yet"
    );
    let reply = app
        .engineer
        .post_form(&path, &[("opened", &opened), ("then", "remove")])
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    let draft = working_job(&app, job).await;
    assert!(draft.task("T9").is_none());
    let t10 = draft.task("T10").expect("T10 stays");
    assert_eq!(t10.precedence.to_string(), "T6");
    let versions = app.db.versions(job).await.expect("versions");
    assert_eq!(
        versions.len(),
        2,
        "the released version stays, a draft is added"
    );
    assert_eq!(versions[1].status, VersionStatus::Released);
    assert!(
        jobfile::read(&versions[1].source)
            .expect("v1")
            .task("T9")
            .is_some()
    );
}

#[tokio::test]
async fn form_mistakes_are_shown_in_words_next_to_the_field_and_nothing_is_stored() {
    let app = spawn_app().await;
    let job = new_job(&app, "Careful").await;
    assert_eq!(
        add_task(&app, job, &task("A", "operator", "")).await.status,
        303
    );
    let reply = add_task(&app, job, &task("B", "operator", "A & | C")).await;
    assert_eq!(reply.status, 422);
    assert!(
        reply.body.contains("id=\"error-task-precedence\""),
        "{}",
        reply.body
    );
    assert!(
        reply
            .body
            .contains("the precedence of B does not parse at line 1, column 5"),
        "{}",
        reply.body
    );
    let reply = add_task(&app, job, &task("B", "operator", "A & Z")).await;
    assert!(
        reply.body.contains("unknown task &#39;Z&#39;") || reply.body.contains("unknown task 'Z'"),
        "{}",
        reply.body
    );
    let reply = add_task(&app, job, &task("B", "robot_arm", "A")).await;
    assert!(reply.body.contains("unknown actor"), "{}", reply.body);
    assert_eq!(
        add_task(&app, job, &task("B", "operator", "A"))
            .await
            .status,
        303
    );
    let page = app.engineer.get(&format!("/jobs/{job}")).await.body;
    assert_eq!(
        page.matches("<g class=\"task").count(),
        2,
        "the drawing follows the edits"
    );
    let mut cycle = task("A", "operator", "B");
    cycle.push(("original", "A"));
    let reply = add_task(&app, job, &cycle).await;
    assert_eq!(reply.status, 422);
    assert!(
        reply.body.contains("precedence cycle through A, B"),
        "{}",
        reply.body
    );
    let stored = working_job(&app, job).await;
    assert_eq!(stored.task("A").expect("A").precedence.to_string(), "");
    assert_eq!(stored.tasks.len(), 2);
}

#[tokio::test]
async fn a_cycle_closed_by_editing_a_later_task_is_shown_next_to_that_tasks_precedence() {
    let app = spawn_app().await;
    let job = new_job(&app, "Circular").await;
    for id in ["A", "B"] {
        let status = add_task(&app, job, &task(id, "operator", "")).await.status;
        assert_eq!(status, 303);
    }
    let mut a_waits = task("A", "operator", "B");
    a_waits.push(("original", "A"));
    assert_eq!(add_task(&app, job, &a_waits).await.status, 303);
    // B is edited, but the cycle is reported at A, the first of its members.
    let mut b_waits = task("B", "operator", "A");
    b_waits.push(("original", "B"));
    let reply = add_task(&app, job, &b_waits).await;
    assert_eq!(reply.status, 422);
    let field = reply
        .body
        .split("id=\"error-task-precedence\">")
        .nth(1)
        .and_then(|rest| rest.split("</span>").next())
        .unwrap_or_else(|| panic!("a mistake next to B's precedence: {}", reply.body));
    assert_eq!(field, "precedence cycle through A, B");
    let stored = working_job(&app, job).await;
    assert_eq!(stored.task("B").expect("B").precedence.to_string(), "");
}

#[tokio::test]
async fn releasing_an_incomplete_draft_lists_its_problems_and_releases_nothing() {
    let app = spawn_app().await;
    let job = new_job(&app, "Unfinished").await;
    assert_eq!(
        add_task(&app, job, &task("A", "operator", "")).await.status,
        303
    );
    let opened = opened(&app, job).await;
    let reply = app
        .engineer
        .post_form(&format!("/jobs/{job}/release"), &[("opened", &opened)])
        .await;
    assert_eq!(reply.status, 422);
    assert!(reply.body.contains("Not released"), "{}", reply.body);
    assert!(reply.body.contains("no task is final"), "{}", reply.body);
    assert_eq!(
        app.db.versions(job).await.expect("v")[0].status,
        VersionStatus::Draft
    );
    let hmi = station(&app.db, app.address, 1)
        .await
        .get("/cells/1/hmi")
        .await
        .body;
    assert!(
        !hmi.contains("Unfinished"),
        "a draft is not offered to the station"
    );
}

#[tokio::test]
async fn the_reference_job_drawing_has_one_node_per_task_and_shows_the_two_or_choices() {
    let app = spawn_app().await;
    let job = job_named(&app, "Connector box").await;
    let Reply {
        status, body: svg, ..
    } = app
        .engineer
        .get(&format!("/jobs/{job}/versions/1/drawing.svg"))
        .await;
    assert_eq!(status, 200);
    assert_eq!(svg.matches("<g class=\"task").count(), 15);
    assert_eq!(
        svg.matches("class=\"task final\"").count(),
        1,
        "the final task is marked"
    );
    assert_eq!(svg.matches("<g class=\"choice\"").count(), 2);
    let page = app.engineer.get(&format!("/jobs/{job}")).await.body;
    assert_eq!(
        page.matches("<g class=\"task").count(),
        15,
        "the job page shows it"
    );
}

#[tokio::test]
async fn a_new_version_page_shows_what_changed_since_the_previous_one() {
    let app = spawn_app().await;
    let job = job_named(&app, "Connector box").await;
    let mut edit = task("T10", "operator", "T6 | T9");
    edit.push(("original", "T10"));
    set(&mut edit, "duration", "7");
    assert_eq!(add_task(&app, job, &edit).await.status, 303);
    let opened = opened(&app, job).await;
    let reply = app
        .engineer
        .post_form(&format!("/jobs/{job}/release"), &[("opened", &opened)])
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    assert_eq!(
        reply.location(),
        format!("/jobs/{job}/versions/2?released=1")
    );
    let page = app.engineer.get(reply.location()).await.body;
    assert!(page.contains("What changed since version 1"), "{page}");
    assert!(page.contains("T10 duration"), "{page}");
    assert!(page.contains("T10 description"), "{page}");
    assert!(page.contains("Released: "), "what was released: {page}");
}

#[tokio::test]
async fn the_try_it_panel_shows_a_timeline_and_the_makespan() {
    let app = spawn_app().await;
    let job = job_named(&app, "Connector box").await;
    let path = format!("/jobs/{job}?try=1&level=2&robot=absent&fail=");
    let Reply {
        status, body: page, ..
    } = app.engineer.get(&path).await;
    assert_eq!(status, 200);
    assert!(page.contains("id=\"makespan\""), "{page}");
    assert!(page.contains("class=\"gantt\""), "a timeline");
    let page = app
        .engineer
        .get(&format!("/jobs/{job}?try=1&fail=T99"))
        .await
        .body;
    assert!(
        page.contains("there is no task &#39;T99&#39;") || page.contains("there is no task 'T99'")
    );
}

#[tokio::test]
async fn a_run_keeps_the_version_it_started_on_when_a_newer_one_is_released() {
    let app = spawn_app().await;
    let _panda = app.panda(0.005, &[]);
    let job = job_named(&app, "Connector box").await;
    let v1 = app.db.versions(job).await.expect("v")[0].id;
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.wait_for("the panda", |s| s.robots.iter().any(|r| r.connected))
        .await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;

    let mut edit = task("T1", "operator", "");
    edit.push(("original", "T1"));
    set(&mut edit, "description", "Begin the job");
    assert_eq!(add_task(&app, job, &edit).await.status, 303);
    let opened = opened(&app, job).await;
    let reply = app
        .engineer
        .post_form(&format!("/jobs/{job}/release"), &[("opened", &opened)])
        .await;
    assert_eq!(reply.status, 303);

    hmi.done_to_the_end().await;
    let run = app.db.last_run(1).await.expect("db").expect("a run");
    assert_eq!(run.outcome, RunOutcome::Finished);
    assert_eq!(run.job_version_id, v1, "the run finished on version 1");
    let newest = app.db.jobs().await.expect("jobs");
    let newest = newest.iter().find(|j| j.id == job).expect("the job");
    assert_eq!(newest.version, 2, "the next run starts version 2");
}

#[tokio::test]
async fn a_version_downloads_as_graphviz_dot_and_as_a_planner_instance_the_planner_accepts() {
    let app = spawn_app().await;
    let job = job_named(&app, "Connector box").await;
    let Reply {
        status, body: dot, ..
    } = app
        .engineer
        .get(&format!("/jobs/{job}/versions/1/graph.dot"))
        .await;
    assert_eq!(status, 200);
    assert!(dot.starts_with("digraph"), "{dot}");
    assert!(dot.contains("T15"));
    let path = format!("/jobs/{job}/versions/1/planner.json");
    let Reply {
        status, body: json, ..
    } = app.engineer.get(&path).await;
    assert_eq!(status, 200);
    let instance = tandem::planner::instance::Instance::from_json(&json).expect("an instance");
    assert!(instance.validate().is_ok(), "the planner accepts it");
}

#[tokio::test]
async fn a_cell_offers_only_the_released_jobs_ticked_for_it_and_stores_a_robot_token() {
    let app = spawn_app().await;
    let job = job_named(&app, "Gearbox cover").await;
    let job = job.to_string();
    let reply = app
        .engineer
        .post_form("/cells/1", &[("name", "Cell A"), ("job", &job)])
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    let hmi = station(&app.db, app.address, 1)
        .await
        .get("/cells/1/hmi")
        .await
        .body;
    assert!(hmi.contains("Gearbox cover"));
    assert!(!hmi.contains(">Connector box<"), "no longer offered: {hmi}");
    let fields = [("actor", "ur5"), ("kind", "robot"), ("name", "UR5")];
    assert_eq!(
        app.engineer
            .post_form("/cells/1/actors", &fields)
            .await
            .status,
        303
    );
    let page = app.engineer.get("/cells").await.body;
    assert!(page.contains("Cell A") && page.contains("UR5"), "{page}");
    assert!(
        page.contains("no token: connects without one (demo cell)"),
        "{page}"
    );
    assert!(
        !page.contains("Make a new token"),
        "only an admin makes tokens"
    );
    // An admin makes the robot's token: shown on the page that made it, never again.
    let made = app.admin.post_form("/cells/1/actors/ur5/token", &[]).await;
    assert_eq!(made.status, 200, "{}", made.body);
    let token = made
        .body
        .split(r#"<code id="robot-token">"#)
        .nth(1)
        .and_then(|rest| rest.split('<').next())
        .expect("the new token is shown")
        .to_string();
    assert_eq!(token.len(), 43);
    let stored = app.db.robot_credential(1, "ur5").await.unwrap().unwrap();
    assert_eq!(
        stored.token_hash,
        Some(tandem::auth::secret::token_hash(&token))
    );
    let later = app.admin.get("/cells").await.body;
    assert!(!later.contains(&token), "the token is shown once");
    assert!(later.contains("token made"), "{later}");
    let bad = [("actor", "arm two"), ("kind", "robot")];
    let reply = app.engineer.post_form("/cells/1/actors", &bad).await;
    assert_eq!(reply.status, 422);
    assert!(
        reply
            .body
            .contains("the id &#39;arm two&#39; may only use letters, digits"),
        "{}",
        reply.body
    );
}

#[tokio::test]
async fn a_cells_policy_is_chosen_on_its_form_and_a_wrong_one_is_refused_without_storing() {
    let app = spawn_app().await;
    let page = app.engineer.get("/cells").await.body;
    assert!(
        page.contains(r#"<option value="paper" selected>"#),
        "{page}"
    );
    let job = job_named(&app, "Connector box").await.to_string();
    let reply = app
        .engineer
        .post_form(
            "/cells/1",
            &[("name", "Cell 1"), ("policy", "fastest"), ("job", &job)],
        )
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    assert_eq!(app.db.cell_policy(1).await.expect("read"), Policy::Fastest);
    let page = app.engineer.get("/cells").await.body;
    assert!(page.contains(r#"<option value="fastest" selected>"#));

    let reply = app
        .engineer
        .post_form(
            "/cells/1",
            &[("name", "Renamed"), ("policy", "quickest"), ("job", &job)],
        )
        .await;
    assert_eq!(reply.status, 422);
    assert!(
        reply
            .body
            .contains("policy: &#39;quickest&#39; is not a policy; choose paper or fastest"),
        "{}",
        reply.body
    );
    assert_eq!(app.db.cell_policy(1).await.expect("read"), Policy::Fastest);
    let cells = app.db.cells().await.expect("cells");
    assert_eq!(cells[0].name, "Cell 1", "nothing stored");
}

#[tokio::test]
async fn a_cell_added_on_the_form_runs_at_once_with_the_robot_added_to_it() {
    let app = spawn_app().await;
    assert_eq!(
        app.engineer
            .post_form("/cells", &[("name", "Cell 2")])
            .await
            .status,
        303
    );
    let cell = app.db.cells().await.expect("cells")[1].id;
    let Reply {
        status,
        body: station,
        ..
    } = station(&app.db, app.address, cell)
        .await
        .get(&format!("/cells/{cell}/hmi"))
        .await;
    assert_eq!(status, 200, "the station is there without a restart");
    assert!(station.contains("Cell 2"));

    let mut robot = Robot::connect_to(&app, cell).await;
    let mut hello = FromRobot::Hello {
        actor: "panda".into(),
        token: None,
        skills: None,
    };
    robot.send(&hello).await;
    assert!(
        matches!(robot.next().await, Some(ToRobot::Error { message }) if message.contains("not a robot")),
        "no robot yet"
    );
    let fields = [("actor", "panda"), ("kind", "robot"), ("name", "Panda 2")];
    let path = format!("/cells/{cell}/actors");
    assert_eq!(app.engineer.post_form(&path, &fields).await.status, 303);
    robot.send(&hello).await;
    assert!(
        matches!(robot.next().await, Some(ToRobot::Error { message }) if message.contains("has no token yet")),
        "a cell that is not the demo's needs its robots' tokens"
    );
    let token = robot_token(&app.db, cell, "panda").await;
    hello = FromRobot::Hello {
        actor: "panda".into(),
        token: Some(token),
        skills: None,
    };
    let job = job_named(&app, "Connector box").await.to_string();
    let fields = [("name", "Cell 2, left"), ("policy", "paper"), ("job", &job)];
    let path = format!("/cells/{cell}");
    assert_eq!(app.engineer.post_form(&path, &fields).await.status, 303);
    robot.send(&hello).await;
    assert!(matches!(robot.next().await, Some(ToRobot::Welcome { .. })));

    let mut hmi = Hmi::connect(&app, cell).await;
    hmi.wait_for("the new name and the robot", |s| {
        s.cell_name == "Cell 2, left" && s.robots.iter().any(|r| r.connected)
    })
    .await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let run = hmi.last.run.clone().expect("a run");
    assert_eq!(run.instruction.map(|i| i.task).as_deref(), Some("T1"));
}

#[tokio::test]
async fn a_level_set_by_hand_is_recorded_with_the_engineers_account_and_why() {
    let app = spawn_app().await;
    let job = job_named(&app, "Connector box").await.to_string();
    let nora = app.operator_id("Nora Novice").await;
    let path = format!("/operators/{nora}/levels");
    let fields = [
        ("job", job.as_str()),
        ("level", "2"),
        ("why", "passed the wiring course"),
    ];
    assert_eq!(app.engineer.post_form(&path, &fields).await.status, 303);
    assert_eq!(
        app.db
            .level(nora, job.parse().unwrap_or(0))
            .await
            .expect("level"),
        2
    );
    let page = app.engineer.get("/operators").await.body;
    assert!(
        page.contains("1 → 2 by Test Engineer: passed the wiring course"),
        "{page}"
    );
    let trail = app.supervisor.get("/audit?action=level+set").await.body;
    assert!(
        trail.contains("Test Engineer") && trail.contains("Nora Novice"),
        "{trail}"
    );
    let reply = app
        .engineer
        .post_form(&path, &[("job", &job), ("level", "0"), ("why", "y")])
        .await;
    assert_eq!(reply.status, 422);
    assert!(reply.body.contains("1 or more"));
    let reply = app
        .engineer
        .post_form(&path, &[("job", &job), ("level", "3")])
        .await;
    assert!(reply.body.contains("say why"));
}

#[tokio::test]
async fn a_retired_job_is_no_longer_offered_on_the_station() {
    let app = spawn_app().await;
    let job = job_named(&app, "Gearbox cover").await;
    let reply = app
        .engineer
        .post_form(&format!("/jobs/{job}/versions/1/retire"), &[])
        .await;
    assert_eq!(reply.status, 303);
    assert_eq!(
        app.db.versions(job).await.expect("v")[0].status,
        VersionStatus::Retired
    );
    let hmi = station(&app.db, app.address, 1)
        .await
        .get("/cells/1/hmi")
        .await
        .body;
    assert!(!hmi.contains("Gearbox cover"), "{hmi}");
    assert!(hmi.contains("Connector box"));
}

#[tokio::test]
async fn tasks_move_up_and_down_and_a_duplicate_comes_right_after_its_original() {
    let app = spawn_app().await;
    let job = new_job(&app, "Order").await;
    for id in ["A", "B", "C"] {
        assert_eq!(
            add_task(&app, job, &task(id, "operator", "")).await.status,
            303
        );
    }
    let first = opened(&app, job).await;
    let path = format!("/jobs/{job}/tasks/C/move");
    let fields = [("opened", first.as_str()), ("dir", "up")];
    assert_eq!(app.engineer.post_form(&path, &fields).await.status, 303);
    let second = opened(&app, job).await;
    let path = format!("/jobs/{job}/tasks/A/duplicate");
    assert_eq!(
        app.engineer
            .post_form(&path, &[("opened", &second)])
            .await
            .status,
        303
    );
    let ids: Vec<String> = working_job(&app, job)
        .await
        .tasks
        .iter()
        .map(|t| t.id.clone())
        .collect();
    assert_eq!(ids, ["A", "A_2", "C", "B"]);
}

#[tokio::test]
async fn removing_an_actor_that_tasks_use_is_refused_with_the_tasks_named() {
    let app = spawn_app().await;
    let job = job_named(&app, "Connector box").await;
    let opened = opened(&app, job).await;
    let fields = [
        ("opened", opened.as_str()),
        ("description", "Casing, three connectors, four wires"),
        ("actors", "operator human"),
    ];
    let reply = app
        .engineer
        .post_form(&format!("/jobs/{job}/job"), &fields)
        .await;
    assert_eq!(reply.status, 422);
    assert!(
        reply.body.contains("T3: actor: unknown actor"),
        "{}",
        reply.body
    );
    assert_eq!(
        app.db.versions(job).await.expect("v").len(),
        1,
        "nothing stored"
    );
    let fields = [("opened", opened.as_str()), ("actors", "panda android")];
    let reply = app
        .engineer
        .post_form(&format!("/jobs/{job}/job"), &fields)
        .await;
    assert!(reply.body.contains("human or robot"), "{}", reply.body);
}

#[tokio::test]
async fn a_recovery_template_still_named_by_a_task_cannot_be_deleted() {
    let app = spawn_app().await;
    let job = job_named(&app, "Connector box").await;
    let opened = opened(&app, job).await;
    let path = format!("/jobs/{job}/templates/by_hand_c1/delete");
    let reply = app.engineer.post_form(&path, &[("opened", &opened)]).await;
    assert_eq!(reply.status, 422);
    assert!(
        reply
            .body
            .contains("unknown recovery template &#39;by_hand_c1&#39;")
            || reply
                .body
                .contains("unknown recovery template 'by_hand_c1'"),
        "{}",
        reply.body
    );
    assert_eq!(
        app.db.versions(job).await.expect("v").len(),
        1,
        "nothing stored"
    );
}

#[tokio::test]
async fn two_first_edits_of_a_released_job_make_one_draft_and_the_second_is_refused() {
    let app = spawn_app().await;
    let job = job_named(&app, "Connector box").await;
    let opened = opened(&app, job).await;
    let path = format!("/jobs/{job}/tasks");
    let mut first = vec![("opened", opened.as_str()), ("original", "T1")];
    first.extend(task("T1", "operator", ""));
    assert_eq!(app.engineer.post_form(&path, &first).await.status, 303);
    let mut second = vec![("opened", opened.as_str())];
    second.extend(task("T16", "operator", "T15"));
    let reply = app.engineer.post_form(&path, &second).await;
    assert_eq!(reply.status, 409);
    assert!(reply.body.contains("T1 description"), "{}", reply.body);
    let versions = app.db.versions(job).await.expect("versions");
    let statuses: Vec<&str> = versions.iter().map(|v| v.status.as_str()).collect();
    assert_eq!(statuses, ["draft", "released"]);
    assert!(working_job(&app, job).await.task("T16").is_none());
}

const CAPABILITIES: &str = include_str!("../examples/aluminium-structure.capabilities.toml");

/// The reference capability file with the first `from` replaced by `to`, and the line the
/// change is on.
fn broken_capabilities(from: &str, to: &str) -> (String, usize) {
    let at = CAPABILITIES.find(from).expect("the text to change");
    let line = CAPABILITIES[..at].lines().count() + 1;
    (CAPABILITIES.replacen(from, to, 1), line)
}

/// One action's row of the cost table: each agent's cost as shown, and the agent named
/// in the last column.
fn cost_row(page: &str, action: &str) -> (Vec<String>, String) {
    let start = page
        .find(&format!("id=\"action-{action}\""))
        .unwrap_or_else(|| panic!("a row for {action}: {page}"));
    let row = &page[start..start + page[start..].find("</tr>").unwrap_or(0)];
    let costs = row
        .split("class=\"cost")
        .skip(1)
        .filter_map(cell_text)
        .map(str::to_string)
        .collect();
    let agent = row
        .split("class=\"agent")
        .nth(1)
        .and_then(cell_text)
        .unwrap_or_default();
    (costs, agent.to_string())
}

/// The text of a cell whose opening tag `part` starts inside.
fn cell_text(part: &str) -> Option<&str> {
    part.split_once('>')
        .map_or("", |(_, t)| t)
        .split('<')
        .next()
}

#[tokio::test]
async fn the_cost_table_of_the_reference_cell_gives_the_panda_the_places_and_the_hold_and_the_operator_the_rest()
 {
    let app = spawn_app().await;
    let Reply {
        status, body: form, ..
    } = app.engineer.get("/capabilities").await;
    assert_eq!(status, 200);
    assert!(form.contains("id=\"capabilities-text\""), "{form}");
    assert!(
        form.contains("place-sp"),
        "the example is in the form: {form}"
    );
    assert!(form.contains("href=\"/capabilities\""), "in the navigation");
    assert!(
        !form.contains("id=\"cost-table\""),
        "no table before the button"
    );

    let reply = app
        .engineer
        .post_form("/capabilities", &[("text", CAPABILITIES)])
        .await;
    assert_eq!(reply.status, 200, "{}", reply.body);
    let page = &reply.body;
    assert!(page.contains("id=\"cost-table\""), "{page}");
    assert!(page.contains("[[agent]]"), "the text stays in the form");
    for action in ["place-sp", "place-cj", "place-lp", "hold-cj"] {
        let (costs, agent) = cost_row(page, action);
        assert_eq!(agent, "panda", "{action}: {costs:?}");
        assert_ne!(costs[0], "inf", "{action}: {costs:?}");
    }
    for action in ["place-sp", "place-cj", "place-lp"] {
        let (costs, _) = cost_row(page, action);
        assert_eq!(
            costs[1], "inf",
            "the operator cannot reach the desk: {costs:?}"
        );
    }
    for action in ["align-cj", "align-lp", "screw-cj", "screw-lp"] {
        let (costs, agent) = cost_row(page, action);
        assert_eq!(agent, "operator", "{action}: {costs:?}");
        assert_eq!(costs[0], "inf", "the panda lacks the skill: {costs:?}");
    }
    assert!(
        !page.contains("no agent can do this"),
        "every action has an agent"
    );
}

#[tokio::test]
async fn an_action_no_agent_can_do_is_flagged_in_the_cost_table() {
    let app = spawn_app().await;
    // The panda cannot screw, and now neither can the operator.
    let (text, _) = broken_capabilities("\"tool-action\", ", "");
    let reply = app
        .engineer
        .post_form("/capabilities", &[("text", &text)])
        .await;
    assert_eq!(reply.status, 200, "{}", reply.body);
    let (costs, agent) = cost_row(&reply.body, "screw-cj");
    assert_eq!(costs, ["inf", "inf"]);
    assert_eq!(agent, "no agent can do this");
    assert!(
        reply.body.contains("class=\"unassigned\""),
        "{}",
        reply.body
    );
}

#[tokio::test]
async fn a_bad_capability_file_shows_each_problem_with_its_line_and_no_table() {
    let app = spawn_app().await;
    let (text, line) = broken_capabilities("skill = \"tool-action\"", "skill = \"weld\"");
    let reply = app
        .engineer
        .post_form("/capabilities", &[("text", &text)])
        .await;
    assert_eq!(reply.status, 422);
    assert!(reply.body.contains("weld"), "{}", reply.body);
    assert!(
        reply.body.contains(&format!("line {line},")),
        "{}",
        reply.body
    );
    assert!(!reply.body.contains("id=\"cost-table\""), "no table");
    assert!(
        reply.body.contains("skill = &#34;weld&#34;"),
        "the text stays"
    );

    let (text, load_line) = broken_capabilities("load = 0.392", "load = -0.392");
    let time_line = load_line + 1;
    let text = text.replacen("time = 20", "time = 0", 1);
    let reply = app
        .engineer
        .post_form("/capabilities", &[("text", &text)])
        .await;
    assert_eq!(reply.status, 422);
    let body = &reply.body;
    assert!(
        body.contains(&format!(
            "line {load_line}, column 8: place-sp: load: must be 0 or more"
        )),
        "{body}"
    );
    assert!(
        body.contains(&format!(
            "line {time_line}, column 8: place-sp: time: must be more than 0"
        )),
        "{body}"
    );
    assert!(!body.contains("id=\"cost-table\""), "no table");
}

#[tokio::test]
async fn a_model_that_is_not_built_in_is_refused_with_the_built_in_ones_named() {
    let app = spawn_app().await;
    let (text, line) = broken_capabilities("model = \"human-arm\"", "model = \"arm.urdf\"");
    let reply = app
        .engineer
        .post_form("/capabilities", &[("text", &text)])
        .await;
    assert_eq!(reply.status, 422);
    let body = &reply.body;
    assert!(body.contains(&format!("line {line},")), "{body}");
    assert!(body.contains("arm.urdf is not a built-in model"), "{body}");
    assert!(body.contains("panda, human-arm"), "{body}");
    assert!(!body.contains("id=\"cost-table\""), "no table");
}

#[tokio::test]
async fn an_over_long_capability_file_is_refused_with_a_message() {
    let app = spawn_app().await;
    let padding = "# padding\n".repeat(30_000);
    let text = format!("{CAPABILITIES}{padding}");
    let reply = app
        .engineer
        .post_form("/capabilities", &[("text", &text)])
        .await;
    assert_eq!(reply.status, 413);
    assert!(reply.body.contains("longer than 256 KiB"), "{}", reply.body);
    assert!(!reply.body.contains("id=\"cost-table\""), "no table");
}

/// One robot, one action: a table that is quick to work out.
const ONE_PLACE: &str = "[[agent]]\nid = \"panda\"\nkind = \"robot\"\nmodel = \"panda\"\nbase = [0.0, 0.0, 0.9]\nskills = [\"place\"]\n\n[[action]]\nid = \"place\"\nskill = \"place\"\nposition = [0.5, 0.0, 1.0]\ntime = 10\n";

#[tokio::test]
async fn a_quick_cost_table_asked_while_a_long_one_is_worked_out_answers_first_and_both_answer() {
    let app = spawn_app().await;
    let engineer = app.engineer.clone();
    let long = tokio::spawn(async move {
        let text = generate::worst_case(2, 3, 3);
        engineer
            .post_form("/capabilities", &[("text", &text)])
            .await
    });
    // Let the long one begin (it takes seconds in a debug build) before the quick one is
    // asked: tables worked out one at a time would have the quick one wait for it.
    tokio::time::sleep(std::time::Duration::from_millis(300)).await;
    let quick = app
        .engineer
        .post_form("/capabilities", &[("text", ONE_PLACE)])
        .await;
    assert_eq!(quick.status, 200, "{}", quick.body);
    assert!(quick.body.contains("id=\"action-place\""), "{}", quick.body);
    assert!(
        !long.is_finished(),
        "the quick table did not wait for the long one"
    );
    let long = long.await.expect("the long request");
    assert_eq!(long.status, 200, "{}", long.body);
    assert!(long.body.contains("id=\"action-a2\""), "{}", long.body);
}

#[tokio::test]
async fn a_capability_file_beyond_the_limits_is_refused_naming_what_is_too_many() {
    let app = spawn_app().await;
    let text = generate::worst_case(16, 500, 63);
    let reply = app
        .engineer
        .post_form("/capabilities", &[("text", &text)])
        .await;
    assert_eq!(reply.status, 422);
    assert!(
        reply
            .body
            .contains("16 agents at 63 distinct places are 1008 reaches; at most 1000"),
        "{}",
        reply.body
    );
    assert!(!reply.body.contains("id=\"cost-table\""), "no table");
}

#[tokio::test]
async fn the_cost_table_downloads_as_a_planning_instance_the_planner_allocates_from() {
    let app = spawn_app().await;
    let form = app.engineer.get("/capabilities").await.body;
    assert!(
        form.contains("formaction=\"/capabilities/instance\""),
        "{form}"
    );
    let reply = app
        .engineer
        .post_form("/capabilities/instance", &[("text", CAPABILITIES)])
        .await;
    assert_eq!(reply.status, 200, "{}", reply.body);
    assert!(
        reply
            .header("content-disposition")
            .contains("attachment; filename=\"capability-instance.json\""),
        "{:?}",
        reply.headers
    );
    let instance = Instance::from_json(&reply.body).expect("a planning instance");
    let problem = instance.validate().expect("a valid one");
    let outcome = solve(&problem, Objective::Total, Options::default());
    assert!(outcome.optimal);
    let plan = outcome.plan.to_json(&problem);
    let agent_of = |action: &str| {
        plan.iter()
            .find(|e| e.action == action)
            .map(|e| e.agent.to_string())
            .unwrap_or_else(|| panic!("{action} is planned"))
    };
    assert_eq!(agent_of("place-lp"), "panda");
    assert_eq!(agent_of("screw-lp"), "operator");

    let (text, line) = broken_capabilities("skill = \"tool-action\"", "skill = \"weld\"");
    let refused = app
        .engineer
        .post_form("/capabilities/instance", &[("text", &text)])
        .await;
    assert_eq!(refused.status, 422);
    assert!(
        refused.body.contains(&format!("line {line}")),
        "{}",
        refused.body
    );
    assert!(
        !refused.header("content-disposition").contains("attachment"),
        "no file for a bad cell"
    );
}

/// A job whose last task needs level 2: a novice's run of it blocks before the end.
const EXPERT_FINISH: &str = r#"name = "Expert finish"
[[actors]]
id = "operator"
kind = "human"
[[tasks]]
id = "A"
description = "Prepare the part"
actor = "operator"
duration = 2.0
[[tasks]]
id = "E"
description = "Seal it as an expert"
actor = "operator"
precedence = "A"
level = 2
final = true
duration = 1.0
"#;

#[tokio::test]
async fn a_level_raised_by_hand_unblocks_the_operators_run_at_once() {
    let app = spawn_app().await;
    let job = jobfile::read(EXPERT_FINISH).expect("valid");
    let job_id = app.db.save_job(EXPERT_FINISH, &job).await.expect("saved");
    let mut offered = app.db.offered_job_ids(1).await.expect("offers");
    offered.push(job_id);
    app.db.set_offered_jobs(1, &offered).await.expect("offered");
    let nora = app.operator_id("Nora Novice").await;

    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.start_run(&app, "Nora Novice", "Expert finish").await;
    // No way to the end is open to a novice, so the run waits from its start.
    let blocked = hmi
        .wait_for("the run blocked for want of level 2", |s| {
            s.run
                .as_ref()
                .is_some_and(|r| r.status == RunStatus::Blocked)
        })
        .await;
    let reason = blocked.run.and_then(|r| r.reason).unwrap_or_default();
    assert_eq!(
        reason,
        "“Seal it as an expert” needs level 2; the operator has level 1 on this job. A supervisor can set the level; the run goes on by itself once it is set."
    );

    let fields = [
        ("job", job_id.to_string()),
        ("level", "2".into()),
        ("by", "Sam Supervisor".into()),
        ("why", "signed off on sealing".into()),
    ];
    let fields: Vec<(&str, &str)> = fields.iter().map(|(k, v)| (*k, v.as_str())).collect();
    let path = format!("/operators/{nora}/levels");
    assert_eq!(app.engineer.post_form(&path, &fields).await.status, 303);
    let resumed = hmi
        .wait_for("the run going on, without a new run", |s| {
            s.run
                .as_ref()
                .is_some_and(|r| r.instruction.as_ref().is_some_and(|i| i.task == "A"))
        })
        .await;
    let run = resumed.run.expect("the run");
    assert_eq!((run.status.as_str(), run.level), ("running", 2));
    assert_eq!(
        hmi.done_to_the_end().await,
        [("A".into(), "step".into()), ("E".into(), "step".into())]
    );
}

// ---- formulas nested too deep ----

/// A job whose task B waits for A inside `depth` parentheses.
fn deeply_nested_job(depth: usize) -> String {
    format!(
        "name = \"Deep\"\n\n[[actors]]\nid = \"operator\"\nkind = \"human\"\n\n\
         [[tasks]]\nid = \"A\"\ndescription = \"a\"\nactor = \"operator\"\n\n\
         [[tasks]]\nid = \"B\"\ndescription = \"b\"\nactor = \"operator\"\nfinal = true\n\
         precedence = \"{}A{}\"\n",
        "(".repeat(depth),
        ")".repeat(depth)
    )
}

#[tokio::test]
async fn an_upload_nested_4000_parentheses_deep_is_refused_by_name_and_the_server_goes_on() {
    let app = spawn_app().await;
    let text = deeply_nested_job(4_000);
    assert!(text.len() < 8_300, "an 8 KB file: {}", text.len());
    let reply = upload(&app, &text).await;
    assert_eq!(reply.status, 422, "{}", reply.body);
    let at = text.find("precedence = \"").expect("the formula") + 14 + 32;
    let (line, column) = jobfile::line_column(&text, at);
    let expected = format!(
        "line {line}, column {column}: B: precedence: parentheses nested deeper than 32 levels"
    );
    assert!(reply.body.contains(&expected), "{expected}: {}", reply.body);
    // The server is still there for everyone else, and takes the same job nested sanely.
    assert_eq!(app.engineer.get("/").await.status, 200);
    assert_eq!(upload(&app, &deeply_nested_job(3)).await.status, 303);
}

#[tokio::test]
async fn a_task_form_nested_4000_parentheses_deep_is_refused_next_to_its_field() {
    let app = spawn_app().await;
    let job = new_job(&app, "Deep in the form").await;
    assert_eq!(
        add_task(&app, job, &task("A", "operator", "")).await.status,
        303
    );
    let deep = format!("{}A{}", "(".repeat(4_000), ")".repeat(4_000));
    let reply = add_task(&app, job, &task("B", "operator", &deep)).await;
    assert_eq!(reply.status, 422);
    assert!(reply.body.contains("id=\"error-task-precedence\""));
    assert!(
        reply.body.contains(
            "the precedence of B does not parse at line 1, column 33 (after &#39;((((((((((((((((((((((((&#39;): parentheses nested deeper than 32 levels"
        ) || reply.body.contains(
            "the precedence of B does not parse at line 1, column 33 (after '(((((((((((((((((((((((('): parentheses nested deeper than 32 levels"
        ),
        "{}",
        reply.body
    );
    assert!(
        working_job(&app, job).await.task("B").is_none(),
        "nothing stored"
    );
    assert_eq!(app.engineer.get(&format!("/jobs/{job}")).await.status, 200);
}

// ---- warnings ----

#[tokio::test]
async fn the_job_page_warns_about_an_alternative_never_needed_and_the_job_still_releases() {
    let app = spawn_app().await;
    let text = "name = \"Warned\"\n\n[[actors]]\nid = \"operator\"\nkind = \"human\"\n\n\
        [[tasks]]\nid = \"k3\"\ndescription = \"spacer\"\nactor = \"operator\"\n\n\
        [[tasks]]\nid = \"k5\"\ndescription = \"plate\"\nactor = \"operator\"\n\n\
        [[tasks]]\nid = \"k6\"\ndescription = \"screw\"\nactor = \"operator\"\nfinal = true\n\
        precedence = \"(k5 & k3) | k5\"\n";
    assert_eq!(upload(&app, text).await.status, 303);
    let job = job_named(&app, "Warned").await;
    let page = app.engineer.get(&format!("/jobs/{job}")).await.body;
    let (line, column) = jobfile::line_column(text, text.find("k5 & k3").expect("there"));
    for warning in [
        format!(
            "<li class=\"warning\">{line}:{column}: warning: k6: precedence: the alternative (k5 &#38; k3) is never needed: k5 alone suffices</li>"
        ),
        "warning: k3: leads to no final task".to_string(),
    ] {
        assert!(page.contains(&warning), "{warning}: {page}");
    }
    assert!(page.contains("This draft is complete."), "{page}");
    let opened = opened(&app, job).await;
    let reply = app
        .engineer
        .post_form(&format!("/jobs/{job}/release"), &[("opened", &opened)])
        .await;
    assert_eq!(
        reply.status, 303,
        "warnings do not stop a release: {}",
        reply.body
    );
    assert_eq!(
        app.db.versions(job).await.expect("v")[0].status,
        VersionStatus::Released
    );
}

#[tokio::test]
async fn a_planning_instance_of_a_task_with_too_many_alternatives_is_refused_by_name() {
    let app = spawn_app().await;
    let mut text =
        "name = \"Many ways\"\n\n[[actors]]\nid = \"operator\"\nkind = \"human\"\n".to_string();
    for i in 1..=14 {
        text += &format!("\n[[tasks]]\nid = \"A{i}\"\ndescription = \"a\"\nactor = \"operator\"\n");
    }
    let pairs: Vec<String> = (0..7)
        .map(|i| format!("(A{} | A{})", 2 * i + 1, 2 * i + 2))
        .collect();
    text += &format!(
        "\n[[tasks]]\nid = \"F\"\ndescription = \"f\"\nactor = \"operator\"\nfinal = true\nprecedence = \"{}\"\n",
        pairs.join(" & ")
    );
    assert_eq!(upload(&app, &text).await.status, 303);
    let job = job_named(&app, "Many ways").await;
    let reply = app
        .engineer
        .get(&format!("/jobs/{job}/versions/1/planner.json"))
        .await;
    assert_eq!(reply.status, 422);
    assert!(
        reply.body.contains(
            "F: precedence: written out as an OR of ANDs it has more than 64 alternatives"
        ),
        "{}",
        reply.body
    );
}

#[tokio::test]
async fn a_robot_task_with_a_skill_the_connected_panda_lacks_is_not_released() {
    let app = spawn_app().await;
    let _panda = app.panda(0.01, &[]);
    let mut hmi = common::hmi::Hmi::connect(&app, 1).await;
    hmi.wait_for_robot().await;
    let file = include_str!("../examples/connector-box.toml").replacen(
        "name = \"Connector box\"",
        "name = \"Flying box\"",
        1,
    );
    let file = file.replacen("skill = \"pick_place\"", "skill = \"fly\"", 1);
    assert_eq!(upload(&app, &file).await.status, 303);
    let job = job_named(&app, "Flying box").await;
    let opened = opened(&app, job).await;
    let reply = app
        .engineer
        .post_form(&format!("/jobs/{job}/release"), &[("opened", &opened)])
        .await;
    assert_eq!(reply.status, 422, "{}", reply.body);
    assert!(
        reply
            .body
            .contains("no robot &#39;panda&#39; has the skill &#39;fly&#39;"),
        "{}",
        reply.body
    );
    assert!(
        reply.body.contains("pick_place, place"),
        "the skills it has are named"
    );
    assert_eq!(
        app.db.versions(job).await.expect("v")[0].status,
        VersionStatus::Draft
    );
}
