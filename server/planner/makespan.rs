//! The forward search through time for `makespan`. A state is a moment: the time, the
//! subassemblies available, the actions running and when each agent is free. A move
//! starts one action now on free agents (hand-over first when needed), or waits for the
//! next moment something finishes. Every optimal schedule starts each action at such a
//! moment, so the search is exact. Our search (not the baseline) also skips a start that
//! could have happened at an earlier moment: some optimal schedule has none.

use std::cell::RefCell;

use super::assignment::Assignment;
use super::astar::{Refined, Space};
use super::baseline;
use super::bounds::{Bounds, Cut, Guide};
use super::loads::Scratch;
use super::plan::Plan;
use super::problem::Problem;

/// A moment of the schedule, in one allocation (a search keeps every moment it meets):
/// the header (time, fresh agents, started above, then the lengths), then when each agent
/// is free, the running actions as (end, action) pairs, what is available, and what is
/// fresh. Times are stored as bits so moments can be hashed.
///
/// - Available: tree-like, subassemblies built and not yet used, atomic ones included;
///   otherwise every non-atomic subassembly built so far. Sorted.
/// - Running: (end time, action), sorted.
/// - Free: when each agent is free, never before the moment's time.
/// - Fresh (our search only): agents free since exactly this moment (bit per agent; busy
///   agents' bits are clear), and subassemblies available since exactly this moment,
///   sorted. A start needs one of its agents or inputs among them; the baseline keeps
///   both empty.
/// - Started above: actions started at this moment go in increasing order, so any set of
///   starts is reached once, not once per order. Starting adds no inputs, so none is
///   lost; an action of cost 0 adds its output through a wait of length 0, which resets
///   this.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Moment(Box<[u64]>);

const HEAD: usize = 5;

/// What a moment holds, to build one.
struct Contents<'a> {
    time: u64,
    fresh_agents: u64,
    started_above: u32,
    free: &'a [u64],
    running: &'a [(u64, u32)],
    have: &'a [u64],
    fresh_have: &'a [u64],
}

impl Moment {
    fn new(p: Contents<'_>) -> Moment {
        let pair = |a: usize, b: usize| a as u64 | (b as u64) << 32;
        let size = HEAD + p.free.len() + 2 * p.running.len() + p.have.len() + p.fresh_have.len();
        let mut words = Vec::with_capacity(size);
        words.extend([
            p.time,
            p.fresh_agents,
            u64::from(p.started_above),
            pair(p.free.len(), p.running.len()),
            pair(p.have.len(), p.fresh_have.len()),
        ]);
        words.extend_from_slice(p.free);
        words.extend(p.running.iter().flat_map(|&(end, a)| [end, u64::from(a)]));
        words.extend_from_slice(p.have);
        words.extend_from_slice(p.fresh_have);
        Moment(words.into_boxed_slice())
    }

    fn time(&self) -> u64 {
        self.0[0]
    }

    fn fresh_agents(&self) -> u64 {
        self.0[1]
    }

    fn started_above(&self) -> u32 {
        self.0[2] as u32
    }

    /// Where each list starts: free, running, have, fresh have, and the end.
    fn offsets(&self) -> [usize; 5] {
        let half = |w: u64, high: bool| (if high { w >> 32 } else { w & 0xffff_ffff }) as usize;
        let free = HEAD;
        let running = free + half(self.0[3], false);
        let have = running + 2 * half(self.0[3], true);
        let fresh = have + half(self.0[4], false);
        [free, running, have, fresh, fresh + half(self.0[4], true)]
    }

    fn free(&self) -> &[u64] {
        let b = self.offsets();
        &self.0[b[0]..b[1]]
    }

    fn running(&self) -> impl Iterator<Item = (u64, u32)> + '_ {
        let b = self.offsets();
        self.0[b[1]..b[2]]
            .chunks_exact(2)
            .map(|c| (c[0], c[1] as u32))
    }

    fn have(&self) -> &[u64] {
        let b = self.offsets();
        &self.0[b[2]..b[3]]
    }

    fn fresh_have(&self) -> &[u64] {
        let b = self.offsets();
        &self.0[b[3]..b[4]]
    }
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
    /// The loads test's tables, reused from one bound to the next.
    scratch: RefCell<Scratch>,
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
            scratch: RefCell::default(),
        }
    }

    /// The start's bound, refined until the loads admit it: no plan costs less.
    pub fn start_bound(&self) -> f64 {
        let start = self.start();
        let mut above = self.quick_bound(&start);
        loop {
            match self.bound(&start, above) {
                Refined::AtLeast(more) => above = more,
                Refined::Exact(bound) => return bound.max(above),
            }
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
            || state.have().binary_search(&(node as u64)).is_ok()
    }

    /// Actions that can start now: inputs available, output neither built nor under way.
    fn startable(&self, state: &Moment) -> Vec<usize> {
        let p = self.problem;
        let claimed = |v: usize| {
            state.have().binary_search(&(v as u64)).is_ok()
                || state
                    .running()
                    .any(|(_, a)| p.actions[a as usize].output == v)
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
                .have()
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
        let now = t(state.time());
        let (action, agent) = (a.action as usize, usize::from(a.agent));
        let Some(effort) = self.problem.effort(action, agent) else {
            return state.clone();
        };
        let inputs = &self.problem.actions[action].inputs;
        let unused = |list: &[u64]| -> Vec<u64> {
            let used = |v: u64| self.problem.tree_like && inputs.contains(&(v as usize));
            list.iter().copied().filter(|&v| !used(v)).collect()
        };
        let mut running: Vec<(u64, u32)> = state.running().collect();
        running.push(((now + effort.duration).to_bits(), a.action));
        running.sort_unstable_by(|x, y| t(x.0).total_cmp(&t(y.0)).then(x.1.cmp(&y.1)));
        let mut free = state.free().to_vec();
        free[agent] = (now + effort.duration).to_bits();
        let mut busy = 1u64 << agent;
        if let (Some(h), Some(len)) = (a.helper, effort.handover) {
            free[usize::from(h)] = (now + len).to_bits();
            busy |= 1 << h;
        }
        // An agent busy for no time (an action or hand-over of cost 0) is free again now.
        let mut fresh_agents = state.fresh_agents() & !busy;
        if self.guide == Guide::Ours {
            for w in (0..free.len()).filter(|&w| busy & (1 << w) != 0) {
                if t(free[w]) <= now {
                    fresh_agents |= 1 << w;
                }
            }
        }
        Moment::new(Contents {
            time: state.time(),
            fresh_agents,
            started_above: a.action + 1,
            free: &free,
            running: &running,
            have: &unused(state.have()),
            fresh_have: &unused(state.fresh_have()),
        })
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
            || state.fresh_agents() & agents != 0
            || self.problem.actions[action]
                .inputs
                .iter()
                .any(|&u| state.fresh_have().binary_search(&(u as u64)).is_ok())
    }

    /// Moves to the next moment something finishes or an agent becomes free. An action
    /// that ends now (cost 0) finishes now: a wait of length 0 makes its output available
    /// at this very moment, so nothing waits for a later event to see it.
    fn wait(&self, state: &Moment) -> Option<Moment> {
        let now = t(state.time());
        let ends_now = state.running().next().is_some_and(|r| t(r.0) <= now);
        let soonest = if ends_now {
            now
        } else {
            state
                .running()
                .map(|r| t(r.0))
                .chain(state.free().iter().map(|&f| t(f)))
                .filter(|&x| x > now)
                .fold(f64::INFINITY, f64::min)
        };
        if !soonest.is_finite() {
            return None;
        }
        let ended: Vec<u64> = state
            .running()
            .filter(|r| t(r.0) <= soonest)
            .map(|r| self.problem.actions[r.1 as usize].output as u64)
            .collect();
        let mut have = state.have().to_vec();
        have.extend(&ended);
        have.sort_unstable();
        // Fresh at the next moment: what ends or becomes free then; after a wait of
        // length 0, also what was fresh already.
        let later = soonest > now;
        let (mut fresh_have, mut fresh_agents) = if later {
            (Vec::new(), 0)
        } else {
            (state.fresh_have().to_vec(), state.fresh_agents())
        };
        if self.guide == Guide::Ours {
            fresh_have.extend(&ended);
            fresh_have.sort_unstable();
            for (w, &f) in state.free().iter().enumerate() {
                if later && t(f) == soonest {
                    fresh_agents |= 1 << w;
                }
            }
        }
        let running: Vec<(u64, u32)> = state.running().filter(|r| t(r.0) > soonest).collect();
        let free: Vec<u64> = state
            .free()
            .iter()
            .map(|&f| t(f).max(soonest).to_bits())
            .collect();
        Some(Moment::new(Contents {
            time: soonest.to_bits(),
            fresh_agents,
            started_above: 0,
            free: &free,
            running: &running,
            have: &have,
            fresh_have: &fresh_have,
        }))
    }
}

impl Space for TimeSpace<'_> {
    type State = Moment;
    type Move = Move;

    fn start(&self) -> Moment {
        let p = self.problem;
        let have: Vec<u64> = if p.tree_like {
            (0..p.subassemblies.len())
                .filter(|&v| p.is_atomic(v))
                .map(|v| v as u64)
                .collect()
        } else {
            Vec::new()
        };
        // At time 0 every agent free is fresh, and only those can start anything.
        let fresh_agents = match self.guide {
            Guide::Ours => (0..p.agents.len())
                .filter(|&w| p.release[w] <= 0.0)
                .fold(0, |m, w| m | 1 << w),
            Guide::Paper => 0,
        };
        let free: Vec<u64> = p.release.iter().map(|r| r.to_bits()).collect();
        Moment::new(Contents {
            time: 0f64.to_bits(),
            fresh_agents,
            started_above: 0,
            free: &free,
            running: &[],
            have: &have,
            fresh_have: &[],
        })
    }

    fn is_goal(&self, state: &Moment) -> bool {
        state.running().next().is_none()
            && state
                .have()
                .binary_search(&(self.problem.root as u64))
                .is_ok()
    }

    fn successors(&self, state: &Moment, out: &mut Vec<(Moment, Move, f64)>) {
        let now = t(state.time());
        if let Some(next) = self.wait(state) {
            let cost = t(next.time()) - now;
            out.push((next, Move::Wait, cost));
        }
        let free: Vec<usize> = (0..state.free().len())
            .filter(|&w| t(state.free()[w]) <= now)
            .collect();
        for action in self
            .startable(state)
            .into_iter()
            .filter(|&a| a as u32 >= state.started_above())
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
        let now = t(state.time());
        let last = state.running().map(|r| t(r.0)).fold(now, f64::max);
        if self.guide == Guide::Ours && self.problem.tree_like {
            // Every piece within the root is used on the way up (its parts are nowhere
            // else), each action up from it after the one below.
            let up = |v: usize| self.bounds.to_root[v];
            let output = |a: u32| self.problem.actions[a as usize].output;
            let running = state.running().map(|(end, a)| t(end) + up(output(a)));
            let have = state.have().iter().map(|&v| now + up(v as usize));
            let latest = running.chain(have).fold(last, f64::max);
            return self.bounds.whole(latest) - now;
        }
        let joins = match self.guide {
            Guide::Paper if self.problem.tree_like => baseline::paper_join_bound(
                self.problem,
                self.bounds,
                state.have().len() + state.running().count(),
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
        let now = t(state.time());
        let cutoff = now + above + self.bounds.lift();
        let running = state
            .running()
            .map(|(end, a)| (self.problem.actions[a as usize].output, t(end)));
        let have = state.have().iter().map(|&v| (v as usize, now));
        let free: Vec<f64> = state.free().iter().map(|&f| t(f)).collect();
        let (finish, cut) =
            self.bounds
                .earliest_finish(self.problem, &free, running.chain(have), cutoff);
        let base = finish.max(now + self.quick_bound(state));
        if cut == Cut::Some && base >= cutoff {
            return Refined::AtLeast(self.bounds.whole(cutoff) - now);
        }
        // The front's f as a time: whether the agents' loads can make it at all.
        let front = now + above;
        if let Some(loads) = self.bounds.loads.as_ref().filter(|_| base <= front) {
            let is_piece = |v: usize| {
                state.have().binary_search(&(v as u64)).is_ok()
                    || (state.running()).any(|(_, a)| self.problem.actions[a as usize].output == v)
            };
            if let Some(todo) = loads.todo(self.problem, is_piece) {
                if !loads.fits(&todo, &free, front, &mut self.scratch.borrow_mut()) {
                    let next = ((front / loads.unit + 1e-9).floor() + 1.0) * loads.unit;
                    return Refined::AtLeast(self.bounds.whole(next) - now);
                }
            }
        }
        // The moment's time is whole when every cost is, so the end's bound may round up.
        match self.bounds.loads {
            // Above the front, the loads are asked again when the state gets there.
            Some(_) if base > front => Refined::AtLeast(self.bounds.whole(base) - now),
            _ => Refined::Exact(self.bounds.whole(base) - now),
        }
    }
}
