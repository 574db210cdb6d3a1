//! The validated planning problem: agents, subassemblies and actions by index, with the
//! derived tables every search needs (producers, consumers, topological rank, durations).
//! It owns no search and no I/O; `instance` is the only way to build one.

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
    /// Seconds of hand-over another agent must give first, per agent doing the action.
    pub handover: Vec<Option<f64>>,
}

impl Action {
    /// Whether the action's inputs have pairwise disjoint parts, all within the output's.
    pub fn splits_parts(&self, subassemblies: &[Subassembly]) -> bool {
        let output = &subassemblies[self.output].parts;
        let mut seen: Vec<u32> = Vec::new();
        for &input in &self.inputs {
            for part in &subassemblies[input].parts {
                if output.binary_search(part).is_err() || seen.contains(part) {
                    return false;
                }
                seen.push(*part);
            }
        }
        true
    }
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
        match act.handover[agent] {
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
}
