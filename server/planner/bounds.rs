//! Admissible bounds on the cost still to pay, precomputed per subassembly once per problem.
//! Each table is a relaxation of the real problem; docs/planner.md says why each is a
//! lower bound. It owns the numbers, not the search that uses them.

use super::loads::Loads;
use super::packing::AgentPacking;
use super::problem::Problem;

/// Which bounds guide a search: ours, or the paper's (see `baseline`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Guide {
    Ours,
    Paper,
}

/// An action flattened for fast passes: output, its runs in `ranked_inputs` and
/// `ranked_efforts`, least duration and least work.
#[derive(Debug, Clone, Copy)]
pub struct RankedAction {
    pub output: u32,
    pub inputs: (u32, u32),
    pub efforts: (u32, u32),
    pub duration: f64,
    pub work: f64,
}

/// Whether [`Bounds::earliest_finish`] dropped ways past its cutoff.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Cut {
    None,
    Some,
}

/// Per-subassembly lower bounds on building it from atomic parts.
pub struct Bounds {
    /// `step-max`: the longest chain of least durations, each action waiting for all the
    /// work below it (spread over the agents, or packed into steps when forced).
    pub critical: Vec<f64>,
    /// Least sum of (duration x agents occupied) over a way to build it (tree-like only).
    pub slot_work: Vec<f64>,
    /// Least agent-seconds over a way to build it (tree-like only).
    pub work: Vec<f64>,
    /// Least duration of the action that builds it.
    pub own_duration: Vec<f64>,
    /// Least (duration x agents occupied) of the action that builds it.
    pub own_slot_work: Vec<f64>,
    /// Least agent-seconds of the action that builds it.
    pub own_work: Vec<f64>,
    /// Least duration of any action that may still be needed below it (the paper's).
    pub least_duration_below: Vec<f64>,
    /// Least agent-seconds of any action that may still be needed below it.
    pub least_work_below: Vec<f64>,
    /// Fewest levels of actions on a way to build it from atomic parts.
    pub levels: Vec<f64>,
    /// Most inputs of any action: the paper's log2 becomes log of this.
    pub arity: usize,
    /// Least duration and least agent-seconds of each action (infinite if nobody can).
    pub action_duration: Vec<f64>,
    pub action_work: Vec<f64>,
    /// Every action some agent can do, grouped by its last input in topological order:
    /// a pass that takes subassemblies by rank meets each action when all its inputs are
    /// final, and only those of subassemblies it reached.
    pub by_rank: Vec<RankedAction>,
    /// The run of `by_rank` whose last input is each subassembly.
    pub after_input: Vec<(u32, u32)>,
    /// Subassemblies by topological rank.
    pub node_at_rank: Vec<u32>,
    /// All inputs of `by_rank`, each action's a contiguous run.
    pub ranked_inputs: Vec<u32>,
    /// (agent, duration) of every agent able to do each action of `by_rank`, likewise.
    pub ranked_efforts: Vec<(usize, f64)>,
    /// For a subassembly with one way to build it (one producer, whose inputs have one
    /// way each, down to atomic parts): the subassemblies those actions build, itself too.
    pub forced: Vec<Option<Vec<u32>>>,
    /// `step-max`: the per-agent packing of the actions certainly still needed.
    pub packing: AgentPacking,
    /// Every time (cost, hand-over, release) is a whole number of seconds, so is every
    /// plan's cost and every cost still to pay: bounds may be rounded up.
    pub whole_seconds: bool,
    /// `makespan`: the least sum of durations from a subassembly up to the root, when it
    /// is certainly needed (else 0; see `to_root`).
    pub to_root: Vec<f64>,
    /// `makespan`, tree-like only: the agents' loads on the actions certainly still to do.
    pub loads: Option<Loads>,
}

impl Bounds {
    pub fn new(problem: &Problem) -> Bounds {
        let n = problem.subassemblies.len();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&v| problem.rank[v]);
        let inf = f64::INFINITY;
        let agents = problem.agents.len() as f64;
        let action_duration: Vec<f64> = (0..problem.actions.len())
            .map(|a| problem.least_duration(a))
            .collect();
        let mut b = Bounds {
            critical: vec![inf; n],
            slot_work: vec![inf; n],
            work: vec![inf; n],
            levels: vec![inf; n],
            own_duration: vec![inf; n],
            own_slot_work: vec![inf; n],
            own_work: vec![inf; n],
            least_duration_below: vec![inf; n],
            least_work_below: vec![inf; n],
            arity: problem
                .actions
                .iter()
                .map(|a| a.inputs.len())
                .max()
                .unwrap_or(2)
                .max(2),
            packing: AgentPacking::new(problem, &action_duration),
            action_duration,
            action_work: (0..problem.actions.len())
                .map(|a| problem.least_work(a))
                .collect(),
            forced: vec![None; n],
            whole_seconds: whole_seconds(problem),
            to_root: vec![f64::INFINITY; n],
            loads: None,
            by_rank: Vec::new(),
            after_input: vec![(0, 0); n],
            node_at_rank: order.iter().map(|&v| v as u32).collect(),
            ranked_inputs: Vec::new(),
            ranked_efforts: Vec::new(),
        };
        let ranked: Vec<usize> = (0..problem.actions.len())
            .filter(|&a| b.action_duration[a].is_finite())
            .collect();
        // Worked out once: strongly connected problems have 3^N actions to sort.
        let last_input: Vec<usize> = (problem.actions.iter())
            .map(|action| {
                let inputs = action.inputs.iter().copied();
                inputs.max_by_key(|&u| problem.rank[u]).unwrap_or(0)
            })
            .collect();
        // By rank of the last input, then by action: a counting sort (ranks are few).
        let mut starts = vec![0usize; n + 1];
        for &a in &ranked {
            starts[problem.rank[last_input[a]] + 1] += 1;
        }
        for r in 0..n {
            starts[r + 1] += starts[r];
        }
        let mut sorted = vec![0; ranked.len()];
        for &a in &ranked {
            let slot = &mut starts[problem.rank[last_input[a]]];
            sorted[*slot] = a;
            *slot += 1;
        }
        let ranked = sorted;
        for a in ranked {
            let run = &mut b.after_input[last_input[a]];
            if run.0 == run.1 {
                *run = (b.by_rank.len() as u32, b.by_rank.len() as u32);
            }
            run.1 += 1;
            let start = b.ranked_inputs.len() as u32;
            b.ranked_inputs
                .extend(problem.actions[a].inputs.iter().map(|&u| u as u32));
            let first_effort = b.ranked_efforts.len() as u32;
            b.ranked_efforts
                .extend(problem.efforts(a).map(|(w, e)| (w, e.duration)));
            b.by_rank.push(RankedAction {
                output: problem.actions[a].output as u32,
                inputs: (start, b.ranked_inputs.len() as u32),
                efforts: (first_effort, b.ranked_efforts.len() as u32),
                duration: b.action_duration[a],
                work: b.action_work[a],
            });
        }
        for v in order {
            if problem.is_atomic(v) {
                b.critical[v] = 0.0;
                b.slot_work[v] = 0.0;
                b.work[v] = 0.0;
                b.levels[v] = 0.0;
                b.own_duration[v] = 0.0;
                b.own_slot_work[v] = 0.0;
                b.own_work[v] = 0.0;
                b.forced[v] = Some(Vec::new());
                continue;
            }
            if let [a] = problem.producers[v][..] {
                let below: Option<Vec<&Vec<u32>>> = problem.actions[a]
                    .inputs
                    .iter()
                    .map(|&u| b.forced[u].as_ref())
                    .collect();
                b.forced[v] = below.map(|lists| {
                    let mut all: Vec<u32> = lists.into_iter().flatten().copied().collect();
                    all.push(v as u32);
                    all
                });
            }
            for &a in &problem.producers[v] {
                let inputs = &problem.actions[a].inputs;
                let duration = b.action_duration[a];
                let longest = inputs.iter().map(|&u| b.critical[u]).fold(0.0, f64::max);
                // Everything below must be done in steps before this action's.
                let beneath = if problem.tree_like {
                    let forced: Option<Vec<u32>> = inputs
                        .iter()
                        .map(|&u| b.forced[u].as_ref())
                        .collect::<Option<Vec<_>>>()
                        .map(|lists| lists.into_iter().flatten().copied().collect());
                    let spread = inputs.iter().map(|&u| b.slot_work[u]).sum::<f64>() / agents;
                    spread.max(forced.map_or(0.0, |items| b.packing.bound(&items)))
                } else {
                    0.0
                };
                let below = |table: &[f64]| inputs.iter().map(|&u| table[u]).sum::<f64>();
                let least_below =
                    |table: &[f64], own: f64| inputs.iter().map(|&u| table[u]).fold(own, f64::min);
                let (slot, work) = (problem.least_slot_work(a), b.action_work[a]);
                b.critical[v] = b.critical[v].min(duration + longest.max(beneath));
                b.slot_work[v] = b.slot_work[v].min(slot + below(&b.slot_work));
                b.work[v] = b.work[v].min(work + below(&b.work));
                b.own_duration[v] = b.own_duration[v].min(duration);
                let deepest = inputs.iter().map(|&u| b.levels[u]).fold(0.0, f64::max);
                b.levels[v] = b.levels[v].min(1.0 + deepest);
                b.own_slot_work[v] = b.own_slot_work[v].min(slot);
                b.own_work[v] = b.own_work[v].min(work);
                let least_d = least_below(&b.least_duration_below, duration);
                let least_w = least_below(&b.least_work_below, work);
                b.least_duration_below[v] = b.least_duration_below[v].min(least_d);
                b.least_work_below[v] = b.least_work_below[v].min(least_w);
            }
        }
        b.to_root = to_root(problem, &b.action_duration);
        b.loads = Loads::new(problem, &b.action_duration);
        b
    }

    /// Rounds a bound on a cost still to pay up to whole seconds when every cost is whole
    /// (the small allowance keeps a sum of whole numbers with rounding noise as it is).
    pub fn whole(&self, bound: f64) -> f64 {
        if self.whole_seconds && bound.is_finite() {
            (bound - 1e-9).ceil()
        } else {
            bound
        }
    }

    /// `step-max`, still to build `todo`: no less than its longest chain, and no less than
    /// its work spread over all agents (each step holds at most `agents` agent-slots).
    pub(crate) fn step_max_quick(&self, todo: &[u32], agents: usize, tree_like: bool) -> f64 {
        let chain = todo
            .iter()
            .map(|&v| self.critical[v as usize])
            .fold(0.0, f64::max);
        let table = if tree_like {
            &self.slot_work
        } else {
            &self.own_slot_work
        };
        let work: f64 = todo.iter().map(|&v| table[v as usize]).sum();
        chain.max(work / agents as f64)
    }

    /// [`Bounds::step_max_quick`], and no less than the per-agent packing of the actions
    /// certainly still needed: each pending subassembly's own, and when tree-like all
    /// those below one with a single way to be built.
    pub(crate) fn step_max(&self, todo: &[u32], agents: usize, tree_like: bool) -> f64 {
        let mut items: Vec<u32> = Vec::new();
        for &v in todo {
            // Unless tree-like, the actions below two pending subassemblies may be shared.
            match &self.forced[v as usize] {
                Some(list) if tree_like => items.extend(list),
                _ => items.push(v),
            }
        }
        self.step_max_quick(todo, agents, tree_like)
            .max(self.packing.bound(&items))
    }

    /// `total`, still to build `todo`: the least work of each (exact when tree-like).
    pub fn total(&self, todo: &[u32], tree_like: bool) -> f64 {
        let table = if tree_like {
            &self.work
        } else {
            &self.own_work
        };
        todo.iter().map(|&v| table[v as usize]).sum()
    }
}

impl Bounds {
    /// `makespan`: the earliest the root can be finished, given when each agent is `free`
    /// (never before now) and the subassemblies available or running until a time
    /// (`seeds`), relaxing agent conflicts: an action waits for its inputs and for all the
    /// work below them poured into the agents' free time. When tree-like, also no sooner
    /// than the agents' capacity holds the least work still to do: an agent free only
    /// after the end adds no capacity (and no cost: it may stay idle), so this is
    /// water-filling, not (work + sum of free times) / K.
    ///
    /// Ways whose relaxed finish is certainly past `cutoff` are dropped on the way up (a
    /// subassembly ready at r is no sooner at the root than r + `to_root`), which leaves
    /// most of the graph unvisited when the question is only whether the bound passes the
    /// cutoff. Then ready times and work hold over the ways kept, and the real finish is
    /// no less than the smaller of the cutoff and what the ways kept give (`Cut::Some`).
    pub(crate) fn earliest_finish(
        &self,
        problem: &Problem,
        free: &[f64],
        seeds: impl Iterator<Item = (usize, f64)>,
        cutoff: f64,
    ) -> (f64, Cut) {
        let n = problem.subassemblies.len();
        let agent_free = free;
        let mut free = free.to_vec();
        free.sort_by(f64::total_cmp);
        let now = free.first().copied().unwrap_or(0.0);
        let (mut ready, mut work) = (vec![f64::INFINITY; n], vec![f64::INFINITY; n]);
        let mut cut = Cut::None;
        // Subassemblies reached, a bit each by rank, taken lowest first. Producers come
        // before consumers, so an action met at its last input finds every input final,
        // and an output it reaches ranks above and is taken later.
        let mut reached = vec![0u64; n.div_ceil(64)];
        let reach = |reached: &mut [u64], v: usize| {
            let r = problem.rank[v];
            reached[r / 64] |= 1 << (r % 64);
        };
        for (v, at) in seeds {
            (ready[v], work[v]) = (at, 0.0);
            reach(&mut reached, v);
        }
        if !problem.tree_like {
            // Atomic parts are never used up.
            for v in (0..n).filter(|&v| problem.is_atomic(v)) {
                (ready[v], work[v]) = (now, 0.0);
                reach(&mut reached, v);
            }
        }
        for word in 0..reached.len() {
            while reached[word] != 0 {
                let bit = reached[word].trailing_zeros() as usize;
                reached[word] &= reached[word] - 1;
                let (first, last) = self.after_input[self.node_at_rank[word * 64 + bit] as usize];
                for action in &self.by_rank[first as usize..last as usize] {
                    let inputs =
                        &self.ranked_inputs[action.inputs.0 as usize..action.inputs.1 as usize];
                    let below: f64 = inputs.iter().map(|&u| work[u as usize]).sum();
                    if !below.is_finite() {
                        continue;
                    }
                    let inputs_ready = inputs.iter().map(|&u| ready[u as usize]);
                    let end = self.relaxed_end(
                        problem.tree_like,
                        action,
                        &free,
                        agent_free,
                        inputs_ready,
                        below,
                    );
                    let out = action.output as usize;
                    if end + self.to_root[out] > cutoff {
                        cut = Cut::Some;
                        continue;
                    }
                    if work[out].is_infinite() {
                        reach(&mut reached, out);
                    }
                    ready[out] = ready[out].min(end);
                    work[out] = work[out].min(action.work + below);
                }
            }
        }
        let root = problem.root;
        let capacity = if problem.tree_like {
            fill(&free, work[root])
        } else {
            0.0
        };
        (ready[root].max(capacity), cut)
    }

    /// When `action` ends at the earliest in [`Bounds::earliest_finish`]'s relaxation: after
    /// its inputs are ready and the work `below` them is poured into the agents' free time
    /// (sorted in `free`), and no sooner than one of its agents is free (`agent_free`, by
    /// agent) plus its duration. Work below may count a shared subassembly twice unless
    /// `tree_like`, so only then does it delay the start.
    fn relaxed_end(
        &self,
        tree_like: bool,
        action: &RankedAction,
        free: &[f64],
        agent_free: &[f64],
        inputs_ready: impl Iterator<Item = f64>,
        below: f64,
    ) -> f64 {
        let now = free.first().copied().unwrap_or(0.0);
        let spread = if tree_like { fill(free, below) } else { now };
        let start = inputs_ready.fold(spread, f64::max);
        let latest_free = free.last().copied().unwrap_or(0.0);
        if start >= latest_free {
            return start + action.duration;
        }
        // The action's agent must be free too (its helper is left out).
        let efforts = &self.ranked_efforts[action.efforts.0 as usize..action.efforts.1 as usize];
        efforts
            .iter()
            .map(|&(w, d)| start.max(agent_free[w]) + d)
            .fold(f64::INFINITY, f64::min)
    }

    /// How far past what is asked a refined `makespan` bound is worth computing exactly:
    /// the next whole second when every time is whole (no cost lies between), otherwise
    /// the least action's duration.
    pub(crate) fn lift(&self) -> f64 {
        if self.whole_seconds {
            return 1.0;
        }
        self.action_duration
            .iter()
            .copied()
            .filter(|&d| d > 0.0)
            .fold(f64::INFINITY, f64::min)
    }
}

/// The least sum of durations on a way up from each subassembly to the root, through
/// consumers, top down; 0 for one whose parts are not all the root's. All 0 unless the
/// problem is tree-like and every action's output is exactly its inputs' parts: an
/// output with a part from nowhere can make a piece holding that part unneeded.
fn to_root(problem: &Problem, action_duration: &[f64]) -> Vec<f64> {
    let n = problem.subassemblies.len();
    let size = |v: usize| problem.subassemblies[v].parts.len();
    let parts_add_up = problem
        .actions
        .iter()
        .all(|a| a.inputs.iter().map(|&u| size(u)).sum::<usize>() == size(a.output));
    if !problem.tree_like || !parts_add_up {
        return vec![0.0; n];
    }
    let root_parts = &problem.subassemblies[problem.root].parts;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&v| std::cmp::Reverse(problem.rank[v]));
    let mut up = vec![f64::INFINITY; n];
    up[problem.root] = 0.0;
    for v in order {
        let within = problem.subassemblies[v]
            .parts
            .iter()
            .all(|p| root_parts.binary_search(p).is_ok());
        if !within {
            up[v] = 0.0;
            continue;
        }
        for &a in &problem.consumers[v] {
            let via = action_duration[a] + up[problem.actions[a].output];
            up[v] = up[v].min(via);
        }
    }
    up
}

/// Whether every finite cost, hand-over and release time is a whole number of seconds.
fn whole_seconds(problem: &Problem) -> bool {
    let whole = |x: &f64| x.fract() == 0.0;
    problem.release.iter().all(whole)
        && problem
            .actions
            .iter()
            .all(|a| a.cost.iter().flatten().all(whole) && a.handover.iter().flatten().all(whole))
}

/// The earliest time by which agents free at the `free` times (sorted) can have done
/// `work` between them: water-filling, the earliest-free agents first. An agent free only
/// after that time takes no part.
pub fn fill(free: &[f64], work: f64) -> f64 {
    let mut before = 0.0;
    for (k, &f) in free.iter().enumerate() {
        before += f;
        let level = (work + before) / (k + 1) as f64;
        if free.get(k + 1).is_none_or(|&next| level <= next) {
            return level;
        }
    }
    work
}
