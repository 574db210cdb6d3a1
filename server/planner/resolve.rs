//! The one validation of an instance (docs/planner.md, the instance file) into a
//! [`Problem`], over its borrowed view (`view`): the agents and nodes become a catalog, each
//! action is resolved against it (as it is read, or afterwards), then the graph is
//! checked. Every refusal names the culprit: the node, action or agent at fault. It owns
//! no search.

use std::borrow::Cow;
use std::fmt;

use hashbrown::{HashMap, HashSet};
use serde::de::{DeserializeSeed, SeqAccess, Visitor};

use super::instance::InstanceError;
use super::problem::{Action, Problem, Subassembly};
use super::view::{ActionView, Actions, Borrowed, InstanceView, NodeView};

/// What an action is resolved against: the agents, and the nodes by name with their parts.
pub(crate) struct Catalog<'a> {
    agents: Vec<Cow<'a, str>>,
    nodes: HashMap<Cow<'a, str>, usize>,
    subassemblies: Vec<Subassembly>,
}

impl<'a> Catalog<'a> {
    pub(crate) fn new(
        agents: &[Cow<'a, str>],
        nodes: &[NodeView<'a>],
    ) -> Result<Catalog<'a>, InstanceError> {
        if agents.is_empty() {
            return Err(InstanceError::NoAgents);
        }
        if agents.len() > 64 {
            return Err(InstanceError::TooManyAgents(agents.len()));
        }
        // At most 64 agents: a scan finds one faster than hashing its name.
        if let Some((_, twice)) =
            (agents.iter().enumerate()).find(|(i, a)| agents[..*i].contains(a))
        {
            return Err(InstanceError::DuplicateAgent(twice.to_string()));
        }
        let mut index = HashMap::with_capacity(nodes.len());
        for (i, node) in nodes.iter().enumerate() {
            if index.insert(node.id.clone(), i).is_some() {
                return Err(InstanceError::DuplicateNode(node.id.to_string()));
            }
        }
        Ok(Catalog {
            agents: agents.to_vec(),
            nodes: index,
            subassemblies: subassemblies(nodes)?,
        })
    }

    fn agent(&self, name: &str) -> Option<usize> {
        self.agents.iter().position(|a| a == name)
    }

    fn node(&self, name: &str) -> Option<usize> {
        self.nodes.get(name).copied()
    }

    fn resolve(&self, view: &ActionView) -> Result<Action, InstanceError> {
        let node = |id: &Cow<str>| {
            self.node(id).ok_or_else(|| InstanceError::UnknownNode {
                action: view.id.to_string(),
                node: id.to_string(),
            })
        };
        let output = node(&view.output)?;
        if self.subassemblies[output].parts.len() == 1 {
            return Err(InstanceError::AtomicOutput {
                action: view.id.to_string(),
                node: view.output.to_string(),
            });
        }
        if view.inputs.is_empty() {
            return Err(InstanceError::NoInputs(view.id.to_string()));
        }
        let inputs = (view.inputs.iter())
            .map(|input| node(&input.0))
            .collect::<Result<Vec<_>, _>>()?;
        let per_agent = |pairs: &mut dyn Iterator<Item = (&Cow<str>, Option<f64>)>| {
            let mut times = vec![None; self.agents.len()];
            for (agent, time) in pairs {
                let w = self
                    .agent(agent)
                    .ok_or_else(|| InstanceError::UnknownAgent {
                        action: view.id.to_string(),
                        agent: agent.to_string(),
                    })?;
                if time.is_some_and(|t| t < 0.0) {
                    return Err(InstanceError::NegativeTime {
                        action: view.id.to_string(),
                        agent: agent.to_string(),
                    });
                }
                times[w] = time;
            }
            Ok(times)
        };
        let cost = per_agent(&mut view.cost.0.iter().map(|(w, c)| (&w.0, *c)))?;
        let handover = match view.handover.is_empty() {
            true => Vec::new(),
            false => per_agent(&mut view.handover.0.iter().map(|(w, h)| (&w.0, Some(*h))))?,
        };
        // A real hand-over takes time; one of none would free its helper at the moment it
        // began, which the makespan search's order of starts does not provide for.
        if let Some((Borrowed(agent), _)) = view.handover.0.iter().find(|(_, h)| *h == 0.0) {
            return Err(InstanceError::InstantHandover {
                action: view.id.to_string(),
                agent: agent.to_string(),
            });
        }
        Ok(Action {
            id: view.id.to_string(),
            output,
            inputs,
            cost,
            handover,
        })
    }
}

/// The nodes as subassemblies, each part named by its index.
fn subassemblies(nodes: &[NodeView]) -> Result<Vec<Subassembly>, InstanceError> {
    let mut part_index: HashMap<&str, u32> = HashMap::new();
    (nodes.iter())
        .map(|node| {
            if node.parts.is_empty() {
                return Err(InstanceError::EmptyNode(node.id.to_string()));
            }
            let mut parts: Vec<u32> = (node.parts.iter())
                .map(|p| {
                    let next = part_index.len() as u32;
                    *part_index.entry(p).or_insert(next)
                })
                .collect();
            parts.sort_unstable();
            parts.dedup();
            Ok(Subassembly {
                id: node.id.to_string(),
                parts,
            })
        })
        .collect()
}

/// Actions resolved one by one, in the order written. The first action named twice and
/// the first refusal are kept, not returned at once, so that validation says them in its
/// own order (and a reading error further on still comes first).
pub(crate) struct Resolver<'a> {
    catalog: Catalog<'a>,
    actions: Vec<Action>,
    ids: HashSet<Cow<'a, str>>,
    twice: Option<String>,
    refused: Option<InstanceError>,
}

impl<'a> Resolver<'a> {
    pub(crate) fn new(catalog: Catalog<'a>) -> Resolver<'a> {
        Resolver {
            catalog,
            actions: Vec::new(),
            ids: HashSet::new(),
            twice: None,
            refused: None,
        }
    }

    fn take(&mut self, view: &ActionView<'a>) {
        if !self.ids.insert(view.id.clone()) && self.twice.is_none() {
            self.twice = Some(view.id.to_string());
        }
        if self.refused.is_none() {
            match self.catalog.resolve(view) {
                Ok(action) => self.actions.push(action),
                Err(refusal) => self.refused = Some(refusal),
            }
        }
    }
}

/// Reads the list of actions, resolving each as it comes.
impl<'de> DeserializeSeed<'de> for Resolver<'de> {
    type Value = Resolver<'de>;

    fn deserialize<D: serde::Deserializer<'de>>(self, deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for Resolver<'de> {
    type Value = Resolver<'de>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a list of actions")
    }

    fn visit_seq<S: SeqAccess<'de>>(mut self, mut seq: S) -> Result<Self, S::Error> {
        while let Some(view) = seq.next_element::<ActionView<'de>>()? {
            self.take(&view);
        }
        Ok(self)
    }
}

impl InstanceView<'_> {
    /// Checks the instance and builds the indexed problem the searches use.
    pub(crate) fn validate(self) -> Result<Problem, InstanceError> {
        let resolver = match self.actions {
            Actions::Resolved(resolver) => *resolver,
            Actions::Read(views) => {
                let mut resolver = Resolver::new(Catalog::new(&self.agents, &self.nodes)?);
                views.iter().for_each(|view| resolver.take(view));
                resolver
            }
        };
        if let Some(twice) = resolver.twice {
            return Err(InstanceError::DuplicateAction(twice));
        }
        let catalog = resolver.catalog;
        let root = (catalog.node(&self.root))
            .ok_or_else(|| InstanceError::UnknownRoot(self.root.to_string()))?;
        let mut release = vec![0.0; catalog.agents.len()];
        for (Borrowed(agent), time) in self.release.0.iter() {
            let w = (catalog.agent(agent))
                .ok_or_else(|| InstanceError::UnknownReleaseAgent(agent.to_string()))?;
            if *time < 0.0 {
                return Err(InstanceError::NegativeRelease(agent.to_string()));
            }
            release[w] = *time;
        }
        if let Some(refusal) = resolver.refused {
            return Err(refusal);
        }
        let (subassemblies, actions) = (catalog.subassemblies, resolver.actions);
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
            agents: self.agents.iter().map(|a| a.to_string()).collect(),
            release,
            subassemblies,
            root,
            actions,
            producers,
            consumers,
            rank: Vec::new(),
            tree_like,
        };
        problem.rank = problem.topological_rank()?;
        let buildable = problem.buildable();
        if !buildable[root] {
            let (culprit, why) = problem.dead_end(&buildable);
            return Err(InstanceError::NoFiniteWay {
                root: self.root.to_string(),
                culprit: problem.subassemblies[culprit].id.clone(),
                why,
            });
        }
        Ok(problem)
    }
}
