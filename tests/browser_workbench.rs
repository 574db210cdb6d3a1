//! The engineer's workbench in a real headless Chromium (Debian's chromium and
//! chromium-driver) over WebDriver: a job built through the forms alone, released and run
//! on the station; a new version released while a run goes on; the drawing rendered; the
//! cost table of a capability file worked out, and a broken file's problem shown.

use crate::common::browser::{
    click, done_to_the_end, fill, screenshot, signed_in, station_with, text, wait_for, wait_text,
};
use crate::common::people;
use crate::common::{settings, spawn_app, start};
use fantoccini::{Client, Locator};
use serde_json::json;
use tandem::auth::credentials::CodeKind;
use tandem::auth::role::Role;
use tandem::core::job::ActorKind;
use tandem::core::job::Job;
use tandem::core::jobfile;
use tandem::core::policy::Policy;
use tandem::db::Db;
use tandem::db::audit::{AuditQuery, Author};
use tandem::db::states::{RunOutcome, VersionStatus};

fn list(items: Option<&Vec<String>>) -> String {
    items.map(|l| l.join(", ")).unwrap_or_default()
}

fn params(robot: Option<&tandem::core::job::RobotCommand>) -> (String, String) {
    match robot {
        None => (String::new(), String::new()),
        Some(r) if r.params.is_empty() => (r.skill.clone(), String::new()),
        Some(r) => (
            r.skill.clone(),
            serde_json::Value::Object(r.params.clone()).to_string(),
        ),
    }
}

/// Builds `job` on the page of a new, empty job through its forms; types a formula that
/// does not parse first for `T10` and checks the message shown next to the field.
async fn build_in_the_forms(client: &Client, job: &Job) {
    for template in &job.recovery_tasks {
        let (skill, params) = params(template.robot.as_ref());
        fill(client, "template-id", &template.id).await;
        fill(client, "template-description", &template.description).await;
        fill(
            client,
            "template-instruction",
            template.instruction.as_deref().unwrap_or(""),
        )
        .await;
        fill(client, "template-actor", &template.actor).await;
        fill(client, "template-duration", &template.duration.to_string()).await;
        fill(client, "template-skill", &skill).await;
        fill(client, "template-params", &params).await;
        click(client, "save-template").await;
        wait_text(client, "templates", "the new template", |t| {
            t.contains(&template.description)
        })
        .await;
    }
    for task in &job.tasks {
        let (skill, params) = params(task.robot.as_ref());
        fill(client, "task-id", &task.id).await;
        fill(client, "task-description", &task.description).await;
        fill(
            client,
            "task-instruction",
            task.instruction.as_deref().unwrap_or(""),
        )
        .await;
        fill(client, "task-actor", &task.actor).await;
        fill(client, "task-duration", &task.duration.to_string()).await;
        // The form shows the fields of the actor's kind only.
        if job.actor(&task.actor).map(|a| a.kind) == Some(ActorKind::Robot) {
            fill(client, "task-skill", &skill).await;
            fill(client, "task-params", &params).await;
        } else {
            fill(client, "task-level", &task.level.to_string()).await;
        }
        fill(
            client,
            "task-restore",
            &list(task.on_failure.restore.as_ref()),
        )
        .await;
        fill(
            client,
            "task-correct",
            &list(task.on_failure.correct.as_ref()),
        )
        .await;
        if task.is_final {
            click(client, "task-final").await;
        }
        if task.id == "T10" {
            fill(client, "task-precedence", "T6 |").await;
            click(client, "save-task").await;
            let error = wait_text(
                client,
                "error-task-precedence",
                "the formula's error",
                |t| !t.is_empty(),
            )
            .await;
            assert!(error.contains("does not parse"), "{error}");
            assert!(
                text(client, "tasks")
                    .await
                    .lines()
                    .all(|l| !l.starts_with("T10 "))
            );
        }
        fill(client, "task-precedence", &task.precedence.to_string()).await;
        click(client, "save-task").await;
        wait_for(client, &format!("task-{}", task.id)).await;
    }
}

/// A database with a cell, its actors and an operator, but no job: what an engineer
/// starts from.
async fn empty_database(dir: &tempfile::TempDir) {
    let url = format!("sqlite://{}", dir.path().join("tandem.db").display());
    let db = Db::open(&url).await.expect("the database opens");
    let cell = db.add_cell("Cell 1").await.expect("a cell");
    db.add_cell_actor(cell, "operator", ActorKind::Human, "Operator station")
        .await
        .expect("a slot");
    db.add_cell_actor(cell, "panda", ActorKind::Robot, "Franka Panda")
        .await
        .expect("a robot");
    let key = db.sign_in_key().await.expect("the key");
    let nora = people::account(&db, "Nora Novice", &[Role::Operator]).await;
    db.set_code(
        nora,
        CodeKind::Pin,
        Some(&key.hash("4711")),
        &Author::command_line(),
    )
    .await
    .expect("her PIN");
}

#[tokio::test]
async fn an_engineer_builds_the_reference_job_in_the_forms_releases_it_and_runs_it_on_the_station()
{
    let dir = tempfile::tempdir().expect("a temp dir");
    empty_database(&dir).await;
    let s = settings(&dir, "127.0.0.1:0");
    let app = start(dir, &s).await;
    let reference = jobfile::read(include_str!("../examples/connector-box.toml")).expect("valid");
    let b = signed_in(&app, Role::Engineer).await;
    let client = &b.client;
    client
        .goto(&app.url("/jobs"))
        .await
        .expect("the job list opens");
    fill(client, "new-name", &reference.name).await;
    click(client, "create-job").await;
    wait_for(client, "task-form").await;
    fill(
        client,
        "job-description",
        reference.description.as_deref().unwrap_or(""),
    )
    .await;
    client
        .find(Locator::Id("job-serial"))
        .await
        .expect("the serial rule's field")
        .select_by_value(reference.serial.need.name())
        .await
        .expect("a serial rule to choose");
    fill(
        client,
        "job-serial-pattern",
        reference.serial.pattern.as_deref().unwrap_or(""),
    )
    .await;
    click(client, "save-job").await;
    wait_for(client, "task-form").await;
    build_in_the_forms(client, &reference).await;

    let jobs = app.db.job_names().await.expect("jobs");
    let row = app
        .db
        .working_version(jobs[0].id)
        .await
        .expect("db")
        .expect("a draft");
    assert_eq!(row.status, VersionStatus::Draft);
    assert_eq!(
        jobfile::read(&row.source).expect("a complete job"),
        reference
    );

    click(client, "release").await;
    wait_text(client, "version-status", "the release", |t| {
        t.contains("released")
    })
    .await;

    client
        .goto(&app.url("/cells"))
        .await
        .expect("the cells page opens");
    let offer = client
        .find(Locator::Css("#cell-1 input[name=job]"))
        .await
        .expect("the job can be offered");
    offer.click().await.expect("ticked");
    // The cell lets the planner pick what starts (docs/scheduling.md).
    client
        .find(Locator::Css("#policy-1 option[value=fastest]"))
        .await
        .expect("the policy can be chosen")
        .click()
        .await
        .expect("chosen");
    client
        .find(Locator::Css("#cell-1 button[type=submit]"))
        .await
        .expect("a save button")
        .click()
        .await
        .expect("saved");
    wait_for(client, "cell-1").await;

    // The cell's robot needs its token: this is no demo database.
    let token = people::robot_token(&app.db, 1, "panda").await;
    let _panda = app.panda_with_token(0.005, &token);
    // The engineer makes this device the cell's station, then the operator signs in.
    client
        .goto(&app.url("/cells/1/hmi"))
        .await
        .expect("the station opens");
    wait_text(client, "not-a-station", "the enrolment", |t| {
        t.contains("not a station")
    })
    .await;
    click(client, "enrol").await;
    wait_text(client, "connection", "online", |t| t == "Online").await;
    // A badge scanner, or the PIN pad, ends with Enter (WebDriver's key U+E007).
    fill(client, "code", "4711\u{E007}").await;
    wait_text(client, "signed-in", "Nora signed in", |t| {
        t == "Nora Novice"
    })
    .await;
    wait_text(client, "robot-status", "the panda", |t| {
        t.contains("panda: idle")
    })
    .await;
    click(client, "start-run").await;
    let titles = done_to_the_end(client).await;
    assert_eq!(titles.first().map(String::as_str), Some("Start the job"));
    assert_eq!(
        titles.last().map(String::as_str),
        Some("Confirm completion")
    );
    let run = app.db.last_run(1).await.expect("db").expect("a run");
    assert_eq!(run.outcome, RunOutcome::Finished);
    assert_eq!(run.setup().policy, Policy::Fastest);
    let nora = app.operator_id("Nora Novice").await;
    assert_eq!(run.operator_id, nora, "the run is the signed-in operator's");
    let trail = app
        .db
        .audit(&AuditQuery::default(), None)
        .await
        .expect("the audit trail");
    let engineer = people::name_of(Role::Engineer);
    for action in [
        "job created",
        "job edited",
        "job released",
        "cell changed",
        "station enrolled",
    ] {
        assert!(
            trail
                .iter()
                .any(|r| r.action == action && r.account_name == engineer),
            "{action} by the engineer: {trail:?}"
        );
    }
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn a_run_in_progress_finishes_on_version_1_while_version_2_is_released() {
    let app = spawn_app().await;
    let _panda = app.panda(0.005, &[]);
    let station = station_with(&app, 1, Some("Nora Novice")).await;
    click(&station.client, "start-run").await;
    wait_text(&station.client, "title", "the first task", |t| {
        t == "Start the job"
    })
    .await;

    let b = signed_in(&app, Role::Engineer).await;
    let client = &b.client;
    let job = app.job_id("Connector box").await;
    client
        .goto(&app.url(&format!("/jobs/{job}?edit=T2")))
        .await
        .expect("the job page opens");
    fill(client, "task-description", "Place the casing").await;
    click(client, "save-task").await;
    wait_text(client, "job-status", "the new draft", |t| {
        t.contains("version 2 (draft)")
    })
    .await;
    click(client, "release").await;
    wait_text(client, "version-status", "version 2 released", |t| {
        t.contains("released")
    })
    .await;
    let changes = text(client, "changes").await;
    assert!(changes.contains("T2 description"), "{changes}");

    let titles = done_to_the_end(&station.client).await;
    assert_eq!(
        titles.get(1).map(String::as_str),
        Some("Pick and place casing"),
        "v1's text"
    );
    client
        .goto(&app.url("/jobs"))
        .await
        .expect("the job list opens");
    let jobs = text(client, "jobs").await;
    assert!(jobs.contains("v1 in Cell 1: finished"), "{jobs}");
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn the_drawing_of_the_reference_job_renders_in_the_browser() {
    let app = spawn_app().await;
    let job = app.job_id("Connector box").await;
    let b = signed_in(&app, Role::Engineer).await;
    let client = &b.client;
    client
        .goto(&app.url(&format!("/jobs/{job}")))
        .await
        .expect("the job page opens");
    let drawing = client
        .find(Locator::Css("#drawing svg"))
        .await
        .expect("a drawing");
    let png = drawing
        .screenshot()
        .await
        .expect("a screenshot of the drawing");
    assert!(png.starts_with(b"\x89PNG"), "a PNG");
    // The screenshot goes back into the page to count its pixels that are not background.
    let data = format!("data:image/png;base64,{}", base64(&png));
    let counted = client
        .execute_async(
            "const [src, done] = arguments; const img = new Image();
             img.onload = () => { const c = document.createElement('canvas');
               c.width = img.width; c.height = img.height; const g = c.getContext('2d');
               g.drawImage(img, 0, 0); const d = g.getImageData(0, 0, c.width, c.height).data;
               let ink = 0; for (let i = 0; i < d.length; i += 4) {
                 if (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200) ink++; }
               done([ink, c.width * c.height]); };
             img.onerror = () => done([-1, 0]); img.src = src;",
            vec![json!(data)],
        )
        .await
        .expect("the pixels are counted");
    let ink = counted[0].as_i64().unwrap_or(-1);
    let all = counted[1].as_i64().unwrap_or(0);
    assert!(all > 10_000, "the drawing has a size: {all} pixels");
    assert!(
        ink > all / 200,
        "the drawing is not blank: {ink} of {all} pixels drawn"
    );
    let nodes = client
        .find_all(Locator::Css("#drawing g.task"))
        .await
        .expect("nodes");
    assert_eq!(nodes.len(), 15);
    let _ = b.client.clone().close().await;
}

fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |n, (i, b)| n | u32::from(*b) << (16 - 8 * i));
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[tokio::test]
async fn the_cost_table_is_worked_out_in_the_browser_and_a_broken_file_shows_its_problem() {
    let app = spawn_app().await;
    let b = signed_in(&app, Role::Engineer).await;
    let client = &b.client;
    client
        .goto(&app.url("/jobs"))
        .await
        .expect("the workbench opens");
    client
        .find(Locator::LinkText("Costs"))
        .await
        .expect("the navigation links the cost table")
        .click()
        .await
        .expect("followed");
    wait_for(client, "capabilities-text").await;
    click(client, "work-out").await;
    wait_for(client, "cost-table").await;
    screenshot(client, "cost-table").await;
    for (action, agent) in [("place-sp", "panda"), ("align-cj", "operator")] {
        let row = text(client, &format!("action-{action}")).await;
        assert!(row.ends_with(agent), "{action} goes to the {agent}: {row}");
    }
    let cheapest = client
        .find(Locator::Css("#action-hold-cj td.cheapest"))
        .await
        .expect("the cheapest agent's cost is marked");
    assert_ne!(cheapest.text().await.expect("its text"), "inf");

    // The first action's skill becomes one that is not in the taxonomy.
    let reference = include_str!("../examples/aluminium-structure.capabilities.toml");
    let at = reference.find("skill = \"place\"").expect("a place action");
    let line = reference[..at].lines().count() + 1;
    let broken = reference.replacen("skill = \"place\"", "skill = \"weld\"", 1);
    fill(client, "capabilities-text", &broken).await;
    click(client, "work-out").await;
    let problems = wait_text(client, "capability-problems", "the problem", |t| {
        !t.is_empty()
    })
    .await;
    screenshot(client, "cost-problem").await;
    assert!(problems.contains("weld"), "{problems}");
    assert!(problems.contains(&format!("line {line},")), "{problems}");
    assert_eq!(text(client, "cost-table").await, "", "no table");
    let kept = client
        .find(Locator::Id("capabilities-text"))
        .await
        .expect("the form")
        .prop("value")
        .await
        .expect("its text");
    assert_eq!(
        kept.as_deref(),
        Some(broken.as_str()),
        "the text typed stays"
    );
    let _ = b.client.clone().close().await;
}
