//! Import of the AND/OR graph text format of the open FlexHRC planner into an instance for
//! the `total` objective. The format: a line `<name> <node count> <root>`; one line
//! `<node> <cost>` per node; then per hyper-arc a line `<arc> <child count> <parent> <cost>
//! <subgraph file or ->` followed by one child name per line. A hyper-arc becomes an action
//! from its children to its parent costing the arc's cost plus the parent's node cost, done
//! by one agent, `team`. A named subgraph file expands the hyper-arc: its graph is spliced
//! in, its root standing for the parent and its leaves for children of the same name.
//! Pure: the caller supplies the text of each file. Every error names the file and line.

use std::collections::{BTreeMap, BTreeSet, HashMap};

use thiserror::Error;

use super::instance::{ActionSpec, Instance, NodeSpec};

#[derive(Debug, Error, PartialEq)]
#[error("{file}:{line}: {message}")]
pub(crate) struct FlexError {
    pub file: String,
    pub line: usize,
    pub message: String,
}

/// The only agent of an imported graph: FlexHRC costs belong to the team.
pub(crate) const AGENT: &str = "team";

/// Imports graph `file`; `read` returns the text of a file named in the same folder.
pub(crate) fn import(
    file: &str,
    read: &dyn Fn(&str) -> Result<String, String>,
) -> Result<Instance, FlexError> {
    let mut graph = Graph::default();
    let root = graph.splice(file, read, "", None, 0)?;
    graph.into_instance(root).map_err(|message| FlexError {
        file: file.to_string(),
        line: 0,
        message,
    })
}

#[derive(Default)]
struct Graph {
    /// Node name -> its node cost.
    nodes: BTreeMap<String, f64>,
    /// (action id, output, inputs, cost).
    actions: Vec<(String, String, Vec<String>, f64)>,
}

struct Lines<'t> {
    file: &'t str,
    lines: std::iter::Peekable<std::iter::Enumerate<std::str::Lines<'t>>>,
}

impl<'t> Lines<'t> {
    fn error(&self, line: usize, message: String) -> FlexError {
        FlexError {
            file: self.file.to_string(),
            line,
            message,
        }
    }

    /// The next non-blank line's number and words; `what` says what was expected.
    fn next(&mut self, what: &str, last: usize) -> Result<(usize, Vec<&'t str>), FlexError> {
        for (i, text) in self.lines.by_ref() {
            let words: Vec<&str> = text.split_whitespace().collect();
            if !words.is_empty() {
                return Ok((i + 1, words));
            }
        }
        Err(self.error(last + 1, format!("the file ends where {what} was expected")))
    }

    fn at_end(&mut self) -> bool {
        while self.lines.peek().is_some_and(|(_, t)| t.trim().is_empty()) {
            self.lines.next();
        }
        self.lines.peek().is_none()
    }
}

fn number<T: std::str::FromStr>(
    lines: &Lines,
    line: usize,
    word: &str,
    what: &str,
) -> Result<T, FlexError> {
    word.parse()
        .map_err(|_| lines.error(line, format!("{what} {word:?} is not a number")))
}

impl Graph {
    /// Adds the graph of `file` under name `prefix`; `parent` stands for its root (with the
    /// expanded arc's cost added) and `children` for its leaves. Returns the root's name.
    fn splice(
        &mut self,
        file: &str,
        read: &dyn Fn(&str) -> Result<String, String>,
        prefix: &str,
        expands: Option<(&str, f64, &[String])>,
        depth: usize,
    ) -> Result<String, FlexError> {
        let text = read(file).map_err(|message| FlexError {
            file: file.to_string(),
            line: 0,
            message,
        })?;
        let mut lines = Lines {
            file,
            lines: text.lines().enumerate().peekable(),
        };
        if depth > 16 {
            return Err(lines.error(
                0,
                "subgraph files nest more than 16 deep (a file including itself?)".into(),
            ));
        }
        let (line, header) = lines.next("the header `<name> <node count> <root>`", 0)?;
        let [_, count, root] = header[..] else {
            return Err(lines.error(
                line,
                "the header must be `<name> <node count> <root>`".into(),
            ));
        };
        let count: usize = number(&lines, line, count, "node count")?;
        let mut local: HashMap<&str, f64> = HashMap::new();
        let mut last = line;
        for _ in 0..count {
            let (line, words) = lines.next("a line `<node> <cost>`", last)?;
            let [name, cost] = words[..] else {
                return Err(lines.error(line, "a node line must be `<node> <cost>`".into()));
            };
            if local
                .insert(name, number(&lines, line, cost, "node cost")?)
                .is_some()
            {
                return Err(lines.error(line, format!("node {name:?} is listed twice")));
            }
            last = line;
        }
        if !local.contains_key(root) {
            return Err(lines.error(1, format!("the root {root:?} is not among the nodes")));
        }
        let mut arcs = Vec::new();
        while !lines.at_end() {
            let (line, words) = lines.next("a hyper-arc", last)?;
            let [arc, k, parent, cost, sub] = words[..] else {
                return Err(lines.error(line, "a hyper-arc line must be `<arc> <child count> <parent> <cost> <subgraph file or ->`".into()));
            };
            let k: usize = number(&lines, line, k, "child count")?;
            let cost: f64 = number(&lines, line, cost, "hyper-arc cost")?;
            let mut children = Vec::new();
            last = line;
            for _ in 0..k {
                let (child_line, child) = lines.next("a child name", last)?;
                let [child] = child[..] else {
                    return Err(lines.error(child_line, "a child line holds one node name".into()));
                };
                children.push((child_line, child));
                last = child_line;
            }
            for (at, name) in std::iter::once((line, parent)).chain(children.iter().copied()) {
                if !local.contains_key(name) {
                    return Err(
                        lines.error(at, format!("hyper-arc {arc:?} names unknown node {name:?}"))
                    );
                }
            }
            arcs.push((line, arc, parent, cost, sub, children));
        }
        let leaves: BTreeSet<&str> = local
            .keys()
            .copied()
            .filter(|n| !arcs.iter().any(|a| a.2 == *n))
            .collect();
        let name = |n: &str| -> String {
            match expands {
                Some((parent, _, _)) if n == root => parent.to_string(),
                Some((_, _, children)) if leaves.contains(n) && children.iter().any(|c| c == n) => {
                    n.to_string()
                }
                _ => format!("{prefix}{n}"),
            }
        };
        for (&n, &cost) in &local {
            self.nodes.entry(name(n)).or_insert(cost);
        }
        for (line, arc, parent, cost, sub, children) in arcs {
            let extra = match expands {
                Some((_, arc_cost, _)) if parent == root => arc_cost,
                _ => 0.0,
            };
            let cost = cost + local[parent] + extra;
            let inputs: Vec<String> = children.iter().map(|&(_, c)| name(c)).collect();
            let id = format!("{prefix}{arc}");
            if sub == "-" {
                self.actions.push((id, name(parent), inputs, cost));
            } else {
                let inner = format!("{id}/");
                self.splice(
                    sub,
                    read,
                    &inner,
                    Some((&name(parent), cost, &inputs)),
                    depth + 1,
                )
                .map_err(|e| {
                    if e.line == 0 {
                        lines.error(line, e.message)
                    } else {
                        e
                    }
                })?;
            }
        }
        Ok(name(root))
    }

    fn into_instance(self, root: String) -> Result<Instance, String> {
        // A node's parts: its own name if nothing builds it, else all parts below it.
        let mut parts: BTreeMap<&str, BTreeSet<String>> = BTreeMap::new();
        for n in self.nodes.keys() {
            if !self.actions.iter().any(|a| &a.1 == n) {
                parts.insert(n, BTreeSet::from([n.clone()]));
            }
        }
        let mut changed = true;
        while changed {
            changed = false;
            for (_, out, inputs, _) in &self.actions {
                let below: BTreeSet<String> = inputs
                    .iter()
                    .flat_map(|i| parts.get(i.as_str()).cloned().unwrap_or_default())
                    .collect();
                let entry = parts.entry(out).or_default();
                let before = entry.len();
                entry.extend(below);
                changed |= entry.len() != before;
            }
        }
        let nodes = self
            .nodes
            .keys()
            .map(|n| {
                let mut p: Vec<String> = parts
                    .get(n.as_str())
                    .map(|s| s.iter().cloned().collect())
                    .unwrap_or_default();
                if p.len() < 2 && self.actions.iter().any(|a| &a.1 == n) {
                    // Built from a single part: still a subassembly, not an atomic part.
                    p.push(format!("{n}*"));
                }
                NodeSpec {
                    id: n.clone(),
                    parts: p,
                }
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
