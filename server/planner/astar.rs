//! The A* engine shared by every search: open list with deterministic tie-breaking,
//! duplicate detection with re-opening, deferred (and, where a space allows, stepwise)
//! heuristic refinement, pruning by the best plan at hand (an [`Incumbent`]'s or the
//! search's own), a limit that returns the best plan found so far with the best lower
//! bound, and the count of nodes expanded. It knows nothing of assembly; a [`Space`]
//! supplies states, moves and bounds.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::hash::{BuildHasher, BuildHasherDefault, Hash, Hasher};
use std::time::Instant;

use hashbrown::HashTable;

use super::first::Incumbent;

/// A search space: states, moves with non-negative costs, and admissible bounds.
pub trait Space {
    type State: Clone + Eq + Hash;
    type Move: Clone;
    fn start(&self) -> Self::State;
    fn is_goal(&self, state: &Self::State) -> bool;
    /// Appends `(successor, move, move cost)` for every move out of `state`.
    fn successors(&self, state: &Self::State, out: &mut Vec<(Self::State, Self::Move, f64)>);
    /// A cheap admissible bound on the cost to go, used when a state is generated.
    fn quick_bound(&self, state: &Self::State) -> f64;
    /// A tighter admissible bound, computed when the state reaches the front at `f` with
    /// `above = f - g` still to pay. Only whether it lifts the state above `above`, and by
    /// how much when that is little, matters then: a space may stop short (see [`Refined`]).
    fn bound(&self, state: &Self::State, _above: f64) -> Refined {
        Refined::Exact(self.quick_bound(state))
    }
}

/// Expansions between two calls of [`Incumbent::improve`], and its tries each time:
/// on binary 64/3 an expansion costs about as much as four tries.
const IMPROVE_EVERY: u64 = 32;
const TRIES_PER_EXPANSION: usize = 4;

/// A refined bound on the cost to go.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Refined {
    /// The bound, computed in full.
    Exact(f64),
    /// The bound is at least this, more than was asked (`above`), and was not computed
    /// further: the state comes back to the front to be refined again when the search
    /// gets there.
    AtLeast(f64),
}

impl Refined {
    /// The bound as far as it was computed: admissible either way.
    pub fn value(self) -> f64 {
        match self {
            Refined::Exact(h) | Refined::AtLeast(h) => h,
        }
    }
}

/// A multiply-rotate hasher (as in rustc's FxHash): states are short arrays of small
/// integers, for which std's DoS-resistant SipHash is several times slower. States come
/// from our own search, not from an adversary.
#[derive(Default)]
struct QuickHasher(u64);

impl Hasher for QuickHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }
    fn write_u64(&mut self, n: u64) {
        self.0 = (self.0.rotate_left(5) ^ n).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_u32(&mut self, n: u32) {
        self.write_u64(u64::from(n));
    }
    fn write_usize(&mut self, n: usize) {
        self.write_u64(n as u64);
    }
    fn finish(&self) -> u64 {
        // The table indexes by the low bits, which a multiply mixes poorly: fold high in.
        let z = (self.0 ^ (self.0 >> 33)).wrapping_mul(0xff51_afd7_ed55_8ccd);
        z ^ (z >> 33)
    }
}

/// What a search returns: the moves from the start, their cost, and how it went.
pub struct Found<M> {
    /// The best plan the search found, if it beats the incumbent's.
    pub moves: Option<(Vec<M>, f64)>,
    /// True when no plan is better than the one returned (or, with `moves` empty, than
    /// the incumbent's; or no plan exists at all).
    pub optimal: bool,
    pub expanded: u64,
    /// A lower bound on every plan's cost: the least f still open when the search
    /// stopped, or the optimum itself when proved.
    pub bound: f64,
}

struct Record<S, M> {
    state: S,
    /// The state's hash, kept so that growing the index never hashes a state again.
    hash: u64,
    parent: u32,
    mv: Option<M>,
    g: f64,
    closed: bool,
}

#[derive(PartialEq)]
struct Open {
    f: f64,
    g: f64,
    seq: u64,
    index: u32,
    refined: bool,
}

impl Eq for Open {}

impl Ord for Open {
    /// The heap pops the greatest: least f first, then the deepest (greatest g), then
    /// the latest generated (depth first across a plateau of equal f). Every key is a
    /// number, so ties break deterministically.
    fn cmp(&self, other: &Open) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then(self.g.total_cmp(&other.g))
            .then(self.seq.cmp(&other.seq))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Open) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// When a search stops short of proving optimality.
#[derive(Debug, Clone, Copy, Default)]
pub struct Limit {
    pub deadline: Option<Instant>,
    /// States expanded at most: unlike the deadline, the same answer on every machine.
    pub expansions: Option<u64>,
}

impl Limit {
    fn reached(&self, expanded: u64) -> bool {
        self.expansions.is_some_and(|n| expanded >= n)
            || self.deadline.is_some_and(|d| Instant::now() >= d)
    }
}

/// Runs A* until the goal is proved optimal or the `limit` is reached. The `incumbent`
/// holds a plan found elsewhere: the search only looks for better ones, asks it to
/// improve every few expansions, and stops with `optimal` and no moves once nothing open
/// could beat it.
pub fn search<S: Space>(space: &S, limit: Limit, incumbent: &mut dyn Incumbent) -> Found<S::Move> {
    // Each state is stored once, in `records`; the index holds record numbers.
    let mut records: Vec<Record<S::State, S::Move>> = Vec::new();
    let mut index: HashTable<u32> = HashTable::new();
    let hasher = BuildHasherDefault::<QuickHasher>::default();
    let mut open = BinaryHeap::new();
    let mut seq = 0u64;
    let start = space.start();
    let f0 = space.quick_bound(&start);
    let hash = hasher.hash_one(&start);
    index.insert_unique(hash, 0, |_| hash);
    records.push(Record {
        state: start,
        hash,
        parent: u32::MAX,
        mv: None,
        g: 0.0,
        closed: false,
    });
    open.push(Open {
        f: f0,
        g: 0.0,
        seq,
        index: 0,
        refined: false,
    });
    // The best goal generated so far; any plan worth finding costs less than `upper`.
    let mut own: Option<(u32, f64)> = None;
    let mut upper = incumbent.cost().unwrap_or(f64::INFINITY);
    let mut expanded = 0u64;
    let mut children = Vec::new();
    // The search's own goal, when it is the best plan at hand.
    let best_own = |own: Option<(u32, f64)>, upper: f64| own.filter(|o| o.1 <= upper);
    let proved = |own: Option<(u32, f64)>, records: &[Record<_, _>], expanded, bound| Found {
        moves: own.map(|(i, _)| path(records, i)),
        optimal: true,
        expanded,
        bound,
    };
    while let Some(top) = open.pop() {
        if top.f >= upper {
            // Nothing open can beat the best plan at hand.
            return proved(best_own(own, upper), &records, expanded, upper);
        }
        let rec = &records[top.index as usize];
        if rec.closed || top.g > rec.g {
            continue;
        }
        if !top.refined {
            let bound = space.bound(&rec.state, top.f - rec.g);
            let f = top.f.max(rec.g + bound.value());
            let refined = matches!(bound, Refined::Exact(_));
            if f > top.f {
                open.push(Open { f, refined, ..top });
                continue;
            }
        }
        if space.is_goal(&rec.state) {
            let cost = rec.g;
            return proved(Some((top.index, cost)), &records, expanded, cost);
        }
        if limit.reached(expanded) {
            let best = match best_own(own, upper) {
                Some((i, _)) => Some(i),
                None if upper.is_infinite() => dive(space, &mut records, top.index),
                None => None,
            };
            return Found {
                moves: best.map(|i| path(&records, i)),
                optimal: false,
                expanded,
                bound: top.f.min(upper),
            };
        }
        expanded += 1;
        if expanded.is_multiple_of(IMPROVE_EVERY) {
            if let Some(cost) = incumbent.improve(IMPROVE_EVERY as usize * TRIES_PER_EXPANSION) {
                upper = upper.min(cost);
            }
        }
        records[top.index as usize].closed = true;
        let (g, f_parent) = (records[top.index as usize].g, top.f);
        children.clear();
        space.successors(&records[top.index as usize].state, &mut children);
        for (child, mv, cost) in children.drain(..) {
            let g_child = g + cost;
            // Pathmax: a child's f is never below its parent's, which keeps it admissible.
            let f = f_parent.max(g_child + space.quick_bound(&child));
            if f >= upper {
                continue;
            }
            let hash = hasher.hash_one(&child);
            let seen = index.find(hash, |&i| records[i as usize].state == child);
            let i = match seen.copied() {
                Some(i) => {
                    let rec = &mut records[i as usize];
                    if g_child >= rec.g {
                        continue;
                    }
                    (rec.parent, rec.mv, rec.g, rec.closed) = (top.index, Some(mv), g_child, false);
                    i
                }
                None => {
                    let i = records.len() as u32;
                    records.push(Record {
                        state: child,
                        hash,
                        parent: top.index,
                        mv: Some(mv),
                        g: g_child,
                        closed: false,
                    });
                    index.insert_unique(hash, i, |&j| records[j as usize].hash);
                    i
                }
            };
            if space.is_goal(&records[i as usize].state) && g_child < upper {
                own = Some((i, g_child));
                upper = g_child;
            }
            seq += 1;
            open.push(Open {
                f,
                g: g_child,
                seq,
                index: i,
                refined: false,
            });
        }
    }
    // Nothing left open: the best plan at hand is optimal, or there is none.
    proved(best_own(own, upper), &records, expanded, upper)
}

/// After a timeout without a plan: completes the most promising open state greedily.
fn dive<S: Space>(
    space: &S,
    records: &mut Vec<Record<S::State, S::Move>>,
    mut at: u32,
) -> Option<u32> {
    let mut children = Vec::new();
    while !space.is_goal(&records[at as usize].state) {
        children.clear();
        space.successors(&records[at as usize].state, &mut children);
        let g = records[at as usize].g;
        let (state, mv, cost) = children.drain(..).min_by(|a, b| {
            (a.2 + space.quick_bound(&a.0)).total_cmp(&(b.2 + space.quick_bound(&b.0)))
        })?;
        records.push(Record {
            state,
            hash: 0, // never indexed: the dive ends the search
            parent: at,
            mv: Some(mv),
            g: g + cost,
            closed: true,
        });
        at = records.len() as u32 - 1;
    }
    Some(at)
}

fn path<S, M: Clone>(records: &[Record<S, M>], mut at: u32) -> (Vec<M>, f64) {
    let cost = records[at as usize].g;
    let mut moves = Vec::new();
    while let Some(mv) = &records[at as usize].mv {
        moves.push(mv.clone());
        at = records[at as usize].parent;
    }
    moves.reverse();
    (moves, cost)
}
