//! First plans, before and beside the search (docs/planner.md, "Anytime"): the
//! [`Incumbent`] the engine prunes by and asks to improve while it runs, and a greedy
//! descent through a search space that gives a plan from the bounds alone. It owns no
//! open list; `astar` does.

use super::astar::{Refined, Space};

/// A plan found outside the search, which the search need not beat by much to give up on
/// and may ask to get better while it runs.
pub trait Incumbent {
    /// The cost of the best plan it holds, if any.
    fn cost(&self) -> Option<f64>;
    /// Works on a better plan for about `tries` steps; the new cost if it improved.
    fn improve(&mut self, tries: usize) -> Option<f64>;
}

/// A plan of known cost (or none) that does not improve.
pub struct Known(pub Option<f64>);

impl Incumbent for Known {
    fn cost(&self) -> Option<f64> {
        self.0
    }
    fn improve(&mut self, _tries: usize) -> Option<f64> {
        None
    }
}

/// A child of the descent's current state: its f so far, whether that was computed in
/// full, the move's cost, the child and the move.
struct Scored<S: Space> {
    f: f64,
    exact: bool,
    cost: f64,
    child: S::State,
    mv: S::Move,
}

/// A first plan without search: from the start, always the move whose cost plus the
/// child's bound is least (a move of lower cost on a tie, then the first), until a goal.
/// Only the children at the least f so far are refined further, each just enough to
/// know whether it stays there (as the search's front does), so a step costs about one
/// bound per child. `None` at a dead end.
pub fn descend<S: Space>(space: &S) -> Option<(Vec<S::Move>, f64)> {
    let mut state = space.start();
    let (mut moves, mut g, mut f) = (Vec::new(), 0.0, space.quick_bound(&state));
    let mut children = Vec::new();
    while !space.is_goal(&state) {
        children.clear();
        space.successors(&state, &mut children);
        let mut scored: Vec<Scored<S>> = (children.drain(..))
            .map(|(child, mv, cost)| Scored {
                f: f.max(g + cost + space.quick_bound(&child)),
                exact: false,
                cost,
                child,
                mv,
            })
            .collect();
        // Cheaper moves first (a start before a wait).
        scored.sort_by(|a, b| a.cost.total_cmp(&b.cost));
        let chosen = loop {
            let least = scored.iter().map(|c| c.f).fold(f64::INFINITY, f64::min);
            if !least.is_finite() {
                return None;
            }
            if let Some(i) = scored.iter().position(|c| c.f <= least && c.exact) {
                break scored.swap_remove(i);
            }
            let c = scored.iter_mut().find(|c| c.f <= least)?;
            let g_child = g + c.cost;
            match space.bound(&c.child, least - g_child) {
                Refined::AtLeast(more) => c.f = c.f.max(g_child + more),
                Refined::Exact(h) => (c.f, c.exact) = (c.f.max(g_child + h), true),
            }
        };
        (state, g, f) = (chosen.child, g + chosen.cost, chosen.f);
        moves.push(chosen.mv);
    }
    Some((moves, g))
}
