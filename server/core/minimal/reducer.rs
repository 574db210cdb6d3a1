//! Taking the alternatives no minimal way needs out of one formula at a time, in the
//! order of the graph, keeping each task's necessary tasks for the ones after it (see the
//! module above).

use std::collections::HashMap;

use super::tasks::Tasks;
use super::{Redundant, Why};
use crate::core::graph::TaskIx;
use crate::core::precedence::Formula;

/// An OR with more alternatives that are not single tasks than this compares only its
/// single-task ones, which keeps a huge formula cheap (leaving more in is always safe).
const MAX_COMPARED: usize = 64;

pub(super) struct Reducer<'a> {
    pub index: HashMap<&'a str, TaskIx>,
    /// Per task reduced so far, its necessary tasks (itself included).
    pub necessary: Vec<Tasks>,
    pub redundant: Vec<Redundant>,
    n: usize,
}

impl<'a> Reducer<'a> {
    pub(super) fn new(index: HashMap<&'a str, TaskIx>, n: usize) -> Reducer<'a> {
        Reducer {
            index,
            necessary: (0..n).map(|t| Tasks::one(n, t)).collect(),
            redundant: Vec::new(),
            n,
        }
    }

    /// The formula without its redundant alternatives, and the tasks it necessarily needs.
    /// `around`: tasks the rest of the task's formula needs whenever this part matters.
    pub(super) fn formula(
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
