//! The command line: parses arguments with clap and hands each subcommand to its module.
//! Exit codes: 0 success, 1 bad input (file or flags); subcommands document their others.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod plan;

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
        Command::Plan(args) => plan::run(args),
    }
}
