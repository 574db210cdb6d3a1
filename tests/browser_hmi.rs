//! The station screen in a real headless Chromium (Debian's chromium and chromium-driver),
//! driven over WebDriver: what an operator sees and presses.

use crate::common::browser::Browser;
use crate::common::browser::{
    click, done_to_the_end, press_done, screenshot, station_with, text, wait_text,
};
use crate::common::{TestApp, free_port, settings, spawn_app, start};
use fantoccini::Locator;
use tandem::db::states::{ExecutionOutcome, FailureKind};

/// A browser that is cell 1's station with `operator` signed in, on its screen, online.
async fn station(app: &TestApp, operator: &str) -> Browser {
    station_with(app, 1, Some(operator)).await
}

/// How each execution of `task` in cell 1's last run ended.
async fn outcomes(app: &TestApp, task: &str) -> Vec<ExecutionOutcome> {
    let run = app.db.last_run(1).await.expect("a run").expect("the run");
    let executions = app.db.executions(run.id).await.expect("executions");
    executions
        .into_iter()
        .filter(|e| e.task == task)
        .map(|e| e.outcome)
        .collect()
}

#[tokio::test]
async fn an_operator_presses_done_through_the_reference_job_while_the_panda_works() {
    let app = spawn_app().await;
    let _panda = app.panda(0.005, &[]);
    let b = station(&app, "Nora Novice").await;
    wait_text(&b.client, "robot-status", "the panda", |t| {
        t.contains("panda: idle")
    })
    .await;
    click(&b.client, "start-run").await;
    wait_text(&b.client, "progress", "the progress", |t| {
        t.starts_with("Step 1 of")
    })
    .await;
    let titles = done_to_the_end(&b.client).await;
    assert_eq!(
        titles,
        [
            "Start the job",
            "Pick and place casing",
            "Connect wire 1",
            "Connect wire 2",
            "Connect wire 3",
            "Connect wire 4",
            "Confirm completion",
        ]
    );
    let outcome = text(&b.client, "last-outcome").await;
    assert!(outcome.contains("Connector box is complete"), "{outcome}");
    assert_eq!(text(&b.client, "start-title").await, "Start the next run");
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn reporting_a_problem_asks_whether_it_can_be_retried_and_says_what_the_recovery_is_for() {
    let app = spawn_app().await;
    let b = station(&app, "Nora Novice").await;
    click(&b.client, "start-run").await;
    wait_text(&b.client, "title", "the first task", |t| {
        t == "Start the job"
    })
    .await;
    click(&b.client, "problem").await;
    wait_text(&b.client, "problem-dialog", "the question", |t| {
        t.contains("Can it be tried again?")
    })
    .await;
    let note = b
        .client
        .find(Locator::Id("note"))
        .await
        .expect("a note field");
    note.send_keys("the fixture was loose")
        .await
        .expect("typing");
    click(&b.client, "retry").await;
    let recovery = wait_text(&b.client, "recovery", "the recovery mark", |t| {
        !t.is_empty()
    })
    .await;
    screenshot(&b.client, "recovery").await;
    assert_eq!(recovery, "Before “Start the job” is tried again");
    assert_eq!(text(&b.client, "phase").await, "Fixing a problem");
    assert_eq!(
        text(&b.client, "title").await,
        "Check the cell is safe, then confirm"
    );
    press_done(&b.client).await;
    wait_text(&b.client, "title", "the retry", |t| t == "Start the job").await;
    assert_eq!(text(&b.client, "recovery").await, "");

    let run = app.db.last_run(1).await.expect("a run").expect("the run");
    let executions = app.db.executions(run.id).await.expect("executions");
    let failed: Vec<(&str, Option<&str>)> = executions
        .iter()
        .filter(|e| e.outcome == ExecutionOutcome::Failed)
        .map(|e| (e.task.as_str(), e.error.map(FailureKind::as_str)))
        .collect();
    assert_eq!(failed, [("T1", Some("restorable"))]);
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn the_page_recovers_from_a_server_restart_and_sends_a_done_pressed_while_offline() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let bind = format!("127.0.0.1:{}", free_port());
    let s = settings(&dir, &bind);
    let mut app = start(dir, &s).await;

    let b = station(&app, "Nora Novice").await;
    click(&b.client, "start-run").await;
    wait_text(&b.client, "title", "the first task", |t| {
        t == "Start the job"
    })
    .await;
    press_done(&b.client).await;
    wait_text(&b.client, "title", "the casing", |t| {
        t == "Pick and place casing"
    })
    .await;

    let dir = app.stop().await;
    wait_text(&b.client, "connection", "offline", |t| {
        t.starts_with("Offline")
    })
    .await;
    screenshot(&b.client, "offline").await;
    press_done(&b.client).await;
    // The Done waits, visibly, for the connection.
    let label = wait_text(&b.client, "done-label", "the Done queued", |t| {
        t.starts_with("Done: ")
    })
    .await;
    assert_eq!(label, "Done: sent when the connection is back");
    let app = start(dir, &s).await;
    wait_text(&b.client, "connection", "online again", |t| t == "Online").await;
    // The panda never came: the operator places the connectors after the casing.
    wait_text(
        &b.client,
        "title",
        "the Done sent after the reconnect",
        |t| t == "Operator picks and places connector 1",
    )
    .await;
    assert_eq!(outcomes(&app, "T2").await, [ExecutionOutcome::Done]);
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn a_blocked_run_shows_why_and_goes_on_when_the_robot_connects() {
    let app = spawn_app().await;
    let b = station(&app, "Erik Expert").await;
    let job = b.client.find(Locator::Id("job")).await.expect("which job");
    job.select_by_label("Connector box x2")
        .await
        .expect("the job");
    click(&b.client, "start-run").await;
    let reason = wait_text(&b.client, "blocked-reason", "the reason", |t| !t.is_empty()).await;
    assert_eq!(
        reason,
        "“Move to home” needs the robot panda, which is not connected, and no other way of finishing the job does without it. Check that the robot is switched on and connected; the run goes on by itself as soon as it is back."
    );
    assert_eq!(text(&b.client, "phase").await, "Stopped");
    assert_eq!(text(&b.client, "done").await, "", "no Done while blocked");

    let _panda = app.panda(0.005, &[]);
    wait_text(&b.client, "title", "an instruction", |t| !t.is_empty()).await;
    assert_eq!(text(&b.client, "blocked-reason").await, "");
    assert_eq!(text(&b.client, "phase").await, "Your turn");
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn a_done_the_server_could_not_save_can_be_pressed_again_and_counts_once() {
    let app = spawn_app().await;
    let b = station(&app, "Nora Novice").await;
    click(&b.client, "start-run").await;
    wait_text(&b.client, "title", "the first task", |t| {
        t == "Start the job"
    })
    .await;

    // Another program holds the database's write lock: the cell cannot log the Done, and
    // says so once SQLite stops waiting.
    let lock = app.lock_writes().await;
    press_done(&b.client).await;
    wait_text(&b.client, "message", "the refusal", |t| {
        t.contains("could not be saved")
    })
    .await;
    assert_eq!(text(&b.client, "title").await, "Start the job");
    lock.release().await;

    press_done(&b.client).await;
    wait_text(
        &b.client,
        "title",
        "the next task after the second Done",
        |t| t == "Pick and place casing",
    )
    .await;
    assert_eq!(outcomes(&app, "T1").await, [ExecutionOutcome::Done]);
    let _ = b.client.clone().close().await;
}
