//! A borrowed view of an instance (docs/planner.md, the instance file), what validation
//! (`resolve`) reads: read straight from JSON text (names borrowed from the text, each
//! object of costs as its pairs, so a file of 28,501 actions is read without a map or a
//! string per cost) or taken from a parsed [`Instance`]. It owns no search.

use std::borrow::Cow;
use std::fmt;

use serde::Deserialize;
use serde::de::{self, MapAccess, SeqAccess, Visitor};

use super::instance::{Instance, InstanceError};
use super::resolve::{Catalog, Resolver};

/// An instance as validation reads it.
pub(crate) struct InstanceView<'a> {
    pub agents: Vec<Cow<'a, str>>,
    pub nodes: Vec<NodeView<'a>>,
    pub root: Cow<'a, str>,
    pub actions: Actions<'a>,
    pub release: Pairs<'a, f64>,
}

/// An instance's actions. When the agents and nodes come before them (as in every file
/// Tandem writes) each is resolved as it is read, so a file of 28,501 actions is never
/// held a second time as views (12 MB, a fifth of reading it); otherwise they are held
/// as read and validation resolves them.
pub(crate) enum Actions<'a> {
    Read(Vec<ActionView<'a>>),
    Resolved(Box<Resolver<'a>>),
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

const FIELDS: &[&str] = &["agents", "nodes", "root", "actions", "release"];

impl<'de: 'a, 'a> Deserialize<'de> for InstanceView<'a> {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct InstanceVisitor;
        impl<'de> Visitor<'de> for InstanceVisitor {
            type Value = InstanceView<'de>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an instance: agents, nodes, root and actions")
            }
            fn visit_map<M: MapAccess<'de>>(self, mut map: M) -> Result<Self::Value, M::Error> {
                let mut agents: Option<Vec<Cow<'de, str>>> = None;
                let mut nodes: Option<Vec<NodeView<'de>>> = None;
                let mut root = None;
                let mut actions = None;
                let mut release = None;
                while let Some(Borrowed(key)) = map.next_key::<Borrowed<'de>>()? {
                    match &*key {
                        "agents" => {
                            unseen(&agents, "agents")?;
                            let names: Vec<Borrowed<'de>> = map.next_value()?;
                            agents = Some(names.into_iter().map(|name| name.0).collect());
                        }
                        "nodes" => {
                            unseen(&nodes, "nodes")?;
                            nodes = Some(map.next_value()?);
                        }
                        "root" => {
                            unseen(&root, "root")?;
                            root = Some(map.next_value::<Borrowed<'de>>()?.0);
                        }
                        "release" => {
                            unseen(&release, "release")?;
                            release = Some(map.next_value()?);
                        }
                        "actions" => {
                            unseen(&actions, "actions")?;
                            let catalog = match (&agents, &nodes) {
                                (Some(agents), Some(nodes)) => Catalog::new(agents, nodes).ok(),
                                _ => None,
                            };
                            actions = Some(match catalog {
                                Some(catalog) => Actions::Resolved(Box::new(
                                    map.next_value_seed(Resolver::new(catalog))?,
                                )),
                                None => Actions::Read(map.next_value()?),
                            });
                        }
                        other => return Err(de::Error::unknown_field(other, FIELDS)),
                    }
                }
                Ok(InstanceView {
                    agents: agents.ok_or_else(|| de::Error::missing_field("agents"))?,
                    nodes: nodes.ok_or_else(|| de::Error::missing_field("nodes"))?,
                    root: root.ok_or_else(|| de::Error::missing_field("root"))?,
                    actions: actions.ok_or_else(|| de::Error::missing_field("actions"))?,
                    release: release.unwrap_or_default(),
                })
            }
        }
        deserializer.deserialize_struct("InstanceView", FIELDS, InstanceVisitor)
    }
}

/// Refuses a field written twice, as a derived reader does.
fn unseen<T, E: de::Error>(slot: &Option<T>, field: &'static str) -> Result<(), E> {
    match slot {
        Some(_) => Err(E::duplicate_field(field)),
        None => Ok(()),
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
            actions: Actions::Read(
                (instance.actions.iter())
                    .map(|a| ActionView {
                        id: name(&a.id),
                        output: name(&a.output),
                        inputs: a.inputs.iter().map(borrowed).collect(),
                        cost: Pairs(a.cost.iter().map(|(w, &c)| (borrowed(w), c)).collect()),
                        handover: Pairs(
                            a.handover.iter().map(|(w, &h)| (borrowed(w), h)).collect(),
                        ),
                    })
                    .collect(),
            ),
            release: Pairs(
                (instance.release.iter())
                    .map(|(w, &r)| (borrowed(w), r))
                    .collect(),
            ),
        }
    }
}
