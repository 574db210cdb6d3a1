//! The command line: parses arguments with clap and hands each subcommand to its module.
//! Exit codes: 0 success, 1 bad input (file or flags); subcommands document their others.

mod check;
mod plan;
mod simulate;

use std::path::Path;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::core::job::Job;
use crate::core::jobfile;

#[derive(Parser)]
#[command(
    name = "tandem",
    version,
    about = "Operator guidance for human-robot collaborative assembly cells"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a job file: print every problem, or a summary of a valid job.
    Check(check::CheckArgs),
    /// Simulate a run of a job on nominal durations.
    Simulate(simulate::SimulateArgs),
    /// Find the optimal allocation of agents over an AND/OR graph (planning.md).
    Plan(plan::PlanArgs),
}

/// Parses the process arguments and runs the chosen subcommand.
pub fn run() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => {
            // clap exits 2 on bad flags; Tandem promises 1 for any bad input.
            let code = if err.use_stderr() { 1 } else { 0 };
            let _ = err.print();
            return ExitCode::from(code);
        }
    };
    match cli.command {
        Command::Check(args) => check::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Plan(args) => plan::run(args),
    }
}

/// Reads and validates a job file, printing every problem to stderr when it is not valid.
fn load_job(path: &Path) -> Result<Job, ExitCode> {
    let text = std::fs::read_to_string(path).map_err(|err| {
        eprintln!("{}: cannot read the job file: {err}", path.display());
        ExitCode::from(1)
    })?;
    jobfile::read(&text).map_err(|problems| {
        for problem in &problems {
            eprintln!("{}:{problem}", path.display());
        }
        let s = if problems.len() == 1 { "" } else { "s" };
        eprintln!(
            "{}: {} problem{s}; the job is not valid",
            path.display(),
            problems.len()
        );
        ExitCode::from(1)
    })
}
