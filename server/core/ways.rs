//! Which tasks some way of finishing the job still needs (docs/scheduling.md).
//!
//! A *way of finishing* is a minimal set of tasks that finishes the job: every formula of
//! its tasks holds over it and the done tasks, it has a final task, and taking out any one
//! of its tasks leaves a set that no longer does. A way consistent with the run contains
//! every running task, since running work cannot be taken back. The graph is laid out
//! without the alternatives no way can need (`minimal`), and the walks here follow
//! *derivations*: from a final task, for every task one alternative at each OR of its
//! precedence; done tasks need nothing more, and an OR that already holds through done
//! tasks needs none of its alternatives.
//!
//! Two questions, answered two ways:
//! - [`Ways::needed`]: the tasks some derivation that reaches every running task needs, in
//!   one walk down from the end that carries which running tasks must still be reached
//!   below each node. Every task of a way is among them; a derivation need not be minimal
//!   (two routes may pick different alternatives at a shared task), so it may keep a task
//!   no way needs. Linear in the size of the graph. It decides what is discarded, which
//!   therefore never drops a task a way needs.
//! - [`Ways::compatible`]: whether a way contains every running task and one more: an
//!   exact search (`ways_exact`), run only for the few tasks about to be dispatched and
//!   for the equivalent tasks the level rule weighs. If a pathological graph exhausts its
//!   budget it answers no, which leaves the task waiting rather than risk running two
//!   equivalent paths at once.

use std::cell::RefCell;

use super::graph::{Graph, Node, NodeIx, TaskIx};
use super::ways_exact::Search;

/// What a task is to the search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Class {
    /// Done: needs nothing, counts as holding.
    Done,
    /// Running: every way must use it.
    Running,
    /// Not started and may be done: a way may include it.
    Open,
    /// Not started and may not be done (failed, discarded, its actor away, above the level).
    Closed,
}

/// Running tasks tracked one bit each; a cell has fewer actors than this.
const MAX_RUNNING: usize = 6;

/// Steps of the exact search, beyond one derivation of the whole graph and its check,
/// before it gives up (and answers no). A search that ends in no may spend all of it, once
/// per task asked about: at 200,000 a run of the densest 400-task job took 8 s of
/// scheduling, at 20,000 it takes 2.7 s (release build).
const BUDGET: usize = 20_000;

/// Steps one derivation of the whole graph and its check can take: each node expanded
/// once, each task's formulas read once to take it out, and once more to see it needed.
/// Without it a plain job of ANDs over 1,900 tasks of 8 ids each ran out before the search
/// could finish its only derivation, and the run was blocked before its first step.
fn allowance(graph: &Graph) -> usize {
    graph.nodes.len() + 2 * graph.uses.iter().map(Vec::len).sum::<usize>() + graph.roots.len()
}

/// A set of subsets of the running tasks (bit `s` set: subset `s` can be reached).
type Family = u64;

pub(crate) struct Ways<'g> {
    graph: &'g Graph,
    /// Owned, so a decision can keep the ways of one state for the next step (`scheduler`).
    class: Vec<Class>,
    feasible: Vec<bool>,
    holds: Vec<bool>,
    /// Bit per running task.
    bit: Vec<u8>,
    all: usize,
    /// Per node: which sets of running tasks a derivation from it can reach.
    family: Vec<Family>,
    /// Per node: no OR the walk could reach lies below it, so the walk reaches the same
    /// tasks below it whatever it owes there.
    or_free: Vec<bool>,
    needed: Option<Vec<bool>>,
    /// The answers of [`Ways::compatible`] so far: the scheduler asks about a task again
    /// for each candidate whose level rule weighs it.
    compatible: RefCell<Vec<Option<bool>>>,
}

impl<'g> Ways<'g> {
    pub(crate) fn new(graph: &'g Graph, class: &[Class]) -> Ways<'g> {
        let running: Vec<TaskIx> = (0..class.len())
            .filter(|&t| class[t] == Class::Running)
            .take(MAX_RUNNING)
            .collect();
        let mut bit = vec![0u8; class.len()];
        for (i, &r) in running.iter().enumerate() {
            bit[r] = 1 << i;
        }
        let mut ways = Ways {
            graph,
            class: class.to_vec(),
            feasible: vec![false; graph.nodes.len()],
            holds: vec![false; graph.nodes.len()],
            bit,
            all: (1usize << running.len()) - 1,
            family: vec![0; graph.nodes.len()],
            or_free: vec![true; graph.nodes.len()],
            needed: None,
            compatible: RefCell::new(vec![None; class.len()]),
        };
        // Only an open task's formula is read (through the atoms that name it): a done or
        // running task needs nothing more and a closed one cannot be used, so the formulas
        // of the part of the job already done are skipped.
        for &t in &graph.topo {
            if ways.class[t] == Class::Open {
                ways.eval(Some(t));
            }
        }
        ways.eval(None);
        if ways.feasible[graph.end] && ways.family[graph.end] & (1 << ways.all) != 0 {
            ways.needed = Some(ways.walk());
        }
        ways
    }

    /// The open tasks some way of finishing needs, or `None` when no way uses every
    /// running task (or no way is left at all).
    pub(crate) fn needed(&self) -> Option<&[bool]> {
        self.needed.as_deref()
    }

    /// The classes these ways were found for.
    pub(crate) fn classes(&self) -> &[Class] {
        &self.class
    }

    /// Whether the task of an atom can be part of a way, and what it reaches.
    fn task_family(&self, t: TaskIx) -> (bool, Family) {
        match self.class.get(t) {
            Some(Class::Done) => (true, 1),
            Some(Class::Running) => (true, 1 | 1 << self.bit[t]),
            Some(Class::Open) if self.feasible[self.graph.roots[t]] => {
                (true, self.family[self.graph.roots[t]])
            }
            _ => (false, 0),
        }
    }

    /// Bottom-up over one formula (`None`: the end's): can each node hold, does it hold
    /// already, which running tasks it reaches. A formula is laid out each node before its
    /// parts, so going through it backwards meets the parts first: no recursion.
    fn eval(&mut self, task: Option<TaskIx>) {
        for n in self.graph.formula_nodes(task).rev() {
            self.eval_node(n);
        }
    }

    fn eval_node(&mut self, n: NodeIx) {
        let (feasible, holds, family) = match &self.graph.nodes[n] {
            Node::True => (true, true, 1),
            Node::Atom(t) => {
                let (feasible, family) = self.task_family(*t);
                let class = self.class.get(*t);
                if class == Some(&Class::Open) {
                    self.or_free[n] = self.or_free[self.graph.roots[*t]];
                }
                (feasible, class == Some(&Class::Done), family)
            }
            // One pass over the parts: a formula of every open task is read at each decision.
            Node::And(cs) => {
                let (mut feasible, mut holds, mut or_free, mut family) = (true, true, true, 1);
                for &c in cs {
                    if self.feasible[c] {
                        family = combine(family, self.family[c]);
                    } else {
                        feasible = false;
                    }
                    holds &= self.holds[c];
                    or_free &= self.or_free[c];
                }
                self.or_free[n] = or_free;
                (feasible, holds, family)
            }
            Node::Or(cs) => {
                let (mut feasible, mut holds, mut family) = (false, false, 0);
                for &c in cs {
                    if self.feasible[c] {
                        family |= self.family[c];
                        feasible = true;
                    }
                    holds |= self.holds[c];
                }
                self.or_free[n] = false;
                (feasible, holds, family)
            }
        };
        self.feasible[n] = feasible;
        self.holds[n] = holds;
        // The walk does not go below what holds or cannot.
        self.or_free[n] |= holds || !feasible;
        // What already holds needs nothing below it, so reaches no running task.
        self.family[n] = if holds { 1 } else { family };
    }

    /// Top-down from the end, each node visited with the running tasks it must reach.
    fn walk(&self) -> Vec<bool> {
        let mut needed = vec![false; self.class.len()];
        let mut seen = vec![0u64; self.graph.nodes.len()];
        let mut stack = vec![(self.graph.end, self.all)];
        // Per AND visited: what its parts from each one to the last reach together.
        let mut after: Vec<Family> = Vec::new();
        while let Some((n, owed)) = stack.pop() {
            // Below an AND every part is visited with some share of what is owed, so
            // without an OR below, what is owed decides nothing: one visit does.
            let owed = if self.or_free[n] { 0 } else { owed };
            if seen[n] & (1 << owed) != 0 || self.holds[n] || !self.feasible[n] {
                continue;
            }
            seen[n] |= 1 << owed;
            match &self.graph.nodes[n] {
                Node::True => {}
                Node::Atom(t) => {
                    if self.class[*t] == Class::Open {
                        needed[*t] = true;
                        stack.push((self.graph.roots[*t], owed));
                    }
                }
                Node::Or(cs) => {
                    for &c in cs {
                        if self.feasible[c] && self.family[c] & (1 << owed) != 0 {
                            stack.push((c, owed));
                        }
                    }
                }
                // Owing nothing, every part owes nothing (a part that can be done can also
                // be done without reaching a running task).
                Node::And(cs) if owed == 0 => stack.extend(cs.iter().map(|&c| (c, 0))),
                Node::And(cs) => {
                    // Each part may take any share of what is owed that the others can
                    // make up the rest of. What the others reach together is the parts
                    // before it combined with the parts after it.
                    after.clear();
                    after.push(1);
                    for &c in cs.iter().rev() {
                        let last = after[after.len() - 1];
                        after.push(combine(self.family[c], last));
                    }
                    let mut before = 1;
                    for (i, &c) in cs.iter().enumerate() {
                        let others = combine(before, after[cs.len() - 1 - i]);
                        before = combine(before, self.family[c]);
                        let within = |s: &u32| *s as usize & !owed == 0;
                        for share in members(self.family[c]).filter(within) {
                            let fits = members(others)
                                .filter(within)
                                .any(|rest| (share | rest) as usize == owed);
                            if fits {
                                stack.push((c, share as usize));
                            }
                        }
                    }
                }
            }
        }
        needed
    }

    /// The tasks still to do (open or running) of one way of finishing that uses every
    /// running task: the first the exact search finds. `None` when no way is left or the
    /// search ran out of its budget.
    pub(crate) fn one_way(&self) -> Option<Vec<TaskIx>> {
        self.needed.as_ref()?;
        let targets: Vec<TaskIx> = (0..self.class.len())
            .filter(|&r| self.class[r] == Class::Running)
            .collect();
        let mut search = Search::new(
            self.graph,
            &self.class,
            &self.feasible,
            &self.holds,
            &targets,
        )?;
        search
            .run(BUDGET + allowance(self.graph))
            .then(|| search.way().to_vec())
    }

    /// Takes as known that no way of finishing contains every running task and one of the
    /// tasks `refused` marks (as an earlier [`Ways::refused`] over fewer running tasks or
    /// more open ones found).
    pub(crate) fn refusing(self, refused: &[bool]) -> Ways<'g> {
        for (answer, _) in self
            .compatible
            .borrow_mut()
            .iter_mut()
            .zip(refused)
            .filter(|(_, r)| **r)
        {
            *answer = Some(false);
        }
        self
    }

    /// The tasks [`Ways::compatible`] has answered no for so far. With more tasks running
    /// or fewer open, no way can contain them either: the ways that contain more tasks, or
    /// are made of fewer, are among these ones.
    pub(crate) fn refused(&self) -> Vec<bool> {
        self.compatible
            .borrow()
            .iter()
            .map(|a| *a == Some(false))
            .collect()
    }

    /// Whether a way of finishing contains every running task and also `t`.
    pub(crate) fn compatible(&self, t: TaskIx) -> bool {
        if let Some(known) = self.compatible.borrow()[t] {
            return known;
        }
        let answer = self.needed.as_ref().is_some_and(|n| n[t]) && {
            let mut targets: Vec<TaskIx> = (0..self.class.len())
                .filter(|&r| self.class[r] == Class::Running)
                .collect();
            targets.push(t);
            Search::new(
                self.graph,
                &self.class,
                &self.feasible,
                &self.holds,
                &targets,
            )
            .is_some_and(|mut search| search.run(BUDGET + allowance(self.graph)))
        };
        self.compatible.borrow_mut()[t] = Some(answer);
        answer
    }
}

/// `{a | b : a in x, b in y}` over families of subsets.
fn combine(x: Family, y: Family) -> Family {
    // Most nodes reach no running task: `{∅}` combines to the other side.
    if x == 1 {
        return y;
    }
    if y == 1 {
        return x;
    }
    let mut out = 0;
    for a in members(x) {
        for b in members(y) {
            out |= 1u64 << (a | b);
        }
    }
    out
}

/// The subsets (bit patterns) a family holds.
fn members(family: Family) -> impl Iterator<Item = u32> {
    let mut rest = family;
    std::iter::from_fn(move || {
        (rest != 0).then(|| {
            let s = rest.trailing_zeros();
            rest &= rest - 1;
            s
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::precedence::Formula;

    /// `y` waits for `a` or `b`; `p` and `q` both wait for `y`; the job ends after both.
    fn shared_choice() -> Graph {
        let f = |text: &str| Formula::parse(text).unwrap();
        let formulas = [f(""), f(""), f("a | b"), f("y"), f("y"), f("p & q")];
        let refs: Vec<&Formula> = formulas.iter().collect();
        Graph::build(
            &["a", "b", "y", "p", "q", "end"],
            &refs,
            &[false, false, false, false, false, true],
        )
    }

    #[test]
    fn a_task_competing_with_running_work_at_a_shared_task_is_not_compatible() {
        let graph = shared_choice();
        let class = [
            Class::Running,
            Class::Open,
            Class::Open,
            Class::Open,
            Class::Open,
            Class::Open,
        ];
        let ways = Ways::new(&graph, &class);
        let needed = ways.needed().unwrap();
        // The linear walk keeps b (it reads the two routes to y as separate choices) ...
        assert!(needed[1] && needed[2] && needed[5]);
        // ... the exact check does not let it run beside a.
        assert!(!ways.compatible(1));
        assert!(ways.compatible(2), "y itself goes with a");
    }

    #[test]
    fn a_task_that_would_make_a_running_one_unnecessary_is_not_compatible() {
        // f = p & q, p = a | b, q = b | c: with a running, b would leave a needed by nothing.
        let f = |text: &str| Formula::parse(text).unwrap();
        let formulas = [f(""), f(""), f(""), f("a | b"), f("b | c"), f("p & q")];
        let refs: Vec<&Formula> = formulas.iter().collect();
        let graph = Graph::build(
            &["a", "b", "c", "p", "q", "f"],
            &refs,
            &[false, false, false, false, false, true],
        );
        let mut class = [Class::Open; 6];
        class[0] = Class::Running;
        let ways = Ways::new(&graph, &class);
        assert!(ways.needed().unwrap()[1], "the quick walk keeps b");
        assert!(!ways.compatible(1), "no way has both a and b");
        assert!(ways.compatible(2), "a and c make a way");
    }

    #[test]
    fn with_nothing_running_every_alternative_is_needed() {
        let graph = shared_choice();
        let class = [Class::Open; 6];
        let ways = Ways::new(&graph, &class);
        assert_eq!(ways.needed().unwrap(), &[true; 6]);
        assert!(ways.compatible(0) && ways.compatible(1));
    }

    #[test]
    fn no_way_is_left_when_a_needed_task_is_closed() {
        let graph = shared_choice();
        let class = [
            Class::Closed,
            Class::Closed,
            Class::Open,
            Class::Open,
            Class::Open,
            Class::Open,
        ];
        assert!(Ways::new(&graph, &class).needed().is_none());
    }
}
