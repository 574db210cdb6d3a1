//! The planner benchmark shared by `tandem plan bench` and `cargo bench --bench planner`:
//! seeded instances solved by our search and by the paper's baseline in the same run, with
//! median times, nodes expanded and the ratio. It measures; it asserts nothing.

use std::fmt::Write;
use std::time::Duration;

use super::generate::{Family, generate};
use super::{Objective, Options, Outcome, solve};

/// One benchmark case: a family and size, solved for one objective.
#[derive(Debug, Clone, Copy)]
pub struct Case {
    pub family: Family,
    pub parts: usize,
    pub agents: usize,
    pub objective: Objective,
}

/// The cases of issue 6's targets, smallest first.
pub fn standard_cases() -> Vec<Case> {
    let case = |family, parts, agents, objective| Case {
        family,
        parts,
        agents,
        objective,
    };
    vec![
        case(Family::StronglyConnected, 8, 3, Objective::StepMax),
        case(Family::StronglyConnected, 10, 2, Objective::StepMax),
        case(Family::Binary, 32, 2, Objective::StepMax),
        case(Family::Chain, 20, 3, Objective::Makespan),
        case(Family::StronglyConnected, 12, 3, Objective::StepMax),
    ]
}

/// Medians over the seeds of one search on one case.
#[derive(Debug, Clone, Copy, Default)]
pub struct Measure {
    pub millis: f64,
    pub expanded: u64,
    /// Seeds whose search proved optimality within the timeout.
    pub optimal: usize,
}

/// Runs `seeds` seeded instances of `case` (seeds 1..=seeds) with our search, and with the
/// baseline unless `baseline_timeout` is `None`. Returns (ours, baseline).
pub fn measure(
    case: Case,
    seeds: u64,
    baseline_timeout: Option<Duration>,
) -> (Measure, Option<Measure>) {
    let mut ours = Vec::new();
    let mut paper = Vec::new();
    for seed in 1..=seeds {
        // Every standard case generates a valid instance; a bad custom case is skipped.
        let instance = generate(case.family, case.parts, case.agents, seed).ok();
        let Some(problem) = instance.and_then(|i| i.validate().ok()) else {
            continue;
        };
        ours.push(solve(&problem, case.objective, Options::default()));
        if let Some(timeout) = baseline_timeout {
            let options = Options {
                baseline: true,
                timeout: Some(timeout),
                ..Options::default()
            };
            paper.push(solve(&problem, case.objective, options));
        }
    }
    (median(&ours), (!paper.is_empty()).then(|| median(&paper)))
}

fn median(outcomes: &[Outcome]) -> Measure {
    let mut millis: Vec<f64> = outcomes
        .iter()
        .map(|o| o.elapsed.as_secs_f64() * 1e3)
        .collect();
    let mut expanded: Vec<u64> = outcomes.iter().map(|o| o.expanded).collect();
    millis.sort_by(f64::total_cmp);
    expanded.sort_unstable();
    Measure {
        millis: millis.get(millis.len() / 2).copied().unwrap_or(0.0),
        expanded: expanded.get(expanded.len() / 2).copied().unwrap_or(0),
        optimal: outcomes.iter().filter(|o| o.optimal).count(),
    }
}

/// Runs every case and formats the side-by-side table (markdown).
pub fn report(cases: &[Case], seeds: u64, baseline_timeout: Option<Duration>) -> String {
    let mut out = String::from(
        "| family | parts | agents | objective | ours median ms | ours expanded | ours optimal | paper median ms | paper expanded | paper optimal | speed-up |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for &case in cases {
        let (ours, paper) = measure(case, seeds, baseline_timeout);
        let _ = write!(
            out,
            "| {} | {} | {} | {} | {:.1} | {} | {}/{seeds} |",
            case.family,
            case.parts,
            case.agents,
            case.objective,
            ours.millis,
            ours.expanded,
            ours.optimal
        );
        let _ = match paper {
            Some(p) => {
                let bound = if p.optimal < seeds as usize { ">=" } else { "" };
                writeln!(
                    out,
                    " {:.1} | {} | {}/{seeds} | {bound}{:.1}x |",
                    p.millis,
                    p.expanded,
                    p.optimal,
                    p.millis / ours.millis.max(1e-3)
                )
            }
            None => writeln!(out, " - | - | - | - |"),
        };
    }
    out
}
