//! The second half of the layout, after the columns: long edges routed through bends (within
//! a budget), then the order of each column swept back and forth by barycentres, keeping the
//! order that crosses fewest edges.

use std::collections::HashMap;

use super::Layout;

/// How edge crossings between neighbouring columns are counted: rows of (from, to) pairs
/// per column, the crossing pairs in all.
pub(super) type Crossings = fn(&[Vec<usize>], &[Vec<usize>], &[usize]) -> usize;

/// Places bends for the edges that skip columns, shortest first while fewer than `budget`
/// are used (an edge past it is drawn straight), then orders each column.
pub(super) fn arrange(
    alternatives: Vec<Vec<Vec<usize>>>,
    preds: &[Vec<usize>],
    mut column: Vec<usize>,
    budget: usize,
    crossings: Crossings,
) -> Layout {
    let n = preds.len();
    let columns = column.iter().max().map_or(0, |c| c + 1);
    let routed = routed(preds, &column, budget);
    // Bends for the routed edges, in task order; `links` joins neighbouring columns.
    let mut links: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut bends = HashMap::new();
    for (t, ps) in preds.iter().enumerate() {
        for &p in ps {
            let mut from = p;
            let mut chain = Vec::new();
            if routed.contains(&(p, t)) {
                for c in column[p] + 1..column[t] {
                    let bend = column.len();
                    column.push(c);
                    links.push(vec![from]);
                    chain.push(bend);
                    from = bend;
                }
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

/// The edges that get bends: shortest first, while the bends fit in `budget`.
fn routed(
    preds: &[Vec<usize>],
    column: &[usize],
    budget: usize,
) -> std::collections::HashSet<(usize, usize)> {
    let mut long: Vec<(usize, usize, usize)> = preds
        .iter()
        .enumerate()
        .flat_map(|(t, ps)| ps.iter().map(move |&p| (t, p)))
        .filter_map(|(t, p)| {
            let span = column[t].saturating_sub(column[p] + 1);
            (span > 0).then_some((span, p, t))
        })
        .collect();
    long.sort_unstable();
    let mut used = 0usize;
    let mut routed = std::collections::HashSet::new();
    for (span, p, t) in long {
        if used.saturating_add(span) > budget {
            break;
        }
        used += span;
        routed.insert((p, t));
    }
    routed
}

fn place(by_column: &[Vec<usize>], row: &mut [usize]) {
    for tasks in by_column {
        tasks.iter().enumerate().for_each(|(r, &t)| row[t] = r);
    }
}

/// The edges into each column as (row of the edge's start, row of its end).
pub(super) fn edge_rows(
    by_column: &[Vec<usize>],
    preds: &[Vec<usize>],
    row: &[usize],
) -> Vec<Vec<(usize, usize)>> {
    by_column
        .iter()
        .map(|tasks| {
            tasks
                .iter()
                .flat_map(|&t| preds[t].iter().map(move |&p| (row[p], row[t])))
                .collect()
        })
        .collect()
}

/// Pairs of edges into the same column that cross (one starts above the other and ends
/// below it), counted as inversions with a Fenwick tree: n log n per column.
pub(super) fn inversions(by_column: &[Vec<usize>], preds: &[Vec<usize>], row: &[usize]) -> usize {
    let mut total = 0;
    for mut edges in edge_rows(by_column, preds, row) {
        edges.sort_unstable();
        let size = edges.iter().map(|e| e.1).max().map_or(0, |m| m + 1);
        let mut tree = vec![0usize; size + 1];
        let mut inserted = 0;
        let mut at = 0;
        while at < edges.len() {
            // Edges that start on the same row never cross each other: count a run of
            // them against the ones before, then add them.
            let run = edges[at..]
                .iter()
                .take_while(|e| e.0 == edges[at].0)
                .count();
            for &(_, end) in &edges[at..at + run] {
                total += inserted - prefix(&tree, end + 1);
            }
            for &(_, end) in &edges[at..at + run] {
                let mut i = end + 1;
                while i <= size {
                    tree[i] += 1;
                    i += i & i.wrapping_neg();
                }
            }
            inserted += run;
            at += run;
        }
    }
    total
}

/// How many of the inserted ends are below `upto` (Fenwick prefix sum).
fn prefix(tree: &[usize], mut upto: usize) -> usize {
    let mut sum = 0;
    while upto > 0 {
        sum += tree[upto];
        upto -= upto & upto.wrapping_neg();
    }
    sum
}
