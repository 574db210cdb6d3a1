//! The acceptance scenarios of docs/scheduling.md (the reference job and its scenarios),
//! and actors leaving mid-run, driven through the core (the simulator over the scheduler)
//! and through the `tandem simulate` command line.

use crate::common::cli::tandem;
use tandem::core::job::Job;
use tandem::core::jobfile;
use tandem::core::recovery::{ErrorKind, RecoveryKind};
use tandem::core::sim::{self, Ending, Outcome, Scenario, What};

fn example(name: &str) -> Job {
    let path = format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("example job file");
    jobfile::read(&text).expect("example jobs are valid")
}

fn run(name: &str, scenario: Scenario) -> Outcome {
    sim::simulate(&example(name), &scenario).expect("the scenario names known actors")
}

fn level(level: u32) -> Scenario {
    Scenario {
        level,
        ..Scenario::default()
    }
}

/// (task, actor, start) of every dispatch, in order.
fn dispatches(outcome: &Outcome) -> Vec<(String, String, f64)> {
    outcome
        .trace
        .iter()
        .filter_map(|e| match &e.what {
            What::Dispatch { task, actor } => Some((task.clone(), actor.clone(), e.t)),
            _ => None,
        })
        .collect()
}

fn dispatched(outcome: &Outcome) -> Vec<String> {
    dispatches(outcome)
        .into_iter()
        .map(|(task, _, _)| task)
        .collect()
}

fn position(list: &[String], task: &str) -> usize {
    list.iter()
        .position(|t| t == task)
        .unwrap_or_else(|| panic!("{task} was never dispatched: {list:?}"))
}

#[test]
fn a_novice_gets_the_wires_one_by_one_and_never_the_merged_task() {
    let outcome = run("connector-box.toml", level(1));
    let tasks = dispatched(&outcome);
    assert_eq!(outcome.ending, Ending::Finished);
    assert!(!tasks.contains(&"T14".to_string()));
    let wires: Vec<usize> = ["T10", "T11", "T12", "T13"]
        .iter()
        .map(|t| position(&tasks, t))
        .collect();
    assert!(
        wires.windows(2).all(|w| w[0] < w[1]),
        "one by one, in order: {tasks:?}"
    );
}

#[test]
fn an_expert_gets_the_merged_wiring_task_and_never_sees_the_single_wires() {
    let outcome = run("connector-box.toml", level(2));
    let tasks = dispatched(&outcome);
    assert_eq!(outcome.ending, Ending::Finished);
    assert!(tasks.contains(&"T14".to_string()));
    for single in ["T10", "T11", "T12", "T13"] {
        assert!(
            !tasks.contains(&single.to_string()),
            "{single} shown to an expert: {tasks:?}"
        );
    }
}

#[test]
fn with_the_robot_absent_the_operator_places_the_connectors_and_the_job_finishes() {
    let outcome = run(
        "connector-box.toml",
        Scenario {
            without: vec!["panda".into()],
            ..level(1)
        },
    );
    let d = dispatches(&outcome);
    assert_eq!(outcome.ending, Ending::Finished);
    for task in ["T7", "T8", "T9"] {
        assert!(
            d.iter().any(|(t, a, _)| t == task && a == "operator"),
            "{task}: {d:?}"
        );
    }
    assert!(d.iter().all(|(_, actor, _)| actor != "panda"), "{d:?}");
}

#[test]
fn with_the_robot_present_it_places_the_connectors_while_the_operator_waits() {
    let outcome = run("connector-box.toml", level(1));
    let tasks = dispatched(&outcome);
    for task in ["T3", "T4", "T5", "T6"] {
        position(&tasks, task);
    }
    assert!(
        !tasks
            .iter()
            .any(|t| ["T7", "T8", "T9"].contains(&t.as_str()))
    );
    let discard_at_t3 = outcome
        .trace
        .iter()
        .any(|e| matches!(&e.what, What::Discard { tasks } if tasks == &["T7", "T8", "T9"]));
    assert!(
        discard_at_t3,
        "dispatching T3 discards the operator's connectors"
    );
}

#[test]
fn a_robot_failure_is_restored_then_retried_then_corrected_and_the_robot_goes_on() {
    let failures = vec![("T4".to_string(), None), ("T4".to_string(), None)];
    let outcome = run(
        "connector-box.toml",
        Scenario {
            failures,
            ..level(1)
        },
    );
    assert_eq!(outcome.ending, Ending::Finished);
    let recoveries: Vec<(RecoveryKind, Vec<String>)> = outcome
        .trace
        .iter()
        .filter_map(|e| match &e.what {
            What::Recovery {
                task,
                kind,
                inserted,
            } if task == "T4" => Some((*kind, inserted.clone())),
            _ => None,
        })
        .collect();
    assert_eq!(recoveries.len(), 2, "{recoveries:?}");
    assert_eq!(
        recoveries[0],
        (
            RecoveryKind::Restore,
            vec!["T4/restore-1/1".into(), "T4/restore-1/2".into()]
        )
    );
    assert_eq!(recoveries[1].0, RecoveryKind::Correct);
    assert_eq!(recoveries[1].1.len(), 3);

    let failed: Vec<ErrorKind> = outcome
        .trace
        .iter()
        .filter_map(|e| match &e.what {
            What::Failed { error, .. } => Some(*error),
            _ => None,
        })
        .collect();
    assert_eq!(failed, [ErrorKind::Restorable, ErrorKind::NonRestorable]);

    let d = dispatches(&outcome);
    let actor_of = |task: &str| {
        d.iter()
            .find(|(t, _, _)| t == task)
            .map(|(_, a, _)| a.clone())
    };
    assert_eq!(
        actor_of("T4/restore-1/1").as_deref(),
        Some("operator"),
        "operator confirms safety"
    );
    assert_eq!(
        actor_of("T4/restore-1/2").as_deref(),
        Some("panda"),
        "robot moves home"
    );
    let by_hand = outcome.run.task("T4/correct-1/3").expect("inserted");
    assert_eq!(by_hand.task.description, "Place connector 1 by hand");
    assert_eq!(actor_of("T4/correct-1/3").as_deref(), Some("operator"));
    let tasks = dispatched(&outcome);
    let retry = tasks.iter().rposition(|t| t == "T4").expect("T4 retried");
    assert!(
        position(&tasks, "T4/restore-1/2") < retry,
        "the restoring path runs before the retry"
    );
    assert!(position(&tasks, "T4/correct-1/3") < position(&tasks, "T5"));
    assert_eq!(
        actor_of("T5").as_deref(),
        Some("panda"),
        "the robot continues with T5"
    );
}

#[test]
fn two_products_keep_the_operator_and_the_robot_working_in_parallel() {
    let outcome = run("connector-box-x2.toml", level(2));
    assert_eq!(outcome.ending, Ending::Finished);
    let d = dispatches(&outcome);
    let start = |task: &str| {
        d.iter()
            .find(|(t, _, _)| t == task)
            .map(|(_, _, s)| *s)
            .expect("dispatched")
    };
    let job = example("connector-box-x2.toml");
    let end = |task: &str| start(task) + job.task(task).map_or(0.0, |t| t.duration);
    // Casing B while the robot works on A; wiring A while the robot works on B; B last.
    assert!(start("B2") >= start("A3") && start("B2") < end("A6"));
    assert!(start("A14") >= end("A6") && start("A14") < end("B6") && start("B4") < end("A14"));
    assert!(start("B14") >= end("B6") && start("B14") > start("A14"));
    // In parallel, the run is much shorter than the same tasks one after the other.
    let makespan = outcome.trace.last().map_or(0.0, |e| e.t);
    let sequential: f64 = d
        .iter()
        .map(|(t, _, _)| job.task(t).map_or(0.0, |t| t.duration))
        .sum();
    assert!(
        makespan < 0.8 * sequential,
        "makespan {makespan} vs {sequential} one after another"
    );
}

#[test]
fn a_robot_leaving_mid_task_brings_back_the_operators_alternative_and_the_run_finishes() {
    let leaves = vec![("panda".to_string(), 16.0)];
    let outcome = run("connector-box.toml", Scenario { leaves, ..level(1) });
    assert_eq!(outcome.ending, Ending::Finished);
    let reinstated = outcome
        .trace
        .iter()
        .find_map(|e| match &e.what {
            What::Reinstate { tasks } => Some((e.t, tasks.clone())),
            _ => None,
        })
        .expect("the discarded alternative comes back");
    assert_eq!(
        reinstated,
        (16.0, vec!["T7".into(), "T8".into(), "T9".into()])
    );
    let d = dispatches(&outcome);
    assert!(
        d.iter()
            .any(|(t, a, s)| t == "T7" && a == "operator" && *s == 16.0),
        "{d:?}"
    );
    assert!(
        !d.iter()
            .any(|(t, _, s)| t == "T5" || (t == "T4" && *s > 16.0))
    );
}

/// The robot on T4 (14 s to 20 s) leaves at 16 with the server's grace of 10 s.
fn robot_away_from(returns: Vec<(String, f64)>) -> Outcome {
    let scenario = Scenario {
        leaves: vec![("panda".into(), 16.0)],
        returns,
        grace: 10.0,
        ..level(1)
    };
    run("connector-box.toml", scenario)
}

fn failures(outcome: &Outcome) -> Vec<(String, f64)> {
    outcome
        .trace
        .iter()
        .filter_map(|e| match &e.what {
            What::Failed { task, .. } => Some((task.clone(), e.t)),
            _ => None,
        })
        .collect()
}

#[test]
fn a_robot_away_longer_than_its_grace_loses_its_task_when_the_grace_ends() {
    let outcome = robot_away_from(Vec::new());
    assert_eq!(outcome.ending, Ending::Finished);
    assert_eq!(failures(&outcome), [("T4".to_string(), 26.0)]);
    let d = dispatches(&outcome);
    // The operator waits out the grace, then takes over the connectors.
    assert!(
        d.iter()
            .any(|(t, a, s)| t == "T7" && a == "operator" && *s == 26.0),
        "{d:?}"
    );
    assert!(!d.iter().any(|(t, _, s)| t == "T7" && *s < 26.0), "{d:?}");
}

#[test]
fn a_robot_back_within_its_grace_reports_its_task_and_nothing_fails() {
    let outcome = robot_away_from(vec![("panda".into(), 18.0)]);
    assert_eq!(outcome.ending, Ending::Finished);
    assert!(failures(&outcome).is_empty(), "{:?}", outcome.trace);
    let done_t4 = outcome.trace.iter().find_map(|e| match &e.what {
        What::Done { task, .. } if task == "T4" => Some(e.t),
        _ => None,
    });
    assert_eq!(done_t4, Some(20.0), "T4 ends when it was due");
    assert!(!dispatches(&outcome).iter().any(|(t, _, _)| t == "T7"));
}

#[test]
fn a_result_the_robot_had_while_away_comes_when_it_is_back() {
    // T4 ends at 20 while the robot is away; it reports as it reconnects at 24.
    let outcome = robot_away_from(vec![("panda".into(), 24.0)]);
    assert!(failures(&outcome).is_empty(), "{:?}", outcome.trace);
    let done_t4 = outcome.trace.iter().find_map(|e| match &e.what {
        What::Done { task, .. } if task == "T4" => Some(e.t),
        _ => None,
    });
    assert_eq!(done_t4, Some(24.0));
}

/// A helper's long task runs beside the robot's way; the operator's way was discarded.
const BESIDE_A_LONG_TASK: &str = r#"
name = "beside a long task"
[[actors]]
id = "operator"
kind = "human"
[[actors]]
id = "helper"
kind = "human"
[[actors]]
id = "panda"
kind = "robot"
[[tasks]]
id = "A"
description = "Prepare"
actor = "operator"
duration = 2.0
[[tasks]]
id = "L"
description = "Long unrelated task"
actor = "helper"
duration = 30.0
[[tasks]]
id = "X"
description = "The robot's way"
actor = "panda"
precedence = "A"
duration = 10.0
robot = { skill = "x" }
[[tasks]]
id = "Y"
description = "The operator's way"
actor = "operator"
precedence = "A"
duration = 10.0
[[tasks]]
id = "F"
description = "Finish"
actor = "operator"
precedence = "(X | Y) & L"
final = true
duration = 1.0
"#;

#[test]
fn the_operators_way_comes_back_when_the_robot_leaves_even_while_other_work_runs() {
    let job = jobfile::read(BESIDE_A_LONG_TASK).expect("valid");
    let scenario = Scenario {
        leaves: vec![("panda".into(), 5.0)],
        ..level(1)
    };
    let outcome = sim::simulate(&job, &scenario).expect("simulated");
    assert_eq!(outcome.ending, Ending::Finished);
    let d = dispatches(&outcome);
    assert!(
        d.iter()
            .any(|(t, a, s)| t == "Y" && a == "operator" && *s == 5.0),
        "the operator takes over when the robot leaves, not when the helper is done: {d:?}"
    );
}

#[test]
fn a_robot_leaving_with_no_alternative_blocks_the_run_until_it_returns() {
    let leaves = vec![("panda".to_string(), 3.0)];
    let blocked = run(
        "gearbox-cover.toml",
        Scenario {
            leaves: leaves.clone(),
            ..level(1)
        },
    );
    match &blocked.ending {
        Ending::Blocked(reason) => assert!(
            reason.starts_with("“Screw the cover down” needs the robot panda"),
            "the task nothing else can do is named: {reason}"
        ),
        other => panic!("expected blocked, got {other:?}"),
    }
    let returns = vec![("panda".to_string(), 100.0)];
    let resumed = run(
        "gearbox-cover.toml",
        Scenario {
            leaves,
            returns,
            ..level(1)
        },
    );
    assert_eq!(resumed.ending, Ending::Finished);
    let first_after = dispatches(&resumed)
        .into_iter()
        .find(|(_, _, s)| *s >= 100.0)
        .expect("resumes");
    assert_eq!((first_after.0.as_str(), first_after.2), ("K3", 100.0));
}

#[test]
fn the_same_inputs_give_the_same_trace() {
    let scenario = Scenario {
        failures: vec![("T5".into(), None)],
        leaves: vec![("panda".into(), 30.0)],
        ..level(2)
    };
    let a = run("connector-box.toml", scenario.clone());
    let b = run("connector-box.toml", scenario);
    assert_eq!(a.trace, b.trace);
}

// ---- through the command line ----

fn json_lines(stdout: &str) -> Vec<serde_json::Value> {
    stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{l}: {e}")))
        .collect()
}

fn events<'a>(lines: &'a [serde_json::Value], event: &str) -> Vec<&'a serde_json::Value> {
    lines.iter().filter(|l| l["event"] == event).collect()
}

#[test]
fn the_command_line_prints_one_json_event_a_line_in_time_order() {
    let (code, stdout, _) = tandem(&["simulate", "examples/connector-box.toml"]);
    assert_eq!(code, 0);
    let lines = json_lines(&stdout);
    let times: Vec<f64> = lines.iter().map(|l| l["t"].as_f64().expect("t")).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(
        stdout.lines().next(),
        Some(r#"{"t":0.0,"event":"dispatch","task":"T1","actor":"operator"}"#)
    );
    assert_eq!(
        stdout.lines().last(),
        Some(r#"{"t":55.0,"event":"finished"}"#)
    );
    let done = events(&lines, "done");
    assert!(
        done.iter()
            .all(|d| d["task"].is_string() && d["actor"].is_string())
    );
}

#[test]
fn the_command_line_runs_the_four_reference_scenarios() {
    let (_, expert, _) = tandem(&["simulate", "examples/connector-box.toml", "--level", "2"]);
    let tasks: Vec<String> = events(&json_lines(&expert), "dispatch")
        .iter()
        .map(|d| d["task"].to_string())
        .collect();
    assert!(tasks.contains(&"\"T14\"".into()) && !tasks.contains(&"\"T10\"".into()));

    let (code, alone, _) = tandem(&[
        "simulate",
        "examples/connector-box.toml",
        "--without",
        "panda",
    ]);
    assert_eq!(code, 0);
    assert!(
        events(&json_lines(&alone), "dispatch")
            .iter()
            .all(|d| d["actor"] == "operator")
    );

    let (code, failing, _) = tandem(&[
        "simulate",
        "examples/connector-box.toml",
        "--fail",
        "T4",
        "--fail",
        "T4",
    ]);
    assert_eq!(code, 0);
    let lines = json_lines(&failing);
    let failed: Vec<&str> = events(&lines, "failed")
        .iter()
        .map(|f| f["error"].as_str().unwrap_or(""))
        .collect();
    assert_eq!(failed, ["restorable", "non-restorable"]);
    let kinds: Vec<&str> = events(&lines, "recovery")
        .iter()
        .map(|r| r["kind"].as_str().unwrap_or(""))
        .collect();
    assert_eq!(kinds, ["restore", "correct"]);
    assert_eq!(
        events(&lines, "recovery")[0]["inserted"],
        serde_json::json!(["T4/restore-1/1", "T4/restore-1/2"])
    );

    let (code, parallel, _) =
        tandem(&["simulate", "examples/connector-box-x2.toml", "--level", "2"]);
    assert_eq!(code, 0);
    let lines = json_lines(&parallel);
    let b2 = events(&lines, "dispatch")
        .into_iter()
        .find(|d| d["task"] == "B2")
        .expect("B2");
    assert_eq!(b2["t"], 10.0, "casing B while the robot starts on A");
}

#[test]
fn a_forced_kind_overrides_escalation_on_the_first_failure() {
    let (code, stdout, _) = tandem(&[
        "simulate",
        "examples/connector-box.toml",
        "--fail",
        "T4:non-restorable",
    ]);
    assert_eq!(code, 0);
    let lines = json_lines(&stdout);
    assert_eq!(events(&lines, "failed")[0]["error"], "non-restorable");
    assert_eq!(events(&lines, "recovery")[0]["kind"], "correct");
}

#[test]
fn a_blocked_run_exits_3_with_its_reason_and_leave_and_return_lines() {
    let (code, stdout, _) = tandem(&[
        "simulate",
        "examples/gearbox-cover.toml",
        "--leave",
        "panda@3",
    ]);
    assert_eq!(code, 3);
    let lines = json_lines(&stdout);
    assert_eq!(
        events(&lines, "leave")[0],
        &serde_json::json!({"t": 3.0, "event": "leave", "actor": "panda"})
    );
    assert_eq!(
        events(&lines, "blocked")[0]["reason"],
        "“Screw the cover down” needs the robot panda, which is not connected, and no other way of finishing the job does without it. Check that the robot is switched on and connected; the run goes on by itself as soon as it is back."
    );

    let (code, stdout, _) = tandem(&[
        "simulate",
        "examples/gearbox-cover.toml",
        "--leave",
        "panda@3",
        "--return",
        "panda@100",
    ]);
    assert_eq!(code, 0);
    assert_eq!(events(&json_lines(&stdout), "return")[0]["t"], 100.0);
}

#[test]
fn the_simulator_gives_a_robot_that_leaves_mid_task_the_servers_grace() {
    let failed_at = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "examples/connector-box.toml",
            "--leave",
            "panda@16",
        ];
        args.extend(extra);
        let (code, stdout, stderr) = tandem(&args);
        assert_eq!(code, 0, "{stderr}");
        let lines = json_lines(&stdout);
        let failed = events(&lines, "failed");
        assert_eq!(failed[0]["task"], "T4");
        assert_eq!(failed[0]["error"], "restorable");
        failed[0]["t"].as_f64().expect("a time")
    };
    assert_eq!(failed_at(&[]), 26.0, "10 s, as `tandem serve` waits");
    assert_eq!(failed_at(&["--robot-grace", "3"]), 19.0);
    assert_eq!(failed_at(&["--robot-grace", "0"]), 16.0);
    let (code, _, stderr) = tandem(&[
        "simulate",
        "examples/connector-box.toml",
        "--robot-grace=-1",
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("'-1' is not a number of seconds >= 0"),
        "{stderr}"
    );
}

#[test]
fn the_table_format_shows_a_column_per_actor_and_a_summary() {
    let (code, stdout, _) = tandem(&[
        "simulate",
        "examples/connector-box.toml",
        "--format",
        "table",
    ]);
    assert_eq!(code, 0);
    let header = stdout.lines().next().expect("header");
    assert!(header.contains("operator") && header.contains("panda"));
    assert!(stdout.contains("finished, makespan 55.0 s"), "{stdout}");
    // The operator waits 22 s for the robot's connectors: 22 + 10 (the robot waits for
    // the casing) over 55 s.
    assert!(stdout.contains("C-ACT 0.00  F-DEL 0.58"), "{stdout}");
    assert!(
        stdout.contains("panda: busy 22.0 s, idle 33.0 s, waiting for others 10.0 s, 4 tasks done"),
        "{stdout}"
    );
}

// ---- events straight into the scheduler ----

use tandem::core::scheduler::{Decision, Event, Run, RunError, Status};

fn done(run: &mut Run, task: &str) -> Vec<Decision> {
    run.handle(Event::Done { task: task.into() })
        .expect("the task is running")
}

#[test]
fn a_result_for_a_task_that_is_not_running_is_refused_and_changes_nothing() {
    let (mut run, _) = Run::start(&example("connector-box.toml"), 1, &[]).expect("starts");
    let before: Vec<_> = run.tasks().iter().map(|t| t.state).collect();
    assert_eq!(
        run.handle(Event::Done { task: "T5".into() }),
        Err(RunError::NotRunning("T5".into()))
    );
    assert_eq!(
        run.handle(Event::Done { task: "T99".into() }),
        Err(RunError::UnknownTask("T99".into()))
    );
    assert_eq!(
        run.handle(Event::ActorLeft {
            actor: "robby".into()
        }),
        Err(RunError::UnknownActor("robby".into()))
    );
    let after: Vec<_> = run.tasks().iter().map(|t| t.state).collect();
    assert_eq!(before, after);
    // The same Done twice counts once: the second is refused.
    done(&mut run, "T1");
    assert_eq!(
        run.handle(Event::Done { task: "T1".into() }),
        Err(RunError::NotRunning("T1".into()))
    );
}

#[test]
fn a_level_change_mid_run_gives_the_operator_the_merged_instruction() {
    let (mut run, _) =
        Run::start(&example("connector-box.toml"), 1, &["panda".into()]).expect("starts");
    for task in ["T1", "T2", "T7", "T8"] {
        done(&mut run, task);
    }
    run.handle(Event::LevelChanged { level: 2 })
        .expect("accepted");
    let decisions = done(&mut run, "T9");
    assert_eq!(
        decisions[0],
        Decision::Dispatch {
            task: "T14".into(),
            actor: "operator".into()
        }
    );
}

#[test]
fn an_abort_ends_the_run_with_its_reason() {
    let (mut run, _) = Run::start(&example("connector-box.toml"), 1, &[]).expect("starts");
    let reason = "safety violation at the fixture".to_string();
    let decisions = run
        .handle(Event::Abort {
            reason: reason.clone(),
        })
        .expect("accepted");
    assert_eq!(
        decisions,
        [Decision::Aborted {
            reason: reason.clone()
        }]
    );
    assert_eq!(run.status(), &Status::Aborted(reason));
    assert_eq!(
        run.handle(Event::Done { task: "T1".into() }),
        Err(RunError::Ended)
    );
}

#[test]
fn a_robot_away_is_not_counted_as_waiting_in_its_functional_delay() {
    let scenario = Scenario {
        leaves: vec![("panda".into(), 3.0)],
        returns: vec![("panda".into(), 60.0)],
        ..level(1)
    };
    let outcome = run("gearbox-cover.toml", scenario);
    assert_eq!(outcome.ending, Ending::Finished);
    let m = tandem::core::fluency::metrics(&outcome.executions);
    let panda = &m.per_actor["panda"];
    // Away from 3 to 60: had that counted, the delay would be over 57 s.
    assert!(panda.delay < 57.0, "{panda:?}");
    // The operator did wait for the robot's work while it was away.
    assert!(m.per_actor["operator"].delay >= 57.0, "{m:?}");
}

// ---- the cost-aware policy ----

use tandem::core::fluency;
use tandem::core::policy::Policy;
use tandem::core::timings::Timings;

fn makespan(outcome: &Outcome) -> f64 {
    fluency::metrics(&outcome.executions).makespan
}

#[test]
fn the_fastest_policy_is_never_slower_than_the_papers_on_the_example_jobs() {
    for name in [
        "connector-box.toml",
        "connector-box-x2.toml",
        "connector-box-x2-manual.toml",
        "gearbox-cover.toml",
    ] {
        for level in [1, 2] {
            for without in [vec![], vec!["panda".to_string()]] {
                let scenario = Scenario {
                    level,
                    without: without.clone(),
                    ..Scenario::default()
                };
                let paper = run(name, scenario.clone());
                let fastest = run(
                    name,
                    Scenario {
                        policy: Policy::Fastest,
                        ..scenario
                    },
                );
                assert_eq!(
                    paper.ending == Ending::Finished,
                    fastest.ending == Ending::Finished,
                    "{name}"
                );
                if paper.ending == Ending::Finished {
                    assert!(
                        makespan(&fastest) <= makespan(&paper) + 1e-9,
                        "{name} level {level} without {without:?}: {} > {}",
                        makespan(&fastest),
                        makespan(&paper)
                    );
                }
            }
        }
    }
    // Where the choice matters, it is quicker: the expert's gearbox (89 s against 90 s).
    let expert = Scenario {
        level: 2,
        ..Scenario::default()
    };
    let paper = makespan(&run("gearbox-cover.toml", expert.clone()));
    let fastest = makespan(&run(
        "gearbox-cover.toml",
        Scenario {
            policy: Policy::Fastest,
            ..expert
        },
    ));
    assert!(fastest < paper, "{fastest} against {paper}");
}

#[test]
fn on_the_parallel_job_the_fastest_policy_has_the_operator_wait_for_the_robot() {
    let expert = level(2);
    let paper = run("connector-box-x2-manual.toml", expert.clone());
    let fastest = run(
        "connector-box-x2-manual.toml",
        Scenario {
            policy: Policy::Fastest,
            ..expert
        },
    );
    // Once casing B is placed (18 s) the robot is still placing A's connectors. The paper's
    // rule never leaves the operator idle: B's connectors go by hand and the robot stops at 32 s.
    let by_paper = dispatched(&paper);
    assert!(by_paper.contains(&"B7".to_string()) && !by_paper.contains(&"B4".to_string()));
    // The planner has the operator wait until A's connectors are in, wire A meanwhile the
    // robot does B, and finishes 13 s sooner.
    let by_fastest = dispatched(&fastest);
    assert!(
        by_fastest.contains(&"B4".to_string()) && !by_fastest.contains(&"B7".to_string()),
        "{by_fastest:?}"
    );
    let operator_after_b2 =
        fastest
            .trace
            .iter()
            .filter(|e| e.t > 10.0)
            .find_map(|e| match &e.what {
                What::Dispatch { task, actor } if actor == "operator" => Some((e.t, task.clone())),
                _ => None,
            });
    assert_eq!(operator_after_b2, Some((32.0, "A14".to_string())));
    assert_eq!((makespan(&paper), makespan(&fastest)), (81.0, 68.0));
}

#[test]
fn with_a_slow_robot_in_the_logs_the_fastest_policy_gives_the_connectors_to_the_operator() {
    let job = example("connector-box.toml");
    // The cell's logged runs: the robot took 14 to 16 s per connector, not the nominal 6 s.
    let samples = ["T4", "T5", "T6"]
        .into_iter()
        .flat_map(|task| [14.0, 15.0, 16.0].map(|s| (task, "panda", s)));
    let logged = Scenario {
        timings: Timings::from_samples(&job, samples),
        ..level(1)
    };
    let paper = sim::simulate(&job, &logged).expect("runs");
    let fastest = sim::simulate(
        &job,
        &Scenario {
            policy: Policy::Fastest,
            ..logged.clone()
        },
    )
    .expect("runs");
    assert!(
        dispatched(&paper).contains(&"T4".to_string()),
        "definition order takes the robot"
    );
    let by_fastest = dispatched(&fastest);
    assert!(
        by_fastest.contains(&"T7".to_string()) && !by_fastest.contains(&"T4".to_string()),
        "{by_fastest:?}"
    );
    assert!(
        makespan(&fastest) < makespan(&paper),
        "{} against {}",
        makespan(&fastest),
        makespan(&paper)
    );
    // On nominal times the robot is quicker, and the same policy keeps it.
    let nominal = sim::simulate(
        &job,
        &Scenario {
            policy: Policy::Fastest,
            ..level(1)
        },
    )
    .expect("runs");
    assert!(dispatched(&nominal).contains(&"T4".to_string()));
}

#[test]
fn the_command_line_runs_the_fastest_policy_and_refuses_an_unknown_one() {
    let (code, stdout, _) = tandem(&[
        "simulate",
        "examples/gearbox-cover.toml",
        "--level",
        "2",
        "--policy",
        "fastest",
    ]);
    assert_eq!(code, 0);
    assert_eq!(
        stdout.lines().last(),
        Some(r#"{"t":89.0,"event":"finished"}"#)
    );
    let (code, _, stderr) = tandem(&[
        "simulate",
        "examples/connector-box.toml",
        "--policy",
        "slowest",
    ]);
    assert_eq!(code, 1);
    assert!(stderr.contains("slowest"), "{stderr}");
}

#[test]
fn the_step_total_counts_the_way_followed_and_holds_while_nothing_changes_it() {
    use tandem::core::scheduler::{Event, Run, TaskState};
    let job = example("connector-box.toml");
    let (mut run, _) = Run::start(&job, 1, &[]).expect("a start");
    let total = run.steps_left();
    // A novice with the robot: the casing, the robot's home and three connectors, the four
    // wires one by one, the start and the end; not the expert's all-wires task nor the
    // operator's connectors.
    assert_eq!(total, 11, "not all {} tasks of the job", job.tasks.len());
    let mut done = 0;
    while let Some(task) = run
        .tasks()
        .iter()
        .find(|t| t.state == TaskState::Running)
        .map(|t| t.task.id.clone())
    {
        run.handle(Event::Done { task }).expect("done");
        done += 1;
        if done < total {
            assert_eq!(done + run.steps_left(), total, "after {done} tasks");
        }
    }
    assert_eq!(done, total);

    // The robot leaving changes the way: the total says so.
    let (mut run, _) = Run::start(&job, 1, &[]).expect("a start");
    run.handle(Event::ActorLeft {
        actor: "panda".into(),
    })
    .expect("left");
    assert_ne!(run.steps_left(), total);
}
