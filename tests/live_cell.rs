//! The live cell driven over both WebSockets: an HMI client written here and the simulated
//! Panda (or a robot driven by hand), against the app on port 0 with a fresh database:
//! whole runs, the expert's merged task, recovery, Done counted once, aborting, a Done the
//! database would not take.

use crate::common::{Hmi, Robot, do_t1_and_t2, spawn_app, tasks};
use tandem::core::status::RunStatus;
use tandem::db::states::{ExecutionOutcome, RunOutcome};
use tandem::protocol::{FromHmi, RobotError, ToHmi, ToRobot};

const FAST: f64 = 0.005;

#[tokio::test]
async fn a_novice_runs_the_reference_job_over_both_websockets_to_the_end() {
    let app = spawn_app().await;
    let _panda = app.panda(FAST, &[]);
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.wait_for_robot().await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let shown = hmi.done_to_the_end().await;
    assert_eq!(
        tasks(&shown),
        ["T1", "T2", "T10", "T11", "T12", "T13", "T15"]
    );
    assert!(shown.iter().all(|(_, kind)| kind == "step"));
    let run = hmi.last.run.clone().expect("a run");
    assert_eq!(run.status, RunStatus::Finished);

    let executions = app.db.executions(run.id).await.expect("executions");
    let done: Vec<&str> = executions.iter().map(|e| e.task.as_str()).collect();
    assert_eq!(
        done,
        [
            "T1", "T2", "T3", "T4", "T5", "T6", "T10", "T11", "T12", "T13", "T15"
        ]
    );
    assert!(
        executions
            .iter()
            .all(|e| e.outcome == ExecutionOutcome::Done)
    );
    let robot: Vec<&str> = executions
        .iter()
        .filter(|e| e.actor == "panda")
        .map(|e| e.task.as_str())
        .collect();
    assert_eq!(robot, ["T3", "T4", "T5", "T6"]);
}

#[tokio::test]
async fn the_expert_gets_the_merged_wiring_task() {
    let app = spawn_app().await;
    let _panda = app.panda(FAST, &[]);
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.wait_for_robot().await;
    hmi.start_run(&app, "Erik Expert", "Connector box").await;
    let shown = hmi.done_to_the_end().await;
    assert_eq!(tasks(&shown), ["T1", "T2", "T14", "T15"]);
    assert_eq!(shown[2].1, "merged");
    assert_eq!(hmi.last.run.as_ref().map(|r| r.level), Some(2));
}

#[tokio::test]
async fn a_robot_failure_shows_the_recovery_path_to_the_operator_and_the_run_finishes() {
    let app = spawn_app().await;
    let fails = [
        ("T4", RobotError::Restorable),
        ("T4", RobotError::Restorable),
    ];
    let _panda = app.panda(FAST, &fails);
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.wait_for_robot().await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let mut recovery = Vec::new();
    let mut last_id = String::new();
    loop {
        let s = hmi
            .wait_for("a new instruction or the end", |s| {
                s.run.as_ref().is_some_and(|r| {
                    r.status == RunStatus::Finished
                        || r.instruction.as_ref().is_some_and(|i| i.id != last_id)
                })
            })
            .await;
        let run = s.run.expect("a run");
        let Some(instruction) = run
            .instruction
            .filter(|_| run.status != RunStatus::Finished)
        else {
            break;
        };
        if let Some(of) = &instruction.recovery_of {
            let kind = instruction
                .recovery_kind
                .map(|k| k.as_str().to_string())
                .unwrap_or_default();
            recovery.push((instruction.task.clone(), of.clone(), kind));
        }
        last_id = instruction.id.clone();
        hmi.send(&FromHmi::Done {
            instruction_id: instruction.id,
        })
        .await;
    }
    let seen: Vec<(&str, &str, &str)> = recovery
        .iter()
        .map(|(t, o, k)| (t.as_str(), o.as_str(), k.as_str()))
        .collect();
    assert_eq!(
        seen,
        [
            ("T4/restore-1/1", "T4", "restore"),
            ("T4/correct-1/1", "T4", "correct"),
            ("T4/correct-1/3", "T4", "correct"),
        ]
    );
    let run = hmi.last.run.clone().expect("a run");
    assert_eq!(run.status, RunStatus::Finished);
    let executions = app.db.executions(run.id).await.expect("executions");
    let failed: Vec<&str> = executions
        .iter()
        .filter(|e| e.outcome == ExecutionOutcome::Failed)
        .map(|e| e.task.as_str())
        .collect();
    assert_eq!(failed, ["T4", "T4"]);
    assert!(
        executions
            .iter()
            .any(|e| e.task == "T5" && e.outcome == ExecutionOutcome::Done)
    );
}

#[tokio::test]
async fn a_done_pressed_twice_counts_once() {
    let app = spawn_app().await;
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let id = hmi
        .last
        .run
        .as_ref()
        .and_then(|r| r.instruction.as_ref())
        .map(|i| i.id.clone())
        .expect("the first instruction");
    hmi.send(&FromHmi::Done {
        instruction_id: id.clone(),
    })
    .await;
    hmi.send(&FromHmi::Done { instruction_id: id }).await;
    let s = hmi
        .wait_for("T2", |s| {
            s.run
                .as_ref()
                .and_then(|r| r.instruction.as_ref())
                .is_some_and(|i| i.task == "T2")
        })
        .await;
    let run = s.run.expect("a run");
    assert_eq!(run.done, ["T1"]);
    let executions = app.db.executions(run.id).await.expect("executions");
    assert_eq!(executions.iter().filter(|e| e.task == "T1").count(), 1);
    assert_eq!(executions.iter().filter(|e| e.task == "T2").count(), 1);
    assert!(hmi.errors.is_empty(), "{:?}", hmi.errors);
}

#[tokio::test]
async fn an_aborted_run_is_logged_with_its_reason_and_cancels_the_robot_goal() {
    let app = spawn_app().await;
    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    do_t1_and_t2(&mut hmi).await;
    let (goal, _) = robot.goal().await;
    hmi.send(&FromHmi::Abort {
        reason: "safety stop".into(),
    })
    .await;
    let s = hmi
        .wait_for("the run to be aborted", |s| {
            s.run
                .as_ref()
                .is_some_and(|r| r.status == RunStatus::Aborted)
        })
        .await;
    assert_eq!(s.run.and_then(|r| r.reason).as_deref(), Some("safety stop"));
    assert_eq!(robot.next().await, Some(ToRobot::Cancel { goal_id: goal }));
    let row = app.db.last_run(1).await.expect("a run").expect("the run");
    assert_eq!(row.outcome, RunOutcome::Aborted);
    assert_eq!(row.reason.as_deref(), Some("safety stop"));
}

#[tokio::test]
async fn the_station_hears_heartbeats_while_the_cell_waits_on_the_database_then_the_refusal() {
    let app = spawn_app().await;
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let instruction = hmi.last.run.clone().and_then(|r| r.instruction);
    let instruction_id = instruction.expect("T1 shown").id;
    let lock = app.lock_writes().await;
    hmi.send(&FromHmi::Done {
        instruction_id: instruction_id.clone(),
    })
    .await;
    // The app's heartbeat is 1 s, SQLite waits 5 s: beats must come before the answer.
    let mut beats = 0;
    let refusal = loop {
        match hmi.next().await.expect("the connection stays open") {
            ToHmi::Heartbeat => beats += 1,
            ToHmi::Error { message } => break message,
            ToHmi::Snapshot(_)
            | ToHmi::IdleWarning { .. }
            | ToHmi::SignedOut { .. }
            | ToHmi::Confirms { .. } => {}
        }
    };
    assert_eq!(refusal, "the change could not be saved; try again");
    assert!(beats >= 3, "{beats} heartbeats while the cell waited");
    lock.release().await;
    hmi.send(&FromHmi::Done { instruction_id }).await;
    hmi.wait_for("T1 done after the Done sent again", |s| {
        s.run.as_ref().is_some_and(|r| r.done == ["T1"])
    })
    .await;
}
