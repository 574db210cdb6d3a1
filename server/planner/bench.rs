//! The planner benchmark shared by `tandem plan bench` and `cargo bench --bench planner`:
//! seeded instances solved by our search and by the paper's baseline in the same run, with
//! median times, nodes expanded and the ratio; how close the plan is at short timeouts
//! (anytime); and reading a large instance file through an [`Instance`] against the
//! borrowed view, side by side. It measures; it asserts nothing.

use std::fmt::Write;
use std::time::{Duration, Instant};

use super::generate::{Family, generate};
use super::{Instance, Objective, Options, Outcome, solve};

/// Our search's timeout in the benchmark: `tandem plan`'s default.
pub const OURS_TIMEOUT: Duration = Duration::from_secs(60);

/// The timeouts the anytime table tries.
pub const ANYTIME_TIMEOUTS: [Duration; 3] = [
    Duration::from_millis(10),
    Duration::from_millis(100),
    Duration::from_secs(1),
];

/// One benchmark case: a family and size, solved for one objective.
#[derive(Debug, Clone, Copy)]
pub struct Case {
    pub family: Family,
    pub parts: usize,
    pub agents: usize,
    pub objective: Objective,
}

/// The cases of issues 6 and 14's targets, smallest first.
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
        case(Family::Binary, 32, 2, Objective::Makespan),
        case(Family::Binary, 64, 3, Objective::Makespan),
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
        let options = Options {
            timeout: Some(OURS_TIMEOUT),
            ..Options::default()
        };
        ours.push(solve(&problem, case.objective, options));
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

/// For each case and seed: the plan a timeout leaves, as a gap to the best lower bound
/// known for that seed (the best bound any run proved, the optimum where one was), in
/// percent: the median and the largest over the seeds, per timeout. A gap of 0 is the
/// optimum.
pub fn anytime_report(cases: &[Case], seeds: u64, timeouts: &[Duration]) -> String {
    let mut out = String::from("| family | parts | agents | objective | timeout s |");
    out.push_str(" median gap % | largest gap % | proved |\n|---|---|---|---|---|---|---|---|\n");
    for &case in cases {
        let problems: Vec<_> = (1..=seeds)
            .filter_map(|seed| generate(case.family, case.parts, case.agents, seed).ok())
            .filter_map(|instance| instance.validate().ok())
            .collect();
        let run = |problem, timeout| {
            let options = Options {
                timeout: Some(timeout),
                ..Options::default()
            };
            solve(problem, case.objective, options)
        };
        let full: Vec<Outcome> = problems.iter().map(|p| run(p, OURS_TIMEOUT)).collect();
        for &timeout in timeouts {
            let short: Vec<Outcome> = problems.iter().map(|p| run(p, timeout)).collect();
            let mut gaps: Vec<f64> = (full.iter().zip(&short))
                .map(|(f, s)| {
                    let floor = f.bound.max(s.bound);
                    let cost = s.cost.unwrap_or(f64::INFINITY);
                    100.0 * (cost - floor).max(0.0) / cost.max(1e-9)
                })
                .collect();
            gaps.sort_by(f64::total_cmp);
            let proved = short.iter().filter(|o| o.optimal).count();
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} | {:.1} | {:.1} | {proved}/{} |",
                case.family,
                case.parts,
                case.agents,
                case.objective,
                timeout.as_secs_f64(),
                gaps.get(gaps.len() / 2).copied().unwrap_or(0.0),
                gaps.last().copied().unwrap_or(0.0),
                short.len()
            );
        }
    }
    out
}

/// A whole `tandem plan` of strongly connected `parts` / `agents` for `step-max`, but the
/// file read from memory, `runs` times each way, alternating: the text through an
/// [`Instance`] and its validation (the way before the view), and through the borrowed
/// view. Medians in milliseconds, reading alone and in all, and the ratio.
pub fn reading_report(parts: usize, agents: usize, runs: usize) -> String {
    let Ok(instance) = generate(Family::StronglyConnected, parts, agents, 1) else {
        return String::new();
    };
    let text = instance.to_json();
    let objective = Objective::StepMax;
    let (mut owned, mut borrowed) = (Vec::new(), Vec::new());
    for _ in 0..runs {
        for (times, via_instance) in [(&mut owned, true), (&mut borrowed, false)] {
            let began = Instant::now();
            let problem = match via_instance {
                true => Instance::from_json(&text).and_then(|i| i.validate()),
                false => Instance::problem_from_json(&text),
            };
            let read = began.elapsed();
            let Ok(problem) = problem else {
                return String::new();
            };
            let outcome = solve(&problem, objective, Options::default());
            times.push((
                read.as_secs_f64() * 1e3,
                began.elapsed().as_secs_f64() * 1e3,
            ));
            drop((problem, outcome));
        }
    }
    let median = |times: &mut Vec<(f64, f64)>, whole: bool| {
        let mut v: Vec<f64> = times
            .iter()
            .map(|t| if whole { t.1 } else { t.0 })
            .collect();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(0.0)
    };
    let (old_read, old_all) = (median(&mut owned, false), median(&mut owned, true));
    let (new_read, new_all) = (median(&mut borrowed, false), median(&mut borrowed, true));
    format!(
        "| instance | actions | through an Instance: read ms | all ms | borrowed view: read ms | all ms | ratio, all |\n|---|---|---|---|---|---|---|\n| strongly-connected {parts}/{agents} step-max | {} | {old_read:.1} | {old_all:.1} | {new_read:.1} | {new_all:.1} | {:.2}x |\n",
        instance.actions.len(),
        old_all / new_all.max(1e-9)
    )
}
