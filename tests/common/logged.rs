//! Runs logged by hand for the review and policy tests: the reference job driven through
//! the same `LiveRun` the cell uses, on the simulator's times (nominal unless `Goes` says), each event written to the
//! log as the cell writes it; then the expertise rule looks at the run, as the cell does.

use tandem::cell::live::LiveRun;
use tandem::core::expertise::Rule;
use tandem::core::recovery::ErrorKind;
use tandem::core::scheduler::{Event, Run, Setup};
use tandem::core::sim::{self, Scenario, What};
use tandem::core::timings::Timings;
use tandem::db::runs::NewRun;
use tandem::review::levels;

use crate::common::TestApp;

/// 2026-12-13 00:00 UTC, in ms: where the logged runs of these tests start.
pub const DAY: i64 = 1_797_120_000_000;
pub const HOUR: i64 = 3_600_000;

/// How a logged run goes.
#[derive(Clone, Copy, PartialEq)]
pub enum Goes {
    Clean,
    /// The operator reports a problem on the casing (T2) once.
    OperatorFails,
    /// The robot fails T4 once.
    RobotFails,
    /// Aborted after the first task.
    Aborted,
    /// Started with the operator absent: blocked from the start, and left open.
    Blocked,
    /// Clean, but the robot takes 15 s per connector (T4..T6) instead of the nominal 6 s.
    SlowRobot,
    /// Clean, but the operator takes 30% longer than nominal on each of their tasks.
    SlowOperator,
}

/// Logs a run of the reference job by `operator` at their level, starting at `at`, on
/// the simulator's nominal times; returns the run id and when it ended.
pub async fn log_run(app: &TestApp, operator: &str, goes: Goes, at: i64) -> (i64, i64) {
    let (operator, job_id) = (
        app.operator_id(operator).await,
        app.job_id("Connector box").await,
    );
    let version = app
        .db
        .job(job_id)
        .await
        .expect("read")
        .expect("the job")
        .version_id;
    let job = app
        .db
        .job_version(version)
        .await
        .expect("read")
        .expect("the job");
    let level = app.db.level(operator, job_id).await.expect("a level");
    let failures = match goes {
        Goes::OperatorFails => vec![("T2".to_string(), Some(ErrorKind::Restorable))],
        Goes::RobotFails => vec![("T4".to_string(), Some(ErrorKind::Restorable))],
        _ => Vec::new(),
    };
    let timings = match goes {
        Goes::SlowRobot => {
            Timings::from_samples(&job, ["T4", "T5", "T6"].map(|t| (t, "panda", 15.0)))
        }
        Goes::SlowOperator => Timings::from_samples(
            &job,
            job.tasks
                .iter()
                .filter(|t| t.actor == "operator")
                .map(|t| (t.id.as_str(), "operator", t.duration * 1.3)),
        ),
        _ => Timings::nominal(),
    };
    let scenario = Scenario {
        level,
        failures,
        timings,
        ..Scenario::default()
    };
    let outcome = sim::simulate(&job, &scenario).expect("the simulation runs");
    let absent = if goes == Goes::Blocked {
        vec!["operator".to_string()]
    } else {
        Vec::new()
    };
    let setup = Setup {
        level,
        absent,
        ..Setup::default()
    };
    let (run, first) = Run::start_with(&job, setup.clone()).expect("the run starts");
    let new = NewRun {
        cell: 1,
        job_version: version,
        operator,
        setup,
        at,
        order: None,
        serial: None,
    };
    let id = app
        .db
        .create_run(&new, {
            let first = first.clone();
            move |id| LiveRun::first_started(id, &first)
        })
        .await
        .expect("the run is logged");
    let (mut live, _) = LiveRun::new(id, job, job_id, "someone".into(), run, at, &first);
    let mut end = at;
    if goes == Goes::Blocked {
        return (id, end);
    }
    for line in outcome.trace {
        let event = match line.what {
            What::Done { task, .. } => Event::Done { task },
            What::Failed { task, error, .. } => Event::Failed {
                task,
                error: Some(error),
            },
            _ => continue,
        };
        end = at + (line.t * 1000.0).round() as i64;
        let planned = live.plan(event, None, end).expect("the event applies");
        app.db.append_event(&planned.record).await.expect("logged");
        live = planned.next;
        if goes == Goes::Aborted {
            let reason = "the fixture broke".to_string();
            let planned = live
                .plan(Event::Abort { reason }, None, end)
                .expect("abort");
            app.db.append_event(&planned.record).await.expect("logged");
            break;
        }
    }
    (id, end)
}

/// Logs a run and lets the rule look at it when it ends, as the cell does.
pub async fn run_and_assess(app: &TestApp, operator: &str, goes: Goes, at: i64) -> i64 {
    let (id, end) = log_run(app, operator, goes, at).await;
    levels::after_run(&app.db, &Rule::default(), id, end + 1)
        .await
        .expect("the rule runs");
    id
}

pub async fn level_of(app: &TestApp, operator: &str) -> u32 {
    let (operator, job) = (
        app.operator_id(operator).await,
        app.job_id("Connector box").await,
    );
    app.db.level(operator, job).await.expect("a level")
}
