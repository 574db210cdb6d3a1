//! A cost table linked to its job in a real headless Chromium, as an engineer clicks: the
//! reference cell's capability file uploaded on /capabilities, the job it is for picked
//! from those offered, the diff with the cheapest agents read, confirmed, and the draft's
//! page with the new actors (docs/workbench.md, "A cost table for a job").

use fantoccini::Locator;

use crate::common::browser::{click, fill, signed_in, text, wait_for};
use crate::common::spawn_app;
use crate::workbench::{job_named, opened, upload};
use tandem::auth::role::Role;

#[tokio::test]
async fn an_engineer_uploads_a_capability_file_picks_its_job_and_saves_its_cheapest_agents_as_a_draft()
 {
    let app = spawn_app().await;
    let reply = upload(&app, include_str!("../examples/aluminium-structure.toml")).await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    let job = job_named(&app, "Aluminium structure").await;
    let v1 = opened(&app, job).await;
    let released = app
        .engineer
        .post_form(&format!("/jobs/{job}/release"), &[("opened", &v1)])
        .await;
    assert_eq!(released.status, 303, "{}", released.body);

    let b = signed_in(&app, Role::Engineer).await;
    let client = &b.client;
    let dir = tempfile::tempdir().expect("a temp dir");
    let file = dir.path().join("cell.capabilities.toml");
    let cell = include_str!("../examples/aluminium-structure.capabilities.toml");
    std::fs::write(&file, cell).expect("written");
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
    wait_for(client, &format!("propose-{job}")).await;
    let offer = text(client, &format!("offer-{job}")).await;
    assert!(offer.contains("8 of 8 actions"), "{offer}");
    assert!(
        offer.contains("start, check"),
        "the tasks with no row: {offer}"
    );

    click(client, &format!("propose-{job}")).await;
    wait_for(client, "comparison").await;
    let diff = text(client, "comparison").await;
    for change in [
        "place-sp actor operator panda",
        "hold-cj actor operator panda",
        "align-cj actor panda operator",
    ] {
        assert!(diff.contains(change), "{change}: {diff}");
    }
    assert!(
        text(client, "kept-start")
            .await
            .contains("no row in the table")
    );
    assert_eq!(
        text(client, "confirm-proposal").await,
        "Save as draft version 2"
    );

    click(client, "confirm-proposal").await;
    wait_for(client, "task-place-sp").await;
    let url = client.current_url().await.expect("a url").to_string();
    assert!(url.ends_with(&format!("/jobs/{job}#tasks")), "{url}");
    assert_eq!(text(client, "job-status").await, "version 2 (draft)");
    for (task, actor) in [
        ("place-sp", "panda"),
        ("place-cj", "panda"),
        ("place-lp", "panda"),
        ("hold-cj", "panda"),
        ("align-cj", "operator"),
        ("start", "operator"),
    ] {
        let row = text(client, &format!("task-{task}")).await;
        let cells: Vec<&str> = row.split_whitespace().collect();
        assert!(
            cells.contains(&actor),
            "{task} is {actor}'s on the draft: {row}"
        );
    }
    let _ = b.client.clone().close().await;
}
