//! `tandem plan`: solve an instance file, generate a benchmark instance, import a FlexHRC
//! graph, or run the planner benchmark. Exit codes: 0 done, 1 bad file or flags, 4 timeout
//! (the best plan found so far is still printed, with `"optimal": false` and its gap to
//! the best bound).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::{Args, Subcommand};
use serde::Serialize;

use crate::planner::generate::{Family, generate};
use crate::planner::plan::EntryJson;
use crate::planner::{self, Instance, Objective, Options, bench, flexhrc};

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub(super) struct PlanArgs {
    #[command(subcommand)]
    command: Option<PlanCommand>,
    /// The instance file (JSON, docs/planner.md).
    #[arg(required = true)]
    file: Option<PathBuf>,
    /// The cost to minimise.
    #[arg(long, required = true)]
    objective: Option<Objective>,
    /// Run the paper's textbook A* instead of ours.
    #[arg(long)]
    baseline: bool,
    /// Give up after this many seconds with the best plan so far (exit 4).
    #[arg(long, default_value = "60", value_parser = parse_seconds)]
    timeout: Duration,
}

#[derive(Subcommand)]
enum PlanCommand {
    /// Write a benchmark instance (docs/planner.md, the benchmark families) to stdout.
    Generate {
        #[arg(long)]
        family: Family,
        #[arg(long)]
        parts: usize,
        #[arg(long, default_value_t = 2)]
        agents: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Convert a FlexHRC AND/OR graph file into an instance for `total` on stdout.
    ImportFlexhrc { file: PathBuf },
    /// Run our planner and the paper's baseline side by side on seeded instances.
    Bench(BenchArgs),
    /// Print the capability-aware cost table of a capability file (docs/capabilities.md).
    Costs {
        file: PathBuf,
        #[arg(long, value_enum, default_value = "table")]
        format: super::costs::Format,
        /// Write this instance's AND/OR graph with the table's costs (matched by action and
        /// agent id) instead.
        #[arg(long, conflicts_with = "format")]
        into: Option<PathBuf>,
    },
}

#[derive(Args)]
struct BenchArgs {
    /// Seeds per case (instances 1..=N); medians are reported.
    #[arg(long, default_value_t = 5)]
    seeds: u64,
    /// Stop each baseline run after this many seconds (0 skips the baseline).
    #[arg(long, default_value = "60", value_parser = parse_seconds)]
    baseline_timeout: Duration,
    /// Only the cases of this family.
    #[arg(long)]
    family: Option<Family>,
    /// Instead, how close our plan is when a timeout of 0.01, 0.1 or 1 s ends the search.
    #[arg(long)]
    anytime: bool,
    /// Instead, reading strongly connected 10/2 through an instance and through the
    /// borrowed view, side by side.
    #[arg(long, conflicts_with = "anytime")]
    reading: bool,
}

fn parse_seconds(text: &str) -> Result<Duration, String> {
    let secs: f64 = text
        .parse()
        .map_err(|_| format!("{text:?} is not a number of seconds"))?;
    Duration::try_from_secs_f64(secs)
        .map_err(|_| format!("{text:?} is not a usable number of seconds"))
}

#[derive(Serialize)]
struct Answer<'a> {
    objective: &'a str,
    cost: Option<f64>,
    optimal: bool,
    /// No plan costs less: the cost itself when optimal.
    bound: f64,
    /// (cost - bound) / cost: how far above the optimum the plan may be.
    gap: Option<f64>,
    expanded: u64,
    millis: f64,
    plan: Vec<EntryJson<'a>>,
}

pub(super) fn run(args: PlanArgs) -> ExitCode {
    let result = match args.command {
        Some(PlanCommand::Generate {
            family,
            parts,
            agents,
            seed,
        }) => generate(family, parts, agents, seed)
            .map(|instance| super::emit(&format!("{}\n", instance.to_json())))
            .map_err(|e| e.to_string()),
        Some(PlanCommand::ImportFlexhrc { file }) => import_flexhrc(&file)
            .map(|instance| super::emit(&format!("{}\n", instance.to_json())))
            .map_err(|e| e.to_string()),
        Some(PlanCommand::Bench(bench_args)) => {
            let cases: Vec<_> = bench::standard_cases()
                .into_iter()
                .filter(|c| bench_args.family.is_none_or(|f| f == c.family))
                .collect();
            let timeout = Some(bench_args.baseline_timeout).filter(|t| !t.is_zero());
            let table = if bench_args.reading {
                bench::reading_report(10, 2, 21)
            } else if bench_args.anytime {
                bench::anytime_report(&cases, bench_args.seeds, &bench::ANYTIME_TIMEOUTS)
            } else {
                bench::report(&cases, bench_args.seeds, timeout)
            };
            super::emit(&table);
            Ok(())
        }
        Some(PlanCommand::Costs { file, format, into }) => {
            return super::costs::run(&file, format, into.as_deref());
        }
        None => match (args.file, args.objective) {
            (Some(file), Some(objective)) => {
                return solve(
                    &file,
                    objective,
                    Options {
                        baseline: args.baseline,
                        timeout: Some(args.timeout),
                        ..Options::default()
                    },
                );
            }
            _ => Err("tandem plan needs FILE and --objective".to_string()),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(1)
        }
    }
}

fn solve(file: &Path, objective: Objective, options: Options) -> ExitCode {
    let text = match std::fs::read_to_string(file) {
        Ok(text) => text,
        Err(e) => {
            eprintln!("error: cannot read {}: {e}", file.display());
            return ExitCode::from(1);
        }
    };
    let problem = match Instance::problem_from_json(&text) {
        Ok(problem) => problem,
        Err(e) => {
            eprintln!("error: {}: {e}", file.display());
            return ExitCode::from(1);
        }
    };
    let outcome = planner::solve(&problem, objective, options);
    let answer = Answer {
        objective: objective.name(),
        cost: outcome.cost,
        optimal: outcome.optimal,
        bound: outcome.bound,
        gap: outcome.gap().map(|g| (g * 1e4).round() / 1e4),
        expanded: outcome.expanded,
        millis: (outcome.elapsed.as_secs_f64() * 1e6).round() / 1e3,
        plan: outcome.plan.to_json(&problem),
    };
    match serde_json::to_string(&answer) {
        Ok(json) => super::emit(&format!("{json}\n")),
        Err(e) => eprintln!("error: cannot write the answer: {e}"),
    }
    drop(answer);
    let optimal = outcome.optimal;
    // The process ends here: freeing a large instance's text and tables piece by piece
    // would take longer than the search (a third of the whole run on 28,501 actions).
    std::mem::forget((text, problem, outcome));
    if optimal {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(4)
    }
}

/// Reads the FlexHRC file and any subgraph files beside it, then converts them.
fn import_flexhrc(file: &Path) -> Result<Instance, String> {
    let folder = file.parent().unwrap_or(Path::new(".")).to_path_buf();
    let read = |name: &str| {
        std::fs::read_to_string(folder.join(name)).map_err(|e| format!("cannot read {name}: {e}"))
    };
    let name = file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    flexhrc::import(&name, &read).map_err(|e| e.to_string())
}
