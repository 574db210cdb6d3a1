//! The cell's policy over real WebSockets: a cell set to "fastest" plans with the median
//! times of its own logged runs (a robot slow in the logs loses the connectors to the
//! operator), each run keeps the policy and the times it planned with, a failed robot task
//! is still repaired as docs/scheduling.md says, and a restart rebuilds the same run from the log.

use crate::common::logged::{DAY, Goes, HOUR, log_run};
use crate::common::{Hmi, TestApp, settings, spawn_app, start, tasks};
use tandem::core::policy::Policy;
use tandem::db::states::{ExecutionOutcome, RunOutcome};
use tandem::protocol::{FromHmi, RobotError};

const FAST: f64 = 0.005;

/// Three clean runs of the reference job in cell 1 in which the robot took 15 s per
/// connector.
async fn log_a_slow_robot(app: &TestApp) {
    for n in 0..3 {
        log_run(app, "Nora Novice", Goes::SlowRobot, DAY + n * HOUR).await;
    }
}

/// The app with cell 1 on the fastest policy.
async fn fastest_cell() -> TestApp {
    let app = spawn_app().await;
    app.db
        .set_cell_policy(1, Policy::Fastest)
        .await
        .expect("set");
    app
}

async fn station(app: &TestApp) -> Hmi {
    let mut hmi = Hmi::connect(app, 1).await;
    hmi.wait_for_robot().await;
    hmi
}

#[tokio::test]
async fn a_fastest_cell_with_a_slow_robot_in_its_logs_gives_the_connectors_to_the_operator() {
    let app = fastest_cell().await;
    log_a_slow_robot(&app).await;
    let _panda = app.panda(FAST, &[]);
    let mut hmi = station(&app).await;

    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let shown = hmi.done_to_the_end().await;
    // By hand: 3 x 10 s; by the robot as logged: 4 s home + 3 x 15 s.
    assert_eq!(
        tasks(&shown),
        [
            "T1", "T2", "T7", "T8", "T9", "T10", "T11", "T12", "T13", "T15"
        ]
    );
    let run = app.db.last_run(1).await.expect("read").expect("a run");
    assert_eq!(run.outcome, RunOutcome::Finished);
    let setup = run.setup();
    assert_eq!(setup.policy, Policy::Fastest);
    let job = app
        .db
        .job_version(run.job_version_id)
        .await
        .expect("read")
        .expect("the job");
    let of = |id: &str| setup.timings.of(job.task(id).expect("a task"));
    assert_eq!(
        (of("T4"), of("T7")),
        (15.0, 10.0),
        "median logged, else nominal"
    );
    let executions = app.db.executions(run.id).await.expect("executions");
    assert!(executions.iter().all(|e| e.actor == "operator"));
    let page = app.supervisor.get(&format!("/runs/{}", run.id)).await.body;
    assert!(
        page.contains(r#"<span id="policy">fastest policy</span>"#),
        "{page}"
    );

    // The same cell back on the paper's policy: definition order gives the robot the connectors.
    app.db.set_cell_policy(1, Policy::Paper).await.expect("set");
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let shown = hmi.done_to_the_end().await;
    assert_eq!(
        tasks(&shown),
        ["T1", "T2", "T10", "T11", "T12", "T13", "T15"]
    );
    let run = app.db.last_run(1).await.expect("read").expect("a run");
    assert_eq!(run.setup().policy, Policy::Paper);
}

#[tokio::test]
async fn a_fastest_cell_without_logged_runs_plans_with_nominal_times_and_keeps_the_robot() {
    let app = fastest_cell().await;
    let _panda = app.panda(FAST, &[]);
    let mut hmi = station(&app).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let shown = hmi.done_to_the_end().await;
    assert_eq!(
        tasks(&shown),
        ["T1", "T2", "T10", "T11", "T12", "T13", "T15"]
    );
    let run = app.db.last_run(1).await.expect("read").expect("a run");
    assert_eq!(run.setup().timings.logged(), 0);
}

#[tokio::test]
async fn a_fastest_run_is_rebuilt_after_a_restart_and_goes_on_where_it_was() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let s = settings(&dir, "127.0.0.1:0");
    let mut app = start(dir, &s).await;
    log_a_slow_robot(&app).await;
    app.db
        .set_cell_policy(1, Policy::Fastest)
        .await
        .expect("set");
    let panda = app.panda(FAST, &[]);
    let mut hmi = station(&app).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    // T1, T2 and the first connector by hand, then the server goes down. (Replayed by the
    // paper's rule, the log would have the robot on the connectors and not replay.)
    let mut pressed = Vec::new();
    while pressed.len() < 3 {
        let n = pressed.len();
        let snapshot = hmi
            .wait_for("the next instruction", |s| {
                s.run
                    .as_ref()
                    .is_some_and(|r| r.done.len() == n && r.instruction.is_some())
            })
            .await;
        let instruction = snapshot.run.and_then(|r| r.instruction).expect("shown");
        pressed.push(instruction.task.clone());
        hmi.send(&FromHmi::Done {
            instruction_id: instruction.id,
        })
        .await;
    }
    assert_eq!(pressed, ["T1", "T2", "T7"]);
    hmi.wait_for("T7 to be done", |s| {
        s.run.as_ref().is_some_and(|r| r.done.len() == 3)
    })
    .await;
    // The robot goes first, so its leaving is logged before the server stops.
    panda.abort();
    hmi.wait_for("the panda to be gone", |s| {
        s.robots.iter().all(|r| !r.connected)
    })
    .await;
    let key = hmi.key.clone();
    let dir = app.stop().await;

    let app = start(dir, &s).await;
    // The station and its operator's session outlive the restart.
    let mut hmi = Hmi::connect_retrying(&app.ws("/ws/hmi/1"), &app.db, key).await;
    let snapshot = hmi
        .wait_for("the rebuilt run", |s| {
            s.run.as_ref().is_some_and(|r| r.instruction.is_some())
        })
        .await;
    let run = snapshot.run.expect("the run");
    assert_eq!(run.done, ["T1", "T2", "T7"]);
    assert_eq!(run.instruction.map(|i| i.task).as_deref(), Some("T8"));
    let rest = hmi.done_to_the_end().await;
    assert_eq!(
        tasks(&rest),
        ["T8", "T9", "T10", "T11", "T12", "T13", "T15"]
    );
    let row = app.db.last_run(1).await.expect("read").expect("a run");
    let executions = app.db.executions(row.id).await.expect("executions");
    let logged: Vec<&str> = executions.iter().map(|e| e.task.as_str()).collect();
    assert_eq!(
        logged,
        [
            "T1", "T2", "T7", "T8", "T9", "T10", "T11", "T12", "T13", "T15"
        ],
        "each task logged once"
    );
}

#[tokio::test]
async fn a_fastest_cell_still_repairs_a_failed_robot_task_by_restoring_then_correcting() {
    let app = fastest_cell().await;
    let fails = [
        ("T4", RobotError::Restorable),
        ("T4", RobotError::Restorable),
    ];
    let _panda = app.panda(FAST, &fails);
    let mut hmi = station(&app).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let shown = hmi.done_to_the_end().await;
    assert_eq!(
        tasks(&shown),
        [
            "T1",
            "T2",
            "T4/restore-1/1",
            "T4/correct-1/1",
            "T4/correct-1/3",
            "T10",
            "T11",
            "T12",
            "T13",
            "T15"
        ]
    );
    let run = app.db.last_run(1).await.expect("read").expect("a run");
    assert_eq!(run.outcome, RunOutcome::Finished);
    let robot: Vec<(String, ExecutionOutcome)> = app
        .db
        .executions(run.id)
        .await
        .expect("executions")
        .into_iter()
        .filter(|e| e.actor == "panda")
        .map(|e| (e.task, e.outcome))
        .collect();
    let robot: Vec<(&str, &str)> = robot
        .iter()
        .map(|(t, o)| (t.as_str(), o.as_str()))
        .collect();
    assert_eq!(
        robot,
        [
            ("T3", "done"),
            ("T4", "failed"),
            ("T4/restore-1/2", "done"),
            ("T4", "failed"),
            ("T4/correct-1/2", "done"),
            ("T5", "done"),
            ("T6", "done")
        ]
    );
}
