//! What no minimal way of finishing can need, seen from the job's structure alone
//! (docs/scheduling.md, ways of finishing). A way of finishing is a minimal set of tasks that finishes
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

mod reducer;
mod tasks;

use super::graph::TaskIx;
use super::precedence::Formula;
use reducer::Reducer;
use tasks::Tasks;

/// The job's formulas without what no minimal way needs, and what was taken out.
#[derive(Debug, Clone)]
pub(crate) struct Reduced {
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
pub(crate) struct Redundant {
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
pub(crate) enum Why {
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
pub(crate) struct DeadEnd {
    pub task: TaskIx,
    pub why: DeadWhy,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum DeadWhy {
    /// No task waits for it, and it is not final.
    Unused,
    /// It is final, but every way to it passes through this final task, which ends the
    /// job first.
    AfterFinal(TaskIx),
    /// The tasks that wait for it, each with whether it leads nowhere itself (`true`) or
    /// names this task only in alternatives that are never needed (`false`).
    Waiters(Vec<(TaskIx, bool)>),
}

/// Reduces the formulas of a job (ids known or not, cycles or not: what cannot be ordered
/// is left as it is).
pub(crate) fn reduce(ids: &[&str], formulas: &[&Formula], finals: &[bool]) -> Reduced {
    let n = ids.len();
    let index: HashMap<&str, TaskIx> = ids.iter().enumerate().map(|(i, id)| (*id, i)).collect();
    let mut reducer = Reducer::new(index, n);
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
