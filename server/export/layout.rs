//! A layered layout of a job's AND/OR graph, for the drawing: each task in the column after
//! the last task it waits for, and the tasks of a column ordered to cross few edges (the
//! barycentre heuristic, swept back and forth). Pure geometry; `svg` draws it.

use std::collections::HashMap;

use crate::core::job::Job;

/// Where each task goes: its column and its row in that column. Places past the tasks are
/// the bends of long edges: an edge that skips columns passes through a bend in each, so it
/// is ordered like a task and never runs through a box.
#[derive(Debug, Clone)]
pub(super) struct Layout {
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

pub(super) fn layout(job: &Job) -> Layout {
    let index: HashMap<&str, usize> = job
        .tasks
        .iter()
        .enumerate()
        .map(|(i, t)| (t.id.as_str(), i))
        .collect();
    let alternatives: Vec<Vec<Vec<usize>>> = job
        .tasks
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
        .collect();
    let preds: Vec<Vec<usize>> = alternatives
        .iter()
        .map(|alts| {
            let mut all: Vec<usize> = alts.iter().flatten().copied().collect();
            all.sort_unstable();
            all.dedup();
            all
        })
        .collect();

    // Longest path from the tasks that wait for nothing; a fixpoint, safe on any valid job.
    let n = job.tasks.len();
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
    let columns = column.iter().max().map_or(0, |c| c + 1);
    // Bends for the edges that skip columns; `links` joins neighbouring columns.
    let mut links: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut bends = HashMap::new();
    for (t, ps) in preds.iter().enumerate() {
        for &p in ps {
            let mut from = p;
            let mut chain = Vec::new();
            for c in column[p] + 1..column[t] {
                let bend = column.len();
                column.push(c);
                links.push(vec![from]);
                chain.push(bend);
                from = bend;
            }
            links[t].push(from);
            bends.insert((p, t), chain);
        }
    }
    let preds = links;
    let places = column.len();
    let mut by_column: Vec<Vec<usize>> = vec![Vec::new(); columns];
    (0..places).for_each(|t| by_column[column[t]].push(t));

    let mut succs = vec![Vec::new(); places];
    for (t, ps) in preds.iter().enumerate() {
        ps.iter().for_each(|&p| succs[p].push(t));
    }
    let mut row = vec![0usize; places];
    let place = |by_column: &Vec<Vec<usize>>, row: &mut Vec<usize>| {
        for tasks in by_column {
            tasks.iter().enumerate().for_each(|(r, &t)| row[t] = r);
        }
    };
    place(&by_column, &mut row);
    // Sweep back and forth, keeping the order that crosses fewest edges.
    let mut best = (crossings(&by_column, &preds, &row), by_column.clone());
    for sweep in 0..8 {
        let forward = sweep % 2 == 0;
        let order: Vec<usize> = if forward {
            (1..columns).collect()
        } else {
            (0..columns.saturating_sub(1)).rev().collect()
        };
        for c in order {
            let neighbours = if forward { &preds } else { &succs };
            let mut keyed: Vec<(f64, usize, usize)> = by_column[c]
                .iter()
                .enumerate()
                .map(|(r, &t)| {
                    let ns = &neighbours[t];
                    let key = if ns.is_empty() {
                        r as f64
                    } else {
                        ns.iter().map(|&p| row[p] as f64).sum::<f64>() / ns.len() as f64
                    };
                    (key, r, t)
                })
                .collect();
            keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            by_column[c] = keyed.into_iter().map(|(_, _, t)| t).collect();
            by_column[c]
                .iter()
                .enumerate()
                .for_each(|(r, &t)| row[t] = r);
        }
        let now = crossings(&by_column, &preds, &row);
        if now < best.0 {
            best = (now, by_column.clone());
        }
    }
    by_column = best.1;
    place(&by_column, &mut row);
    let rows = by_column.iter().map(Vec::len).max().unwrap_or(0);
    Layout {
        column,
        row,
        bends,
        columns,
        rows,
        alternatives,
    }
}

/// Pairs of edges between neighbouring columns that cross.
fn crossings(by_column: &[Vec<usize>], preds: &[Vec<usize>], row: &[usize]) -> usize {
    let mut total = 0;
    for tasks in by_column {
        let edges: Vec<(usize, usize)> = tasks
            .iter()
            .flat_map(|&t| preds[t].iter().map(move |&p| (row[p], row[t])))
            .collect();
        for (i, a) in edges.iter().enumerate() {
            total += edges[i + 1..]
                .iter()
                .filter(|b| (a.0 as i64 - b.0 as i64) * (a.1 as i64 - b.1 as i64) < 0)
                .count();
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;

    #[test]
    fn every_task_comes_after_what_it_waits_for_and_no_two_share_a_place() {
        let job = jobfile::read(include_str!("../../examples/connector-box.toml")).unwrap();
        let l = layout(&job);
        for (t, alts) in l.alternatives.iter().enumerate() {
            for &p in alts.iter().flatten() {
                assert!(
                    l.column[p] < l.column[t],
                    "{} before {}",
                    job.tasks[p].id,
                    job.tasks[t].id
                );
            }
        }
        let mut places: Vec<(usize, usize)> = (0..job.tasks.len())
            .map(|t| (l.column[t], l.row[t]))
            .collect();
        places.sort();
        places.dedup();
        assert_eq!(places.len(), job.tasks.len());
        // T10 waits for T6 or T9: two alternatives of one task each.
        assert_eq!(l.alternatives[9].len(), 2);
    }
}
