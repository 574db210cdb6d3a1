//! The AND/OR graph of a run: every task's precedence formula laid out as numbered nodes,
//! with the links both ways (a formula's parts, and where each task is named), and one
//! extra OR node, the *end*, over the final tasks. Built once per job shape; the scheduler
//! rebuilds it when recovery inserts tasks. The formulas are laid out without the
//! alternatives no minimal way of finishing needs (`minimal`), so every walk over the
//! graph sees only what a way can need.

use std::collections::HashMap;

use super::job::Job;
use super::minimal;
use super::precedence::Formula;

/// Index of a task in definition order.
pub(crate) type TaskIx = usize;
/// Index of a formula node.
pub(crate) type NodeIx = usize;

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Node {
    True,
    Atom(TaskIx),
    And(Vec<NodeIx>),
    Or(Vec<NodeIx>),
}

/// Whose formula a node belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Owner {
    Task(TaskIx),
    End,
}

#[derive(Debug, Clone)]
pub struct Graph {
    pub nodes: Vec<Node>,
    /// The node a node is part of; `None` at the top of a formula.
    pub parent: Vec<Option<NodeIx>>,
    pub owner: Vec<Owner>,
    /// Per task, the top node of its precedence.
    pub roots: Vec<NodeIx>,
    /// Per task, the atoms that name it (in other tasks' formulas, or in the end node).
    pub uses: Vec<Vec<NodeIx>>,
    /// The OR over the final tasks: the job is finished when it holds.
    pub end: NodeIx,
    /// Tasks ordered so that each comes after every task its formula names.
    pub topo: Vec<TaskIx>,
    /// Per task, its precedence as laid out: without the alternatives no way needs.
    pub formulas: Vec<Formula>,
}

impl Graph {
    /// Lays out the formulas of a valid job (ids known, no cycles).
    pub fn build(ids: &[&str], precedences: &[&Formula], finals: &[bool]) -> Graph {
        let reduced = minimal::reduce(ids, precedences, finals);
        let index: HashMap<&str, TaskIx> = ids.iter().enumerate().map(|(i, id)| (*id, i)).collect();
        let mut graph = Graph {
            nodes: Vec::new(),
            parent: Vec::new(),
            owner: Vec::new(),
            roots: Vec::with_capacity(ids.len()),
            uses: vec![Vec::new(); ids.len()],
            end: 0,
            topo: Vec::new(),
            formulas: Vec::new(),
        };
        for (t, formula) in reduced.formulas.iter().enumerate() {
            let root = graph.add(formula, &index, Owner::Task(t), None);
            graph.roots.push(root);
        }
        let finals: Vec<Formula> = reduced
            .finals
            .iter()
            .map(|&t| Formula::Task(ids[t].to_string()))
            .collect();
        graph.end = graph.add_or(&finals, &index, Owner::End, None);
        graph.topo = graph.topological_order();
        graph.formulas = reduced.formulas;
        graph
    }

    /// The graph of a job as written.
    pub fn of_job(job: &Job) -> Graph {
        let ids: Vec<&str> = job.tasks.iter().map(|t| t.id.as_str()).collect();
        let formulas: Vec<&Formula> = job.tasks.iter().map(|t| &t.precedence).collect();
        let finals: Vec<bool> = job.tasks.iter().map(|t| t.is_final).collect();
        Graph::build(&ids, &formulas, &finals)
    }

    fn push(&mut self, node: Node, owner: Owner, parent: Option<NodeIx>) -> NodeIx {
        self.nodes.push(node);
        self.parent.push(parent);
        self.owner.push(owner);
        self.nodes.len() - 1
    }

    fn add(
        &mut self,
        f: &Formula,
        index: &HashMap<&str, TaskIx>,
        owner: Owner,
        parent: Option<NodeIx>,
    ) -> NodeIx {
        match f {
            Formula::True => self.push(Node::True, owner, parent),
            Formula::Task(id) => {
                // A valid job names only known tasks; an unknown one is an atom of nothing.
                let t = index.get(id.as_str()).copied().unwrap_or(usize::MAX);
                let me = self.push(Node::Atom(t), owner, parent);
                if let Some(uses) = self.uses.get_mut(t) {
                    uses.push(me);
                }
                me
            }
            Formula::And(parts) => {
                let me = self.push(Node::And(Vec::new()), owner, parent);
                let children = parts
                    .iter()
                    .map(|p| self.add(p, index, owner, Some(me)))
                    .collect();
                self.nodes[me] = Node::And(children);
                me
            }
            Formula::Or(parts) => self.add_or(parts, index, owner, parent),
        }
    }

    fn add_or(
        &mut self,
        parts: &[Formula],
        index: &HashMap<&str, TaskIx>,
        owner: Owner,
        parent: Option<NodeIx>,
    ) -> NodeIx {
        let me = self.push(Node::Or(Vec::new()), owner, parent);
        let children = parts
            .iter()
            .map(|p| self.add(p, index, owner, Some(me)))
            .collect();
        self.nodes[me] = Node::Or(children);
        me
    }

    /// The tasks a task's formula names, each once.
    pub fn predecessors(&self, t: TaskIx) -> Vec<TaskIx> {
        let mut out = Vec::new();
        let mut stack = vec![self.roots[t]];
        while let Some(n) = stack.pop() {
            match &self.nodes[n] {
                Node::True => {}
                Node::Atom(p) => {
                    if !out.contains(p) {
                        out.push(*p);
                    }
                }
                Node::And(cs) | Node::Or(cs) => stack.extend(cs),
            }
        }
        out
    }

    /// The nodes of a task's formula (`None`: the end's). A formula is laid out in one run
    /// of nodes, each node before its parts.
    pub(crate) fn formula_nodes(&self, task: Option<TaskIx>) -> std::ops::Range<NodeIx> {
        match task {
            Some(t) => self.roots[t]..self.roots.get(t + 1).copied().unwrap_or(self.end),
            None => self.end..self.nodes.len(),
        }
    }

    /// The task whose formula a node is in, climbing from an atom: `None` for the end node.
    pub fn owner_task(&self, n: NodeIx) -> Option<TaskIx> {
        match self.owner[n] {
            Owner::Task(t) => Some(t),
            Owner::End => None,
        }
    }

    fn topological_order(&self) -> Vec<TaskIx> {
        let n = self.roots.len();
        let preds: Vec<Vec<TaskIx>> = (0..n).map(|t| self.predecessors(t)).collect();
        let mut waiting: Vec<usize> = preds.iter().map(Vec::len).collect();
        let mut successors = vec![Vec::new(); n];
        for (t, ps) in preds.iter().enumerate() {
            for &p in ps {
                if p < n {
                    successors[p].push(t);
                }
            }
        }
        let mut ready: Vec<TaskIx> = (0..n).rev().filter(|&t| waiting[t] == 0).collect();
        let mut order = Vec::with_capacity(n);
        while let Some(t) = ready.pop() {
            order.push(t);
            for &s in successors[t].iter().rev() {
                waiting[s] -= 1;
                if waiting[s] == 0 {
                    ready.push(s);
                }
            }
        }
        order
    }
}
