//! The agents' loads bound of `makespan` on tree-like problems (docs/planner.md, bound 8).
//! The actions certainly still to start (below the root, through subassemblies with one
//! way to be built, down to what is available or running) must each be done by some
//! agent after that agent is free, and each is followed by at least its tail: the least
//! durations of the actions above it, up to the root. Dropping every other precedence
//! leaves unrelated agents with tails, where an agent best does its actions longest tail
//! first (Jackson's rule); so a makespan T is possible only if the actions can be given
//! to agents such that, in that order, every action's end plus its tail is at most T.
//! Whether they can is a dynamic programme over loads: exact with two agents (for each
//! load of one, the least load of the other), and with more, one agent against the rest
//! of the team pooled (their free time before T - tail holding the work), for each agent
//! in turn. Times are counted in whole units, rounded down, which only loosens the test.
//! It owns this test only; `makespan` decides when to ask it.

use super::problem::Problem;

/// Most units the longest possible load may have: durations are counted in units of
/// `unit` seconds so that a programme's table stays this small.
const MOST_UNITS: f64 = 4096.0;

/// Most cells of the three-agent table (loads of two agents); past it, the pooled test.
const MOST_CELLS: usize = 1 << 20;

/// No way, in the three-agent table.
const NONE: i16 = i16::MAX;

pub struct Loads {
    agents: usize,
    /// Per subassembly: its only producer some agent can do, if it has exactly one.
    only: Vec<Option<u32>>,
    /// Per action and agent: its duration in units, rounded down (`None`: cannot).
    units: Vec<Option<u32>>,
    /// Seconds per unit: 1 when every duration is whole and the sums small.
    pub unit: f64,
}

/// Tables reused between tests.
#[derive(Default)]
pub struct Scratch {
    best: Vec<u32>,
    table: Vec<i16>,
}

/// The actions certainly still to start from one state, longest tail first.
pub struct Todo {
    /// (action, tail in units).
    pub actions: Vec<(u32, u32)>,
}

impl Loads {
    /// Only for tree-like problems (otherwise two pending subassemblies may share actions)
    /// whose root has one way to be built.
    pub fn new(problem: &Problem, action_duration: &[f64]) -> Option<Loads> {
        let agents = problem.agents.len();
        let only: Vec<Option<u32>> = (problem.producers.iter())
            .map(|list| {
                let mut able = list.iter().filter(|&&a| action_duration[a].is_finite());
                match (able.next(), able.next()) {
                    (Some(&a), None) => Some(a as u32),
                    _ => None,
                }
            })
            .collect();
        // With a choice at the root no action is certain: the test would never apply.
        if !problem.tree_like || only[problem.root].is_none() {
            return None;
        }
        let durations = |a: usize| problem.efforts(a).map(|(_, e)| e.duration);
        let longest: f64 = (0..problem.actions.len())
            .map(|a| durations(a).fold(0.0, f64::max))
            .sum();
        let whole = (0..problem.actions.len()).all(|a| durations(a).all(|d| d.fract() == 0.0));
        let unit = if whole && longest <= MOST_UNITS {
            1.0
        } else {
            (longest / MOST_UNITS).max(f64::MIN_POSITIVE)
        };
        let mut units = vec![None; problem.actions.len() * agents];
        for a in 0..problem.actions.len() {
            for (w, e) in problem.efforts(a) {
                units[a * agents + w] = Some((e.duration / unit).floor() as u32);
            }
        }
        Some(Loads {
            agents,
            only,
            units,
            unit,
        })
    }

    fn times(&self, action: u32) -> &[Option<u32>] {
        &self.units[action as usize * self.agents..][..self.agents]
    }

    /// `action`'s duration on `agent` and the most load the agent may then have, with room
    /// `cap` before the target and the action's `tail` after it, if it can at all.
    fn limit(&self, action: u32, agent: usize, cap: u32, tail: u32) -> Option<(usize, usize)> {
        let room = cap.checked_sub(tail);
        let fits = self.times(action)[agent].zip(room).filter(|&(t, l)| t <= l);
        fits.map(|(t, l)| (t as usize, l as usize))
    }

    /// The actions certainly still to start when the pieces (subassemblies available or
    /// running) are those `is_piece` says; `None` when the root's action is not certain.
    pub fn todo(&self, problem: &Problem, is_piece: impl Fn(usize) -> bool) -> Option<Todo> {
        let last = self.only[problem.root].filter(|_| !is_piece(problem.root))?;
        let mut actions = vec![(last, 0)];
        let mut stack = vec![(last, 0)];
        while let Some((a, tail)) = stack.pop() {
            let fastest = self.times(a).iter().flatten().min().copied();
            let above = tail + fastest.unwrap_or(0);
            for &u in &problem.actions[a as usize].inputs {
                if let Some(below) = self.only[u].filter(|_| !is_piece(u)) {
                    actions.push((below, above));
                    stack.push((below, above));
                }
            }
        }
        actions.sort_unstable_by(|x, y| y.1.cmp(&x.1).then(x.0.cmp(&y.0)));
        Some(Todo { actions })
    }

    /// Whether the relaxation allows the root to be finished by `target`, with each agent
    /// free at `free`. False proves every plan from this state ends after `target`.
    pub fn fits(&self, todo: &Todo, free: &[f64], target: f64, scratch: &mut Scratch) -> bool {
        // A target past any load the tables count proves nothing (and the bound asked
        // without a cutoff asks about infinity).
        let units = target / self.unit;
        if units.is_nan() || units > MOST_UNITS * 4.0 {
            return true;
        }
        // In units, everything rounded down: a plan ending by `target` meets these too.
        let cap = |w: usize| {
            let room = (target / self.unit + 1e-9).floor() - (free[w] / self.unit).floor();
            if room < 0.0 { None } else { Some(room as u32) }
        };
        let caps: Vec<Option<u32>> = (0..self.agents).map(cap).collect();
        // No agent's load passes all the time it could spend on these actions: the
        // three-agent table needs no more rows or columns than that.
        let total = |w: usize| -> usize {
            let times = todo.actions.iter().filter_map(|&(a, _)| self.times(a)[w]);
            times.map(|t| t as usize).sum()
        };
        let size = |w: usize, cap: u32| (cap as usize).min(total(w)) + 1;
        match caps[..] {
            [Some(c0), Some(c1), Some(c2)] if size(0, c0) * size(1, c1) <= MOST_CELLS => {
                let sizes = [size(0, c0), size(1, c1)];
                self.fits_three(todo, [c0, c1, c2], sizes, &mut scratch.table, None)
            }
            _ => (0..self.agents).all(|one| self.fits_one(todo, one, &caps, &mut scratch.best)),
        }
    }

    /// For three agents, a way of giving `todo`'s actions to agents that meets `target`
    /// in the relaxation (as (action, agent)), if [`Loads::fits`] admits it exactly: a
    /// first plan's allocation, since on binary trees the relaxation's optimum is often
    /// the real one.
    pub fn assign(&self, todo: &Todo, free: &[f64], target: f64) -> Option<Vec<(u32, u16)>> {
        let units = target / self.unit;
        if self.agents != 3 || units.is_nan() || units > MOST_UNITS * 4.0 {
            return None;
        }
        let cap = |w: usize| {
            let room = (units + 1e-9).floor() - (free[w] / self.unit).floor();
            (room >= 0.0).then_some(room as u32)
        };
        let caps = [cap(0)?, cap(1)?, cap(2)?];
        let total = |w: usize| -> usize {
            let times = todo.actions.iter().filter_map(|&(a, _)| self.times(a)[w]);
            times.map(|t| t as usize).sum()
        };
        let [rows, width] = [0, 1].map(|w| (caps[w] as usize).min(total(w)) + 1);
        if rows * width > MOST_CELLS {
            return None;
        }
        let mut layers = Vec::new();
        let mut table = Vec::new();
        if !self.fits_three(todo, caps, [rows, width], &mut table, Some(&mut layers)) {
            return None;
        }
        // Back from any cell of the last table: each action went to an agent whose choice
        // gives that cell's value from the table before it.
        let last = layers.last()?;
        let at = last.iter().position(|&v| v != NONE)?;
        let (mut l0, mut l1, mut value) = (at / width, at % width, last[at]);
        let mut start = vec![NONE; rows * width];
        start[0] = 0;
        let mut given = Vec::with_capacity(todo.actions.len());
        for (k, &(a, tail)) in todo.actions.iter().enumerate().rev() {
            let old = if k == 0 { &start } else { &layers[k - 1] };
            let limit = |w: usize| self.limit(a, w, caps[w], tail);
            let third = limit(2).filter(|&(t, l)| {
                let o = old[l0 * width + l1];
                o != NONE && o as usize + t == value as usize && value as usize <= l
            });
            let second =
                limit(1).filter(|&(t, l)| l1 >= t && l1 <= l && old[l0 * width + l1 - t] == value);
            let first = limit(0)
                .filter(|&(t, l)| l0 >= t && l0 <= l && old[(l0 - t) * width + l1] == value);
            let agent = if let Some((t, _)) = third {
                value -= t as i16;
                2
            } else if let Some((t, _)) = second {
                l1 -= t;
                1
            } else {
                let (t, _) = first?;
                l0 -= t;
                0
            };
            given.push((a, agent));
        }
        given.reverse();
        Some(given)
    }

    /// [`Loads::fits`] for three agents all free before the target, exactly: `table[l0 *
    /// width + l1]` is the least load of the third agent when the first two have loads l0
    /// and l1 (below `rows` and `width`), over the ways meeting every tail so far
    /// (`NONE`: no way); with `layers`, each action's table is kept there. Each action makes
    /// a new table from the old, row by row, in passes over whole rows (16-bit loads,
    /// which baseline x86-64 compares 8 at a time).
    fn fits_three(
        &self,
        todo: &Todo,
        caps: [u32; 3],
        [rows, width]: [usize; 2],
        table: &mut Vec<i16>,
        mut layers: Option<&mut Vec<Vec<i16>>>,
    ) -> bool {
        table.clear();
        table.resize(2 * rows * width, NONE);
        let (mut old, mut new) = table.split_at_mut(rows * width);
        old[0] = 0;
        // Loads reached so far on the first two agents: the rows and columns to visit.
        let (mut top, mut right) = (0usize, 0usize);
        for &(a, tail) in &todo.actions {
            let limit = |w: usize| self.limit(a, w, caps[w], tail);
            let (first, second, third) = (limit(0), limit(1), limit(2));
            let new_top = first.map_or(top, |(t, l)| top.max((top + t).min(l)));
            let new_right = second.map_or(right, |(t, l)| right.max((right + t).min(l)));
            let cols = new_right + 1;
            let mut least = NONE;
            for l0 in 0..=new_top {
                let row = &mut new[l0 * width..][..cols];
                let here = &old[l0 * width..][..cols];
                // The third agent takes it.
                match third {
                    Some((t, l)) => {
                        let (t, l) = (t as i16, l as i16);
                        for (n, &o) in row.iter_mut().zip(here) {
                            let v = o.saturating_add(t);
                            *n = if v <= l { v } else { NONE };
                        }
                    }
                    None => row.fill(NONE),
                }
                // The second agent takes it: the same row, shifted right.
                if let Some((t, l)) = second {
                    let end = cols.min(l + 1);
                    if t < end {
                        for (n, &o) in row[t..end].iter_mut().zip(&here[..end - t]) {
                            *n = (*n).min(o);
                        }
                    }
                }
                // The first agent takes it: the row below.
                if let Some((t, _)) = first.filter(|&(t, l)| l0 >= t && l0 <= l) {
                    let below = &old[(l0 - t) * width..][..cols];
                    for (n, &o) in row.iter_mut().zip(below) {
                        *n = (*n).min(o);
                    }
                }
                least = least.min(row.iter().copied().min().unwrap_or(NONE));
            }
            if least == NONE {
                return false;
            }
            if let Some(layers) = layers.as_mut() {
                layers.push(new.to_vec());
            }
            (top, right) = (new_top, new_right);
            std::mem::swap(&mut old, &mut new);
        }
        true
    }

    /// [`Loads::fits`] for agent `one` against the others pooled. `best[l]` is the least
    /// pooled load when `one` has load l, over the ways meeting every tail so far
    /// (`u32::MAX`: none).
    fn fits_one(&self, todo: &Todo, one: usize, caps: &[Option<u32>], best: &mut Vec<u32>) -> bool {
        // The work the pool can do before `deadline` units: each agent from when it is free.
        let pooled_caps: Vec<u32> = (0..self.agents)
            .filter(|&w| w != one)
            .filter_map(|w| caps[w])
            .collect();
        let pool_room = |deadline: u32| -> u32 {
            (pooled_caps.iter())
                .map(|&c| c.saturating_sub(deadline))
                .sum()
        };
        let my_cap = caps[one];
        best.clear();
        best.push(0);
        for &(a, tail) in &todo.actions {
            let times = self.times(a);
            let pooled = (0..self.agents)
                .filter(|&w| w != one && caps[w].is_some())
                .filter_map(|w| times[w])
                .min();
            let pooled_limit = pool_room(tail);
            let mine = times[one].zip(my_cap).and_then(|(m, c)| {
                // Loads above this never meet the tail on `one`.
                c.checked_sub(tail).map(|limit| (m, limit))
            });
            let old = best.len();
            let grow = mine.map_or(0, |(m, limit)| (old + m as usize).min(limit as usize + 1));
            if grow > old {
                best.resize(grow, u32::MAX);
            }
            // Downwards, so each entry moved up still holds this action's old value.
            let mut any = false;
            for l in (0..old).rev() {
                let b = best[l];
                if b == u32::MAX {
                    continue;
                }
                best[l] = match pooled {
                    Some(p) if b + p <= pooled_limit => {
                        any = true;
                        b + p
                    }
                    _ => u32::MAX,
                };
                if let Some((m, limit)) = mine {
                    let up = l + m as usize;
                    if up <= limit as usize {
                        any = true;
                        best[up] = best[up].min(b);
                    }
                }
            }
            if !any {
                return false;
            }
        }
        true
    }
}
