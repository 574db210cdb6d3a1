//! Whether a pending task may start: its precedence as written holds over the done tasks.
//! The scheduler asks it of every pending task at every decision, so each formula is laid
//! out once over task indices rather than looking its ids up by name each time. Both
//! walks recurse as deep as a formula nests, which parsing bounds
//! ([`MAX_NESTING`](super::precedence::MAX_NESTING)), as `Formula::eval` does.

use std::collections::HashMap;

use super::graph::TaskIx;
use super::precedence::Formula;

#[derive(Debug, Clone)]
enum Cond {
    True,
    Task(TaskIx),
    /// An id no task has (only in a job that is not valid): never holds.
    Unknown,
    All(Vec<Cond>),
    Any(Vec<Cond>),
}

/// Per task, its precedence over task indices.
#[derive(Debug, Clone, Default)]
pub(crate) struct Readiness(Vec<Cond>);

impl Readiness {
    pub(crate) fn new<'f>(
        precedences: impl IntoIterator<Item = &'f Formula>,
        index: &HashMap<String, TaskIx>,
    ) -> Readiness {
        Readiness(
            precedences
                .into_iter()
                .map(|f| Cond::of(f, index))
                .collect(),
        )
    }

    /// Whether task `t`'s precedence holds when `done` says which tasks are done.
    pub(crate) fn ready(&self, t: TaskIx, done: &impl Fn(TaskIx) -> bool) -> bool {
        self.0[t].holds(done)
    }
}

impl Cond {
    fn of(f: &Formula, index: &HashMap<String, TaskIx>) -> Cond {
        match f {
            Formula::True => Cond::True,
            Formula::Task(id) => index.get(id).map_or(Cond::Unknown, |&t| Cond::Task(t)),
            Formula::And(parts) => Cond::All(parts.iter().map(|p| Cond::of(p, index)).collect()),
            Formula::Or(parts) => Cond::Any(parts.iter().map(|p| Cond::of(p, index)).collect()),
        }
    }

    fn holds(&self, done: &impl Fn(TaskIx) -> bool) -> bool {
        match self {
            Cond::True => true,
            Cond::Task(t) => done(*t),
            Cond::Unknown => false,
            Cond::All(parts) => parts.iter().all(|p| p.holds(done)),
            Cond::Any(parts) => parts.iter().any(|p| p.holds(done)),
        }
    }
}
