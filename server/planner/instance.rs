//! The instance file (docs/planner.md, the instance file): its JSON model and its
//! validation into a
//! [`Problem`]. Every refusal names the culprit: the node, action or agent at fault.
//! It owns no search.

use std::collections::{BTreeMap, HashMap};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::problem::{Action, Problem, Subassembly};

/// A planning problem as it travels in JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instance {
    pub agents: Vec<String>,
    pub nodes: Vec<NodeSpec>,
    pub root: String,
    pub actions: Vec<ActionSpec>,
    /// Time each named agent is busy until (`makespan` only); others are free at 0.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub release: BTreeMap<String, f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    pub id: String,
    pub parts: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionSpec {
    pub id: String,
    pub output: String,
    pub inputs: Vec<String>,
    /// Seconds per agent; `null` (or a missing agent) means it cannot do the action.
    pub cost: BTreeMap<String, Option<f64>>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub handover: BTreeMap<String, f64>,
}

#[derive(Debug, Error, PartialEq)]
pub enum InstanceError {
    #[error("not a valid instance file: {0}")]
    Json(String),
    #[error("the instance has no agents")]
    NoAgents,
    #[error("the instance has {0} agents; the planner handles at most 64")]
    TooManyAgents(usize),
    #[error("agent {0:?} is listed twice")]
    DuplicateAgent(String),
    #[error("node {0:?} is listed twice")]
    DuplicateNode(String),
    #[error("node {0:?} has no parts")]
    EmptyNode(String),
    #[error("action {0:?} is listed twice")]
    DuplicateAction(String),
    #[error("the root {0:?} is not a known node")]
    UnknownRoot(String),
    #[error("action {action:?} names unknown node {node:?}")]
    UnknownNode { action: String, node: String },
    #[error("action {action:?} names unknown agent {agent:?}")]
    UnknownAgent { action: String, agent: String },
    #[error("release time names unknown agent {0:?}")]
    UnknownReleaseAgent(String),
    #[error("action {action:?} produces atomic node {node:?}, which exists from the start")]
    AtomicOutput { action: String, node: String },
    #[error("action {0:?} has no inputs")]
    NoInputs(String),
    #[error("action {action:?} gives agent {agent:?} a negative time")]
    NegativeTime { action: String, agent: String },
    #[error(
        "action {action:?} gives agent {agent:?} a hand-over of 0 seconds; a hand-over takes time, leave it out if there is none"
    )]
    InstantHandover { action: String, agent: String },
    #[error("agent {0:?} has a negative release time")]
    NegativeRelease(String),
    #[error("node {0:?} is part of a cycle")]
    Cycle(String),
    #[error("there is no way to build the root {root:?} with finite cost: {culprit:?} {why}")]
    NoFiniteWay {
        root: String,
        /// The first subassembly, from the root down, that nothing can make.
        culprit: String,
        why: &'static str,
    },
}

impl Instance {
    pub fn from_json(text: &str) -> Result<Instance, InstanceError> {
        serde_json::from_str(text).map_err(|e| InstanceError::Json(e.to_string()))
    }

    pub fn to_json(&self) -> String {
        // Serializing plain strings, vectors and maps of numbers cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Checks the instance and builds the indexed problem the searches use.
    pub fn validate(&self) -> Result<Problem, InstanceError> {
        if self.agents.is_empty() {
            return Err(InstanceError::NoAgents);
        }
        if self.agents.len() > 64 {
            return Err(InstanceError::TooManyAgents(self.agents.len()));
        }
        let agent_index = index_of(&self.agents, InstanceError::DuplicateAgent)?;
        let node_ids: Vec<String> = self.nodes.iter().map(|n| n.id.clone()).collect();
        let node_index = index_of(&node_ids, InstanceError::DuplicateNode)?;
        let action_ids: Vec<String> = self.actions.iter().map(|a| a.id.clone()).collect();
        index_of(&action_ids, InstanceError::DuplicateAction)?;
        let subassemblies = self.subassemblies()?;
        let root = *node_index
            .get(&self.root)
            .ok_or_else(|| InstanceError::UnknownRoot(self.root.clone()))?;
        let mut release = vec![0.0; self.agents.len()];
        for (agent, &time) in &self.release {
            let w = *agent_index
                .get(agent)
                .ok_or_else(|| InstanceError::UnknownReleaseAgent(agent.clone()))?;
            if time < 0.0 {
                return Err(InstanceError::NegativeRelease(agent.clone()));
            }
            release[w] = time;
        }
        let actions = self
            .actions
            .iter()
            .map(|spec| spec.resolve(&node_index, &agent_index, &subassemblies))
            .collect::<Result<Vec<_>, _>>()?;
        let mut producers = vec![Vec::new(); subassemblies.len()];
        let mut consumers = vec![Vec::new(); subassemblies.len()];
        for (a, action) in actions.iter().enumerate() {
            producers[action.output].push(a);
            for &input in &action.inputs {
                consumers[input].push(a);
            }
        }
        let tree_like = actions.iter().all(|a| a.splits_parts(&subassemblies));
        let mut problem = Problem {
            agents: self.agents.clone(),
            release,
            subassemblies,
            root,
            actions,
            producers,
            consumers,
            rank: Vec::new(),
            tree_like,
        };
        problem.rank = topological_rank(&problem)?;
        let buildable = problem.buildable();
        if !buildable[root] {
            let (culprit, why) = dead_end(&problem, &buildable);
            return Err(InstanceError::NoFiniteWay {
                root: self.root.clone(),
                culprit: problem.subassemblies[culprit].id.clone(),
                why,
            });
        }
        Ok(problem)
    }

    fn subassemblies(&self) -> Result<Vec<Subassembly>, InstanceError> {
        let mut part_index: HashMap<&str, u32> = HashMap::new();
        self.nodes
            .iter()
            .map(|node| {
                if node.parts.is_empty() {
                    return Err(InstanceError::EmptyNode(node.id.clone()));
                }
                let mut parts: Vec<u32> = node
                    .parts
                    .iter()
                    .map(|p| {
                        let next = part_index.len() as u32;
                        *part_index.entry(p.as_str()).or_insert(next)
                    })
                    .collect();
                parts.sort_unstable();
                parts.dedup();
                Ok(Subassembly {
                    id: node.id.clone(),
                    parts,
                })
            })
            .collect()
    }
}

impl ActionSpec {
    fn resolve(
        &self,
        nodes: &HashMap<String, usize>,
        agents: &HashMap<String, usize>,
        subassemblies: &[Subassembly],
    ) -> Result<Action, InstanceError> {
        let node = |id: &String| {
            nodes
                .get(id)
                .copied()
                .ok_or_else(|| InstanceError::UnknownNode {
                    action: self.id.clone(),
                    node: id.clone(),
                })
        };
        let output = node(&self.output)?;
        if subassemblies[output].parts.len() == 1 {
            return Err(InstanceError::AtomicOutput {
                action: self.id.clone(),
                node: self.output.clone(),
            });
        }
        if self.inputs.is_empty() {
            return Err(InstanceError::NoInputs(self.id.clone()));
        }
        let inputs = self
            .inputs
            .iter()
            .map(node)
            .collect::<Result<Vec<_>, _>>()?;
        let per_agent = |map: Vec<(&String, Option<f64>)>| {
            let mut times = vec![None; agents.len()];
            for (agent, time) in map {
                let w = *agents
                    .get(agent)
                    .ok_or_else(|| InstanceError::UnknownAgent {
                        action: self.id.clone(),
                        agent: agent.clone(),
                    })?;
                if time.is_some_and(|t| t < 0.0) {
                    return Err(InstanceError::NegativeTime {
                        action: self.id.clone(),
                        agent: agent.clone(),
                    });
                }
                times[w] = time;
            }
            Ok(times)
        };
        let cost = per_agent(self.cost.iter().map(|(w, &c)| (w, c)).collect())?;
        let handover = per_agent(self.handover.iter().map(|(w, &h)| (w, Some(h))).collect())?;
        // A real hand-over takes time; one of none would free its helper at the moment it
        // began, which the makespan search's order of starts does not provide for.
        if let Some((agent, _)) = self.handover.iter().find(|(_, h)| **h == 0.0) {
            return Err(InstanceError::InstantHandover {
                action: self.id.clone(),
                agent: agent.clone(),
            });
        }
        Ok(Action {
            id: self.id.clone(),
            output,
            inputs,
            cost,
            handover,
        })
    }
}

/// Where an unbuildable root's trouble starts: walking down from the root through the
/// inputs that cannot be built, the first subassembly no action with an able agent makes
/// (there is one: atomic subassemblies are always there, and the graph has no cycle).
fn dead_end(problem: &Problem, buildable: &[bool]) -> (usize, &'static str) {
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

fn index_of(
    names: &[String],
    duplicate: fn(String) -> InstanceError,
) -> Result<HashMap<String, usize>, InstanceError> {
    let mut index = HashMap::with_capacity(names.len());
    for (i, name) in names.iter().enumerate() {
        if index.insert(name.clone(), i).is_some() {
            return Err(duplicate(name.clone()));
        }
    }
    Ok(index)
}

/// Kahn's algorithm over input -> output edges; a leftover node lies on or after a cycle.
fn topological_rank(problem: &Problem) -> Result<Vec<usize>, InstanceError> {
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
