//! The station on a shop floor, in a real headless Chromium: a double tap confirms one
//! step, an operator who cannot complete a step waits for a supervisor who resumes the run,
//! a robot that drops out is shown at once, the blocked screen names the task nothing else
//! can do, and Abort asks for a reason from a list behind a confirmation.

use std::time::Duration;

use fantoccini::Locator;

use crate::common::browser::{
    Browser, click, done_pressable, instruction_id, press_done, screenshot, station_with, text,
    wait_done_enabled, wait_text,
};
use crate::common::{Robot, TestApp, WAIT, settings, spawn_app, start};
use tandem::db::states::ExecutionOutcome;

/// Cell 1's station with Nora Novice signed in, a run of the first job started and its
/// first task shown.
async fn novice_at_the_first_task(app: &TestApp) -> Browser {
    let b = station_with(app, 1, Some("Nora Novice")).await;
    click(&b.client, "start-run").await;
    wait_text(&b.client, "title", "the first task", |t| {
        t == "Start the job"
    })
    .await;
    b
}

/// Clicks Done twice, `gap_ms` apart, as fast fingers do (in the page, so the gap is exact).
async fn double_tap(client: &fantoccini::Client, gap_ms: u64) {
    client
        .execute(
            "const b = document.getElementById('done'); b.click(); \
             setTimeout(function () { b.click(); }, arguments[0]);",
            vec![serde_json::json!(gap_ms)],
        )
        .await
        .expect("the taps");
}

#[tokio::test]
async fn a_double_tap_120_ms_apart_confirms_one_step_and_the_next_waits_its_time() {
    let app = spawn_app().await;
    let b = novice_at_the_first_task(&app).await;
    wait_done_enabled(&b.client).await;
    double_tap(&b.client, 120).await;
    wait_text(&b.client, "title", "the casing", |t| {
        t == "Pick and place casing"
    })
    .await;
    tokio::time::sleep(Duration::from_millis(1500)).await;
    assert_eq!(
        text(&b.client, "title").await,
        "Pick and place casing",
        "the second tap did not confirm the casing"
    );
    let run = app.db.last_run(1).await.expect("a run").expect("the run");
    let done: Vec<String> = app
        .db
        .executions(run.id)
        .await
        .expect("executions")
        .into_iter()
        .filter(|e| e.outcome == ExecutionOutcome::Done)
        .map(|e| e.task)
        .collect();
    assert_eq!(done, ["T1"]);

    // Enter typed into a field is not Done, nor is a scanner's burst ending in Enter.
    let id = instruction_id(&b.client).await;
    let body = b.client.find(Locator::Css("body")).await.expect("a body");
    body.send_keys("4711\u{E007}").await.expect("a scan");
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert_eq!(instruction_id(&b.client).await, id, "a scan is not Done");
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn cannot_complete_waits_for_a_supervisor_who_resumes_the_run_from_its_page() {
    let app = spawn_app().await;
    let b = novice_at_the_first_task(&app).await;
    // Retry possible: the restoring path; then its step cannot be completed either.
    click(&b.client, "problem").await;
    click(&b.client, "retry").await;
    wait_text(&b.client, "title", "the restoring step", |t| {
        t == "Check the cell is safe, then confirm"
    })
    .await;
    click(&b.client, "problem").await;
    click(&b.client, "cannot").await;
    let reason = wait_text(&b.client, "held-reason", "the wait", |t| !t.is_empty()).await;
    screenshot(&b.client, "held").await;
    assert_eq!(
        reason,
        "“Check the cell is safe, then confirm” could not be done while recovering from “Start the job”."
    );
    assert_eq!(text(&b.client, "phase").await, "Waiting for a supervisor");
    let told = text(&b.client, "held-told").await;
    assert!(
        told.starts_with("Told: ") && told.contains("Test Supervisor"),
        "the supervisors are named: {told}"
    );
    assert_eq!(text(&b.client, "done").await, "", "no Done while waiting");
    assert_eq!(
        text(&b.client, "title").await,
        "",
        "no instruction while waiting"
    );

    let run = app
        .db
        .last_run(1)
        .await
        .expect("a run")
        .expect("the run")
        .id;
    let page = app.supervisor.get(&format!("/runs/{run}")).await.body;
    assert!(page.contains("waiting for a supervisor"), "{page}");
    let resume = format!("/runs/{run}/resume");
    let retry = app.supervisor.post_form(&resume, &[("how", "retry")]).await;
    assert_eq!(retry.status, 303, "{}", retry.body);
    wait_text(&b.client, "title", "the step given again", |t| {
        t == "Check the cell is safe, then confirm"
    })
    .await;

    // Cannot complete on the operator's own task: never "do it by hand", a supervisor decides.
    press_done(&b.client).await;
    wait_text(&b.client, "title", "the first task again", |t| {
        t == "Start the job"
    })
    .await;
    click(&b.client, "problem").await;
    click(&b.client, "cannot").await;
    let reason = wait_text(&b.client, "held-reason", "the second wait", |t| {
        !t.is_empty()
    })
    .await;
    assert_eq!(reason, "“Start the job” cannot be completed.");
    let no_note = app
        .supervisor
        .post_form(&resume, &[("how", "done_by_hand")])
        .await;
    assert_eq!(no_note.status, 400);
    assert!(no_note.body.contains("note"), "{}", no_note.body);
    let by_hand = app
        .supervisor
        .post_form(
            &resume,
            &[
                ("how", "done_by_hand"),
                ("note", "started it from the panel"),
            ],
        )
        .await;
    assert_eq!(by_hand.status, 303, "{}", by_hand.body);
    wait_text(&b.client, "title", "the casing", |t| {
        t == "Pick and place casing"
    })
    .await;
    let trail = app.supervisor.get("/audit?action=run+resumed").await.body;
    assert!(trail.contains("Test Supervisor"), "{trail}");
    let failures = app
        .db
        .executions(run)
        .await
        .expect("executions")
        .into_iter()
        .filter(|e| e.outcome == ExecutionOutcome::Failed)
        .count();
    assert_eq!(failures, 3, "the executions keep every report");
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn the_robot_dropping_mid_task_is_shown_at_once_and_then_what_changed() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut s = settings(&dir, "127.0.0.1:0");
    s.cell.robot_grace = Duration::from_secs(5);
    // The robot is driven by hand and sends no heartbeats while the operator works: a slow
    // machine must not take its quiet for a lost connection.
    s.heartbeat = Duration::from_secs(5);
    let app = start(dir, &s).await;
    let b = station_with(&app, 1, Some("Nora Novice")).await;
    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
    wait_text(&b.client, "robot-status", "the robot", |t| {
        t.contains("panda: idle")
    })
    .await;
    click(&b.client, "start-run").await;
    for title in ["Start the job", "Pick and place casing"] {
        wait_text(&b.client, "title", title, |t| t == title).await;
        press_done(&b.client).await;
    }
    let (_, task) = robot.goal().await;
    assert_eq!(task, "T3");
    wait_text(&b.client, "robot-status", "the robot working", |t| {
        t.contains("Move to home")
    })
    .await;
    robot.close().await;
    let title = wait_text(&b.client, "robot-offline-title", "the banner", |t| {
        !t.is_empty()
    })
    .await;
    screenshot(&b.client, "robot-offline").await;
    assert_eq!(title, "The robot panda is offline");
    let said = text(&b.client, "robot-offline-text").await;
    assert!(said.contains("It was doing “Move to home”"), "{said}");
    assert!(said.contains("Before you reach into the cell"), "{said}");
    let next = text(&b.client, "robot-offline-next").await;
    assert!(next.starts_with("If it is not back within"), "{next}");
    assert!(
        !text(&b.client, "waiting")
            .await
            .contains("The robot is doing"),
        "the station no longer says the robot is working"
    );
    wait_text(&b.client, "robot-offline-title", "the grace's end", |t| {
        t == "The robot panda did not come back"
    })
    .await;
    let said = text(&b.client, "robot-offline-text").await;
    assert_eq!(
        said,
        "“Move to home” was not finished. Check the part before you go on."
    );
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn the_blocked_screen_names_the_task_nothing_else_can_do_and_the_start_form_warns() {
    let app = spawn_app().await;
    let b = station_with(&app, 1, Some("Erik Expert")).await;
    let job = b.client.find(Locator::Id("job")).await.expect("which job");
    job.select_by_label("Gearbox cover").await.expect("the job");
    let warning = wait_text(&b.client, "start-warning", "the warning", |t| !t.is_empty()).await;
    assert_eq!(
        warning,
        "Gearbox cover cannot be finished without the robot panda, which is not connected. A run started now stops where it needs the robot, and goes on when it is back."
    );
    job.select_by_label("Connector box").await.expect("the job");
    wait_text(&b.client, "start-warning", "no warning", str::is_empty).await;
    job.select_by_label("Gearbox cover").await.expect("the job");
    click(&b.client, "start-run").await;
    // The operator's tasks up to the cover go by hand (the bearing has a hand press). The
    // run may block while the screen is read, so each turn takes whichever shows first.
    let mut deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let reason = text(&b.client, "blocked-reason").await;
        if !reason.is_empty() {
            assert!(
                reason.starts_with("“Screw the cover down” needs the robot panda"),
                "{reason}"
            );
            assert!(reason.contains("the run goes on by itself"), "{reason}");
            break;
        }
        if done_pressable(&b.client).await {
            click(&b.client, "done").await;
            deadline = tokio::time::Instant::now() + WAIT;
        }
        assert!(
            tokio::time::Instant::now() < deadline,
            "neither a step nor the blocked screen"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    screenshot(&b.client, "blocked").await;
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn abort_asks_for_a_reason_from_a_list_behind_a_confirmation() {
    let app = spawn_app().await;
    let b = novice_at_the_first_task(&app).await;
    click(&b.client, "abort").await;
    wait_text(&b.client, "abort-title", "the confirmation", |t| {
        t == "Abort the run?"
    })
    .await;
    click(&b.client, "abort-confirm").await;
    wait_text(&b.client, "abort-needs", "the reason asked for", |t| {
        t == "Choose or type a reason first."
    })
    .await;
    click(&b.client, "abort-cancel").await;
    assert_eq!(
        text(&b.client, "title").await,
        "Start the job",
        "Back keeps the run"
    );
    click(&b.client, "abort").await;
    let safety = b
        .client
        .find(Locator::Css("#abort-reasons [data-reason='Safety stop']"))
        .await
        .expect("the preset reason");
    safety.click().await.expect("chosen");
    click(&b.client, "abort-confirm").await;
    let outcome = wait_text(&b.client, "last-outcome", "the abort", |t| {
        t.contains("aborted")
    })
    .await;
    assert!(outcome.ends_with("was aborted: Safety stop"), "{outcome}");
    assert_eq!(
        text(&b.client, "run-line").await,
        "",
        "the header forgets the run"
    );
    let _ = b.client.clone().close().await;
}
