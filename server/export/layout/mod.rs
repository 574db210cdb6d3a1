//! A layered layout of a job's AND/OR graph, for the drawing: each task in the column after
//! the last task it waits for, and the tasks of a column ordered to cross few edges (the
//! barycentre heuristic, swept back and forth). Pure geometry; `svg` draws it.
//!
//! It scales to the largest job the intake takes (docs/job-files.md): the columns come from
//! one pass in topological order, crossings are counted as inversions (n log n), and long
//! edges are routed through bends only within a budget proportional to the graph (shortest
//! edges first), so a dense job of 2,000 tasks does not become millions of bends. A job
//! within the budget is laid out exactly as [`reference::layout`], the straightforward
//! version the tests compare against and the bench measures.

use std::collections::HashMap;

use crate::core::job::Job;

mod order;
pub mod reference;

/// Where each task goes: its column and its row in that column. Places past the tasks are
/// the bends of long edges: an edge that skips columns passes through a bend in each, so it
/// is ordered like a task and never runs through a box (within the bend budget).
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub column: Vec<usize>,
    pub row: Vec<usize>,
    /// Per (from, to) task pair, the bends the edge passes through, in order.
    pub bends: HashMap<(usize, usize), Vec<usize>>,
    pub columns: usize,
    pub rows: usize,
    /// Per task, its alternatives: each a set of task indices it may wait for.
    pub alternatives: Vec<Vec<Vec<usize>>>,
}

/// More alternatives than this and a task's precedence is drawn as its single AND of all.
const MAX_ALTERNATIVES: usize = 16;

/// Bends per task and edge of the graph that long edges may use together.
const BENDS_PER_ELEMENT: usize = 4;

pub fn layout(job: &Job) -> Layout {
    let alternatives = alternatives(job);
    let preds = predecessors(&alternatives);
    let column = columns(&preds);
    let edges: usize = preds.iter().map(Vec::len).sum();
    let budget = BENDS_PER_ELEMENT * (preds.len() + edges);
    order::arrange(alternatives, &preds, column, budget, order::inversions)
}

/// Per task, its alternatives as sets of task indices (unknown ids left out).
fn alternatives(job: &Job) -> Vec<Vec<Vec<usize>>> {
    let index: HashMap<&str, usize> = job
        .tasks
        .iter()
        .enumerate()
        .map(|(i, t)| (t.id.as_str(), i))
        .collect();
    job.tasks
        .iter()
        .map(|t| {
            let sets = t
                .precedence
                .alternatives(MAX_ALTERNATIVES)
                .unwrap_or_else(|| {
                    let mut all: Vec<String> = t
                        .precedence
                        .task_ids()
                        .iter()
                        .map(|s| s.to_string())
                        .collect();
                    all.sort();
                    all.dedup();
                    vec![all]
                });
            sets.into_iter()
                .map(|set| {
                    set.iter()
                        .filter_map(|id| index.get(id.as_str()).copied())
                        .collect::<Vec<_>>()
                })
                .filter(|set| !set.is_empty())
                .collect()
        })
        .collect()
}

/// Per task, every task any of its alternatives waits for, sorted.
fn predecessors(alternatives: &[Vec<Vec<usize>>]) -> Vec<Vec<usize>> {
    alternatives
        .iter()
        .map(|alts| {
            let mut all: Vec<usize> = alts.iter().flatten().copied().collect();
            all.sort_unstable();
            all.dedup();
            all
        })
        .collect()
}

/// The longest path to each task from the tasks that wait for nothing, in one pass in
/// topological order (Kahn). Tasks on a cycle (a draft may have one) come after what they
/// wait for outside it, as far as that is known.
fn columns(preds: &[Vec<usize>]) -> Vec<usize> {
    let n = preds.len();
    let mut waiting: Vec<usize> = preds.iter().map(Vec::len).collect();
    let mut succs = vec![Vec::new(); n];
    for (t, ps) in preds.iter().enumerate() {
        ps.iter().for_each(|&p| succs[p].push(t));
    }
    let mut column = vec![0usize; n];
    let mut placed = vec![false; n];
    let mut ready: Vec<usize> = (0..n).filter(|&t| waiting[t] == 0).collect();
    while let Some(t) = ready.pop() {
        placed[t] = true;
        for &s in &succs[t] {
            column[s] = column[s].max(column[t] + 1);
            waiting[s] -= 1;
            if waiting[s] == 0 {
                ready.push(s);
            }
        }
    }
    for t in (0..n).filter(|&t| !placed[t]) {
        let after = preds[t]
            .iter()
            .filter(|&&p| placed[p])
            .map(|&p| column[p] + 1);
        column[t] = column[t].max(after.max().unwrap_or(0)).min(n - 1);
    }
    column
}

#[cfg(test)]
mod tests;
