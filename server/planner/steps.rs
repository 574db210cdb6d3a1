//! The backward step search for `step-max` and `total`. A state is the set of
//! subassemblies still to build (plus, when one subassembly may feed several actions, those
//! already placed later in the plan, which may not be inputs of earlier steps). A move is
//! one step ending just before the steps already chosen: for `step-max` up to one action per
//! agent-slot, costing its longest action; for `total` one action, costing its work.

use super::Objective;
use super::assignment::Assignment;
use super::astar::{Refined, Space};
use super::baseline;
use super::bounds::{Bounds, Guide};
use super::plan::Plan;
use super::problem::Problem;

/// Subassemblies still to build, sorted; and those built later, when that matters.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Pending {
    pub(super) todo: Box<[u32]>,
    pub(super) built_later: Box<[u32]>,
}

pub struct StepSpace<'a> {
    pub(super) problem: &'a Problem,
    pub(super) bounds: &'a Bounds,
    pub(super) objective: Objective,
    pub(super) guide: Guide,
}

pub(super) type Successors = Vec<(Pending, Box<[Assignment]>, f64)>;

impl<'a> StepSpace<'a> {
    pub fn new(
        problem: &'a Problem,
        bounds: &'a Bounds,
        objective: Objective,
        guide: Guide,
    ) -> Self {
        StepSpace {
            problem,
            bounds,
            objective,
            guide,
        }
    }

    /// Lays the steps end to end from time 0; `moves` run from the root's step backwards.
    pub fn plan(&self, moves: &[Box<[Assignment]>]) -> Plan {
        let mut plan = Plan::default();
        let mut time = 0.0;
        for step in moves.iter().rev() {
            let longest = step
                .iter()
                .map(|&a| plan.push_action(self.problem, a, time))
                .fold(0.0, f64::max);
            time += longest;
        }
        plan
    }

    /// Producers of `node` some agent can do whose inputs are not built later.
    pub(super) fn usable<'s>(
        &'s self,
        node: u32,
        state: &'s Pending,
    ) -> impl Iterator<Item = usize> + 's {
        let later = &state.built_later;
        self.problem.producers[node as usize]
            .iter()
            .copied()
            .filter(move |&a| {
                self.bounds.action_duration[a].is_finite()
                    && self.problem.actions[a]
                        .inputs
                        .iter()
                        .all(|&u| later.binary_search(&(u as u32)).is_err())
            })
    }

    /// Chooses up to one action per agent among the subassemblies from `from` on.
    fn choose(
        &self,
        state: &Pending,
        from: usize,
        chosen: &mut Vec<(u32, usize)>,
        out: &mut Successors,
    ) {
        if !chosen.is_empty() {
            self.assign_all(state, chosen, out);
        }
        if chosen.len() == self.problem.agents.len() {
            return;
        }
        for i in from..state.todo.len() {
            for a in self.usable(state.todo[i], state) {
                chosen.push((state.todo[i], a));
                self.choose(state, i + 1, chosen, out);
                chosen.pop();
            }
        }
    }

    /// The state before a step: its outputs leave the to-do list, its inputs join it.
    pub(super) fn after(&self, state: &Pending, chosen: &[(u32, usize)]) -> Pending {
        let mut todo: Vec<u32> = state
            .todo
            .iter()
            .copied()
            .filter(|v| !chosen.iter().any(|c| c.0 == *v))
            .collect();
        for &(_, a) in chosen {
            for &u in &self.problem.actions[a].inputs {
                if !self.problem.is_atomic(u) && !todo.contains(&(u as u32)) {
                    todo.push(u as u32);
                }
            }
        }
        todo.sort_unstable();
        let built_later = if self.problem.tree_like {
            Box::default()
        } else {
            let mut later: Vec<u32> = state
                .built_later
                .iter()
                .copied()
                .chain(chosen.iter().map(|c| c.0))
                .collect();
            later.sort_unstable();
            later.into()
        };
        Pending {
            todo: todo.into(),
            built_later,
        }
    }
}

impl Space for StepSpace<'_> {
    type State = Pending;
    type Move = Box<[Assignment]>;

    fn start(&self) -> Pending {
        let root = self.problem.root;
        // A root of one part is there from the start: nothing to build, at no cost.
        let todo: Box<[u32]> = if self.problem.is_atomic(root) {
            Box::default()
        } else {
            Box::new([root as u32])
        };
        Pending {
            todo,
            built_later: Box::default(),
        }
    }

    fn is_goal(&self, state: &Pending) -> bool {
        state.todo.is_empty()
    }

    fn successors(&self, state: &Pending, out: &mut Successors) {
        match self.objective {
            // One action per step, always for the subassembly nearest the root: every
            // order gives the same total, and this one never places an input too late.
            Objective::Total => {
                let Some(&node) = state
                    .todo
                    .iter()
                    .max_by_key(|&&v| self.problem.rank[v as usize])
                else {
                    return;
                };
                for a in self.usable(node, state) {
                    self.assign_all(state, &[(node, a)], out);
                }
            }
            _ => self.choose(state, 0, &mut Vec::new(), out),
        }
    }

    fn bound(&self, state: &Pending, _above: f64) -> Refined {
        Refined::Exact(match (self.guide, self.objective) {
            (Guide::Ours, Objective::StepMax) => {
                let agents = self.problem.agents.len();
                let bound = self
                    .bounds
                    .step_max(&state.todo, agents, self.problem.tree_like);
                self.bounds.whole(bound)
            }
            _ => self.quick_bound(state),
        })
    }

    fn quick_bound(&self, state: &Pending) -> f64 {
        let tree_like = self.problem.tree_like;
        match (self.guide, self.objective) {
            (Guide::Ours, Objective::Total) => self.bounds.total(&state.todo, tree_like),
            (Guide::Ours, _) => {
                let agents = self.problem.agents.len();
                let bound = self.bounds.step_max_quick(&state.todo, agents, tree_like);
                self.bounds.whole(bound)
            }
            (Guide::Paper, Objective::Total) => baseline::paper_bound(
                self.problem,
                self.bounds,
                &state.todo,
                &self.bounds.least_work_below,
            ),
            (Guide::Paper, _) => baseline::paper_bound(
                self.problem,
                self.bounds,
                &state.todo,
                &self.bounds.least_duration_below,
            ),
        }
    }
}
