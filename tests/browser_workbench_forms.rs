//! The job page's forms in a real headless Chromium, as an engineer uses them: a saved
//! task brings the page back to the task form, a refused one to the summary of its
//! mistakes with the first bad field focused, and a cycle named in the summary.

use fantoccini::{Client, Locator};

use crate::common::browser::{Browser, click, fill, signed_in, text, wait_for, wait_text};
use crate::common::{TestApp, spawn_app};
use tandem::auth::role::Role;

/// A browser on the page of a new, empty job named `name`, made through the jobs page.
pub async fn on_a_new_job(app: &TestApp, name: &str) -> Browser {
    let b = signed_in(app, Role::Engineer).await;
    b.client
        .goto(&app.url("/jobs"))
        .await
        .expect("the job list opens");
    fill(&b.client, "new-name", name).await;
    click(&b.client, "create-job").await;
    wait_for(&b.client, "task-form").await;
    b
}

/// Fills the task form with a human task and saves it.
pub async fn add_task(client: &Client, id: &str, precedence: &str) {
    fill(client, "task-id", id).await;
    fill(client, "task-description", &format!("Task {id}")).await;
    fill(client, "task-actor", "operator").await;
    fill(client, "task-precedence", precedence).await;
    click(client, "save-task").await;
}

/// The id of the element that has the focus.
async fn focused(client: &Client) -> String {
    client
        .execute("return document.activeElement.id", vec![])
        .await
        .expect("the focus is read")
        .as_str()
        .unwrap_or_default()
        .to_string()
}

/// Whether the element is within the window's height now (scrolled to).
async fn in_view(client: &Client, id: &str) -> bool {
    client
        .execute(
            "const r = document.getElementById(arguments[0]).getBoundingClientRect();
             return r.bottom > 0 && r.top < window.innerHeight;",
            vec![serde_json::json!(id)],
        )
        .await
        .expect("the position is read")
        .as_bool()
        .unwrap_or(false)
}

/// What a field holds.
pub async fn value(client: &Client, id: &str) -> String {
    client
        .find(Locator::Id(id))
        .await
        .unwrap_or_else(|err| panic!("#{id} is on the page: {err}"))
        .prop("value")
        .await
        .expect("its value")
        .unwrap_or_default()
}

async fn url(client: &Client) -> String {
    client.current_url().await.expect("a url").to_string()
}

#[tokio::test]
async fn a_saved_task_returns_to_the_task_form_and_a_refused_one_focuses_its_first_bad_field() {
    let app = spawn_app().await;
    let b = on_a_new_job(&app, "Bracket").await;
    let client = &b.client;
    add_task(client, "T1", "").await;
    wait_for(client, "task-T1").await;
    assert!(
        url(client).await.ends_with("#task-form"),
        "{}",
        url(client).await
    );
    assert!(
        in_view(client, "task-form").await,
        "the form is where the eye is"
    );
    assert_eq!(
        value(client, "task-id").await,
        "",
        "an empty form for the next task"
    );

    fill(client, "task-id", "T2").await;
    fill(client, "task-description", "").await;
    fill(client, "task-precedence", "T1 |").await;
    click(client, "save-task").await;
    let summary = wait_text(client, "error-summary", "the summary", |t| !t.is_empty()).await;
    assert!(summary.contains("2 mistakes"), "{summary}");
    assert!(
        summary.contains("description: describe the task"),
        "{summary}"
    );
    assert!(summary.contains("does not parse"), "{summary}");
    assert_eq!(
        focused(client).await,
        "task-description",
        "the first bad field"
    );
    assert!(in_view(client, "task-description").await);
    let links = client
        .find_all(Locator::Css("#error-summary a"))
        .await
        .expect("links");
    let mut targets = Vec::new();
    for link in &links {
        targets.push(link.attr("href").await.expect("href").unwrap_or_default());
    }
    assert_eq!(targets, ["#task-description", "#task-precedence"]);
    // What was typed stays, and the link takes the eye to its field.
    assert_eq!(value(client, "task-precedence").await, "T1 |");
    // The summary at the top links to each field.
    client
        .execute("window.scrollTo(0, 0)", vec![])
        .await
        .expect("scrolled up");
    links[1].click().await.expect("the link is followed");
    assert!(url(client).await.ends_with("#task-precedence"));
    assert!(in_view(client, "task-precedence").await);
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn a_cycle_closed_in_the_form_is_named_in_the_summary() {
    let app = spawn_app().await;
    let b = on_a_new_job(&app, "Bracket").await;
    let client = &b.client;
    add_task(client, "T1", "").await;
    wait_for(client, "task-T1").await;
    add_task(client, "T2", "T1").await;
    wait_for(client, "task-T2").await;
    client
        .find(Locator::Css("#task-T1 a[href*=\"edit=\"]"))
        .await
        .expect("an Edit link")
        .click()
        .await
        .expect("followed");
    wait_text(client, "task-form", "the edit", |t| t.contains("Save task")).await;
    fill(client, "task-precedence", "T2").await;
    click(client, "save-task").await;
    let summary = wait_text(client, "error-summary", "the summary", |t| !t.is_empty()).await;
    assert!(
        summary.contains("precedence cycle through T1, T2"),
        "{summary}"
    );
    assert_eq!(focused(client).await, "task-precedence");
    let _ = b.client.clone().close().await;
}

/// Whether the element with this id is shown.
async fn shown(client: &Client, id: &str) -> bool {
    client
        .find(Locator::Id(id))
        .await
        .unwrap_or_else(|err| panic!("#{id} is on the page: {err}"))
        .is_displayed()
        .await
        .expect("its display")
}

/// The values the precedence field offers now.
async fn offered(client: &Client) -> Vec<String> {
    let options = client
        .execute(
            "return [...document.getElementById('task-ids').options].map(o => o.value)",
            vec![],
        )
        .await
        .expect("the options are read");
    serde_json::from_value(options).expect("a list of values")
}

#[tokio::test]
async fn the_task_form_shows_the_actors_kinds_fields_bounds_its_numbers_and_offers_task_ids() {
    let app = spawn_app().await;
    let b = on_a_new_job(&app, "Bracket").await;
    let client = &b.client;
    add_task(client, "T1", "").await;
    wait_for(client, "task-T1").await;
    add_task(client, "T2", "").await;
    wait_for(client, "task-T2").await;

    fill(client, "task-actor", "panda").await;
    assert!(shown(client, "task-skill").await, "a robot's skill");
    assert!(!shown(client, "task-level").await, "no level for a robot");
    fill(client, "task-actor", "operator").await;
    assert!(shown(client, "task-level").await, "a human's level");
    assert!(!shown(client, "task-skill").await, "no skill for a human");

    fill(client, "task-precedence", "T").await;
    assert_eq!(offered(client).await, ["T1", "T2"]);
    fill(client, "task-precedence", "(T1 | T").await;
    assert_eq!(offered(client).await, ["(T1 | T1", "(T1 | T2"]);

    // A level below 1 is stopped in the browser, named at its field.
    fill(client, "task-id", "T3").await;
    fill(client, "task-description", "Task T3").await;
    fill(client, "task-precedence", "T1").await;
    fill(client, "task-level", "0").await;
    click(client, "save-task").await;
    let message = client
        .execute(
            "return document.getElementById('task-level').validationMessage",
            vec![],
        )
        .await
        .expect("the message is read");
    assert!(
        !message.as_str().unwrap_or_default().is_empty(),
        "the browser names the bound"
    );
    assert!(
        client.find(Locator::Id("task-T3")).await.is_err(),
        "not added"
    );
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn a_release_says_what_was_released_and_leads_to_offering_it_on_a_cell() {
    let app = spawn_app().await;
    let b = on_a_new_job(&app, "Bracket").await;
    let client = &b.client;
    let job = app
        .db
        .job_named("Bracket")
        .await
        .expect("db")
        .expect("the new job")
        .id;
    fill(client, "task-id", "T1").await;
    fill(client, "task-description", "Fit the bracket").await;
    fill(client, "task-actor", "operator").await;
    click(client, "task-final").await;
    click(client, "save-task").await;
    wait_for(client, "task-T1").await;
    click(client, "release").await;
    let released = wait_text(client, "released", "the release", |t| !t.is_empty()).await;
    assert!(
        released.contains("Bracket, version 1, 1 task"),
        "{released}"
    );
    assert!(
        released.contains("No cell offers this job yet"),
        "{released}"
    );
    click(client, "next-offer").await;
    let offer = format!("#cell-1 input[name=job][value=\"{job}\"]");
    client
        .find(Locator::Css(&offer))
        .await
        .expect("the job can be offered on Cell 1")
        .click()
        .await
        .expect("ticked");
    client
        .find(Locator::Css("#cell-1 button[type=submit]"))
        .await
        .expect("a save button")
        .click()
        .await
        .expect("saved");
    wait_for(client, "cell-1").await;
    client
        .goto(&app.url(&format!("/jobs/{job}")))
        .await
        .expect("the job page");
    let versions = text(client, "versions").await;
    assert_eq!(versions, "v1 released (run by Cell 1)");
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn importing_a_file_of_an_existing_jobs_name_asks_and_imports_it_as_a_new_job() {
    let app = spawn_app().await;
    let b = signed_in(&app, Role::Engineer).await;
    let client = &b.client;
    let dir = tempfile::tempdir().expect("a temp dir");
    let file = dir.path().join("connector-box.toml");
    std::fs::write(&file, include_str!("../examples/connector-box.toml")).expect("written");
    client
        .goto(&app.url("/jobs"))
        .await
        .expect("the job list opens");
    client
        .find(Locator::Id("import-file"))
        .await
        .expect("the file field")
        .send_keys(&file.display().to_string())
        .await
        .expect("the file is chosen");
    click(client, "import-job").await;
    let question = wait_text(client, "import-question", "the question", |t| !t.is_empty()).await;
    assert!(
        question.contains("There is a job named Connector box already"),
        "{question}"
    );
    assert_eq!(
        value(client, "import-new-name").await,
        "Connector box (copy)"
    );
    fill(client, "import-new-name", "Connector box, left").await;
    click(client, "import-as-new").await;
    wait_text(client, "job-name", "the new job", |t| {
        t == "Connector box, left"
    })
    .await;
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn an_engineer_undoes_an_edit_compares_two_versions_and_copies_one_as_a_new_job() {
    let app = spawn_app().await;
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
    fill(client, "task-id", "T99").await;
    fill(client, "task-description", "One task too many").await;
    fill(client, "task-actor", "operator").await;
    click(client, "save-task").await;
    wait_for(client, "task-T99").await;
    click(client, "undo").await;
    wait_text(client, "tasks", "the undo", |t| !t.contains("T99")).await;
    assert!(
        text(client, "tasks").await.contains("Place the casing"),
        "the edit before stays"
    );

    click(client, "compare-versions").await;
    let table = wait_text(client, "comparison", "the comparison", |t| !t.is_empty()).await;
    assert!(table.contains("Version 1"), "{table}");
    assert!(table.contains("T2 description"), "{table}");
    assert!(
        table.contains("Pick and place casing"),
        "version 1's side: {table}"
    );
    assert!(
        table.contains("Place the casing"),
        "version 2's side: {table}"
    );

    client
        .goto(&app.url(&format!("/jobs/{job}")))
        .await
        .expect("the job page");
    click(client, "copy-job").await;
    fill(client, "copy-name", "Connector box, right").await;
    click(client, "copy").await;
    wait_text(client, "job-name", "the copy", |t| {
        t == "Connector box, right"
    })
    .await;
    assert!(
        text(client, "tasks").await.contains("Place the casing"),
        "the draft copied"
    );
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn a_capability_file_uploaded_from_disk_gives_its_cost_table() {
    let app = spawn_app().await;
    let b = signed_in(&app, Role::Engineer).await;
    let client = &b.client;
    let reference = include_str!("../examples/aluminium-structure.capabilities.toml");
    let dir = tempfile::tempdir().expect("a temp dir");
    let file = dir.path().join("cell.capabilities.toml");
    std::fs::write(&file, reference).expect("written");
    client
        .goto(&app.url("/capabilities"))
        .await
        .expect("the cost page opens");
    fill(client, "capabilities-text", "").await;
    client
        .find(Locator::Id("capabilities-file"))
        .await
        .expect("the file field")
        .send_keys(&file.display().to_string())
        .await
        .expect("the file is chosen");
    click(client, "work-out").await;
    wait_for(client, "cost-table").await;
    let row = text(client, "action-place-sp").await;
    assert!(row.ends_with("panda"), "{row}");
    assert_eq!(
        value(client, "capabilities-text").await.trim(),
        reference.trim(),
        "the uploaded file is shown in the form"
    );
    let _ = b.client.clone().close().await;
}
