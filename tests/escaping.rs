//! Hostile text: markup (`<script>`, `"><img onerror=...>`, `]]>`, `&`, quotes) typed into
//! every text field of a job, a cell, an operator, a note and a reason comes back as text on
//! every page and drawing, and no script runs in the browser; a stored job whose actor id
//! holds markup (saved before ids were checked) still opens, runs its trial and is escaped;
//! and a spreadsheet formula in a name or a note is written to the CSV exports as text.

use fantoccini::Client;
use tandem::core::jobfile;
use tandem::core::status::RunStatus;
use tandem::protocol::{FromHmi, Phase};

use crate::common::browser::{browser, csp_violations, watch_csp};
use crate::common::{Hmi, TestApp, spawn_app};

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

async fn check_pages(app: &TestApp, paths: &[String]) {
    for path in paths {
        let reply = app.http.get(path).await;
        assert_eq!(reply.status, 200, "{path}: {}", reply.body);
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
    let reply = app
        .http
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
        .http
        .post_form(&format!("/jobs/{job}/release"), &[("opened", &opened)])
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    let reply = app
        .http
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
    assert_eq!(app.http.post_form("/cells/1", &fields).await.status, 303);

    // A run with a problem noted in markup, then one aborted for a reason in markup.
    let _panda = app.panda(0.05, &[]);
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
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
    let signed = format!("Sue {MARK}");
    let reply = app
        .http
        .post_form(
            &format!("/runs/{aborted}/abort"),
            &[("reason", MARK), ("name", &signed)],
        )
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    let person = app.operator_id(&operator).await;
    let job_text = job.to_string();
    let reply = app
        .http
        .post_form(
            &format!("/operators/{person}/override"),
            &[
                ("job", &job_text),
                ("level", "1"),
                ("reason", MARK),
                ("name", &signed),
            ],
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

    let paths: Vec<String> = [
        "/".to_string(),
        "/cells".to_string(),
        "/cells/1/hmi".to_string(),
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
    ]
    .into();
    check_pages(&app, &paths).await;
    let legacy_paths: Vec<String> = [
        format!("/jobs/{legacy}"),
        format!("/jobs/{legacy}?try=1&level=1&robot=present"),
        format!("/jobs/{legacy}/versions/1"),
        format!("/jobs/{legacy}/versions/1/drawing.svg"),
    ]
    .into();
    for path in &legacy_paths {
        let reply = app.http.get(path).await;
        assert_eq!(reply.status, 200, "{path}: {}", reply.body);
        assert!(!reply.body.contains("<img"), "{path}:\n{}", reply.body);
        assert!(reply.body.contains("pwned=3"), "{path} shows the actor");
    }
    let trial = app.http.get(&legacy_paths[1]).await.body;
    assert!(
        trial.contains("&lt;img src=x onerror=window.pwned=3&gt; waits 5.0 s for T2"),
        "the waiting bar names the actor as text: {trial}"
    );

    let b = browser().await;
    watch_csp(&b.client).await;
    for path in [
        legacy_paths[1].clone(),
        format!("/jobs/{job}?try=1&level=1&robot=present"),
        format!("/runs/{finished}"),
        format!("/runs/{aborted}"),
        format!("/operators/{person}"),
    ] {
        b.client
            .goto(&app.url(&path))
            .await
            .expect("the page opens");
        assert_inert(&b.client, &path).await;
    }
    b.client
        .goto(&app.url("/cells/1/hmi"))
        .await
        .expect("the station opens");
    let outcome =
        crate::common::browser::wait_text(&b.client, "last-outcome", "the aborted run", |t| {
            t.contains("was aborted")
        })
        .await;
    assert!(
        outcome.contains(MARK),
        "the reason shows as text: {outcome}"
    );
    assert_inert(&b.client, "the station").await;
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
async fn a_formula_in_an_operators_name_or_a_note_is_written_to_the_csv_as_text() {
    let app = spawn_app().await;
    let formula = r#"=HYPERLINK("http://evil.example/?"&A1,"click")"#;
    let reply = app.http.post_form("/operators", &[("name", formula)]).await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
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

    let runs = app.http.get("/runs.csv").await.body;
    let tasks = app
        .http
        .get(&format!("/runs/{}/tasks.csv", run.id))
        .await
        .body;
    let mut seen = Vec::new();
    for line in runs.lines().chain(tasks.lines()) {
        for field in csv_fields(line) {
            assert!(
                !field.starts_with(['=', '+', '-', '@', '\t', '\r'])
                    || field.parse::<f64>().is_ok(),
                "a live formula in the CSV: {field:?} in {line}"
            );
            seen.push(field);
        }
    }
    for text in [format!("'{formula}"), "'@SUM(1)".into(), "'+1 more".into()] {
        assert!(seen.contains(&text), "{text} is kept as text: {seen:?}");
    }
}
