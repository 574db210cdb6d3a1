//! The one validation of an instance (docs/planner.md, the instance file) into a [`Problem`], over a
//! borrowed view of it: read straight from JSON text (names borrowed from the text, each
//! object of costs as its pairs, so a file of 28,501 actions is read without a map or a
//! string per cost) or taken from a parsed [`Instance`]. Every refusal names the
//! culprit: the node, action or agent at fault. It owns no search.

use std::borrow::Cow;
use std::collections::{HashMap, HashSet};
use std::fmt;

use serde::Deserialize;
use serde::de::{MapAccess, SeqAccess, Visitor};

use super::instance::{Instance, InstanceError};
use super::problem::{Action, Problem, Subassembly};

/// An instance as validation reads it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InstanceView<'a> {
    #[serde(borrow)]
    pub agents: Vec<Cow<'a, str>>,
    #[serde(borrow)]
    pub nodes: Vec<NodeView<'a>>,
    #[serde(borrow)]
    pub root: Cow<'a, str>,
    #[serde(borrow)]
    pub actions: Vec<ActionView<'a>>,
    #[serde(borrow, default)]
    pub release: Pairs<'a, f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NodeView<'a> {
    #[serde(borrow)]
    pub id: Cow<'a, str>,
    #[serde(borrow)]
    pub parts: Vec<Cow<'a, str>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ActionView<'a> {
    #[serde(borrow)]
    pub id: Cow<'a, str>,
    #[serde(borrow)]
    pub output: Cow<'a, str>,
    #[serde(borrow)]
    pub inputs: Few<Borrowed<'a>>,
    #[serde(borrow)]
    pub cost: Pairs<'a, Option<f64>>,
    #[serde(borrow, default)]
    pub handover: Pairs<'a, f64>,
}

/// Up to three items in place, any more on the heap: an action's inputs and costs are
/// short, and 28,501 actions should not mean 57,002 allocations to read and free (nor
/// should each action be so large that moving it costs more than they would).
pub(crate) struct Few<T> {
    inline: [Option<T>; 3],
    rest: Vec<T>,
}

impl<T> Default for Few<T> {
    fn default() -> Self {
        Few {
            inline: [const { None }; 3],
            rest: Vec::new(),
        }
    }
}

impl<T> Few<T> {
    fn push(&mut self, item: T) {
        match self.inline.iter_mut().find(|slot| slot.is_none()) {
            Some(slot) => *slot = Some(item),
            None => self.rest.push(item),
        }
    }

    pub(crate) fn iter(&self) -> impl Iterator<Item = &T> {
        self.inline.iter().flatten().chain(&self.rest)
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.inline[0].is_none()
    }
}

impl<T> FromIterator<T> for Few<T> {
    fn from_iter<I: IntoIterator<Item = T>>(items: I) -> Self {
        let mut few = Few::default();
        items.into_iter().for_each(|item| few.push(item));
        few
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Few<T> {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct FewVisitor<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for FewVisitor<T> {
            type Value = Few<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a list")
            }
            fn visit_seq<S: SeqAccess<'de>>(self, mut seq: S) -> Result<Few<T>, S::Error> {
                let mut few = Few::default();
                while let Some(item) = seq.next_element()? {
                    few.push(item);
                }
                Ok(few)
            }
        }
        deserializer.deserialize_seq(FewVisitor(std::marker::PhantomData))
    }
}

/// A JSON object of names to values, as its pairs in the order written (a name written
/// twice counts as its last value, as a map would have it).
pub(crate) struct Pairs<'a, V>(pub Few<(Borrowed<'a>, V)>);

impl<V> Pairs<'_, V> {
    pub(crate) fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl<V> Default for Pairs<'_, V> {
    fn default() -> Self {
        Pairs(Few::default())
    }
}

impl<'de: 'a, 'a, V: Deserialize<'de>> Deserialize<'de> for Pairs<'a, V> {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct PairsVisitor<V>(std::marker::PhantomData<V>);
        impl<'de, V: Deserialize<'de>> Visitor<'de> for PairsVisitor<V> {
            type Value = Pairs<'de, V>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map of agent names to numbers")
            }
            fn visit_map<M: MapAccess<'de>>(self, mut map: M) -> Result<Self::Value, M::Error> {
                let mut pairs = Few::default();
                while let Some(pair) = map.next_entry::<Borrowed<'de>, V>()? {
                    pairs.push(pair);
                }
                Ok(Pairs(pairs))
            }
        }
        deserializer.deserialize_map(PairsVisitor(std::marker::PhantomData))
    }
}

/// A name borrowed from the text where it has no escapes.
pub(crate) struct Borrowed<'a>(pub Cow<'a, str>);

impl<'de: 'a, 'a> Deserialize<'de> for Borrowed<'a> {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Name<'a>(#[serde(borrow)] Cow<'a, str>);
        Name::deserialize(deserializer).map(|n| Borrowed(n.0))
    }
}

impl<'a> InstanceView<'a> {
    pub(crate) fn from_json(text: &'a str) -> Result<InstanceView<'a>, InstanceError> {
        serde_json::from_str(text).map_err(|e| InstanceError::Json(e.to_string()))
    }

    /// A view of a parsed instance, borrowing its names.
    pub(crate) fn of(instance: &'a Instance) -> InstanceView<'a> {
        let name = |s: &'a String| Cow::Borrowed(s.as_str());
        let borrowed = |s: &'a String| Borrowed(Cow::Borrowed(s.as_str()));
        InstanceView {
            agents: instance.agents.iter().map(name).collect(),
            nodes: (instance.nodes.iter())
                .map(|n| NodeView {
                    id: name(&n.id),
                    parts: n.parts.iter().map(name).collect(),
                })
                .collect(),
            root: name(&instance.root),
            actions: (instance.actions.iter())
                .map(|a| ActionView {
                    id: name(&a.id),
                    output: name(&a.output),
                    inputs: a.inputs.iter().map(borrowed).collect(),
                    cost: Pairs(a.cost.iter().map(|(w, &c)| (borrowed(w), c)).collect()),
                    handover: Pairs(a.handover.iter().map(|(w, &h)| (borrowed(w), h)).collect()),
                })
                .collect(),
            release: Pairs(
                (instance.release.iter())
                    .map(|(w, &r)| (borrowed(w), r))
                    .collect(),
            ),
        }
    }

    /// Checks the instance and builds the indexed problem the searches use.
    pub(crate) fn validate(&self) -> Result<Problem, InstanceError> {
        if self.agents.is_empty() {
            return Err(InstanceError::NoAgents);
        }
        if self.agents.len() > 64 {
            return Err(InstanceError::TooManyAgents(self.agents.len()));
        }
        // At most 64 agents: a scan finds one faster than hashing its name.
        if let Some(twice) = (self.agents.iter().enumerate())
            .find(|(i, a)| self.agents[..*i].contains(a))
            .map(|(_, a)| a)
        {
            return Err(InstanceError::DuplicateAgent(twice.to_string()));
        }
        let agent_index = Agents(&self.agents);
        let node_index = index_of(
            self.nodes.iter().map(|n| &n.id),
            InstanceError::DuplicateNode,
        )?;
        let mut action_ids = HashSet::with_capacity(self.actions.len());
        if let Some(twice) = (self.actions.iter()).find(|a| !action_ids.insert(&*a.id)) {
            return Err(InstanceError::DuplicateAction(twice.id.to_string()));
        }
        let subassemblies = self.subassemblies()?;
        let root = *node_index
            .get(&*self.root)
            .ok_or_else(|| InstanceError::UnknownRoot(self.root.to_string()))?;
        let mut release = vec![0.0; self.agents.len()];
        for (Borrowed(agent), time) in self.release.0.iter() {
            let w = agent_index
                .get(agent)
                .ok_or_else(|| InstanceError::UnknownReleaseAgent(agent.to_string()))?;
            if *time < 0.0 {
                return Err(InstanceError::NegativeRelease(agent.to_string()));
            }
            release[w] = *time;
        }
        let actions = (self.actions.iter())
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

    fn subassemblies(&self) -> Result<Vec<Subassembly>, InstanceError> {
        let mut part_index: HashMap<&str, u32> = HashMap::new();
        (self.nodes.iter())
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
}

impl ActionView<'_> {
    fn resolve(
        &self,
        nodes: &HashMap<&str, usize>,
        agents: &Agents,
        subassemblies: &[Subassembly],
    ) -> Result<Action, InstanceError> {
        let node = |id: &Cow<str>| {
            nodes
                .get(&**id)
                .copied()
                .ok_or_else(|| InstanceError::UnknownNode {
                    action: self.id.to_string(),
                    node: id.to_string(),
                })
        };
        let output = node(&self.output)?;
        if subassemblies[output].parts.len() == 1 {
            return Err(InstanceError::AtomicOutput {
                action: self.id.to_string(),
                node: self.output.to_string(),
            });
        }
        if self.inputs.is_empty() {
            return Err(InstanceError::NoInputs(self.id.to_string()));
        }
        let inputs = (self.inputs.iter())
            .map(|input| node(&input.0))
            .collect::<Result<Vec<_>, _>>()?;
        let per_agent = |pairs: &mut dyn Iterator<Item = (&Cow<str>, Option<f64>)>| {
            let mut times = vec![None; agents.0.len()];
            for (agent, time) in pairs {
                let w = agents
                    .get(agent)
                    .ok_or_else(|| InstanceError::UnknownAgent {
                        action: self.id.to_string(),
                        agent: agent.to_string(),
                    })?;
                if time.is_some_and(|t| t < 0.0) {
                    return Err(InstanceError::NegativeTime {
                        action: self.id.to_string(),
                        agent: agent.to_string(),
                    });
                }
                times[w] = time;
            }
            Ok(times)
        };
        let cost = per_agent(&mut self.cost.0.iter().map(|(w, c)| (&w.0, *c)))?;
        let handover = match self.handover.is_empty() {
            true => Vec::new(),
            false => per_agent(&mut self.handover.0.iter().map(|(w, h)| (&w.0, Some(*h))))?,
        };
        // A real hand-over takes time; one of none would free its helper at the moment it
        // began, which the makespan search's order of starts does not provide for.
        if let Some((Borrowed(agent), _)) = self.handover.0.iter().find(|(_, h)| *h == 0.0) {
            return Err(InstanceError::InstantHandover {
                action: self.id.to_string(),
                agent: agent.to_string(),
            });
        }
        Ok(Action {
            id: self.id.to_string(),
            output,
            inputs,
            cost,
            handover,
        })
    }
}

/// The agents' names, found by a scan.
struct Agents<'v, 'a>(&'v [Cow<'a, str>]);

impl Agents<'_, '_> {
    fn get(&self, name: &str) -> Option<usize> {
        self.0.iter().position(|a| a == name)
    }
}

fn index_of<'n>(
    names: impl Iterator<Item = &'n Cow<'n, str>>,
    duplicate: fn(String) -> InstanceError,
) -> Result<HashMap<&'n str, usize>, InstanceError> {
    let mut index = HashMap::new();
    for (i, name) in names.enumerate() {
        if index.insert(&**name, i).is_some() {
            return Err(duplicate(name.to_string()));
        }
    }
    Ok(index)
}
