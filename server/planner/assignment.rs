//! Which agents do a backward step's actions: the best (bottleneck) assignment for our
//! search or every assignment for the paper's, hand-over helpers included, and the
//! maximal-step rule that skips steps leaving an agent idle for nothing. It owns the
//! choice of agents, not which actions a step holds (`steps`).

use super::Objective;
use super::bounds::Guide;
use super::steps::{Pending, StepSpace, Successors};

/// One action given to an agent, with the agent handing it a part first, if any.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assignment {
    pub action: u32,
    pub agent: u16,
    pub helper: Option<u16>,
}

impl StepSpace<'_> {
    /// Finds agent assignments for a step's actions: the best one (ours) or all (paper).
    pub(super) fn assign_all(
        &self,
        state: &Pending,
        chosen: &[(u32, usize)],
        out: &mut Successors,
    ) {
        let outputs = || chosen.iter().map(|&(v, _)| v);
        let feeds_step = chosen.iter().any(|&(_, a)| {
            self.problem.actions[a]
                .inputs
                .iter()
                .any(|&u| outputs().any(|v| v as usize == u))
        });
        if feeds_step {
            return;
        }
        let mut current = Vec::with_capacity(chosen.len());
        let mut best: Option<(f64, Vec<Assignment>)> = None;
        let mut each = Vec::new();
        self.assign(chosen, 0, 0.0, &mut current, &mut best, &mut each);
        let next = self.after(state, chosen);
        match self.guide {
            Guide::Ours => {
                if let Some((cost, step)) =
                    best.filter(|(cost, step)| !self.could_take_more(state, chosen, step, *cost))
                {
                    out.push((next, step.into(), cost));
                }
            }
            Guide::Paper => out.extend(
                each.into_iter()
                    .map(|(cost, step)| (next.clone(), step, cost)),
            ),
        }
    }

    /// Whether a `step-max` step leaves a free agent that could build, within the step's
    /// length, a pending subassembly with only one way to be built. Some optimal plan never
    /// does that (moving such an action later into the step costs nothing), so the search
    /// may skip the step; docs/planner.md gives the argument.
    fn could_take_more(
        &self,
        state: &Pending,
        chosen: &[(u32, usize)],
        step: &[Assignment],
        length: f64,
    ) -> bool {
        // Only when tree-like: otherwise another pending subassembly may need it as an
        // input before this step.
        if self.objective != Objective::StepMax || !self.problem.tree_like {
            return false;
        }
        let used = step.iter().fold(0u64, |m, c| {
            m | 1 << c.agent | c.helper.map_or(0, |h| 1 << h)
        });
        let free = |w: usize| used & (1 << w) == 0;
        let helper_free = |w: usize| (0..self.problem.agents.len()).any(|h| h != w && free(h));
        let consumed_now = |q: u32| {
            chosen
                .iter()
                .any(|&(_, a)| self.problem.actions[a].inputs.contains(&(q as usize)))
        };
        state
            .todo
            .iter()
            .filter(|q| !chosen.iter().any(|c| c.0 == **q) && !consumed_now(**q))
            .any(|&q| {
                let mut ways = self.usable(q, state);
                let (Some(only), None) = (ways.next(), ways.next()) else {
                    return false;
                };
                let fits_step = !self.problem.actions[only]
                    .inputs
                    .iter()
                    .any(|&u| chosen.iter().any(|c| c.0 as usize == u));
                fits_step
                    && self.problem.efforts(only).any(|(w, e)| {
                        free(w) && e.duration <= length && (e.handover.is_none() || helper_free(w))
                    })
            })
    }

    fn assign(
        &self,
        chosen: &[(u32, usize)],
        k: usize,
        cost: f64,
        current: &mut Vec<Assignment>,
        best: &mut Option<(f64, Vec<Assignment>)>,
        each: &mut Vec<(f64, Box<[Assignment]>)>,
    ) {
        if self.guide == Guide::Ours && best.as_ref().is_some_and(|(b, _)| cost >= *b) {
            return;
        }
        let Some(&(_, action)) = chosen.get(k) else {
            if self.guide == Guide::Paper {
                each.push((cost, current.clone().into()));
            }
            *best = Some((cost, current.clone()));
            return;
        };
        let used = current.iter().fold(0u64, |m, c| {
            m | 1 << c.agent | c.helper.map_or(0, |h| 1 << h)
        });
        let busy = |w: usize| used & (1 << w) != 0;
        for (agent, effort) in self.problem.efforts(action).filter(|&(w, _)| !busy(w)) {
            let step_cost = match self.objective {
                Objective::Total => cost + effort.work(),
                _ => cost.max(effort.duration),
            };
            // Under `total` any helper costs the same: the first free one stands for all.
            let any_helper = self.objective == Objective::Total && self.guide == Guide::Ours;
            let needs_helper = effort.handover.is_some();
            let helpers = (0..self.problem.agents.len())
                .filter(|&h| needs_helper && h != agent && !busy(h))
                .take(if any_helper { 1 } else { usize::MAX })
                .map(|h| Some(h as u16));
            let alone = (!needs_helper).then_some(None);
            for helper in alone.into_iter().chain(helpers) {
                current.push(Assignment {
                    action: action as u32,
                    agent: agent as u16,
                    helper,
                });
                self.assign(chosen, k + 1, step_cost, current, best, each);
                current.pop();
            }
        }
    }
}
