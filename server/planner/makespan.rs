//! The forward search through time for `makespan`. A state is a moment: the time, the
//! subassemblies available, the actions running and when each agent is free. A move
//! starts one action now on free agents (hand-over first when needed), or waits for the
//! next moment something finishes. Every optimal schedule starts each action at such a
//! moment, so the search is exact. Our search (not the baseline) also skips a start that
//! could have happened at an earlier moment: some optimal schedule has none.

use super::assignment::Assignment;
use super::astar::{Refined, Space};
use super::baseline;
use super::bounds::{Bounds, Cut, Guide};
use super::plan::Plan;
use super::problem::Problem;

/// A moment of the schedule. Times are stored as bits so moments can be hashed.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Moment {
    time: u64,
    /// Tree-like: subassemblies built and not yet used, atomic ones included.
    /// Otherwise: every non-atomic subassembly built so far.
    have: Box<[u32]>,
    /// (end time, action), sorted.
    running: Box<[(u64, u32)]>,
    /// When each agent is free, never before `time`.
    free: Box<[u64]>,
    /// Our search only: agents free since exactly this moment (bit per agent; busy
    /// agents' bits are clear), and subassemblies available since exactly this moment,
    /// sorted. A start needs one of its agents or inputs among them; the baseline keeps
    /// both empty.
    fresh_agents: u64,
    fresh_have: Box<[u32]>,
    /// Actions started at this moment go in increasing order: any set of starts is
    /// reached once, not once per order. Starting adds no inputs, so none is lost; an
    /// action of cost 0 adds its output through a wait of length 0, which resets this.
    started_above: u32,
}

#[derive(Debug, Clone)]
pub enum Move {
    Start { assignment: Assignment, at: f64 },
    Wait,
}

pub struct TimeSpace<'a> {
    problem: &'a Problem,
    bounds: &'a Bounds,
    guide: Guide,
}

fn t(bits: u64) -> f64 {
    f64::from_bits(bits)
}

impl<'a> TimeSpace<'a> {
    pub fn new(problem: &'a Problem, bounds: &'a Bounds, guide: Guide) -> Self {
        TimeSpace {
            problem,
            bounds,
            guide,
        }
    }

    pub fn plan(&self, moves: &[Move]) -> Plan {
        let mut plan = Plan::default();
        for mv in moves {
            if let Move::Start { assignment, at } = *mv {
                plan.push_action(self.problem, assignment, at);
            }
        }
        plan
    }

    fn available(&self, state: &Moment, node: usize) -> bool {
        (!self.problem.tree_like && self.problem.is_atomic(node))
            || state.have.binary_search(&(node as u32)).is_ok()
    }

    /// Actions that can start now: inputs available, output neither built nor under way.
    fn startable(&self, state: &Moment) -> Vec<usize> {
        let p = self.problem;
        let claimed = |v: usize| {
            state.have.binary_search(&(v as u32)).is_ok()
                || state
                    .running
                    .iter()
                    .any(|&(_, a)| p.actions[a as usize].output == v)
        };
        let ready = |a: usize| {
            p.actions[a]
                .inputs
                .iter()
                .all(|&u| self.available(state, u))
                && !claimed(p.actions[a].output)
        };
        if p.tree_like {
            // Each action once: from the first of its inputs.
            let mut list: Vec<usize> = state
                .have
                .iter()
                .flat_map(|&v| {
                    p.consumers[v as usize]
                        .iter()
                        .copied()
                        .filter(move |&a| p.actions[a].inputs[0] == v as usize)
                })
                .filter(|&a| ready(a))
                .collect();
            list.sort_unstable();
            list
        } else {
            (0..p.actions.len()).filter(|&a| ready(a)).collect()
        }
    }

    fn start_action(&self, state: &Moment, a: Assignment) -> Moment {
        let now = t(state.time);
        let (action, agent) = (a.action as usize, usize::from(a.agent));
        let mut next = state.clone();
        let Some(effort) = self.problem.effort(action, agent) else {
            return next;
        };
        if self.problem.tree_like {
            let inputs = &self.problem.actions[action].inputs;
            let unused = |list: &[u32]| -> Box<[u32]> {
                list.iter()
                    .copied()
                    .filter(|&v| !inputs.contains(&(v as usize)))
                    .collect()
            };
            next.have = unused(&state.have);
            next.fresh_have = unused(&state.fresh_have);
        }
        let mut running = state.running.to_vec();
        running.push(((now + effort.duration).to_bits(), a.action));
        running.sort_unstable_by(|x, y| t(x.0).total_cmp(&t(y.0)).then(x.1.cmp(&y.1)));
        next.running = running.into();
        next.free[agent] = (now + effort.duration).to_bits();
        next.started_above = a.action + 1;
        let mut busy = 1u64 << agent;
        if let (Some(h), Some(len)) = (a.helper, effort.handover) {
            next.free[usize::from(h)] = (now + len).to_bits();
            busy |= 1 << h;
        }
        // An agent busy for no time (an action or hand-over of cost 0) is free again now.
        next.fresh_agents &= !busy;
        if self.guide == Guide::Ours {
            for w in (0..next.free.len()).filter(|&w| busy & (1 << w) != 0) {
                if t(next.free[w]) <= now {
                    next.fresh_agents |= 1 << w;
                }
            }
        }
        next
    }

    /// Whether starting `action` now on `agent` (and `helper`) is as early as it could
    /// have started: one of them became free, or one of its inputs available, just now.
    /// Otherwise all were ready at an earlier moment while the agents stayed idle, and the
    /// start could move there. Moving starts earlier never delays anything (the agents
    /// were idle, the inputs unused, the output unclaimed, or the action would not be
    /// startable now), so some optimal schedule never needs such a start. The baseline
    /// keeps every start.
    fn starts_at_its_earliest(
        &self,
        state: &Moment,
        action: usize,
        agent: usize,
        helper: Option<u16>,
    ) -> bool {
        let agents = 1u64 << agent | helper.map_or(0, |h| 1 << h);
        self.guide == Guide::Paper
            || state.fresh_agents & agents != 0
            || self.problem.actions[action]
                .inputs
                .iter()
                .any(|&u| state.fresh_have.binary_search(&(u as u32)).is_ok())
    }

    /// Moves to the next moment something finishes or an agent becomes free. An action
    /// that ends now (cost 0) finishes now: a wait of length 0 makes its output available
    /// at this very moment, so nothing waits for a later event to see it.
    fn wait(&self, state: &Moment) -> Option<Moment> {
        let now = t(state.time);
        let ends_now = state.running.first().is_some_and(|r| t(r.0) <= now);
        let soonest = if ends_now {
            now
        } else {
            state
                .running
                .iter()
                .map(|r| t(r.0))
                .chain(state.free.iter().map(|&f| t(f)))
                .filter(|&x| x > now)
                .fold(f64::INFINITY, f64::min)
        };
        if !soonest.is_finite() {
            return None;
        }
        let ended: Vec<u32> = state
            .running
            .iter()
            .filter(|r| t(r.0) <= soonest)
            .map(|r| self.problem.actions[r.1 as usize].output as u32)
            .collect();
        let mut have = state.have.to_vec();
        have.extend(&ended);
        have.sort_unstable();
        // Fresh at the next moment: what ends or becomes free then; after a wait of
        // length 0, also what was fresh already.
        let later = soonest > now;
        let (mut fresh_have, mut fresh_agents) = if later {
            (Vec::new(), 0)
        } else {
            (state.fresh_have.to_vec(), state.fresh_agents)
        };
        if self.guide == Guide::Ours {
            fresh_have.extend(&ended);
            fresh_have.sort_unstable();
            for (w, &f) in state.free.iter().enumerate() {
                if later && t(f) == soonest {
                    fresh_agents |= 1 << w;
                }
            }
        }
        Some(Moment {
            started_above: 0,
            time: soonest.to_bits(),
            have: have.into(),
            fresh_have: fresh_have.into(),
            fresh_agents,
            running: state
                .running
                .iter()
                .copied()
                .filter(|r| t(r.0) > soonest)
                .collect(),
            free: state
                .free
                .iter()
                .map(|&f| t(f).max(soonest).to_bits())
                .collect(),
        })
    }
}

impl Space for TimeSpace<'_> {
    type State = Moment;
    type Move = Move;

    fn start(&self) -> Moment {
        let p = self.problem;
        let have = if p.tree_like {
            (0..p.subassemblies.len())
                .filter(|&v| p.is_atomic(v))
                .map(|v| v as u32)
                .collect()
        } else {
            Box::default()
        };
        // At time 0 every agent free is fresh, and only those can start anything.
        let fresh_agents = match self.guide {
            Guide::Ours => (0..p.agents.len())
                .filter(|&w| p.release[w] <= 0.0)
                .fold(0, |m, w| m | 1 << w),
            Guide::Paper => 0,
        };
        Moment {
            time: 0f64.to_bits(),
            have,
            running: Box::default(),
            free: p.release.iter().map(|r| r.to_bits()).collect(),
            fresh_agents,
            fresh_have: Box::default(),
            started_above: 0,
        }
    }

    fn is_goal(&self, state: &Moment) -> bool {
        state.running.is_empty()
            && state
                .have
                .binary_search(&(self.problem.root as u32))
                .is_ok()
    }

    fn successors(&self, state: &Moment, out: &mut Vec<(Moment, Move, f64)>) {
        let now = t(state.time);
        if let Some(next) = self.wait(state) {
            let cost = t(next.time) - now;
            out.push((next, Move::Wait, cost));
        }
        let free: Vec<usize> = (0..state.free.len())
            .filter(|&w| t(state.free[w]) <= now)
            .collect();
        for action in self
            .startable(state)
            .into_iter()
            .filter(|&a| a as u32 >= state.started_above)
        {
            for (agent, effort) in self
                .problem
                .efforts(action)
                .filter(|(w, _)| free.contains(w))
            {
                let helpers: Vec<Option<u16>> = match effort.handover {
                    None => vec![None],
                    Some(_) => free
                        .iter()
                        .filter(|&&h| h != agent)
                        .map(|&h| Some(h as u16))
                        .collect(),
                };
                for helper in helpers {
                    if !self.starts_at_its_earliest(state, action, agent, helper) {
                        continue;
                    }
                    let assignment = Assignment {
                        action: action as u32,
                        agent: agent as u16,
                        helper,
                    };
                    out.push((
                        self.start_action(state, assignment),
                        Move::Start {
                            assignment,
                            at: now,
                        },
                        0.0,
                    ));
                }
            }
        }
    }

    fn quick_bound(&self, state: &Moment) -> f64 {
        let now = t(state.time);
        let last = state.running.iter().map(|r| t(r.0)).fold(now, f64::max);
        if self.guide == Guide::Ours && self.problem.tree_like {
            // Every piece within the root is used on the way up (its parts are nowhere
            // else), each action up from it after the one below.
            let up = |v: usize| self.bounds.to_root[v];
            let output = |a: u32| self.problem.actions[a as usize].output;
            let running = state.running.iter().map(|&(end, a)| t(end) + up(output(a)));
            let have = state.have.iter().map(|&v| now + up(v as usize));
            let latest = running.chain(have).fold(last, f64::max);
            return self.bounds.whole(latest) - now;
        }
        let joins = match self.guide {
            Guide::Paper if self.problem.tree_like => baseline::paper_join_bound(
                self.problem,
                self.bounds,
                state.have.len() + state.running.len(),
            ),
            _ => 0.0,
        };
        (last - now).max(joins)
    }

    /// The relaxed ready time of the root, computed exactly up to a lift past `above`
    /// (see [`Bounds::earliest_finish`]): past that, the state goes back to the open list
    /// at the cutoff and is looked at again only if the search gets there.
    fn bound(&self, state: &Moment, above: f64) -> Refined {
        if self.guide == Guide::Paper {
            return Refined::Exact(self.quick_bound(state));
        }
        let now = t(state.time);
        let cutoff = now + above + self.bounds.lift();
        let running = state
            .running
            .iter()
            .map(|&(end, a)| (self.problem.actions[a as usize].output, t(end)));
        let have = state.have.iter().map(|&v| (v as usize, now));
        let free: Vec<f64> = state.free.iter().map(|&f| t(f)).collect();
        let (finish, cut) =
            self.bounds
                .earliest_finish(self.problem, &free, running.chain(have), cutoff);
        let lower = finish.max(now + self.quick_bound(state));
        // The moment's time is whole when every cost is, so the end's bound may round up.
        match cut {
            Cut::Some if lower >= cutoff => Refined::AtLeast(self.bounds.whole(cutoff) - now),
            _ => Refined::Exact(self.bounds.whole(lower) - now),
        }
    }
}
