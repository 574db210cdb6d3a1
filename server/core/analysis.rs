//! The AND/OR structure of a job: its OR points, the tasks that belong to each alternative
//! alone, and the equivalent tasks (the first tasks of competing alternatives, which the
//! level rule of docs/scheduling.md compares).
//!
//! An alternative of an OR owns a task when every route from the OR down to the task goes
//! through that alternative: the alternative dominates the task in the graph read from the
//! OR downwards (formula node -> its parts -> the task an atom names -> its formula).

use petgraph::algo::dominators::simple_fast;
use petgraph::graph::{DiGraph, NodeIndex};

use super::graph::{Graph, Node, NodeIx, Owner, TaskIx};

/// One OR in the job: where it is, and its alternatives.
#[derive(Debug, Clone)]
pub(crate) struct OrPoint {
    pub node: NodeIx,
    /// The task whose precedence holds the OR, or `None` for the choice between finals.
    pub task: Option<TaskIx>,
    pub alternatives: Vec<Alternative>,
}

#[derive(Debug, Clone)]
pub(crate) struct Alternative {
    /// The tasks only this alternative needs, in definition order.
    pub tasks: Vec<TaskIx>,
    /// Its first tasks: those of `tasks` that wait for none of `tasks`.
    pub first: Vec<TaskIx>,
}

impl OrPoint {
    /// True when at least two alternatives own work of their own: a real choice of paths.
    pub(crate) fn is_choice(&self) -> bool {
        self.alternatives
            .iter()
            .filter(|a| !a.first.is_empty())
            .count()
            >= 2
    }
}

/// Every OR of the graph (the end node included when there are several finals).
pub(crate) fn or_points(graph: &Graph) -> Vec<OrPoint> {
    let task_count = graph.roots.len();
    // Nodes 0..n are formula nodes, n.. are tasks.
    let mut down =
        DiGraph::<(), ()>::with_capacity(graph.nodes.len() + task_count, graph.nodes.len() * 2);
    for _ in 0..graph.nodes.len() + task_count {
        down.add_node(());
    }
    let task_node = |t: TaskIx| NodeIndex::new(graph.nodes.len() + t);
    for (n, node) in graph.nodes.iter().enumerate() {
        match node {
            Node::True => {}
            Node::Atom(t) => {
                down.add_edge(NodeIndex::new(n), task_node(*t), ());
            }
            Node::And(cs) | Node::Or(cs) => {
                for &c in cs {
                    down.add_edge(NodeIndex::new(n), NodeIndex::new(c), ());
                }
            }
        }
    }
    for (t, &root) in graph.roots.iter().enumerate() {
        down.add_edge(task_node(t), NodeIndex::new(root), ());
    }

    let mut points = Vec::new();
    for (n, node) in graph.nodes.iter().enumerate() {
        let Node::Or(children) = node else { continue };
        if children.len() < 2 {
            continue;
        }
        let dominators = simple_fast(&down, NodeIndex::new(n));
        // For each task below the OR, the dominator just under the OR tells its alternative.
        let mut alternatives: Vec<Alternative> = children
            .iter()
            .map(|_| Alternative {
                tasks: Vec::new(),
                first: Vec::new(),
            })
            .collect();
        for t in 0..task_count {
            let mut at = task_node(t);
            let mut below = None;
            while let Some(up) = dominators.immediate_dominator(at) {
                if up.index() == n {
                    below = Some(at.index());
                    break;
                }
                at = up;
            }
            if let Some(alt) = below.and_then(|b| children.iter().position(|&c| c == b)) {
                alternatives[alt].tasks.push(t);
            }
        }
        for alt in &mut alternatives {
            alt.first = alt
                .tasks
                .iter()
                .copied()
                .filter(|&t| !graph.predecessors(t).iter().any(|p| alt.tasks.contains(p)))
                .collect();
        }
        let task = match graph.owner[n] {
            Owner::Task(t) => Some(t),
            Owner::End => None,
        };
        points.push(OrPoint {
            node: n,
            task,
            alternatives,
        });
    }
    points
}

/// Per task, its equivalent tasks: the first tasks of the alternatives competing with one
/// it is a first task of.
pub(crate) fn equivalents(points: &[OrPoint], task_count: usize) -> Vec<Vec<TaskIx>> {
    let mut out = vec![Vec::new(); task_count];
    for point in points.iter().filter(|p| p.is_choice()) {
        for (i, alt) in point.alternatives.iter().enumerate() {
            for &t in &alt.first {
                for (j, other) in point.alternatives.iter().enumerate() {
                    if i != j {
                        for &e in &other.first {
                            if !out[t].contains(&e) {
                                out[t].push(e);
                            }
                        }
                    }
                }
            }
        }
    }
    out
}

/// The distinct groups of equivalent tasks, each a list of alternatives' first tasks.
pub(crate) fn equivalent_groups(points: &[OrPoint]) -> Vec<Vec<Vec<TaskIx>>> {
    let mut groups: Vec<Vec<Vec<TaskIx>>> = Vec::new();
    for point in points.iter().filter(|p| p.is_choice()) {
        let group: Vec<Vec<TaskIx>> = point
            .alternatives
            .iter()
            .filter(|a| !a.first.is_empty())
            .map(|a| a.first.clone())
            .collect();
        if !groups.contains(&group) {
            groups.push(group);
        }
    }
    groups
}
