//! The live cell driven over both WebSockets: an HMI client written here and the simulated
//! Panda (or a robot driven by hand), against the app on port 0 with a fresh database.

mod common;

use std::time::Duration;

use common::{Hmi, Robot, http_get, spawn_app, spawn_app_with_grace, tasks};
use tandem::protocol::{FromHmi, FromRobot, GoalStatus, RobotError, ToRobot};

const FAST: f64 = 0.005;

#[tokio::test]
async fn a_novice_runs_the_reference_job_over_both_websockets_to_the_end() {
    let app = spawn_app().await;
    let _panda = app.panda(FAST, &[]);
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
    hmi.wait_for("the panda to connect", |s| {
        s.robots.iter().any(|r| r.connected)
    })
    .await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let shown = hmi.done_to_the_end().await;
    assert_eq!(
        tasks(&shown),
        ["T1", "T2", "T10", "T11", "T12", "T13", "T15"]
    );
    assert!(shown.iter().all(|(_, kind)| kind == "step"));
    let run = hmi.last.run.clone().expect("a run");
    assert_eq!(run.status, "finished");

    let executions = app.db.executions(run.id).await.expect("executions");
    let done: Vec<&str> = executions.iter().map(|e| e.task.as_str()).collect();
    assert_eq!(
        done,
        [
            "T1", "T2", "T3", "T4", "T5", "T6", "T10", "T11", "T12", "T13", "T15"
        ]
    );
    assert!(executions.iter().all(|e| e.outcome == "done"));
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
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
    hmi.wait_for("the panda to connect", |s| {
        s.robots.iter().any(|r| r.connected)
    })
    .await;
    hmi.start_run(&app, "Erik Expert", "Connector box").await;
    let shown = hmi.done_to_the_end().await;
    assert_eq!(tasks(&shown), ["T1", "T2", "T14", "T15"]);
    assert_eq!(shown[2].1, "merged");
    assert_eq!(hmi.last.run.as_ref().map(|r| r.level), Some(2));
}

#[tokio::test]
async fn the_robot_disconnecting_mid_run_sends_its_work_to_the_operator() {
    let app = spawn_app().await;
    let mut robot = Robot::connect(&app).await;
    robot
        .send(&FromRobot::Hello {
            actor: "panda".into(),
        })
        .await;
    assert!(matches!(robot.next().await, Some(ToRobot::Welcome { .. })));
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    for n in 1..=2 {
        let s = hmi
            .wait_for("an instruction", |s| {
                s.run.as_ref().is_some_and(|r| r.instruction.is_some())
            })
            .await;
        let id = s
            .run
            .and_then(|r| r.instruction)
            .map(|i| i.id)
            .unwrap_or_default();
        hmi.send(&FromHmi::Done { instruction_id: id }).await;
        hmi.wait_for("the instruction to be done", |s| {
            s.run.as_ref().is_some_and(|r| r.done.len() >= n)
        })
        .await;
    }
    let Some(ToRobot::Goal { task, .. }) = robot.next().await else {
        panic!("the robot should get a goal");
    };
    assert_eq!(task, "T3");
    robot.close().await;

    hmi.wait_for("the operator to get the connectors", |s| {
        s.run
            .as_ref()
            .and_then(|r| r.instruction.as_ref())
            .is_some_and(|i| i.task == "T7")
    })
    .await;
    assert!(hmi.last.robots.iter().all(|r| !r.connected));
    let shown = hmi.done_to_the_end().await;
    assert_eq!(
        tasks(&shown),
        ["T7", "T8", "T9", "T10", "T11", "T12", "T13", "T15"]
    );
    assert_eq!(
        hmi.last.run.as_ref().map(|r| r.status.as_str()),
        Some("finished")
    );
}

#[tokio::test]
async fn a_robot_failure_shows_the_recovery_path_to_the_operator_and_the_run_finishes() {
    let app = spawn_app().await;
    let fails = [
        ("T4", RobotError::Restorable),
        ("T4", RobotError::Restorable),
    ];
    let _panda = app.panda(FAST, &fails);
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
    hmi.wait_for("the panda to connect", |s| {
        s.robots.iter().any(|r| r.connected)
    })
    .await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let mut recovery = Vec::new();
    let mut last_id = String::new();
    loop {
        let s = hmi
            .wait_for("a new instruction or the end", |s| {
                s.run.as_ref().is_some_and(|r| {
                    r.status == "finished"
                        || r.instruction.as_ref().is_some_and(|i| i.id != last_id)
                })
            })
            .await;
        let run = s.run.expect("a run");
        let Some(instruction) = run.instruction.filter(|_| run.status != "finished") else {
            break;
        };
        if let Some(of) = &instruction.recovery_of {
            let kind = instruction.recovery_kind.clone().unwrap_or_default();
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
    assert_eq!(run.status, "finished");
    let executions = app.db.executions(run.id).await.expect("executions");
    let failed: Vec<&str> = executions
        .iter()
        .filter(|e| e.outcome == "failed")
        .map(|e| e.task.as_str())
        .collect();
    assert_eq!(failed, ["T4", "T4"]);
    assert!(
        executions
            .iter()
            .any(|e| e.task == "T5" && e.outcome == "done")
    );
}

#[tokio::test]
async fn a_done_pressed_twice_counts_once() {
    let app = spawn_app().await;
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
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
async fn a_malformed_message_gets_an_error_and_the_connection_stays_open() {
    let app = spawn_app().await;
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
    hmi.send_text("this is not json").await;
    assert!(hmi.error().await.contains("cannot read the message"));
    hmi.send_text(r#"{"type":"dance"}"#).await;
    assert!(hmi.error().await.contains("dance"));
    hmi.send(&FromHmi::StartRun {
        operator: 99,
        job: 1,
    })
    .await;
    assert!(hmi.error().await.contains("no operator 99"));
    hmi.start_run(&app, "Nora Novice", "Connector box").await;

    let mut robot = Robot::connect(&app).await;
    robot.send_text("{").await;
    assert!(matches!(robot.next().await, Some(ToRobot::Error { .. })));
    robot
        .send(&FromRobot::Hello {
            actor: "kuka".into(),
        })
        .await;
    let Some(ToRobot::Error { message }) = robot.next().await else {
        panic!("an unknown actor should be refused");
    };
    assert!(message.contains("'kuka' is not a robot"), "{message}");
    robot
        .send(&FromRobot::Hello {
            actor: "panda".into(),
        })
        .await;
    assert!(matches!(robot.next().await, Some(ToRobot::Welcome { .. })));
}

#[tokio::test]
async fn a_result_for_a_goal_never_given_is_refused() {
    let app = spawn_app().await;
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let mut robot = Robot::connect(&app).await;
    robot
        .send(&FromRobot::Hello {
            actor: "panda".into(),
        })
        .await;
    assert!(matches!(robot.next().await, Some(ToRobot::Welcome { .. })));
    robot
        .send(&FromRobot::Result {
            goal_id: "r1-T3-1".into(),
            status: GoalStatus::Succeeded,
            error: None,
            message: None,
        })
        .await;
    let Some(ToRobot::Error { message }) = robot.next().await else {
        panic!("the result should be refused");
    };
    assert!(message.contains("was not given"), "{message}");
    let run = hmi.last.run.clone().expect("a run");
    assert!(run.done.is_empty());
}

#[tokio::test]
async fn a_message_over_64_kib_is_refused() {
    let app = spawn_app().await;
    let mut robot = Robot::connect(&app).await;
    let huge = format!(r#"{{"type":"hello","actor":"{}"}}"#, "x".repeat(70 * 1024));
    robot.send_text(&huge).await;
    assert!(robot.next().await.is_none(), "the connection should close");
    let mut again = Robot::connect(&app).await;
    again
        .send(&FromRobot::Hello {
            actor: "panda".into(),
        })
        .await;
    assert!(matches!(again.next().await, Some(ToRobot::Welcome { .. })));
}

#[tokio::test]
async fn an_unknown_cell_is_a_404_page() {
    let app = spawn_app().await;
    let (status, body) = http_get(app.address, "/cells/42/hmi").await;
    assert_eq!(status, 404);
    assert!(body.contains("There is no cell"), "{body}");
    let (status, _) = http_get(app.address, "/cells/abc/hmi").await;
    assert_eq!(status, 404);
    let (status, body) = http_get(app.address, "/").await;
    assert_eq!(status, 200);
    assert!(body.contains("Cell 1"));
}

/// Presses Done on the operator's first two tasks (T1, T2).
async fn do_t1_and_t2(hmi: &mut Hmi) {
    for n in 1..=2 {
        let s = hmi
            .wait_for("an instruction", |s| {
                s.run
                    .as_ref()
                    .is_some_and(|r| r.instruction.is_some() && r.done.len() == n - 1)
            })
            .await;
        let id = s
            .run
            .and_then(|r| r.instruction)
            .map(|i| i.id)
            .unwrap_or_default();
        hmi.send(&FromHmi::Done { instruction_id: id }).await;
    }
}

#[tokio::test]
async fn a_robot_that_comes_back_within_the_grace_period_reports_its_goal_once() {
    let app = spawn_app_with_grace(Duration::from_secs(20)).await;
    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    do_t1_and_t2(&mut hmi).await;
    let (goal, task) = robot.goal().await;
    assert_eq!(task, "T3");
    robot.close().await;
    hmi.wait_for("the panda to be away", |s| {
        s.robots.iter().all(|r| !r.connected)
    })
    .await;

    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
    let (again, task) = robot.goal().await;
    assert_eq!((again.as_str(), task.as_str()), (goal.as_str(), "T3"));
    let result = FromRobot::Result {
        goal_id: goal.clone(),
        status: GoalStatus::Succeeded,
        error: None,
        message: None,
    };
    robot.send(&result).await;
    robot.send(&result).await;
    let (_, next) = robot.goal().await;
    assert_eq!(next, "T4");
    let run = hmi.last.run.clone().expect("a run");
    let executions = app.db.executions(run.id).await.expect("executions");
    let t3: Vec<&str> = executions
        .iter()
        .filter(|e| e.task == "T3")
        .map(|e| e.outcome.as_str())
        .collect();
    assert_eq!(t3, ["done"]);
    assert!(executions.iter().all(|e| e.task != "T7"));
}

#[tokio::test]
async fn a_robot_that_stops_sending_heartbeats_is_taken_as_gone() {
    let app = spawn_app().await;
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
    hmi.wait_for("the panda to connect", |s| {
        s.robots.iter().all(|r| r.connected)
    })
    .await;
    // The test robot never sends a heartbeat (the app's interval is 1 s).
    hmi.wait_for("the silent panda to be dropped", |s| {
        s.robots.iter().all(|r| !r.connected)
    })
    .await;
    assert!(
        robot.next().await.is_none(),
        "the server closes the connection"
    );
}

#[tokio::test]
async fn a_run_that_needs_the_absent_robot_is_blocked_and_resumes_when_it_connects() {
    let app = spawn_app().await;
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
    hmi.start_run(&app, "Erik Expert", "Connector box x2").await;
    let s = hmi
        .wait_for("the run to be blocked", |s| {
            s.run.as_ref().is_some_and(|r| r.status == "blocked")
        })
        .await;
    let run = s.run.expect("a run");
    assert_eq!(
        run.reason.as_deref(),
        Some("A3 needs panda, which is absent")
    );
    assert!(run.instruction.is_none());

    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
    hmi.wait_for("the run to resume with an instruction", |s| {
        s.run
            .as_ref()
            .is_some_and(|r| r.status == "running" && r.instruction.is_some())
    })
    .await;
}

#[tokio::test]
async fn an_aborted_run_is_logged_with_its_reason_and_cancels_the_robot_goal() {
    let app = spawn_app().await;
    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
    let mut hmi = Hmi::connect(&app.ws("/ws/hmi/1")).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    do_t1_and_t2(&mut hmi).await;
    let (goal, _) = robot.goal().await;
    hmi.send(&FromHmi::Abort {
        reason: "safety stop".into(),
    })
    .await;
    let s = hmi
        .wait_for("the run to be aborted", |s| {
            s.run.as_ref().is_some_and(|r| r.status == "aborted")
        })
        .await;
    assert_eq!(s.run.and_then(|r| r.reason).as_deref(), Some("safety stop"));
    assert_eq!(robot.next().await, Some(ToRobot::Cancel { goal_id: goal }));
    let row = app.db.last_run(1).await.expect("a run").expect("the run");
    assert_eq!(row.outcome, "aborted");
    assert_eq!(row.reason.as_deref(), Some("safety stop"));
}
