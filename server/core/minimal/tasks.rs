//! A set of tasks, one bit each: what the reduction's necessary tasks are kept in, so a
//! union or an intersection costs the job's tasks over 64.

use crate::core::graph::TaskIx;

#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct Tasks(Vec<u64>);

impl Tasks {
    pub(super) fn none(n: usize) -> Tasks {
        Tasks(vec![0; n.div_ceil(64)])
    }

    pub(super) fn one(n: usize, t: TaskIx) -> Tasks {
        let mut set = Tasks::none(n);
        set.insert(t);
        set
    }

    pub(super) fn insert(&mut self, t: TaskIx) {
        self.0[t / 64] |= 1 << (t % 64);
    }

    pub(super) fn remove(&mut self, t: TaskIx) {
        self.0[t / 64] &= !(1 << (t % 64));
    }

    /// The tasks in the set, in order.
    pub(super) fn members(&self) -> impl Iterator<Item = TaskIx> + '_ {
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

    pub(super) fn contains(&self, t: TaskIx) -> bool {
        self.0[t / 64] & (1 << (t % 64)) != 0
    }

    pub(super) fn union_with(&mut self, other: &Tasks) {
        self.0.iter_mut().zip(&other.0).for_each(|(a, b)| *a |= b);
    }

    pub(super) fn intersect_with(&mut self, other: &Tasks) {
        self.0.iter_mut().zip(&other.0).for_each(|(a, b)| *a &= b);
    }
}
