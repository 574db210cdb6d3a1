//! The layout as first written: columns by a fixpoint over all tasks, every long edge routed
//! through bends, crossings counted pair by pair. Quadratic and worse on big jobs, so the
//! server does not use it; it is what [`super::layout`] must give on any job within its
//! bend budget (the tests hold the two together) and the baseline the `pages` bench times.

use super::order::{self, edge_rows};
use super::{Layout, alternatives, predecessors};
use crate::core::job::Job;

pub fn layout(job: &Job) -> Layout {
    let alternatives = alternatives(job);
    let preds = predecessors(&alternatives);
    let column = fixpoint_columns(&preds);
    order::arrange(alternatives, &preds, column, usize::MAX, pairwise)
}

/// Longest path from the tasks that wait for nothing, by relaxing every task until nothing
/// changes (n passes at worst).
fn fixpoint_columns(preds: &[Vec<usize>]) -> Vec<usize> {
    let n = preds.len();
    let mut column = vec![0usize; n];
    for _ in 0..n {
        let mut changed = false;
        for t in 0..n {
            let want = preds[t].iter().map(|&p| column[p] + 1).max().unwrap_or(0);
            if want > column[t] && want < n {
                column[t] = want;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    column
}

/// Crossing pairs of edges into the same column, every pair looked at.
pub fn pairwise(by_column: &[Vec<usize>], preds: &[Vec<usize>], row: &[usize]) -> usize {
    let mut total = 0;
    for edges in edge_rows(by_column, preds, row) {
        for (i, a) in edges.iter().enumerate() {
            total += edges[i + 1..]
                .iter()
                .filter(|b| (a.0 as i64 - b.0 as i64) * (a.1 as i64 - b.1 as i64) < 0)
                .count();
        }
    }
    total
}
