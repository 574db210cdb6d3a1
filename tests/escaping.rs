//! Hostile text: markup (`<script>`, `"><img onerror=...>`, `]]>`, `&`, quotes) typed into
//! every text field of a job, a cell, an operator, a person's account, a note and a reason
//! comes back as text on every page and drawing (the workbench, the review, the users and
//! the audit trail, the account page, the station and its sign-in, the sign-in page and an
//! enrolment link), and no script runs in the browser nor breaks the content security
//! policy; a stored job whose actor id holds markup (saved before ids were checked) still
//! opens, runs its trial and is escaped; and a spreadsheet formula in a name, a note or a
//! reason is written to every CSV export (runs, tasks, audit) as text.

use fantoccini::Client;
use tandem::core::jobfile;
use tandem::core::status::RunStatus;
use tandem::protocol::{FromHmi, Phase};

use tandem::auth::role::Role;
use tandem::auth::secret::{new_token, token_hash};
use tandem::db::audit::Author;

use crate::common::browser::{self, csp_violations, watch_csp};
use crate::common::http::Http;
use crate::common::{Hmi, people, spawn_app};

/// What each field holds: a script, an attribute break-out with an event handler, a CDATA
/// end, an ampersand and both quotes.
const MARK: &str = r#"<script>window.pwned=1</script>"><img src=x onerror=window.pwned=2>]]>&'q"#;
/// An actor id a database from before the id rule may hold.
const LEGACY_ACTOR: &str = "<img src=x onerror=window.pwned=3>";

fn toml_string(text: &str) -> String {
    format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
}

fn hostile_job(name: &str) -> String {
    let m = toml_string(MARK);
    format!(
        r#"name = {name}
description = {m}

[[actors]]
id = "operator"
kind = "human"

[[actors]]
id = "panda"
kind = "robot"

[[tasks]]
id = "T1.a:b-c_d"
description = {m}
instruction = {m}
actor = "operator"

[[tasks]]
id = "T2"
description = {m}
actor = "panda"
precedence = "T1.a:b-c_d"
duration = 0.2
robot = {{ skill = "pick_place", object = {m} }}

[[tasks]]
id = "T3"
description = {m}
instruction = {m}
actor = "operator"
precedence = "T2"
final = true
on_failure = {{ restore = ["fix"] }}

[[recovery_tasks]]
id = "fix"
description = {m}
instruction = {m}
actor = "operator"
"#,
        name = toml_string(name)
    )
}

/// A job as an old database holds it: its human's id is markup; the robot's task first, so
/// that the human waits (the Gantt's waiting bar names the actor in its tooltip).
fn legacy_job() -> String {
    format!(
        r#"name = "Legacy box"

[[actors]]
id = {actor}
kind = "human"

[[actors]]
id = "panda"
kind = "robot"

[[tasks]]
id = "T1"
description = "Robot places the casing"
actor = "panda"
duration = 5.0

[[tasks]]
id = "T2"
description = "Close the box"
actor = {actor}
precedence = "T1"
final = true
"#,
        actor = toml_string(LEGACY_ACTOR)
    )
}

/// The page holds the marks as text and none as markup.
fn assert_escaped(path: &str, body: &str) {
    for raw in ["<script>window", "<img src=x", "\"><img", "]]>"] {
        assert!(
            !body.contains(raw),
            "{path} holds {raw:?} as markup:\n{body}"
        );
    }
    assert!(
        body.contains("window.pwned"),
        "{path} shows no mark at all:\n{body}"
    );
}

/// Each page of `paths` answers `status` to `http` and holds the marks as text.
async fn check_pages(http: &Http, status: u16, paths: &[String]) {
    for path in paths {
        let reply = http.get(path).await;
        assert_eq!(reply.status, status, "{path}: {}", reply.body);
        assert_escaped(path, &reply.body);
    }
}

/// No script of the marks ran, no element of theirs was made, and the page broke no rule
/// of the content security policy.
async fn assert_inert(client: &Client, what: &str) {
    let found = client
        .execute(
            "return [typeof window.pwned, document.querySelectorAll(\"img[src='x'], script:not([src])\").length];",
            vec![],
        )
        .await
        .expect("the page answers");
    assert_eq!(found, serde_json::json!(["undefined", 0]), "{what}");
    assert_eq!(csp_violations(client).await, Vec::<String>::new(), "{what}");
}

#[tokio::test]
async fn markup_in_every_text_field_is_shown_as_text_on_every_page_and_no_script_runs() {
    let app = spawn_app().await;
    let job_name = format!("Box {MARK}");
    let operator = format!("Op {MARK}");
    // A supervisor whose account's name is markup: aborts, overrides and the audit trail
    // name them.
    let sue_name = format!("Sue {MARK}");
    let sue = people::signed_in_as(&app.db, app.address, &sue_name, &[Role::Supervisor]).await;
    let reply = app
        .engineer
        .post_multipart(
            "/jobs/import",
            &[("file", "box.toml", &hostile_job(&job_name))],
        )
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    let job = app
        .db
        .job_names()
        .await
        .expect("jobs")
        .into_iter()
        .find(|j| j.name == job_name)
        .expect("the job")
        .id;
    let draft = app
        .db
        .working_version(job)
        .await
        .expect("read")
        .expect("a draft");
    let opened = format!("{}:{}", draft.id, draft.revision);
    let reply = app
        .engineer
        .post_form(&format!("/jobs/{job}/release"), &[("opened", &opened)])
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    let reply = app
        .admin
        .post_form("/operators", &[("name", &operator)])
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    let mut cell_form = vec![
        ("name".to_string(), format!("Cell {MARK}")),
        ("policy".to_string(), "paper".to_string()),
    ];
    for j in app.db.jobs().await.expect("jobs") {
        cell_form.push(("job".to_string(), j.id.to_string()));
    }
    let fields: Vec<(&str, &str)> = cell_form
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    assert_eq!(
        app.engineer.post_form("/cells/1", &fields).await.status,
        303
    );

    // A run with a problem noted in markup, then one aborted for a reason in markup.
    let _panda = app.panda(0.05, &[]);
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.wait_for_robot().await;
    hmi.start_run(&app, &operator, &job_name).await;
    let first = hmi
        .wait_for("the first task", |s| {
            s.run
                .as_ref()
                .and_then(|r| r.instruction.as_ref())
                .is_some()
        })
        .await;
    let run = first.run.expect("a run");
    let instruction = run.instruction.expect("an instruction");
    assert_eq!(
        instruction.text, MARK,
        "the station gets the text as written"
    );
    hmi.send(&FromHmi::Done {
        instruction_id: instruction.id,
    })
    .await;
    let last = hmi
        .wait_for("the final task", |s| {
            s.run
                .as_ref()
                .and_then(|r| r.instruction.as_ref())
                .is_some_and(|i| i.task == "T3")
        })
        .await;
    let id = last.run.and_then(|r| r.instruction).expect("T3").id;
    hmi.send(&FromHmi::Problem {
        instruction_id: id,
        retry: true,
        note: Some(MARK.to_string()),
    })
    .await;
    hmi.done_to_the_end().await;
    let finished = run.id;
    hmi.start_run(&app, &operator, &job_name).await;
    let aborted = hmi.last.run.as_ref().expect("the second run").id;
    let reply = sue
        .post_form(&format!("/runs/{aborted}/abort"), &[("reason", MARK)])
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    let person = app.operator_id(&operator).await;
    let job_text = job.to_string();
    let reply = sue
        .post_form(
            &format!("/operators/{person}/override"),
            &[("job", &job_text), ("level", "1"), ("reason", MARK)],
        )
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);

    // A job an old database holds, its actor id markup: it still opens and runs a trial.
    let source = legacy_job();
    let stored = jobfile::read_stored(&source).expect("a stored version reads");
    assert!(
        jobfile::read(&source).is_err(),
        "a new upload of it is refused"
    );
    app.db.save_job(&source, &stored).await.expect("stored");
    let legacy = app.job_id("Legacy box").await;

    let sue_filter = format!("/audit?account={}", encoded(&sue_name));
    let paths: Vec<String> = [
        "/".to_string(),
        "/cells".to_string(),
        "/jobs".to_string(),
        format!("/jobs/{job}"),
        format!("/jobs/{job}?edit=T2"),
        format!("/jobs/{job}?template=fix"),
        format!("/jobs/{job}?try=1&level=1&robot=present&fail=T3"),
        format!("/jobs/{job}/versions/1"),
        format!("/jobs/{job}/versions/1/drawing.svg"),
        "/runs".to_string(),
        format!("/runs/{finished}"),
        format!("/runs/{aborted}"),
        "/operators".to_string(),
        format!("/operators/{person}"),
        "/shifts".to_string(),
        "/users".to_string(),
        "/audit".to_string(),
        sue_filter.clone(),
    ]
    .into();
    check_pages(&app.admin, 200, &paths).await;
    check_pages(&sue, 200, &["/account".to_string()]).await;
    // The station, with the operator signed in at it and with nobody (its sign-in); any
    // other browser is told it is not a station, naming the cell.
    let at_work = Http::with_cookie(app.address, &hmi.key.cookie());
    check_pages(&at_work, 200, &["/cells/1/hmi".to_string()]).await;
    let free = people::station(&app.db, app.address, 1).await;
    check_pages(&free, 200, &["/cells/1/hmi".to_string()]).await;
    check_pages(&app.http, 403, &["/cells/1/hmi".to_string()]).await;
    // A station's one-time enrolment link names the cell; the sign-in page keeps a `next`
    // and a name typed into it.
    let code = new_token();
    app.db
        .create_enrolment(
            1,
            &token_hash(&code),
            tandem::db::now_ms() + 60_000,
            &Author::command_line(),
        )
        .await
        .expect("a link");
    let next = format!("/sign-in?next={}", encoded(&format!("/jobs?x={MARK}")));
    check_pages(
        &app.http,
        200,
        &[format!("/stations/enrol/{code}"), next.clone()],
    )
    .await;
    let refused = app
        .http
        .post_form(
            "/sign-in",
            &[("name", MARK), ("password", "wrong"), ("next", MARK)],
        )
        .await;
    assert_escaped("a refused sign-in", &refused.body);

    let legacy_paths: Vec<String> = [
        format!("/jobs/{legacy}"),
        format!("/jobs/{legacy}?try=1&level=1&robot=present"),
        format!("/jobs/{legacy}/versions/1"),
        format!("/jobs/{legacy}/versions/1/drawing.svg"),
    ]
    .into();
    for path in &legacy_paths {
        let reply = app.engineer.get(path).await;
        assert_eq!(reply.status, 200, "{path}: {}", reply.body);
        assert!(!reply.body.contains("<img"), "{path}:\n{}", reply.body);
        assert!(reply.body.contains("pwned=3"), "{path} shows the actor");
    }
    let trial = app.engineer.get(&legacy_paths[1]).await.body;
    assert!(
        trial.contains("&lt;img src=x onerror=window.pwned=3&gt; waits 5.0 s for T2"),
        "the waiting bar names the actor as text: {trial}"
    );

    let b = browser::signed_in(&app, Role::Admin).await;
    watch_csp(&b.client).await;
    for path in [
        legacy_paths[1].clone(),
        format!("/jobs/{job}?try=1&level=1&robot=present"),
        format!("/runs/{finished}"),
        format!("/runs/{aborted}"),
        format!("/operators/{person}"),
        "/users".to_string(),
        sue_filter,
        next,
    ] {
        b.client
            .goto(&app.url(&path))
            .await
            .expect("the page opens");
        assert_inert(&b.client, &path).await;
    }
    let station = browser::station_with(&app, 1, Some(&operator)).await;
    watch_csp(&station.client).await;
    station
        .client
        .goto(&app.url("/cells/1/hmi"))
        .await
        .expect("the station opens");
    let outcome = browser::wait_text(&station.client, "last-outcome", "the aborted run", |t| {
        t.contains("was aborted")
    })
    .await;
    assert!(
        outcome.contains(MARK),
        "the reason shows as text: {outcome}"
    );
    assert_inert(&station.client, "the station").await;
}

/// `text` as a query's value.
fn encoded(text: &str) -> String {
    url::form_urlencoded::byte_serialize(text.as_bytes()).collect()
}

/// The fields of one CSV line (RFC 4180: quoted fields may hold commas and quotes).
fn csv_fields(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                chars.next();
                fields.last_mut().expect("a field").push('"');
            }
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(String::new()),
            c => fields.last_mut().expect("a field").push(c),
        }
    }
    fields
}

#[tokio::test]
async fn a_formula_in_a_name_a_note_or_a_reason_is_written_to_every_csv_as_text() {
    let app = spawn_app().await;
    let formula = r#"=HYPERLINK("http://evil.example/?"&A1,"click")"#;
    let reply = app
        .admin
        .post_form("/operators", &[("name", formula)])
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    // A supervisor whose account's name is a formula changes the operator's level.
    let boss = people::signed_in_as(&app.db, app.address, "@boss", &[Role::Supervisor]).await;
    let person = app.operator_id(formula).await;
    let job = app.job_id("Connector box").await.to_string();
    let reply = boss
        .post_form(
            &format!("/operators/{person}/override"),
            &[("job", &job), ("level", "2"), ("reason", "-1 for now")],
        )
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.start_run(&app, formula, "Connector box").await;
    let first = hmi
        .wait_for("the first task", |s| {
            s.run
                .as_ref()
                .and_then(|r| r.instruction.as_ref())
                .is_some()
        })
        .await;
    let run = first.run.expect("a run");
    hmi.send(&FromHmi::Problem {
        instruction_id: run.instruction.expect("an instruction").id,
        retry: true,
        note: Some("@SUM(1)".into()),
    })
    .await;
    hmi.wait_for("the recovery", |s| {
        s.run.as_ref().is_some_and(|r| r.phase == Phase::Recovery)
    })
    .await;
    hmi.send(&FromHmi::Abort {
        reason: "+1 more".into(),
    })
    .await;
    hmi.wait_for("the abort", |s| {
        s.run
            .as_ref()
            .is_some_and(|r| r.status == RunStatus::Aborted)
    })
    .await;

    let runs = app.supervisor.get("/runs.csv").await.body;
    let tasks = app
        .supervisor
        .get(&format!("/runs/{}/tasks.csv", run.id))
        .await
        .body;
    let audit = app.supervisor.get("/audit.csv").await.body;
    let mut seen = Vec::new();
    for line in runs.lines().chain(tasks.lines()).chain(audit.lines()) {
        for field in csv_fields(line) {
            assert!(
                !field.starts_with(['=', '+', '-', '@', '\t', '\r'])
                    || field.parse::<f64>().is_ok(),
                "a live formula in the CSV: {field:?} in {line}"
            );
            seen.push(field);
        }
    }
    for text in [
        format!("'{formula}"),
        "'@SUM(1)".into(),
        "'+1 more".into(),
        "'@boss".into(),
    ] {
        assert!(seen.contains(&text), "{text} is kept as text: {seen:?}");
    }
}
