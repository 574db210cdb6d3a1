//! The team-level planner (docs/planner.md): given an AND/OR graph of an assembly, a team of
//! agents and their costs, it finds the allocation and order that is optimal for an
//! objective, and proves it. Pure and synchronous: no I/O and no clock except the optional
//! search deadline.
//!
//! A tour: [`instance`] reads and validates the JSON instance into a [`Problem`];
//! [`generate`] makes the benchmark families; [`flexhrc`] imports FlexHRC graphs;
//! [`plan`] says what a valid plan is and what it costs; [`bounds`] holds the admissible
//! bounds; [`steps`] searches step by step backwards from the root (`step-max`, `total`);
//! [`assignment`] gives a step's actions to agents; [`makespan`] searches forwards
//! through time (`makespan`); [`astar`] is the engine both
//! run on; [`baseline`] is the paper's textbook A*, kept for the benchmark [`bench`].

pub(crate) mod assignment;
pub mod astar;
pub(crate) mod baseline;
pub mod bench;
pub mod bounds;
pub mod first;
pub mod flexhrc;
pub mod generate;
pub mod improve;
pub mod instance;
pub mod listing;
pub mod loads;
pub mod makespan;
pub(crate) mod packing;
pub(crate) mod plan;
pub(crate) mod problem;
pub(crate) mod resolve;
pub mod steps;
pub(crate) mod view;

use std::fmt;
use std::str::FromStr;
use std::time::{Duration, Instant};

pub use instance::Instance;
pub use plan::Plan;
pub use problem::Problem;

/// The cost function a plan is optimal for (docs/planner.md, the model: the objectives).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objective {
    /// Steps of simultaneous actions by distinct agents; a step costs its longest action.
    StepMax,
    /// Asynchronous agents: the time the last action ends.
    Makespan,
    /// The agent-seconds of all actions (hand-overs count for both agents).
    Total,
}

impl Objective {
    pub const ALL: [Objective; 3] = [Objective::StepMax, Objective::Makespan, Objective::Total];

    pub fn name(self) -> &'static str {
        match self {
            Objective::StepMax => "step-max",
            Objective::Makespan => "makespan",
            Objective::Total => "total",
        }
    }
}

impl fmt::Display for Objective {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Objective {
    type Err = String;
    fn from_str(s: &str) -> Result<Objective, String> {
        Objective::ALL
            .into_iter()
            .find(|o| o.name() == s)
            .ok_or_else(|| format!("unknown objective {s:?} (step-max, makespan, total)"))
    }
}

/// Which search to run and for how long.
#[derive(Debug, Clone, Copy, Default)]
pub struct Options {
    /// Run the paper's textbook A* instead of ours.
    pub baseline: bool,
    /// Stop after this long with the best plan found so far.
    pub timeout: Option<Duration>,
    /// Stop after expanding this many states with the best plan found so far: the same
    /// answer however busy the machine is (the cell's policy needs that to replay a run).
    pub expansions: Option<u64>,
}

/// A search's answer.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub objective: Objective,
    /// The plan's cost; `None` only when a timeout struck before any plan was found.
    pub cost: Option<f64>,
    /// True when the search proved the plan optimal.
    pub optimal: bool,
    /// A lower bound on every plan's cost: the cost itself when optimal, else the best
    /// bound the search had proved when it stopped.
    pub bound: f64,
    pub expanded: u64,
    pub elapsed: Duration,
    pub plan: Plan,
}

impl Outcome {
    /// How far the plan may be above the optimum, as a share of its cost: 0 when optimal.
    pub fn gap(&self) -> Option<f64> {
        let cost = self.cost?;
        Some(if cost > 0.0 {
            ((cost - self.bound) / cost).max(0.0)
        } else {
            0.0
        })
    }
}

/// Finds an optimal plan for `objective`, or the best found within the limits. Our
/// search starts from a constructive plan (a greedy descent, and for `makespan` list
/// schedules improved while the search runs) and looks only for better ones; the
/// baseline starts bare.
pub fn solve(problem: &Problem, objective: Objective, options: Options) -> Outcome {
    let began = Instant::now();
    let deadline = options.timeout.map(|t| began + t);
    let limit = astar::Limit {
        deadline,
        expansions: options.expansions,
    };
    let table = bounds::Bounds::new(problem);
    let guide = if options.baseline {
        bounds::Guide::Paper
    } else {
        bounds::Guide::Ours
    };
    let ours = guide == bounds::Guide::Ours;
    let found = match objective {
        Objective::StepMax | Objective::Total => {
            let space = steps::StepSpace::new(problem, &table, objective, guide);
            let first = ours.then(|| first::descend(&space)).flatten();
            let first = first.map(|(moves, _)| space.plan(&moves));
            let mut known = first::Known(first.as_ref().map(|p| p.cost(objective)));
            let found = astar::search(&space, limit, &mut known);
            let plan = found.moves.as_ref().map(|(m, _)| space.plan(m)).or(first);
            (plan, found.optimal, found.expanded, found.bound)
        }
        Objective::Makespan => {
            let space = makespan::TimeSpace::new(problem, &table, guide);
            let seeds: Vec<Plan> = (ours.then(|| first::descend(&space)).flatten())
                .map(|(moves, _)| space.plan(&moves))
                .into_iter()
                .collect();
            let improver = ours
                .then(|| improve::Improver::new(problem, &table, &seeds, space.start_bound()))
                .flatten();
            let (found, first) = match improver {
                Some(mut improver) => {
                    let found = astar::search(&space, limit, &mut improver);
                    (found, Some(improver.plan()))
                }
                None => (astar::search(&space, limit, &mut first::Known(None)), None),
            };
            let plan = found.moves.as_ref().map(|(m, _)| space.plan(m)).or(first);
            (plan, found.optimal, found.expanded, found.bound)
        }
    };
    let (plan, optimal, expanded, bound) = found;
    let cost = plan.as_ref().map(|p| p.cost(objective));
    let plan = plan.unwrap_or_default().sorted();
    Outcome {
        objective,
        cost,
        optimal,
        bound: if optimal {
            cost.unwrap_or(bound)
        } else {
            bound
        },
        expanded,
        elapsed: began.elapsed(),
        plan,
    }
}
