//! Constructive `makespan` plans by list scheduling, the search's first incumbent
//! (docs/planner.md, "Anytime"). A *way* picks one producer for each subassembly the root
//! needs; its actions are then placed one at a time, the ready one of highest priority
//! first, each on the agent (and hand-over helper) that finishes it earliest, unless the
//! recipe names its agent, in the first gap of their time that fits. It owns building
//! and timing one such schedule; `improve` searches over recipes.

use std::collections::BinaryHeap;

use super::assignment::Assignment;
use super::bounds::{Bounds, fill};
use super::plan::Plan;
use super::problem::Problem;

/// What a list schedule is built from: a producer per subassembly (those the root does
/// not need are ignored), a priority per action, and optionally an agent per action.
#[derive(Debug, Clone)]
pub struct Recipe {
    pub producer: Vec<Option<u32>>,
    pub priority: Vec<f64>,
    /// An agent the action must go to, if it can do it.
    pub agent: Vec<Option<u16>>,
}

/// A list schedule: each placed action's assignment and times, in the order placed.
#[derive(Debug, Clone, Default)]
pub struct Schedule {
    pub placed: Vec<(Assignment, f64, f64)>,
    pub makespan: f64,
}

pub struct Lister<'a> {
    pub problem: &'a Problem,
    pub bounds: &'a Bounds,
}

/// An agent's busy times, sorted by start.
type Busy = Vec<(f64, f64)>;

impl Lister<'_> {
    /// The way whose producers have the least relaxed finish (each action after its
    /// inputs and after the work below spread over the agents), ties to less work; with
    /// `by_work`, the least work instead.
    pub fn way(&self, by_work: bool) -> Vec<Option<u32>> {
        let p = self.problem;
        let mut free = p.release.clone();
        free.sort_by(f64::total_cmp);
        let n = p.subassemblies.len();
        let (mut ready, mut work) = (vec![f64::INFINITY; n], vec![f64::INFINITY; n]);
        let mut producer = vec![None; n];
        for &v in &self.bounds.node_at_rank {
            let v = v as usize;
            if p.is_atomic(v) {
                (ready[v], work[v]) = (0.0, 0.0);
                continue;
            }
            for &a in &p.producers[v] {
                let inputs = &p.actions[a].inputs;
                let below: f64 = inputs.iter().map(|&u| work[u]).sum();
                let duration = self.bounds.action_duration[a];
                if !(below + duration).is_finite() {
                    continue;
                }
                let start = (inputs.iter().map(|&u| ready[u])).fold(fill(&free, below), f64::max);
                let (r, w) = (start + duration, below + self.bounds.action_work[a]);
                let better = match by_work {
                    false => (r, w) < (ready[v], work[v]),
                    true => (w, r) < (work[v], ready[v]),
                };
                if better {
                    (ready[v], work[v], producer[v]) = (r, w, Some(a as u32));
                }
            }
        }
        producer
    }

    /// The actions of a way the root needs, each once, the root's first.
    pub fn needed(&self, producer: &[Option<u32>]) -> Vec<usize> {
        let p = self.problem;
        let mut seen = vec![false; p.subassemblies.len()];
        let mut stack = vec![p.root];
        let mut actions = Vec::new();
        while let Some(v) = stack.pop() {
            if p.is_atomic(v) || std::mem::replace(&mut seen[v], true) {
                continue;
            }
            let Some(a) = producer[v] else { continue };
            actions.push(a as usize);
            stack.extend(&p.actions[a as usize].inputs);
        }
        actions
    }

    /// Each action's tail within the way: its least duration plus the longest tail of the
    /// actions using its output (0 for actions not in `actions`).
    pub fn tails(&self, actions: &[usize]) -> Vec<f64> {
        let p = self.problem;
        let mut tail = vec![0.0; p.actions.len()];
        let mut by_rank = actions.to_vec();
        by_rank.sort_by_key(|&a| std::cmp::Reverse(p.rank[p.actions[a].output]));
        let mut above = vec![0.0f64; p.subassemblies.len()];
        for a in by_rank {
            let action = &p.actions[a];
            tail[a] = self.bounds.action_duration[a] + above[action.output];
            for &u in &action.inputs {
                above[u] = above[u].max(tail[a]);
            }
        }
        tail
    }

    /// The list schedule of `recipe`, or `None` if its way does not reach the root.
    pub fn schedule(&self, recipe: &Recipe) -> Option<Schedule> {
        let p = self.problem;
        let actions = self.needed(&recipe.producer);
        // Per action of the way: inputs still to be finished; per subassembly: its users.
        let mut waiting = vec![0usize; p.actions.len()];
        let mut users: Vec<Vec<u32>> = vec![Vec::new(); p.subassemblies.len()];
        let mut heap = BinaryHeap::new();
        let key = |a: usize| (Priority(recipe.priority[a]), std::cmp::Reverse(a));
        for &a in &actions {
            for &u in p.actions[a].inputs.iter().filter(|&&u| !p.is_atomic(u)) {
                waiting[a] += 1;
                users[u].push(a as u32);
            }
            if waiting[a] == 0 {
                heap.push(key(a));
            }
        }
        let mut end = vec![0.0f64; p.subassemblies.len()];
        let mut busy: Vec<Busy> = (p.release.iter()).map(|&r| vec![(0.0, r)]).collect();
        let mut schedule = Schedule::default();
        while let Some((_, std::cmp::Reverse(a))) = heap.pop() {
            let inputs = &p.actions[a].inputs;
            let ready = inputs.iter().map(|&u| end[u]).fold(0.0, f64::max);
            let (assignment, start, finish) = self.place(a, ready, &busy, recipe)?;
            occupy(&mut busy[usize::from(assignment.agent)], start, finish);
            if let Some(h) = assignment.helper {
                let len = p.effort(a, usize::from(assignment.agent))?.handover?;
                occupy(&mut busy[usize::from(h)], start, start + len);
            }
            let output = p.actions[a].output;
            end[output] = finish;
            schedule.placed.push((assignment, start, finish));
            schedule.makespan = schedule.makespan.max(finish);
            for &user in &users[output] {
                waiting[user as usize] -= 1;
                if waiting[user as usize] == 0 {
                    heap.push(key(user as usize));
                }
            }
        }
        (schedule.placed.len() == actions.len()).then_some(schedule)
    }

    /// The plan of a schedule.
    pub fn plan(&self, schedule: &Schedule) -> Plan {
        let mut plan = Plan::default();
        for &(assignment, start, _) in &schedule.placed {
            plan.push_action(self.problem, assignment, start);
        }
        plan
    }

    /// The agent, helper and start that finish `action` earliest from `ready` on.
    fn place(
        &self,
        action: usize,
        ready: f64,
        busy: &[Busy],
        recipe: &Recipe,
    ) -> Option<(Assignment, f64, f64)> {
        let p = self.problem;
        let forced = recipe.agent[action].filter(|&w| p.effort(action, usize::from(w)).is_some());
        let mut best: Option<(Assignment, f64, f64)> = None;
        for (w, effort) in p.efforts(action) {
            if forced.is_some_and(|f| usize::from(f) != w) {
                continue;
            }
            let helpers = match effort.handover {
                None => vec![None],
                Some(_) => (0..p.agents.len()).filter(|&h| h != w).map(Some).collect(),
            };
            for helper in helpers {
                // Nothing starts before its agents' release, not even an action of no time.
                let released = helper.map_or(p.release[w], |h| p.release[w].max(p.release[h]));
                let mut start = ready.max(released);
                // The first start where the doer, and the helper, are both free long enough.
                loop {
                    let mut later = gap(&busy[w], start, effort.duration);
                    if let (Some(h), Some(len)) = (helper, effort.handover) {
                        later = later.max(gap(&busy[h], later, len));
                    }
                    if later <= start {
                        break;
                    }
                    start = later;
                }
                let finish = start + effort.duration;
                if best.as_ref().is_none_or(|b| finish < b.2) {
                    let assignment = Assignment {
                        action: action as u32,
                        agent: w as u16,
                        helper: helper.map(|h| h as u16),
                    };
                    best = Some((assignment, start, finish));
                }
            }
        }
        best
    }
}

/// A priority, ordered as a number (the heap pops the greatest).
#[derive(PartialEq)]
struct Priority(f64);

impl Eq for Priority {}

impl PartialOrd for Priority {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Priority {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// The earliest time from `from` at which `busy` leaves `length` free.
fn gap(busy: &Busy, from: f64, length: f64) -> f64 {
    let mut start = from;
    for &(s, e) in busy {
        if e <= start {
            continue;
        }
        if s >= start + length {
            break;
        }
        start = start.max(e);
    }
    start
}

fn occupy(busy: &mut Busy, start: f64, end: f64) {
    let at = busy.partition_point(|&(s, _)| s <= start);
    busy.insert(at, (start, end));
}
