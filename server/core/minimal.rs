//! What no minimal way of finishing can need, seen from the job's structure alone
//! (scheduling.md section 3). A way of finishing is a minimal set of tasks that finishes
//! the job; this module takes out of each formula the alternatives no minimal way needs,
//! and finds the tasks from which no final task can be reached. The graph the scheduler
//! walks is laid out from the formulas it returns, so none of those is ever dispatched, and
//! the check of a job warns about each one.
//!
//! An alternative is never needed when another alternative of the same OR holds whenever
//! it does: `(a & b) | a`, `a | a`, `x | y` where every way to `x` passes through `y`, or
//! `y & (x | y)`. "Holds whenever" rests on each task's *necessary* tasks: those that every
//! set of tasks that can do it contains (itself, every part of an AND, what all alternatives
//! of an OR share). Taking such an alternative out changes no way of finishing, since a set
//! of tasks where it holds holds the other alternative too; what the out-taken alternative
//! alone needed is then needed by no way.

use std::collections::HashMap;

use super::graph::TaskIx;
use super::precedence::Formula;

/// The job's formulas without what no minimal way needs, and what was taken out.
#[derive(Debug, Clone)]
pub struct Reduced {
    /// Per task, its precedence without the alternatives that are never needed.
    pub formulas: Vec<Formula>,
    /// The final tasks a way of finishing can end with: not those every way to which
    /// passes through another final task.
    pub finals: Vec<TaskIx>,
    /// Every alternative taken out, in definition order.
    pub redundant: Vec<Redundant>,
    /// The tasks no final task can be reached from, in definition order.
    pub dead_ends: Vec<DeadEnd>,
}

#[derive(Debug, Clone)]
pub struct Redundant {
    /// The task whose precedence has the alternative.
    pub task: TaskIx,
    /// The alternative, as written.
    pub alternative: Formula,
    /// Where it starts: the number of task ids before it in the formula.
    pub first_atom: usize,
    pub why: Why,
}

/// Why an alternative is never needed; each names the alternative that holds instead.
#[derive(Debug, Clone, PartialEq)]
pub enum Why {
    /// The same alternative is written before it.
    Repeated,
    /// The other alternative needs only tasks this one names: `(a & b) | a`.
    Suffices(Formula),
    /// The rest of the formula needs the other alternative anyway: `y & (x | y)`.
    Anyway(Formula),
    /// Every way to this alternative passes through the other one.
    Through(Formula),
}

#[derive(Debug, Clone)]
pub struct DeadEnd {
    pub task: TaskIx,
    pub why: DeadWhy,
}

#[derive(Debug, Clone, PartialEq)]
pub enum DeadWhy {
    /// No task waits for it, and it is not final.
    Unused,
    /// It is final, but every way to it passes through this final task, which ends the
    /// job first.
    AfterFinal(TaskIx),
    /// The tasks that wait for it, each with whether it leads nowhere itself (`true`) or
    /// names this task only in alternatives that are never needed (`false`).
    Waiters(Vec<(TaskIx, bool)>),
}

/// An OR with more alternatives that are not single tasks than this compares only its
/// single-task ones, which keeps a huge formula cheap (leaving more in is always safe).
const MAX_COMPARED: usize = 64;

/// Reduces the formulas of a job (ids known or not, cycles or not: what cannot be ordered
/// is left as it is).
pub fn reduce(ids: &[&str], formulas: &[&Formula], finals: &[bool]) -> Reduced {
    let n = ids.len();
    let index: HashMap<&str, TaskIx> = ids.iter().enumerate().map(|(i, id)| (*id, i)).collect();
    let mut reducer = Reducer {
        index,
        necessary: (0..n).map(|t| Tasks::one(n, t)).collect(),
        redundant: Vec::new(),
        n,
    };
    let mut reduced: Vec<Formula> = formulas.iter().map(|f| (*f).clone()).collect();
    for t in topological(formulas, &reducer.index) {
        let (formula, necessary) = reducer.formula(formulas[t], &Tasks::none(n), 0, t);
        reducer.necessary[t].union_with(&necessary);
        reduced[t] = formula;
    }
    let candidates: Vec<TaskIx> = (0..n).filter(|&t| finals[t]).collect();
    let after_final = |f: TaskIx| {
        candidates
            .iter()
            .copied()
            .find(|&g| g != f && reducer.necessary[f].contains(g))
    };
    let kept: Vec<TaskIx> = candidates
        .iter()
        .copied()
        .filter(|&f| after_final(f).is_none())
        .collect();

    let mut reached = vec![false; n];
    let mut stack = kept.clone();
    while let Some(t) = stack.pop() {
        if !std::mem::replace(&mut reached[t], true) {
            stack.extend(
                reduced[t]
                    .task_ids()
                    .into_iter()
                    .filter_map(|id| reducer.index.get(id).copied()),
            );
        }
    }
    let mut waiters: Vec<Vec<TaskIx>> = vec![Vec::new(); n];
    for (w, formula) in formulas.iter().enumerate() {
        for id in formula.task_ids() {
            if let Some(&t) = reducer.index.get(id) {
                if waiters[t].last() != Some(&w) {
                    waiters[t].push(w);
                }
            }
        }
    }
    let dead_ends = (0..n)
        .filter(|&t| !reached[t])
        .map(|t| DeadEnd {
            task: t,
            why: match after_final(t) {
                Some(g) if finals[t] => DeadWhy::AfterFinal(g),
                _ if waiters[t].is_empty() => DeadWhy::Unused,
                _ => DeadWhy::Waiters(waiters[t].iter().map(|&w| (w, !reached[w])).collect()),
            },
        })
        .collect();
    let mut redundant = reducer.redundant;
    redundant.sort_by_key(|r| (r.task, r.first_atom));
    Reduced {
        formulas: reduced,
        finals: kept,
        redundant,
        dead_ends,
    }
}

struct Reducer<'a> {
    index: HashMap<&'a str, TaskIx>,
    /// Per task reduced so far, its necessary tasks (itself included).
    necessary: Vec<Tasks>,
    redundant: Vec<Redundant>,
    n: usize,
}

impl Reducer<'_> {
    /// The formula without its redundant alternatives, and the tasks it necessarily needs.
    /// `around`: tasks the rest of the task's formula needs whenever this part matters.
    fn formula(
        &mut self,
        f: &Formula,
        around: &Tasks,
        first_atom: usize,
        task: TaskIx,
    ) -> (Formula, Tasks) {
        match f {
            Formula::True | Formula::Task(_) => (f.clone(), self.needs(f)),
            Formula::And(parts) => {
                let needs: Vec<Tasks> = parts.iter().map(|p| self.needs(p)).collect();
                // What the parts before and after each one need, so each part's
                // surroundings cost one pass.
                let mut before = vec![around.clone()];
                for need in &needs[..needs.len().saturating_sub(1)] {
                    let mut next = before[before.len() - 1].clone();
                    next.union_with(need);
                    before.push(next);
                }
                let mut after = Tasks::none(self.n);
                let mut out = vec![Formula::True; parts.len()];
                let mut all = Tasks::none(self.n);
                let starts = atom_starts(parts, first_atom);
                for i in (0..parts.len()).rev() {
                    let mut surroundings = before[i].clone();
                    surroundings.union_with(&after);
                    let (part, need) = self.formula(&parts[i], &surroundings, starts[i], task);
                    all.union_with(&need);
                    after.union_with(&needs[i]);
                    out[i] = part;
                }
                (Formula::And(out), all)
            }
            Formula::Or(parts) => self.or(parts, around, first_atom, task),
        }
    }

    fn or(
        &mut self,
        parts: &[Formula],
        around: &Tasks,
        first_atom: usize,
        task: TaskIx,
    ) -> (Formula, Tasks) {
        let starts = atom_starts(parts, first_atom);
        let alternatives: Vec<(Formula, Tasks)> = parts
            .iter()
            .zip(&starts)
            .map(|(p, &start)| self.formula(p, around, start, task))
            .collect();
        let single: Vec<Option<TaskIx>> = alternatives
            .iter()
            .map(|(f, _)| match f {
                Formula::Task(id) => self.index.get(id.as_str()).copied(),
                _ => None,
            })
            .collect();
        let compared = single.iter().filter(|s| s.is_none()).count() <= MAX_COMPARED;
        // The single-task alternatives still kept, as a set and by task, so a long OR of
        // task ids costs one pass over bit sets rather than a comparison of every pair.
        let mut by_task: HashMap<TaskIx, Vec<usize>> = HashMap::new();
        let mut singles = Tasks::none(self.n);
        for (i, s) in single.iter().enumerate() {
            if let Some(t) = *s {
                by_task.entry(t).or_default().push(i);
                singles.insert(t);
            }
        }
        let mut kept = vec![true; parts.len()];
        // From the last, so that of two alternatives that hold together the first stays.
        for i in (0..parts.len()).rev() {
            let mut holding = alternatives[i].1.clone();
            holding.union_with(around);
            let mut candidates = holding.clone();
            candidates.intersect_with(&singles);
            let other_single = candidates
                .members()
                .find_map(|t| by_task[&t].iter().copied().find(|&j| j != i && kept[j]));
            let instead = other_single.or_else(|| {
                compared
                    .then(|| {
                        (0..parts.len()).find(|&j| {
                            j != i
                                && kept[j]
                                && single[j].is_none()
                                && self.holds(&alternatives[j].0, &holding)
                        })
                    })
                    .flatten()
            });
            if let Some(j) = instead {
                kept[i] = false;
                if let Some(t) = single[i] {
                    if by_task[&t].iter().all(|&k| k == i || !kept[k]) {
                        singles.remove(t);
                    }
                }
                let why = self.why(&parts[i], &parts[j], around);
                self.redundant.push(Redundant {
                    task,
                    alternative: parts[i].clone(),
                    first_atom: starts[i],
                    why,
                });
            }
        }
        let mut survivors: Vec<(Formula, Tasks)> = alternatives
            .into_iter()
            .zip(kept)
            .filter_map(|(alternative, kept)| kept.then_some(alternative))
            .collect();
        if survivors.len() == 1 {
            return survivors.remove(0);
        }
        let mut shared: Option<Tasks> = None;
        let mut kept_parts = Vec::with_capacity(survivors.len());
        for (f, need) in survivors {
            match &mut shared {
                Some(s) => s.intersect_with(&need),
                None => shared = Some(need),
            }
            kept_parts.push(f);
        }
        let shared = shared.unwrap_or_else(|| Tasks::none(self.n));
        (Formula::Or(kept_parts), shared)
    }

    fn why(&self, alternative: &Formula, instead: &Formula, around: &Tasks) -> Why {
        let named = self.named(alternative);
        if alternative == instead {
            Why::Repeated
        } else if self.holds(instead, &named) {
            Why::Suffices(instead.clone())
        } else if self.holds(instead, around) {
            Why::Anyway(instead.clone())
        } else {
            Why::Through(instead.clone())
        }
    }

    /// The tasks every set of tasks where `f` holds contains (before any reduction).
    fn needs(&self, f: &Formula) -> Tasks {
        match f {
            Formula::True => Tasks::none(self.n),
            Formula::Task(id) => self
                .index
                .get(id.as_str())
                .map_or_else(|| Tasks::none(self.n), |&t| self.necessary[t].clone()),
            Formula::And(parts) => {
                let mut all = Tasks::none(self.n);
                parts.iter().for_each(|p| all.union_with(&self.needs(p)));
                all
            }
            Formula::Or(parts) => parts
                .iter()
                .map(|p| self.needs(p))
                .reduce(|mut shared, need| {
                    shared.intersect_with(&need);
                    shared
                })
                .unwrap_or_else(|| Tasks::none(self.n)),
        }
    }

    /// The tasks a formula names.
    fn named(&self, f: &Formula) -> Tasks {
        let mut named = Tasks::none(self.n);
        for id in f.task_ids() {
            if let Some(&t) = self.index.get(id) {
                named.insert(t);
            }
        }
        named
    }

    fn holds(&self, f: &Formula, tasks: &Tasks) -> bool {
        f.eval(&|id| self.index.get(id).is_some_and(|&t| tasks.contains(t)))
    }
}

/// Where each part starts, counted in task ids from the start of the whole formula.
fn atom_starts(parts: &[Formula], first_atom: usize) -> Vec<usize> {
    let mut at = first_atom;
    parts
        .iter()
        .map(|p| {
            let start = at;
            at += p.task_ids().len();
            start
        })
        .collect()
}

/// The tasks in an order where each comes after every task its formula names; tasks on a
/// cycle (or after one) are left out.
fn topological(formulas: &[&Formula], index: &HashMap<&str, TaskIx>) -> Vec<TaskIx> {
    let n = formulas.len();
    let mut waiting = vec![0usize; n];
    let mut successors: Vec<Vec<TaskIx>> = vec![Vec::new(); n];
    for (t, formula) in formulas.iter().enumerate() {
        let mut preds: Vec<TaskIx> = formula
            .task_ids()
            .into_iter()
            .filter_map(|id| index.get(id).copied())
            .collect();
        preds.sort_unstable();
        preds.dedup();
        waiting[t] = preds.len();
        preds.into_iter().for_each(|p| successors[p].push(t));
    }
    let mut ready: Vec<TaskIx> = (0..n).filter(|&t| waiting[t] == 0).collect();
    let mut order = Vec::with_capacity(n);
    while let Some(t) = ready.pop() {
        order.push(t);
        for &s in &successors[t] {
            waiting[s] -= 1;
            if waiting[s] == 0 {
                ready.push(s);
            }
        }
    }
    order
}

/// A set of tasks, one bit each.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Tasks(Vec<u64>);

impl Tasks {
    fn none(n: usize) -> Tasks {
        Tasks(vec![0; n.div_ceil(64)])
    }

    fn one(n: usize, t: TaskIx) -> Tasks {
        let mut set = Tasks::none(n);
        set.insert(t);
        set
    }

    fn insert(&mut self, t: TaskIx) {
        self.0[t / 64] |= 1 << (t % 64);
    }

    fn remove(&mut self, t: TaskIx) {
        self.0[t / 64] &= !(1 << (t % 64));
    }

    /// The tasks in the set, in order.
    fn members(&self) -> impl Iterator<Item = TaskIx> + '_ {
        self.0.iter().enumerate().flat_map(|(w, &word)| {
            let mut rest = word;
            std::iter::from_fn(move || {
                (rest != 0).then(|| {
                    let bit = rest.trailing_zeros() as usize;
                    rest &= rest - 1;
                    w * 64 + bit
                })
            })
        })
    }

    fn contains(&self, t: TaskIx) -> bool {
        self.0[t / 64] & (1 << (t % 64)) != 0
    }

    fn union_with(&mut self, other: &Tasks) {
        self.0.iter_mut().zip(&other.0).for_each(|(a, b)| *a |= b);
    }

    fn intersect_with(&mut self, other: &Tasks) {
        self.0.iter_mut().zip(&other.0).for_each(|(a, b)| *a &= b);
    }
}
