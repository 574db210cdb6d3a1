//! Import of the AND/OR graph text format of the open FlexHRC planner (the ANDOR library)
//! into an instance for the `total` objective. A hyper-arc becomes an action from its
//! children to its parent costing the arc's cost plus the parent's node cost, done by one
//! agent, `team`. A hyper-arc naming a subgraph is replaced by that graph: FlexHRC's
//! reader opens the name plus `.txt`, relative to the folder of the top-level file (a
//! name may hold a folder); the subgraph's root stands for the arc's parent, its leaves
//! for the arc's children (by name when the names are the same, else in the order
//! listed), its other nodes are named under the arc. The arc's own cost is the upper
//! level's estimate of its subgraph and is not added (docs/planner.md). Pure: the caller
//! supplies the text of each file. Every error names the file and line; nesting is
//! bounded and a cycle of subgraph files is refused, naming the files.

pub mod file;

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::rc::Rc;

use super::instance::{ActionSpec, Instance, NodeSpec};
use file::{FileGraph, HyperArc, parse};

/// What is wrong, in which file, at which line (0 when it is about the whole file).
#[derive(Debug, PartialEq)]
pub struct FlexError {
    pub file: String,
    pub line: usize,
    pub message: String,
}

impl fmt::Display for FlexError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            0 => write!(f, "{}: {}", self.file, self.message),
            line => write!(f, "{}:{line}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for FlexError {}

/// The only agent of an imported graph: FlexHRC costs belong to the team.
pub const AGENT: &str = "team";

/// Subgraph files nest at most this deep (the top-level file is the first).
pub const MAX_DEPTH: usize = 16;

/// Actions an import makes at most: nesting multiplies them, and the library's largest
/// table makes 56.
pub const MAX_ACTIONS: usize = 2_000;

/// Imports graph `file`; `read` returns the text of a file named relative to the
/// top-level file's folder (as FlexHRC's reader opens subgraphs).
pub fn import(
    file: &str,
    read: &dyn Fn(&str) -> Result<String, String>,
) -> Result<Instance, FlexError> {
    let mut splicer = Splicer {
        read,
        files: HashMap::new(),
        nodes: BTreeMap::new(),
        actions: Vec::new(),
    };
    let top = splicer.load(file)?;
    let root = splicer.splice(file, &top, "", None, &mut vec![file.to_string()])?;
    splicer.into_instance(root).map_err(|message| FlexError {
        file: file.to_string(),
        line: 0,
        message,
    })
}

struct Splicer<'r> {
    read: &'r dyn Fn(&str) -> Result<String, String>,
    /// Each file read and parsed once, however many hyper-arcs name it.
    files: HashMap<String, Rc<FileGraph>>,
    /// Node name -> its node cost (where the node is first listed).
    nodes: BTreeMap<String, f64>,
    /// (action id, output, inputs, cost).
    actions: Vec<(String, String, Vec<String>, f64)>,
}

impl Splicer<'_> {
    fn load(&mut self, file: &str) -> Result<Rc<FileGraph>, FlexError> {
        if let Some(graph) = self.files.get(file) {
            return Ok(graph.clone());
        }
        let text = (self.read)(file).map_err(|message| FlexError {
            file: file.to_string(),
            line: 0,
            message,
        })?;
        let graph = Rc::new(parse(file, &text)?);
        self.files.insert(file.to_string(), graph.clone());
        Ok(graph)
    }

    /// Adds the graph of `file` under name `prefix`; `boundary` names its root and leaves
    /// when it expands a hyper-arc. `chain` is the files open, top-level first. Returns the
    /// root's name.
    fn splice(
        &mut self,
        file: &str,
        graph: &FileGraph,
        prefix: &str,
        boundary: Option<HashMap<String, String>>,
        chain: &mut Vec<String>,
    ) -> Result<String, FlexError> {
        let boundary = boundary.unwrap_or_default();
        let name = |n: &str| -> String {
            boundary
                .get(n)
                .cloned()
                .unwrap_or_else(|| format!("{prefix}{n}"))
        };
        for (n, cost) in &graph.nodes {
            self.nodes.entry(name(n)).or_insert(*cost);
        }
        for arc in &graph.arcs {
            let at = |message: String| FlexError {
                file: file.to_string(),
                line: arc.line,
                message,
            };
            let output = name(&arc.parent);
            let inputs: Vec<String> = arc.children.iter().map(|c| name(c)).collect();
            let id = format!("{prefix}{}", arc.name);
            let Some(sub) = &arc.subgraph else {
                if self.actions.len() >= MAX_ACTIONS {
                    return Err(at(format!(
                        "the graph makes more than {MAX_ACTIONS} actions with its subgraphs"
                    )));
                }
                let cost = arc.cost + self.nodes[&output];
                self.actions.push((id, output, inputs, cost));
                continue;
            };
            let sub_file = format!("{sub}.txt");
            if let Some(first) = chain.iter().position(|f| *f == sub_file) {
                let cycle: Vec<&str> = chain[first..].iter().map(String::as_str).collect();
                return Err(at(format!(
                    "hyper-arc {:?} names subgraph {sub:?}, which includes itself: {} -> {sub_file}",
                    arc.name,
                    cycle.join(" -> ")
                )));
            }
            if chain.len() >= MAX_DEPTH {
                return Err(at(format!(
                    "hyper-arc {:?} names subgraph {sub:?}, nesting subgraph files more than {MAX_DEPTH} deep",
                    arc.name
                )));
            }
            let inner = self.load(&sub_file).map_err(|e| match e.line {
                0 => at(format!(
                    "hyper-arc {:?} names subgraph {sub:?}, but {}",
                    arc.name, e.message
                )),
                _ => e,
            })?;
            let names = boundary_names(arc, &inner, &output, &inputs).map_err(at)?;
            chain.push(sub_file.clone());
            self.splice(&sub_file, &inner, &format!("{id}/"), Some(names), chain)?;
            chain.pop();
        }
        Ok(name(&graph.root))
    }

    fn into_instance(self, root: String) -> Result<Instance, String> {
        let mut parts = parts_below(&self.nodes, &self.actions);
        let nodes = (self.nodes.keys())
            .map(|n| NodeSpec {
                id: n.clone(),
                parts: parts.remove(n.as_str()).unwrap_or_default(),
            })
            .collect();
        let actions = self
            .actions
            .into_iter()
            .map(|(id, output, inputs, cost)| ActionSpec {
                id,
                output,
                inputs,
                cost: BTreeMap::from([(AGENT.to_string(), Some(cost))]),
                handover: BTreeMap::new(),
            })
            .collect();
        let instance = Instance {
            agents: vec![AGENT.to_string()],
            nodes,
            root,
            actions,
            release: BTreeMap::new(),
        };
        instance.validate().map_err(|e| e.to_string())?;
        Ok(instance)
    }
}

/// What the subgraph `inner` of `arc` calls the arc's parent (`output`) and children
/// (`inputs`): its root, and its leaves by name when they are the children's names,
/// else in the order its node lines list them.
fn boundary_names(
    arc: &HyperArc,
    inner: &FileGraph,
    output: &str,
    inputs: &[String],
) -> Result<HashMap<String, String>, String> {
    let sub = arc.subgraph.as_deref().unwrap_or_default();
    if !inner.arcs.iter().any(|a| a.parent == inner.root) {
        return Err(format!(
            "hyper-arc {:?} names subgraph {sub:?}, whose root {:?} no hyper-arc builds",
            arc.name, inner.root
        ));
    }
    let leaves = inner.leaves();
    let mut names = HashMap::from([(inner.root.clone(), output.to_string())]);
    let same_names = {
        let mut a: Vec<&str> = leaves.clone();
        let mut b: Vec<&str> = arc.children.iter().map(String::as_str).collect();
        a.sort_unstable();
        b.sort_unstable();
        a == b
    };
    if same_names {
        for (child, input) in arc.children.iter().zip(inputs) {
            names.insert(child.clone(), input.clone());
        }
    } else if leaves.len() == inputs.len() {
        for (leaf, input) in leaves.iter().zip(inputs) {
            names.insert(leaf.to_string(), input.clone());
        }
    } else {
        return Err(format!(
            "hyper-arc {:?} has {} children ({}) but its subgraph {sub:?} has {} leaves ({})",
            arc.name,
            arc.children.len(),
            arc.children.join(", "),
            leaves.len(),
            leaves.join(", ")
        ));
    }
    Ok(names)
}

/// Each node's parts: its own name if nothing builds it, else all the parts below it,
/// worked out in topological order (a node on a cycle is left as a part of its own;
/// validation names the cycle). A node built from a single part (a pose of the plate)
/// is still a subassembly, not a part: it gets a part of its own, `<node>*`, which the
/// nodes above it hold too, so the graph stays tree-like.
fn parts_below<'n>(
    nodes: &'n BTreeMap<String, f64>,
    actions: &'n [(String, String, Vec<String>, f64)],
) -> HashMap<&'n str, Vec<String>> {
    let mut producers: HashMap<&str, Vec<usize>> = HashMap::new();
    let mut consumers: HashMap<&str, Vec<usize>> = HashMap::new();
    for (a, (_, output, inputs, _)) in actions.iter().enumerate() {
        producers.entry(output).or_default().push(a);
        for input in inputs {
            consumers.entry(input).or_default().push(a);
        }
    }
    // Kahn's algorithm over input -> output: a node is done once every input of every
    // action making it is.
    let mut waiting: HashMap<&str, usize> = (nodes.keys())
        .map(|n| {
            let below = producers.get(n.as_str()).map_or(0, |list| {
                list.iter().map(|&a| actions[a].2.len()).sum::<usize>()
            });
            (n.as_str(), below)
        })
        .collect();
    let mut ready: Vec<&str> = (waiting.iter())
        .filter(|(_, w)| **w == 0)
        .map(|(n, _)| *n)
        .collect();
    let mut parts: HashMap<&str, Vec<String>> = HashMap::new();
    while let Some(n) = ready.pop() {
        let mut mine: Vec<String> = match producers.get(n) {
            None => vec![n.to_string()],
            Some(list) => (list.iter())
                .flat_map(|&a| actions[a].2.iter())
                .flat_map(|input| parts[input.as_str()].iter().cloned())
                .collect(),
        };
        mine.sort_unstable();
        mine.dedup();
        if mine.len() < 2 && producers.contains_key(n) {
            mine.push(format!("{n}*"));
        }
        parts.insert(n, mine);
        for &a in consumers.get(n).into_iter().flatten() {
            let output = actions[a].1.as_str();
            if let Some(w) = waiting.get_mut(output) {
                *w -= 1;
                if *w == 0 {
                    ready.push(output);
                }
            }
        }
    }
    for n in nodes.keys() {
        parts.entry(n.as_str()).or_insert_with(|| vec![n.clone()]);
    }
    parts
}
