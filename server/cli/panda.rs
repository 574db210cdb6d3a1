//! `tandem panda`: the simulated Panda as its own process, connecting to a server like a
//! real robot driver. Runs until interrupted.

use std::process::ExitCode;
use std::time::Duration;

use clap::Args;

use crate::panda::{self, PandaSettings};
use crate::protocol::RobotError;

#[derive(Args, Debug)]
pub(super) struct PandaArgs {
    /// The server's WebSocket address.
    #[arg(long, default_value = "ws://127.0.0.1:8080")]
    url: String,
    /// The cell to join.
    #[arg(long, default_value_t = 1)]
    cell: i64,
    /// The actor id to connect as.
    #[arg(long, default_value = "panda")]
    actor: String,
    /// The token set for this robot on /cells, if one is.
    #[arg(long, env = "TANDEM_ROBOT_TOKEN")]
    token: Option<String>,
    /// Factor on nominal durations (0.01 = a hundred times faster).
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// Fail the next attempt of a task (repeatable).
    #[arg(long, value_name = "TASK[:restorable|non-restorable]", value_parser = parse_failure)]
    fail: Vec<(String, RobotError)>,
    /// Probability in [0, 1] that any goal fails (restorable).
    #[arg(long, default_value_t = 0.0)]
    fail_rate: f64,
    /// Seed of the jitter and failure draws.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn parse_failure(text: &str) -> Result<(String, RobotError), String> {
    let (task, kind) = match text.split_once(':') {
        None => (text, RobotError::Restorable),
        Some((task, "restorable")) => (task, RobotError::Restorable),
        Some((task, "non-restorable")) => (task, RobotError::NonRestorable),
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

pub(super) fn run(args: &PandaArgs) -> ExitCode {
    super::init_logging();
    if !(args.speed.is_finite() && args.speed >= 0.0) {
        eprintln!("--speed must be a number >= 0");
        return ExitCode::from(1);
    }
    if !(0.0..=1.0).contains(&args.fail_rate) {
        eprintln!("--fail-rate must be between 0 and 1");
        return ExitCode::from(1);
    }
    let settings = PandaSettings {
        url: args.url.clone(),
        cell: args.cell,
        actor: args.actor.clone(),
        token: args.token.clone(),
        tokens: None,
        speed: args.speed,
        fail: args.fail.clone(),
        fail_rate: args.fail_rate,
        seed: args.seed,
        heartbeat: Duration::from_secs(5),
    };
    let runtime = match tokio::runtime::Runtime::new() {
        Ok(runtime) => runtime,
        Err(err) => {
            eprintln!("cannot start the runtime: {err}");
            return ExitCode::from(2);
        }
    };
    runtime.block_on(async {
        tokio::select! {
            _ = panda::run(settings) => {}
            _ = tokio::signal::ctrl_c() => {}
        }
    });
    ExitCode::SUCCESS
}
