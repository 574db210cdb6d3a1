//! The validated planning problem: agents, subassemblies and actions by index, with the
//! derived tables every search needs (producers, consumers, topological rank, durations)
//! and the graph checks validation asks of it (a cycle, where an unbuildable root's
//! trouble starts). It owns no search and no I/O; `view` is the only way to build one.

use super::instance::InstanceError;

/// A subassembly (an OR node). Atomic subassemblies have one part.
#[derive(Debug, Clone)]
pub struct Subassembly {
    pub id: String,
    /// Indices into the problem's part list, sorted.
    pub parts: Vec<u32>,
}

/// An assembly action (an AND node): joins its inputs into its output.
#[derive(Debug, Clone)]
pub struct Action {
    pub id: String,
    pub output: usize,
    pub inputs: Vec<usize>,
    /// Seconds per agent; `None` means the agent cannot do it.
    pub cost: Vec<Option<f64>>,
    /// Seconds of hand-over another agent must give first, per agent doing the action;
    /// empty when no agent needs one (most actions: nothing to allocate then).
    pub handover: Vec<Option<f64>>,
}

impl Action {
    /// Whether the action's inputs have pairwise disjoint parts, all within the output's.
    /// Part lists are sorted, so each check is a walk, with nothing allocated (it runs
    /// once per action of files of hundreds of thousands).
    pub fn splits_parts(&self, subassemblies: &[Subassembly]) -> bool {
        let output = &subassemblies[self.output].parts;
        let parts = |u: usize| subassemblies[u].parts.as_slice();
        let within =
            (self.inputs.iter()).all(|&u| parts(u).iter().all(|p| output.binary_search(p).is_ok()));
        within
            && (self.inputs.iter().enumerate()).all(|(i, &u)| {
                self.inputs[..i]
                    .iter()
                    .all(|&v| disjoint(parts(u), parts(v)))
            })
    }
}

/// Whether two sorted lists share no item.
fn disjoint(a: &[u32], b: &[u32]) -> bool {
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => return false,
        }
    }
    true
}

/// How an agent does an action: its own time and the hand-over it needs first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Effort {
    /// Time the doing agent is busy: hand-over plus its own cost.
    pub duration: f64,
    /// Time the helping agent is busy, when a hand-over is needed.
    pub handover: Option<f64>,
}

impl Effort {
    /// Agent-seconds spent: the doer's time plus the helper's.
    pub fn work(&self) -> f64 {
        self.duration + self.handover.unwrap_or(0.0)
    }
    /// Agents occupied at the start: one, or two with a hand-over.
    pub fn agents(&self) -> usize {
        1 + usize::from(self.handover.is_some())
    }
}

/// A validated problem. Every index in it is in range and the graph is acyclic.
#[derive(Debug, Clone)]
pub struct Problem {
    pub agents: Vec<String>,
    /// Time each agent becomes free (the `makespan` objective's release times).
    pub release: Vec<f64>,
    pub subassemblies: Vec<Subassembly>,
    pub root: usize,
    pub actions: Vec<Action>,
    /// Actions producing each subassembly.
    pub producers: Vec<Vec<usize>>,
    /// Actions taking each subassembly as an input.
    pub consumers: Vec<Vec<usize>>,
    /// Position in a topological order: every input ranks below the output.
    pub rank: Vec<usize>,
    /// True when no plan can use one subassembly twice: every action's inputs have
    /// disjoint parts within the output's. Then a plan's subassemblies form a tree.
    pub tree_like: bool,
}

impl Problem {
    pub fn is_atomic(&self, node: usize) -> bool {
        self.subassemblies[node].parts.len() == 1
    }

    /// What agent `agent` spends doing `action`, or `None` if it cannot.
    pub fn effort(&self, action: usize, agent: usize) -> Option<Effort> {
        let act = &self.actions[action];
        let cost = act.cost[agent]?;
        match act.handover.get(agent).copied().flatten() {
            Some(_) if self.agents.len() < 2 => None,
            handover => Some(Effort {
                duration: cost + handover.unwrap_or(0.0),
                handover,
            }),
        }
    }

    /// The efforts of all agents able to do `action`, with the agent's index.
    pub fn efforts(&self, action: usize) -> impl Iterator<Item = (usize, Effort)> + '_ {
        (0..self.agents.len()).filter_map(move |w| self.effort(action, w).map(|e| (w, e)))
    }

    /// Least duration of `action` over all agents (infinite if nobody can do it).
    pub fn least_duration(&self, action: usize) -> f64 {
        self.efforts(action)
            .map(|(_, e)| e.duration)
            .fold(f64::INFINITY, f64::min)
    }

    /// Least agent-seconds of `action` over all agents.
    pub fn least_work(&self, action: usize) -> f64 {
        self.efforts(action)
            .map(|(_, e)| e.work())
            .fold(f64::INFINITY, f64::min)
    }

    /// Least duration times agents occupied, the share of a step's capacity it takes.
    pub fn least_slot_work(&self, action: usize) -> f64 {
        self.efforts(action)
            .map(|(_, e)| e.duration * e.agents() as f64)
            .fold(f64::INFINITY, f64::min)
    }

    /// Which subassemblies can be built with finite cost, in topological order.
    pub fn buildable(&self) -> Vec<bool> {
        let mut order: Vec<usize> = (0..self.subassemblies.len()).collect();
        order.sort_by_key(|&v| self.rank[v]);
        let mut can = vec![false; order.len()];
        for v in order {
            can[v] = self.is_atomic(v)
                || self.producers[v].iter().any(|&a| {
                    self.least_duration(a).is_finite()
                        && self.actions[a].inputs.iter().all(|&u| can[u])
                });
        }
        can
    }

    /// Where an unbuildable root's trouble starts: walking down from the root through the
    /// inputs that cannot be built, the first subassembly no action with an able agent makes
    /// (there is one: atomic subassemblies are always there, and the graph has no cycle).
    pub fn dead_end(&self, buildable: &[bool]) -> (usize, &'static str) {
        let problem = self;
        let mut queue = std::collections::VecDeque::from([problem.root]);
        let mut seen = vec![false; buildable.len()];
        while let Some(v) = queue.pop_front() {
            let able: Vec<usize> = problem.producers[v]
                .iter()
                .copied()
                .filter(|&a| problem.least_duration(a).is_finite())
                .collect();
            if problem.producers[v].is_empty() {
                return (v, "is made by no action");
            }
            if able.is_empty() {
                return (v, "is made only by actions no agent can do");
            }
            for a in able {
                for &u in &problem.actions[a].inputs {
                    if !buildable[u] && !std::mem::replace(&mut seen[u], true) {
                        queue.push_back(u);
                    }
                }
            }
        }
        (problem.root, "cannot be built")
    }

    /// Kahn's algorithm over input -> output edges; a leftover node lies on or after a cycle.
    pub fn topological_rank(&self) -> Result<Vec<usize>, InstanceError> {
        let problem = self;
        let n = problem.subassemblies.len();
        let mut waiting: Vec<usize> = problem.actions.iter().map(|a| a.inputs.len()).collect();
        let mut pending_producers: Vec<usize> = problem.producers.iter().map(Vec::len).collect();
        let mut ready: Vec<usize> = (0..n).filter(|&v| pending_producers[v] == 0).collect();
        let mut rank = vec![usize::MAX; n];
        let mut next = 0;
        while let Some(v) = ready.pop() {
            rank[v] = next;
            next += 1;
            for &a in &problem.consumers[v] {
                waiting[a] -= 1;
                if waiting[a] == 0 {
                    let out = problem.actions[a].output;
                    pending_producers[out] -= 1;
                    if pending_producers[out] == 0 {
                        ready.push(out);
                    }
                }
            }
        }
        let Some(mut v) = (0..n).find(|&v| rank[v] == usize::MAX) else {
            return Ok(rank);
        };
        // An unranked node has a producer with an unranked input; following such inputs
        // must come back to a node already seen, and that node lies on a cycle.
        let mut seen = vec![false; n];
        while !seen[v] {
            seen[v] = true;
            let unranked_input = problem.producers[v]
                .iter()
                .flat_map(|&a| problem.actions[a].inputs.iter().copied())
                .find(|&u| rank[u] == usize::MAX);
            match unranked_input {
                Some(u) => v = u,
                None => break,
            }
        }
        Err(InstanceError::Cycle(problem.subassemblies[v].id.clone()))
    }
}
