//! The AND/OR structure of a job: its OR points, the tasks that belong to each alternative
//! alone, and the equivalent tasks (the first tasks of competing alternatives, which the
//! level rule of docs/scheduling.md compares).
//!
//! An alternative of an OR owns a task when every route from the OR down to the task goes
//! through that alternative: the alternative dominates the task in the graph read from the
//! OR downwards (formula node -> its parts -> the task an atom names -> its formula).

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
    let down = Down::of(graph);
    let mut dominators = Dominators::new(down.size());
    let mut points = Vec::new();
    for (n, node) in graph.nodes.iter().enumerate() {
        let Node::Or(children) = node else { continue };
        if children.len() < 2 {
            continue;
        }
        dominators.from(&down, n);
        let mut alternatives: Vec<Alternative> = children
            .iter()
            .map(|_| Alternative {
                tasks: Vec::new(),
                first: Vec::new(),
            })
            .collect();
        for t in 0..task_count {
            let below = dominators.under(down.task(t));
            if let Some(alt) = below.and_then(|b| children.iter().position(|&c| c == b)) {
                alternatives[alt].tasks.push(t);
            }
        }
        let mut owned = vec![false; task_count];
        for alt in &mut alternatives {
            alt.tasks.iter().for_each(|&t| owned[t] = true);
            alt.first = alt
                .tasks
                .iter()
                .copied()
                .filter(|&t| !graph.predecessors(t).iter().any(|&p| owned[p]))
                .collect();
            alt.tasks.iter().for_each(|&t| owned[t] = false);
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

/// The graph read from an OR downwards: formula node -> its parts -> the task an atom names
/// -> its formula. Nodes `0..formula nodes` are formula nodes, the rest tasks. It has no
/// cycle (a valid job's precedence has none).
struct Down {
    edges: Vec<Vec<usize>>,
    formula_nodes: usize,
}

impl Down {
    fn of(graph: &Graph) -> Down {
        let formula_nodes = graph.nodes.len();
        let mut edges: Vec<Vec<usize>> = graph
            .nodes
            .iter()
            .map(|node| match node {
                Node::True => Vec::new(),
                Node::Atom(t) => vec![formula_nodes + t],
                Node::And(cs) | Node::Or(cs) => cs.clone(),
            })
            .collect();
        edges.extend(graph.roots.iter().map(|&root| vec![root]));
        Down {
            edges,
            formula_nodes,
        }
    }

    fn size(&self) -> usize {
        self.edges.len()
    }

    fn task(&self, t: TaskIx) -> usize {
        self.formula_nodes + t
    }
}

/// Immediate dominators from one start node of `Down`, and for each node the child of the
/// start whose subtree of the dominator tree holds it. On a graph without cycles one pass
/// in reverse postorder settles every dominator (Cooper, Harvey and Kennedy's intersection);
/// its buffers are kept from one start to the next, so reading every OR of a job costs one
/// walk of the graph per OR (petgraph's general algorithm with its hash maps took minutes
/// on a dense 2,000-task job).
struct Dominators {
    /// Per node: its place in reverse postorder from the start, `usize::MAX` if unreached.
    order: Vec<usize>,
    idom: Vec<usize>,
    under: Vec<Option<usize>>,
    up: Vec<Vec<usize>>,
    postorder: Vec<usize>,
    stack: Vec<(usize, usize)>,
}

impl Dominators {
    fn new(size: usize) -> Dominators {
        Dominators {
            order: vec![usize::MAX; size],
            idom: vec![usize::MAX; size],
            under: vec![None; size],
            up: vec![Vec::new(); size],
            postorder: Vec::new(),
            stack: Vec::new(),
        }
    }

    fn from(&mut self, down: &Down, start: usize) {
        for &x in &self.postorder {
            self.order[x] = usize::MAX;
            self.idom[x] = usize::MAX;
            self.under[x] = None;
            self.up[x].clear();
        }
        self.postorder.clear();
        // Depth first with an explicit stack (a formula may nest deep, a job be long).
        let mut seen = std::mem::take(&mut self.order);
        seen[start] = 0;
        self.stack.push((start, 0));
        while let Some((x, next)) = self.stack.pop() {
            if let Some(&y) = down.edges[x].get(next) {
                self.stack.push((x, next + 1));
                self.up[y].push(x);
                if seen[y] == usize::MAX {
                    seen[y] = 0;
                    self.stack.push((y, 0));
                }
            } else {
                self.postorder.push(x);
            }
        }
        self.order = seen;
        let last = self.postorder.len() - 1;
        for (i, &x) in self.postorder.iter().enumerate() {
            self.order[x] = last - i;
        }
        self.idom[start] = start;
        for i in (0..last).rev() {
            let x = self.postorder[i];
            let mut preds = self.up[x].iter().copied();
            let first = preds.next().expect("a reached node has a predecessor");
            let idom = preds.fold(first, |a, b| self.intersect(a, b));
            self.idom[x] = idom;
            self.under[x] = if idom == start {
                Some(x)
            } else {
                self.under[idom]
            };
        }
    }

    /// Every predecessor comes before its node in reverse postorder on a graph without
    /// cycles, so its dominator is known when the node is reached.
    fn intersect(&self, mut a: usize, mut b: usize) -> usize {
        while a != b {
            while self.order[a] > self.order[b] {
                a = self.idom[a];
            }
            while self.order[b] > self.order[a] {
                b = self.idom[b];
            }
        }
        a
    }

    /// The child of the start that dominates the node, if the start reaches it.
    fn under(&self, x: usize) -> Option<usize> {
        self.under[x]
    }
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
