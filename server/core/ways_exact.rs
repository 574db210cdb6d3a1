//! The exact question behind a dispatch: is there one consistent way of finishing (one
//! alternative at every OR it passes) that reaches every task of a given set? A depth-first
//! search from the end, branching only at ORs with a wanted task below them, undoing its
//! moves from a trail when it backtracks. See `ways` for the model.

use super::graph::{Graph, Node, NodeIx, Owner, TaskIx};
use super::ways::Class;

#[derive(Clone, Copy)]
enum Item {
    Node(NodeIx),
    Task(TaskIx),
}

enum Undo {
    Pushed,
    Popped(Item),
    Covered(u64),
    Chose(NodeIx),
    Expanded(TaskIx),
}

pub(super) struct Search<'a> {
    graph: &'a Graph,
    class: &'a [Class],
    /// Per node: which wanted tasks lie below it on a route that can lead to the end.
    mask: Vec<u64>,
    /// Per task: its bit, if it is wanted.
    bit: Vec<u64>,
    all: u64,
    agenda: Vec<Item>,
    choice: Vec<Option<NodeIx>>,
    expanded: Vec<bool>,
    covered: u64,
    trail: Vec<Undo>,
    steps: usize,
}

impl<'a> Search<'a> {
    /// `None` when there are too many targets, or one cannot reach the end at all.
    pub(super) fn new(
        graph: &'a Graph,
        class: &'a [Class],
        feasible: &[bool],
        holds: &[bool],
        targets: &[TaskIx],
    ) -> Option<Search<'a>> {
        if targets.len() > 64 {
            return None;
        }
        let mut mask = vec![0u64; graph.nodes.len()];
        let mut bit = vec![0u64; class.len()];
        for (i, &t) in targets.iter().enumerate() {
            let b = 1u64 << i;
            bit[t] |= b;
            let mut task_seen = vec![false; class.len()];
            let mut stack: Vec<NodeIx> = graph.uses[t].clone();
            while let Some(n) = stack.pop() {
                if mask[n] & b != 0 || holds[n] || !feasible[n] {
                    continue;
                }
                mask[n] |= b;
                match (graph.parent[n], graph.owner[n]) {
                    (Some(p), _) => stack.push(p),
                    (None, Owner::End) => {}
                    (None, Owner::Task(owner)) => {
                        if class[owner] == Class::Open && !task_seen[owner] {
                            task_seen[owner] = true;
                            stack.extend(&graph.uses[owner]);
                        }
                    }
                }
            }
        }
        let all = if targets.len() == 64 {
            u64::MAX
        } else {
            (1u64 << targets.len()) - 1
        };
        if mask[graph.end] != all {
            return None;
        }
        Some(Search {
            graph,
            class,
            mask,
            bit,
            all,
            agenda: vec![Item::Node(graph.end)],
            choice: vec![None; graph.nodes.len()],
            expanded: vec![false; class.len()],
            covered: 0,
            trail: Vec::new(),
            steps: 0,
        })
    }

    /// True when a way reaches every target; false when none does or the budget ran out.
    pub(super) fn run(&mut self, budget: usize) -> bool {
        self.solve(budget)
    }

    fn push(&mut self, item: Item) {
        self.agenda.push(item);
        self.trail.push(Undo::Pushed);
    }

    fn undo_to(&mut self, mark: usize) {
        while self.trail.len() > mark {
            match self.trail.pop() {
                Some(Undo::Pushed) => {
                    self.agenda.pop();
                }
                Some(Undo::Popped(item)) => self.agenda.push(item),
                Some(Undo::Covered(before)) => self.covered = before,
                Some(Undo::Chose(n)) => self.choice[n] = None,
                Some(Undo::Expanded(t)) => self.expanded[t] = false,
                None => break,
            }
        }
    }

    fn solve(&mut self, budget: usize) -> bool {
        loop {
            self.steps += 1;
            if self.steps > budget {
                return false;
            }
            let Some(item) = self.agenda.pop() else {
                return self.covered == self.all;
            };
            self.trail.push(Undo::Popped(item));
            let n = match item {
                Item::Task(t) => {
                    if !self.expanded[t] {
                        self.expanded[t] = true;
                        self.trail.push(Undo::Expanded(t));
                        self.push(Item::Node(self.graph.roots[t]));
                    }
                    continue;
                }
                Item::Node(n) => n,
            };
            let wanted = self.mask[n] & !self.covered;
            if wanted == 0 {
                continue;
            }
            match &self.graph.nodes[n] {
                Node::True => {}
                Node::Atom(u) => {
                    if self.bit[*u] & !self.covered != 0 {
                        self.trail.push(Undo::Covered(self.covered));
                        self.covered |= self.bit[*u];
                    }
                    if self.class[*u] == Class::Open {
                        self.push(Item::Task(*u));
                    }
                }
                Node::And(cs) => {
                    for &c in cs {
                        if self.mask[c] & !self.covered != 0 {
                            self.push(Item::Node(c));
                        }
                    }
                }
                Node::Or(cs) => {
                    if let Some(c) = self.choice[n] {
                        self.push(Item::Node(c));
                        continue;
                    }
                    let options: Vec<NodeIx> = cs
                        .iter()
                        .copied()
                        .filter(|&c| self.mask[c] & wanted != 0)
                        .collect();
                    let mark = self.trail.len();
                    for c in options {
                        self.choice[n] = Some(c);
                        self.trail.push(Undo::Chose(n));
                        self.push(Item::Node(c));
                        if self.solve(budget) {
                            return true;
                        }
                        if self.steps > budget {
                            return false;
                        }
                        self.undo_to(mark);
                    }
                    // Last, the case where this OR is only support and the wanted tasks
                    // are reached another way: go on without it.
                }
            }
        }
    }
}
