//! `tandem simulate FILE`: a run of a job through the core scheduler on nominal durations,
//! printed as JSON lines (one event a line, in time order) or as a table for a person.
//! Exit codes: 0 finished, 3 blocked with nothing left to wait for, 1 bad file or flags.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use crate::cell::CellSettings;
use crate::core::fluency;
use crate::core::job::Job;
use crate::core::policy::Policy;
use crate::core::recovery::ErrorKind;
use crate::core::sim::{self, Ending, Outcome, Scenario, TraceEvent, What};
use crate::core::timings::Timings;

#[derive(Args)]
pub(super) struct SimulateArgs {
    /// The job file (TOML).
    file: PathBuf,
    /// The operator's expertise level.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    level: u32,
    /// An actor absent from the start (repeatable).
    #[arg(long, value_name = "ACTOR")]
    without: Vec<String>,
    /// Fail the next attempt of a task (repeat to fail later attempts too); without a
    /// kind, escalation decides.
    #[arg(long, value_name = "TASK[:restorable|non-restorable]", value_parser = parse_failure)]
    fail: Vec<(String, Option<ErrorKind>)>,
    /// An actor leaves at a time in seconds (repeatable).
    #[arg(long, value_name = "ACTOR@SECONDS", value_parser = parse_at)]
    leave: Vec<(String, f64)>,
    /// An actor comes back at a time in seconds (repeatable).
    #[arg(long = "return", value_name = "ACTOR@SECONDS", value_parser = parse_at)]
    returns: Vec<(String, f64)>,
    /// Seconds an actor that left mid-task may take to come back before the task fails
    /// (restorable), as the server gives a robot (`cell.robot_grace_s`, whose default this
    /// is); 0 fails it at once.
    // A constant, not `Settings::default()`: clap works every default out when it reads any
    // command line, and the settings' default reads the system's time zone database, 5 ms
    // at every start of every command.
    #[arg(long, value_name = "SECONDS", value_parser = parse_grace,
          default_value_t = CellSettings::ROBOT_GRACE.as_secs_f64())]
    robot_grace: f64,
    #[arg(long, value_enum, default_value_t = Format::Json)]
    format: Format,
    /// Which ready task goes first: definition order (paper), or the quickest plan to the
    /// end from the team-level planner (fastest).
    #[arg(long, value_enum, default_value_t = PolicyArg::Paper)]
    policy: PolicyArg,
}

#[derive(Clone, Copy, ValueEnum)]
enum PolicyArg {
    Paper,
    Fastest,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Json,
    Table,
}

fn parse_failure(text: &str) -> Result<(String, Option<ErrorKind>), String> {
    let (task, kind) = match text.split_once(':') {
        None => (text, None),
        Some((task, "restorable")) => (task, Some(ErrorKind::Restorable)),
        Some((task, "non-restorable")) => (task, Some(ErrorKind::NonRestorable)),
        Some((_, other)) => {
            return Err(format!(
                "unknown failure kind '{other}': use restorable or non-restorable"
            ));
        }
    };
    if task.is_empty() {
        return Err("name the task to fail, as TASK or TASK:restorable".to_string());
    }
    Ok((task.to_string(), kind))
}

fn parse_grace(text: &str) -> Result<f64, String> {
    text.parse::<f64>()
        .ok()
        .filter(|s| s.is_finite() && *s >= 0.0)
        .ok_or_else(|| format!("'{text}' is not a number of seconds >= 0"))
}

fn parse_at(text: &str) -> Result<(String, f64), String> {
    let (actor, at) = text
        .split_once('@')
        .ok_or("write it as ACTOR@SECONDS, for example panda@30")?;
    let seconds: f64 = at
        .parse()
        .map_err(|_| format!("'{at}' is not a number of seconds"))?;
    if actor.is_empty() || !seconds.is_finite() || seconds < 0.0 {
        return Err(
            "write it as ACTOR@SECONDS with SECONDS >= 0, for example panda@30".to_string(),
        );
    }
    Ok((actor.to_string(), seconds))
}

pub(super) fn run(args: &SimulateArgs) -> ExitCode {
    let job = match super::load_job(&args.file) {
        Ok(job) => job,
        Err(code) => return code,
    };
    if let Err(message) = check_names(&job, args) {
        eprintln!("error: {message}");
        return ExitCode::from(1);
    }
    let scenario = Scenario {
        level: args.level,
        without: args.without.clone(),
        failures: args.fail.clone(),
        leaves: args.leave.clone(),
        returns: args.returns.clone(),
        grace: args.robot_grace,
        policy: match args.policy {
            PolicyArg::Paper => Policy::Paper,
            PolicyArg::Fastest => Policy::Fastest,
        },
        timings: Timings::nominal(),
    };
    let outcome = match sim::simulate(&job, &scenario) {
        Ok(outcome) => outcome,
        Err(err) => {
            eprintln!("error: {err}");
            return ExitCode::from(1);
        }
    };
    match args.format {
        Format::Json => print_json(&outcome.trace),
        Format::Table => super::emit(&table(&job, &outcome)),
    }
    match outcome.ending {
        Ending::Finished => ExitCode::SUCCESS,
        Ending::Blocked(_) | Ending::Held { .. } => ExitCode::from(3),
    }
}

/// Flags that name an actor or a task must name one of the job's.
fn check_names(job: &Job, args: &SimulateArgs) -> Result<(), String> {
    let actors: Vec<&str> = job.actors.iter().map(|a| a.id.as_str()).collect();
    let named = args.without.iter().map(|a| ("--without", a));
    let named = named.chain(args.leave.iter().map(|(a, _)| ("--leave", a)));
    let named = named.chain(args.returns.iter().map(|(a, _)| ("--return", a)));
    for (flag, actor) in named {
        if !actors.contains(&actor.as_str()) {
            return Err(format!(
                "{flag}: unknown actor '{actor}' (the job's actors: {})",
                actors.join(", ")
            ));
        }
    }
    for (task, _) in &args.fail {
        // Inserted recovery tasks are named after the task they recover (T4/restore-1/1).
        let base = task.split('/').next().unwrap_or(task);
        if job.task(base).is_none() {
            return Err(format!("--fail: unknown task '{task}'"));
        }
    }
    Ok(())
}

fn print_json(trace: &[TraceEvent]) {
    let mut lines = String::new();
    for event in trace {
        let mut event = event.clone();
        event.t = (event.t * 1e6).round() / 1e6;
        if let Ok(line) = serde_json::to_string(&event) {
            lines.push_str(&line);
            lines.push('\n');
        }
    }
    super::emit(&lines);
}

/// A timeline with one column per actor, then the run's figures: makespan, busy, idle and
/// waiting time per actor, and the fluency metrics.
fn table(job: &Job, outcome: &Outcome) -> String {
    let actors: Vec<&str> = job.actors.iter().map(|a| a.id.as_str()).collect();
    let width = 34;
    let mut out = format!("{:>8}  ", "time");
    for actor in &actors {
        out += &format!("{actor:<width$}");
    }
    out += "\n";
    for event in &outcome.trace {
        let (actor, cell) = match &event.what {
            What::Dispatch { task, actor } => {
                let text = outcome
                    .run
                    .task(task)
                    .map_or("", |t| t.task.description.as_str());
                (Some(actor), format!("> {task} {text}"))
            }
            What::Done { task, actor } => (Some(actor), format!("v {task} done")),
            What::Failed { task, actor, error } => (
                Some(actor),
                format!("x {task} failed ({})", error_text(*error)),
            ),
            What::Leave { actor } => (Some(actor), "leaves".to_string()),
            What::Return { actor } => (Some(actor), "returns".to_string()),
            What::Discard { tasks } => (None, format!("discarded {}", tasks.join(" "))),
            What::Reinstate { tasks } => (None, format!("brought back {}", tasks.join(" "))),
            What::Recovery {
                task,
                kind,
                inserted,
            } => (
                None,
                format!("{} path for {task}: {}", kind.as_str(), inserted.join(" ")),
            ),
            What::Blocked { reason } => (None, format!("BLOCKED: {reason}")),
            What::Held { task, reason } => (
                None,
                format!("WAITING FOR A SUPERVISOR on {task}: {reason}"),
            ),
            What::Finished => (None, "FINISHED".to_string()),
            What::Aborted { reason } => (None, format!("ABORTED: {reason}")),
        };
        out += &format!("{:>8.1}  ", event.t);
        match actor {
            Some(actor) => {
                for a in &actors {
                    let text = if a == actor {
                        truncate(&cell, width - 2)
                    } else {
                        String::new()
                    };
                    out += &format!("{text:<width$}");
                }
            }
            None => out += &format!("-- {cell}"),
        }
        out = out.trim_end().to_string() + "\n";
    }
    let m = fluency::metrics(&outcome.executions);
    out += "\nSummary\n";
    match &outcome.ending {
        Ending::Finished => out += &format!("  finished, makespan {:.1} s\n", m.makespan),
        Ending::Blocked(reason) => out += &format!("  blocked at {:.1} s: {reason}\n", m.makespan),
        Ending::Held { reason, .. } => {
            out += &format!(
                "  waiting for a supervisor at {:.1} s: {reason}\n",
                m.makespan
            );
        }
    }
    for actor in &actors {
        let done = outcome
            .executions
            .iter()
            .filter(|e| e.actor == *actor && !e.failed)
            .count();
        let (busy, idle, delay) = m
            .per_actor
            .get(*actor)
            .map_or((0.0, m.makespan, 0.0), |a| (a.busy, a.idle, a.delay));
        out += &format!(
            "  {actor}: busy {busy:.1} s, idle {idle:.1} s, waiting for others {delay:.1} s, {done} tasks done\n"
        );
    }
    out += &format!(
        "  H-IDLE {:.2}  R-IDLE {:.2}  C-ACT {:.2}  F-DEL {:.2}  ({} failures)\n",
        m.h_idle, m.r_idle, m.c_act, m.f_del, m.failures
    );
    out
}

fn error_text(error: ErrorKind) -> &'static str {
    match error {
        ErrorKind::Restorable => "restorable",
        ErrorKind::NonRestorable => "non-restorable",
    }
}

fn truncate(text: &str, max: usize) -> String {
    if text.chars().count() <= max {
        text.to_string()
    } else {
        text.chars().take(max - 1).collect::<String>() + "~"
    }
}
