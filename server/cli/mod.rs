//! The command line: parses arguments with clap and hands each subcommand to its module.
//! Exit codes: 0 success, 1 bad input (file or flags); subcommands document their others.

mod check;
mod costs;
mod panda;
mod plan;
mod robots;
mod serve;
mod simulate;
mod stations;
mod users;

use std::future::Future;
use std::path::Path;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use crate::core::job::Job;
use crate::core::jobfile;
use crate::db::Db;
use crate::settings::{self, Flag, Settings, Sources};

#[derive(Parser)]
#[command(
    name = "tandem",
    version,
    about = "Operator guidance for human-robot collaborative assembly cells"
)]
struct Cli {
    /// Without a subcommand, `serve` runs with its defaults.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Check a job file: print every problem, or a summary of a valid job.
    Check(check::CheckArgs),
    /// Simulate a run of a job on nominal durations.
    Simulate(simulate::SimulateArgs),
    /// Find the optimal allocation of agents over an AND/OR graph (docs/planner.md).
    Plan(plan::PlanArgs),
    /// Serve the operator HMI and the robot WebSocket (the default).
    Serve(serve::ServeArgs),
    /// Run the simulated Franka Panda against a server.
    Panda(panda::PandaArgs),
    /// Accounts: add, list, disable, enable, set a password (docs/security.md).
    Users(users::UsersArgs),
    /// Stations: print a one-time link that enrols a browser as a cell's station.
    Stations(stations::StationsArgs),
    /// Robots: make a robot's token.
    Robots(robots::RobotsArgs),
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
        Some(Command::Check(args)) => check::run(&args),
        Some(Command::Simulate(args)) => simulate::run(&args),
        Some(Command::Plan(args)) => plan::run(args),
        Some(Command::Serve(args)) => serve::run(&args),
        Some(Command::Panda(args)) => panda::run(&args),
        Some(Command::Users(args)) => users::run(&args),
        Some(Command::Stations(args)) => stations::run(&args),
        Some(Command::Robots(args)) => robots::run(&args),
        None => serve::run(&serve::ServeArgs::default()),
    }
}

/// Logs to stderr, `RUST_LOG` to filter (default: info).
fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .try_init();
}

/// Writes a command's answer to standard output. A reader that has gone away (`| head`)
/// wanted no more, which is no error; any other failure to write is said on stderr.
fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(err) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        if err.kind() != std::io::ErrorKind::BrokenPipe {
            eprintln!("error: cannot write the answer: {err}");
        }
    }
}

/// Reads and validates a job file, printing every problem to stderr when it is not valid,
/// and every warning when it is.
fn load_job(path: &Path) -> Result<Job, ExitCode> {
    let text = std::fs::read_to_string(path).map_err(|err| {
        eprintln!("{}: cannot read the job file: {err}", path.display());
        ExitCode::from(1)
    })?;
    let job = jobfile::read(&text).map_err(|problems| {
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
    })?;
    for warning in jobfile::warnings(&text) {
        eprintln!("{}:{warning}", path.display());
    }
    Ok(job)
}

/// The database a command works on: the server's, as its settings name it (the settings
/// file, `DATABASE_URL`, `--database`); the server may be running, SQLite lets both in.
#[derive(Args, Debug, Clone)]
struct Database {
    /// The settings file (default: ./tandem.toml when there is one). Also TANDEM_CONFIG.
    #[arg(long, value_name = "FILE")]
    config: Option<std::path::PathBuf>,
    /// The SQLite database (created and migrated if missing; setting `database`).
    #[arg(long, value_name = "URL")]
    database: Option<String>,
}

/// Reads the settings and opens the database, then runs `work` on them: its answer on
/// stdout (exit 0), or its problem on stderr (exit 1); exit 2 when the database cannot be
/// opened, 1 for bad settings.
fn with_db<F, Fut>(database: &Database, work: F) -> ExitCode
where
    F: FnOnce(Db, Settings) -> Fut,
    Fut: Future<Output = Result<String, String>>,
{
    let flags = database
        .database
        .iter()
        .map(|value| Flag {
            written: "--database".to_string(),
            key: "database".to_string(),
            value: value.clone(),
        })
        .collect();
    let env = |name: &str| std::env::var(name).ok();
    let sources = Sources {
        config: database.config.clone(),
        env: &env,
        flags,
    };
    let settings = match settings::load(&sources) {
        Ok(settings) => settings,
        Err(err) => {
            eprintln!("tandem: {err}");
            return ExitCode::from(1);
        }
    };
    let runtime = match tokio::runtime::Runtime::new() {
        Ok(runtime) => runtime,
        Err(err) => {
            eprintln!("cannot start the runtime: {err}");
            return ExitCode::from(2);
        }
    };
    runtime.block_on(async {
        let db = match Db::open(&settings.database).await {
            Ok(db) => db,
            Err(err) => {
                eprintln!("tandem: {err}");
                return ExitCode::from(2);
            }
        };
        match work(db, settings).await {
            Ok(answer) => {
                emit(&answer);
                ExitCode::SUCCESS
            }
            Err(problem) => {
                eprintln!("{problem}");
                ExitCode::from(1)
            }
        }
    })
}
