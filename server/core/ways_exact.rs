//! The exact question behind a dispatch: is there a way of finishing, a minimal set of
//! tasks that finishes the job, that contains every task of a given set? A depth-first
//! search from the end over derivations (one alternative at each OR it meets), with its
//! choices on an explicit stack and its moves on a trail that backtracking undoes. A
//! derivation that reaches every wanted task is a set of tasks that finishes the job; the
//! tasks in it that are not wanted and that others make up for are taken out, and what is
//! left is a way when no wanted task can be taken out either. See `ways` for the model.
//!
//! Finding such a set is hard in general (it contains the question whether a task is in
//! some minimal hitting set), so the search has a budget of steps. It tries first the
//! alternatives that hold already over what it has chosen (they add nothing), then those
//! with a wanted task below, and drops a branch as soon as some wanted task can no longer
//! be reached from what is left to expand.

use super::graph::{Graph, Node, NodeIx, Owner, TaskIx};
use super::ways::Class;

enum Undo {
    Pushed,
    Popped(NodeIx),
    Covered(u64),
    Joined,
}

/// An OR the search has chosen at, with what is left to try.
struct Choice {
    options: Vec<NodeIx>,
    next: usize,
    /// The trail's length just after the OR was taken from the agenda.
    mark: usize,
}

pub(super) struct Search<'a> {
    graph: &'a Graph,
    class: &'a [Class],
    feasible: &'a [bool],
    holds: &'a [bool],
    /// Per node: which wanted tasks lie below it on a route that can lead to the end.
    mask: Vec<u64>,
    /// Per task: its bit, if it is wanted.
    bit: Vec<u64>,
    all: u64,
    /// Nodes still to expand.
    agenda: Vec<NodeIx>,
    /// Per wanted task: how many nodes on the agenda may still reach it.
    reach: Vec<u32>,
    /// The tasks of the derivation so far (open ones expanded, running ones reached).
    way: Vec<TaskIx>,
    in_way: Vec<bool>,
    covered: u64,
    trail: Vec<Undo>,
    choices: Vec<Choice>,
    steps: usize,
}

impl<'a> Search<'a> {
    /// `None` when there are too many targets, or one cannot reach the end at all.
    pub(super) fn new(
        graph: &'a Graph,
        class: &'a [Class],
        feasible: &'a [bool],
        holds: &'a [bool],
        targets: &[TaskIx],
    ) -> Option<Search<'a>> {
        if targets.len() > 64 {
            return None;
        }
        let mut bit = vec![0u64; class.len()];
        for (i, &t) in targets.iter().enumerate() {
            bit[t] |= 1u64 << i;
        }
        // A wanted task lies below a node when a route climbs to it from an atom naming the
        // task, through nodes that can hold and do not yet, and from an open task's formula
        // on to the atoms naming that task. Only open tasks' formulas and the end's can hold
        // (the others are never read), and the tasks in order have every task a formula
        // names before it: one pass over them, each node after its parts, for all targets.
        let mut mask = vec![0u64; graph.nodes.len()];
        let open = graph.topo.iter().filter(|&&x| class[x] == Class::Open);
        for formula in open.map(|&x| Some(x)).chain([None]) {
            for n in graph.formula_nodes(formula).rev() {
                if holds[n] || !feasible[n] {
                    continue;
                }
                mask[n] = match &graph.nodes[n] {
                    Node::True => 0,
                    Node::Atom(x) => bit.get(*x).map_or(0, |&b| match class[*x] {
                        Class::Open => b | mask[graph.roots[*x]],
                        _ => b,
                    }),
                    Node::And(cs) | Node::Or(cs) => cs.iter().fold(0, |m, &c| m | mask[c]),
                };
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
        let mut search = Search {
            graph,
            class,
            feasible,
            holds,
            mask,
            bit,
            all,
            agenda: Vec::new(),
            reach: vec![0; targets.len()],
            way: Vec::new(),
            in_way: vec![false; class.len()],
            covered: 0,
            trail: Vec::new(),
            choices: Vec::new(),
            steps: 0,
        };
        search.push(graph.end);
        Some(search)
    }

    /// The open and running tasks of the way the last successful `run` found.
    pub(super) fn way(&self) -> &[TaskIx] {
        &self.way
    }

    /// True when a way contains every target; false when none does or the budget ran out.
    pub(super) fn run(&mut self, budget: usize) -> bool {
        loop {
            self.steps += 1;
            if self.steps > budget {
                return false;
            }
            let Some(n) = self.pop() else {
                // The check reads every formula of the derivation: it counts as that many steps.
                self.steps += self.way.len();
                if self.covered == self.all && self.shrinks_to_way() {
                    return true;
                }
                if !self.backtrack() {
                    return false;
                }
                continue;
            };
            match &self.graph.nodes[n] {
                Node::True => {}
                Node::Atom(u) => match self.class[*u] {
                    Class::Running if !self.in_way[*u] => self.join(*u),
                    Class::Open if !self.in_way[*u] => {
                        self.join(*u);
                        self.push(self.graph.roots[*u]);
                    }
                    _ => {}
                },
                Node::And(cs) => cs.iter().rev().for_each(|&c| self.push(c)),
                Node::Or(cs) => {
                    let options = self.options(cs);
                    self.choices.push(Choice {
                        options,
                        next: 0,
                        mark: self.trail.len(),
                    });
                    if !self.take_or_backtrack() {
                        return false;
                    }
                    continue;
                }
            }
            if self.lost() && !self.backtrack() {
                return false;
            }
        }
    }

    /// An OR's alternatives in the order to try them (see the module comment).
    fn options(&self, cs: &[NodeIx]) -> Vec<NodeIx> {
        let feasible: Vec<NodeIx> = cs.iter().copied().filter(|&c| self.feasible[c]).collect();
        let rank = |c: NodeIx| {
            if self.holds_now(c) {
                0
            } else if self.mask[c] & !self.covered != 0 {
                1
            } else {
                2
            }
        };
        let mut ranked: Vec<(u8, NodeIx)> = feasible.into_iter().map(|c| (rank(c), c)).collect();
        ranked.sort_by_key(|&(r, _)| r);
        ranked.into_iter().map(|(_, c)| c).collect()
    }

    /// Takes the next option of the innermost choice, backtracking past choices with no
    /// option left or where the option loses a wanted task. False when none is left.
    fn take_or_backtrack(&mut self) -> bool {
        while let Some(choice) = self.choices.last_mut() {
            let (next, mark) = (choice.next, choice.mark);
            choice.next += 1;
            let Some(&option) = choice.options.get(next) else {
                self.choices.pop();
                continue;
            };
            self.undo_to(mark);
            self.push(option);
            if !self.lost() {
                return true;
            }
        }
        false
    }

    fn backtrack(&mut self) -> bool {
        self.steps += 1;
        self.take_or_backtrack()
    }

    /// Some wanted task not reached yet can no longer be reached from the agenda.
    fn lost(&self) -> bool {
        (0..self.reach.len()).any(|b| self.covered & (1 << b) == 0 && self.reach[b] == 0)
    }

    fn push(&mut self, n: NodeIx) {
        if self.holds[n] {
            return;
        }
        self.agenda.push(n);
        self.trail.push(Undo::Pushed);
        self.count(n, 1);
    }

    fn pop(&mut self) -> Option<NodeIx> {
        let n = self.agenda.pop()?;
        self.trail.push(Undo::Popped(n));
        self.count(n, -1);
        Some(n)
    }

    fn count(&mut self, n: NodeIx, by: i32) {
        let mut bits = self.mask[n];
        while bits != 0 {
            let b = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            self.reach[b] = self.reach[b].wrapping_add_signed(by);
        }
    }

    fn join(&mut self, u: TaskIx) {
        self.in_way[u] = true;
        self.way.push(u);
        self.trail.push(Undo::Joined);
        if self.bit[u] & !self.covered != 0 {
            self.trail.push(Undo::Covered(self.covered));
            self.covered |= self.bit[u];
        }
    }

    fn undo_to(&mut self, mark: usize) {
        while self.trail.len() > mark {
            match self.trail.pop() {
                Some(Undo::Pushed) => {
                    if let Some(n) = self.agenda.pop() {
                        self.count(n, -1);
                    }
                }
                Some(Undo::Popped(n)) => {
                    self.agenda.push(n);
                    self.count(n, 1);
                }
                Some(Undo::Covered(before)) => self.covered = before,
                Some(Undo::Joined) => {
                    if let Some(u) = self.way.pop() {
                        self.in_way[u] = false;
                    }
                }
                None => break,
            }
        }
    }

    /// Whether a node holds over the done tasks and the tasks chosen so far.
    fn holds_now(&self, n: NodeIx) -> bool {
        self.holds_over(n, &self.in_way)
    }

    /// Whether the derivation, with the tasks that are not wanted taken out while it still
    /// finishes, is a way. On a dense graph nearly every derivation holds a task some other
    /// route makes up for, so backtracking until one is minimal as it stands can take
    /// exponentially long; taking such tasks out finds the way inside it. Tasks are tried
    /// from the end down, so each is weighed after every task whose formula names it, and
    /// one pass leaves every task not wanted needed. The result is a way when no wanted
    /// task can be taken out either.
    fn shrinks_to_way(&mut self) -> bool {
        let mut kept = self.in_way.clone();
        // Each task weighed reads the formulas that name it: they count as steps.
        let mut read = 0;
        for &x in self.graph.topo.iter().rev() {
            if kept[x] && !self.wanted(x) {
                read += self.graph.uses[x].len();
                self.removable(x, &mut kept);
            }
        }
        let way = self.way.iter().filter(|&&x| kept[x] && self.wanted(x));
        let minimal = way.clone().all(|&x| {
            read += self.graph.uses[x].len();
            !self.removable(x, &mut kept.clone())
        });
        self.steps += read;
        minimal
    }

    fn wanted(&self, x: TaskIx) -> bool {
        self.bit[x] != 0
    }

    /// Takes `x` out of `kept` when every formula of a kept task that names it, and the
    /// end, still hold without it; leaves `kept` as it was otherwise.
    fn removable(&self, x: TaskIx, kept: &mut [bool]) -> bool {
        kept[x] = false;
        let holds = self.graph.uses[x]
            .iter()
            .all(|&atom| match self.graph.owner[atom] {
                Owner::Task(o) if !kept[o] => true,
                // A running task's formula was not derived: read it whole.
                Owner::Task(o) if self.class[o] == Class::Running => {
                    self.holds_over(self.graph.roots[o], kept)
                }
                _ => self.still_holds(atom, kept),
            });
        if !holds {
            kept[x] = true;
        }
        holds
    }

    /// Whether the formula of `atom`, which held over `kept` with the atom's task, still
    /// holds without it (taken out of `kept`). Only the nodes above the atom can have
    /// changed: climbing, an AND falls with its part, an OR stands if another part holds.
    /// Reading every atom of the task this way answers as reading its formulas whole:
    /// where a formula falls, some atom of the task lies under a route of nodes that all
    /// fell, and the climb from it reaches the top.
    fn still_holds(&self, atom: NodeIx, kept: &[bool]) -> bool {
        let mut n = atom;
        while let Some(p) = self.graph.parent[n] {
            if let Node::Or(cs) = &self.graph.nodes[p] {
                if cs.iter().any(|&c| c != n && self.holds_over(c, kept)) {
                    return true;
                }
            }
            n = p;
        }
        false
    }

    /// Whether a node holds over the done tasks and the tasks in `kept`.
    fn holds_over(&self, n: NodeIx, kept: &[bool]) -> bool {
        match &self.graph.nodes[n] {
            Node::True => true,
            Node::Atom(u) => self.class[*u] == Class::Done || kept[*u],
            Node::And(cs) => cs.iter().all(|&c| self.holds_over(c, kept)),
            Node::Or(cs) => cs.iter().any(|&c| self.holds_over(c, kept)),
        }
    }
}
