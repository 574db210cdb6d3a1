//! Robots coming and going: leaving mid-run (its work goes to the operator), coming back
//! within the grace period, missing heartbeats (and not counted as missing them while the
//! cell waits on the database), a run blocked until the robot connects, and a robot whose
//! token is set connecting only with it.

use std::time::Duration;

use crate::common::people::robot_token;
use crate::common::{Hmi, Robot, TestApp, do_t1_and_t2, spawn_app, spawn_app_with_grace, tasks};
use tandem::core::status::RunStatus;
use tandem::db::states::{ExecutionOutcome, FailureKind};
use tandem::panda::{self, PandaSettings};
use tandem::protocol::{FromHmi, FromRobot, GoalStatus, ToRobot};

/// Waits until the operator of the reference run gets the connectors (T7) because the
/// robot's T3 failed when its grace ran out, logged with why; the run's id.
pub async fn the_operator_gets_the_connectors_as_t3_is_lost(app: &TestApp, hmi: &mut Hmi) -> i64 {
    hmi.wait_for("the operator to get the connectors", |s| {
        s.run
            .as_ref()
            .and_then(|r| r.instruction.as_ref())
            .is_some_and(|i| i.task == "T7")
    })
    .await;
    let run = hmi.last.run.as_ref().map_or(0, |r| r.id);
    let executions = app.db.executions(run).await.expect("executions");
    let t3 = executions.iter().find(|e| e.task == "T3").expect("T3 ran");
    assert_eq!(
        (t3.outcome, t3.error, t3.note.as_deref()),
        (
            ExecutionOutcome::Failed,
            Some(FailureKind::Restorable),
            Some("panda left and did not come back in time")
        )
    );
    run
}

#[tokio::test]
async fn the_robot_disconnecting_mid_run_sends_its_work_to_the_operator() {
    let app = spawn_app().await;
    let mut robot = Robot::connect(&app).await;
    robot
        .send(&FromRobot::Hello {
            actor: "panda".into(),
            token: None,
            skills: None,
        })
        .await;
    assert!(matches!(robot.next().await, Some(ToRobot::Welcome { .. })));
    let mut hmi = Hmi::connect(&app, 1).await;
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

    the_operator_gets_the_connectors_as_t3_is_lost(&app, &mut hmi).await;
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
async fn a_robot_that_comes_back_within_the_grace_period_reports_its_goal_once() {
    let app = spawn_app_with_grace(Duration::from_secs(20)).await;
    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
    let mut hmi = Hmi::connect(&app, 1).await;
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
    let mut hmi = Hmi::connect(&app, 1).await;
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
async fn a_robot_hears_heartbeats_while_the_cell_waits_on_the_database_and_keeps_its_connection() {
    let app = spawn_app_with_grace(Duration::from_secs(30)).await;
    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    do_t1_and_t2(&mut hmi).await;
    let (goal, task) = robot.goal().await;
    assert_eq!(task, "T3");
    let lock = app.lock_writes().await;
    let result = FromRobot::Result {
        goal_id: goal,
        status: GoalStatus::Succeeded,
        error: None,
        message: None,
    };
    robot.send(&result).await;
    // The app's heartbeat is 1 s and a robot silent for 3 s is gone; SQLite waits 5 s. The
    // test robot sends no heartbeat: the wait is the server's, not the robot's silence.
    let mut beats = 0;
    let refusal = loop {
        match robot
            .next_message()
            .await
            .expect("the connection stays open")
        {
            ToRobot::Heartbeat => beats += 1,
            ToRobot::Error { message } => break message,
            _ => {}
        }
    };
    assert!(refusal.contains("could not be saved"), "{refusal}");
    assert!(beats >= 3, "{beats} heartbeats while the cell waited");
    lock.release().await;
    robot.send(&result).await;
    let (_, next) = robot.goal().await;
    assert_eq!(next, "T4", "the report sent again counts");
}

#[tokio::test]
async fn a_run_that_needs_the_absent_robot_is_blocked_and_resumes_when_it_connects() {
    let app = spawn_app().await;
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.start_run(&app, "Erik Expert", "Connector box x2").await;
    let s = hmi
        .wait_for("the run to be blocked", |s| {
            s.run
                .as_ref()
                .is_some_and(|r| r.status == RunStatus::Blocked)
        })
        .await;
    let run = s.run.expect("a run");
    assert_eq!(
        run.reason.as_deref(),
        Some(
            "“Move to home” needs the robot panda, which is not connected, and no other way of finishing the job does without it. Check that the robot is switched on and connected; the run goes on by itself as soon as it is back."
        )
    );
    assert!(run.instruction.is_none());

    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
    hmi.wait_for("the run to resume with an instruction", |s| {
        s.run
            .as_ref()
            .is_some_and(|r| r.status == RunStatus::Running && r.instruction.is_some())
    })
    .await;
}

#[tokio::test]
async fn a_robot_with_a_token_set_connects_only_when_its_hello_gives_it() {
    let app = spawn_app().await;
    let token = robot_token(&app.db, 1, "panda").await;
    let mut robot = Robot::connect(&app).await;
    for (token, refusal) in [
        (None, "robot 'panda' needs its token in hello"),
        (Some("guess"), "wrong token for robot 'panda'"),
    ] {
        robot
            .send(&FromRobot::Hello {
                actor: "panda".into(),
                token: token.map(String::from),
                skills: None,
            })
            .await;
        let Some(ToRobot::Error { message }) = robot.next().await else {
            panic!("a hello without the right token is refused");
        };
        assert_eq!(message, refusal);
    }
    let mut hmi = Hmi::connect(&app, 1).await;
    assert!(
        hmi.last.robots.iter().all(|r| !r.connected),
        "still not connected"
    );
    robot
        .send(&FromRobot::Hello {
            actor: "panda".into(),
            token: Some(token.clone()),
            skills: None,
        })
        .await;
    assert!(matches!(robot.next().await, Some(ToRobot::Welcome { .. })));
    hmi.wait_for_robot().await;
    robot.close().await;

    // The simulated Panda given the token (`tandem panda --token`) runs the robot's part.
    let _panda = tokio::spawn(panda::run(PandaSettings {
        url: format!("ws://{}", app.address),
        speed: 0.005,
        token: Some(token),
        ..PandaSettings::default()
    }));
    hmi.wait_for_robot().await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let shown = hmi.done_to_the_end().await;
    assert_eq!(
        tasks(&shown),
        ["T1", "T2", "T10", "T11", "T12", "T13", "T15"]
    );
}
