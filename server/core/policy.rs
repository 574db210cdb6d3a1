//! Which ready task goes first (docs/scheduling.md, the policy). `Paper`: definition order, the
//! paper's rule. `Fastest`: ask the planner (docs/planner.md) for the quickest way
//! to finish the rest of the run from now, and start only what that plan starts now; it
//! may leave an actor waiting when waiting is quicker. Either way the scheduler still checks
//! every rule of docs/scheduling.md (needed, compatible, ready, the level rule) before a task
//! starts.

use super::graph::TaskIx;
use super::job::Task;
use super::planning::{self, Progress};
use super::scheduler::TaskState;
use crate::planner::{self, Objective, Options, Plan, Problem};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Policy {
    #[default]
    Paper,
    Fastest,
}

impl Policy {
    pub const ALL: [Policy; 2] = [Policy::Paper, Policy::Fastest];

    /// The setting's name, as stored and as the forms and the command line spell it.
    pub fn name(self) -> &'static str {
        match self {
            Policy::Paper => "paper",
            Policy::Fastest => "fastest",
        }
    }

    /// The policy a name names; `None` for anything else.
    pub fn named(name: &str) -> Option<Policy> {
        Policy::ALL.into_iter().find(|p| p.name() == name)
    }
}

impl std::fmt::Display for Policy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How many states the planner may expand per decision; past it, the best plan found so
/// far. A count, not a time, so that replaying a run's log decides exactly as the run did
/// however busy the machine is. The policy benchmark's jobs need at most 13,523 (a line of
/// six stations, 30 ms on this machine); the budget is about 0.1 s of thinking.
const THINKING: u64 = 50_000;

/// What the planner sees of a run.
pub(crate) struct Situation<'a> {
    pub agents: &'a [String],
    pub tasks: &'a [Task],
    pub states: &'a [TaskState],
    /// Seconds each running task still needs.
    pub left: &'a dyn Fn(TaskIx) -> f64,
    /// The task's duration if it may be done now (actor present, level), else `None`.
    pub durations: &'a dyn Fn(TaskIx) -> Option<f64>,
}

/// The tasks the quickest plan starts now, in its order, then each agent's first task of
/// the plan (the scheduler starts it if it is ready and its actor free); `None` when the
/// planner finds no plan (the caller then keeps to definition order).
pub(crate) fn start_now(situation: &Situation<'_>) -> Option<Vec<TaskIx>> {
    let progress: Vec<Progress> = situation
        .states
        .iter()
        .enumerate()
        .map(|(t, state)| match state {
            TaskState::Done => Progress::Done,
            TaskState::Running => Progress::Running((situation.left)(t)),
            TaskState::Pending => Progress::Open,
            TaskState::Failed | TaskState::Discarded => Progress::Closed,
        })
        .collect();
    let index = |t: &Task| situation.tasks.iter().position(|x| x.id == t.id);
    let durations = |t: &Task| index(t).and_then(|i| (situation.durations)(i));
    let instance = planning::remaining(situation.agents, situation.tasks, &progress, &durations);
    let problem = instance.validate().ok()?;
    let options = Options {
        expansions: Some(THINKING),
        ..Options::default()
    };
    let outcome = planner::solve(&problem, Objective::Makespan, options);
    outcome.cost?;
    let used = used_entries(&problem, &outcome.plan);
    let entries = &outcome.plan.entries;
    // Each agent's first entry the plan uses: until then the plan only has the agent wait
    // (or do what nothing uses, which is never started), so starting it now, when it is
    // ready, delays nothing and may help later (an optimal plan puts a task anywhere in its
    // slack).
    let first_of_agent = |i: usize| {
        entries[i].hands_to.is_none()
            && !(0..i).any(|j| used[j] && entries[j].agent == entries[i].agent)
    };
    let mut now: Vec<TaskIx> = Vec::new();
    let starts_now = entries
        .iter()
        .enumerate()
        .filter(|&(i, e)| used[i] && e.start <= 1e-9 && e.hands_to.is_none());
    let may_start_now = entries
        .iter()
        .enumerate()
        .filter(|&(i, e)| used[i] && e.start > 1e-9 && first_of_agent(i));
    for entry in starts_now.chain(may_start_now).map(|(_, e)| e) {
        let action = &problem.actions[entry.action].id;
        let task = planning::task_of(action)
            .and_then(|id| situation.tasks.iter().position(|t| t.id == id));
        if let Some(t) = task.filter(|&t| situation.states[t] == TaskState::Pending) {
            if !now.contains(&t) {
                now.push(t);
            }
        }
    }
    Some(now)
}

/// Which entries of `plan` the root is built from. A makespan plan may also start an action
/// nothing uses (an idle agent costs nothing): starting that task would spend the actor on a
/// path the plan does not take, and discard the one it does.
fn used_entries(problem: &Problem, plan: &Plan) -> Vec<bool> {
    let mut used = vec![false; plan.entries.len()];
    let mut wanted = vec![problem.root];
    let mut seen = vec![false; problem.subassemblies.len()];
    while let Some(node) = wanted.pop() {
        if std::mem::replace(&mut seen[node], true) {
            continue;
        }
        for (i, entry) in plan.entries.iter().enumerate() {
            let action = &problem.actions[entry.action];
            if action.output == node {
                used[i] = true;
                wanted.extend(&action.inputs);
            }
        }
    }
    used
}
