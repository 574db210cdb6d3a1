//! The A* engine shared by every search: open list with deterministic tie-breaking,
//! duplicate detection with re-opening, deferred heuristic refinement, a timeout that
//! returns the best plan found so far, and the count of nodes expanded. It knows nothing
//! of assembly; a [`Space`] supplies states, moves and bounds.

use std::cmp::Ordering;
use std::collections::hash_map::Entry;
use std::collections::{BinaryHeap, HashMap};
use std::hash::{BuildHasherDefault, Hash, Hasher};
use std::time::Instant;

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
    /// A tighter admissible bound, computed once when the state first reaches the front.
    fn bound(&self, state: &Self::State) -> f64 {
        self.quick_bound(state)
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
    pub moves: Option<(Vec<M>, f64)>,
    pub optimal: bool,
    pub expanded: u64,
}

struct Record<S, M> {
    state: S,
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

/// Runs A* until the goal is proved optimal or the `limit` is reached.
pub fn search<S: Space>(space: &S, limit: Limit) -> Found<S::Move> {
    let mut records: Vec<Record<S::State, S::Move>> = Vec::new();
    let mut index: HashMap<S::State, u32, BuildHasherDefault<QuickHasher>> = HashMap::default();
    let mut open = BinaryHeap::new();
    let mut seq = 0u64;
    let start = space.start();
    let f0 = space.quick_bound(&start);
    index.insert(start.clone(), 0);
    records.push(Record {
        state: start,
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
    let mut incumbent: Option<(u32, f64)> = None;
    let mut expanded = 0u64;
    let mut children = Vec::new();
    while let Some(top) = open.pop() {
        let rec = &records[top.index as usize];
        if rec.closed || top.g > rec.g {
            continue;
        }
        if !top.refined {
            let f = top.f.max(rec.g + space.bound(&rec.state));
            if f > top.f {
                open.push(Open {
                    f,
                    refined: true,
                    ..top
                });
                continue;
            }
        }
        if space.is_goal(&rec.state) {
            return Found {
                moves: Some(path(&records, top.index)),
                optimal: true,
                expanded,
            };
        }
        if limit.reached(expanded) {
            let best = incumbent
                .map(|(i, _)| i)
                .or_else(|| dive(space, &mut records, top.index));
            return Found {
                moves: best.map(|i| path(&records, i)),
                optimal: false,
                expanded,
            };
        }
        expanded += 1;
        records[top.index as usize].closed = true;
        let (g, f_parent) = (records[top.index as usize].g, top.f);
        children.clear();
        space.successors(&records[top.index as usize].state, &mut children);
        for (child, mv, cost) in children.drain(..) {
            let g_child = g + cost;
            let i = match index.entry(child) {
                Entry::Occupied(slot) => {
                    let i = *slot.get();
                    let rec = &mut records[i as usize];
                    if g_child >= rec.g {
                        continue;
                    }
                    (rec.parent, rec.mv, rec.g, rec.closed) = (top.index, Some(mv), g_child, false);
                    i
                }
                Entry::Vacant(slot) => {
                    let i = records.len() as u32;
                    records.push(Record {
                        state: slot.key().clone(),
                        parent: top.index,
                        mv: Some(mv),
                        g: g_child,
                        closed: false,
                    });
                    slot.insert(i);
                    i
                }
            };
            let rec = &records[i as usize];
            if space.is_goal(&rec.state) && incumbent.is_none_or(|(_, c)| g_child < c) {
                incumbent = Some((i, g_child));
            }
            // Pathmax: a child's f is never below its parent's, which keeps it admissible.
            let f = f_parent.max(g_child + space.quick_bound(&rec.state));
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
    Found {
        moves: None,
        optimal: true,
        expanded,
    }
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
