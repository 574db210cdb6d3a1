use proptest::prelude::*;

use super::order::inversions;
use super::reference::{self, pairwise};
use super::*;
use crate::core::generate::{assembly_line, dense};
use crate::core::intake::{MAX_PRECEDENCE_IDS, MAX_TASKS};
use crate::core::jobfile;

#[test]
fn every_task_comes_after_what_it_waits_for_and_no_two_share_a_place() {
    let job = jobfile::read(include_str!("../../../examples/connector-box.toml")).unwrap();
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

#[test]
fn the_example_jobs_are_laid_out_as_the_reference_lays_them_out() {
    for text in [
        include_str!("../../../examples/connector-box.toml"),
        include_str!("../../../examples/connector-box-x2.toml"),
        include_str!("../../../examples/gearbox-cover.toml"),
    ] {
        let job = jobfile::read(text).unwrap();
        assert_eq!(layout(&job), reference::layout(&job), "{}", job.name);
    }
    let line = assembly_line(5);
    assert_eq!(layout(&line), reference::layout(&line));
}

#[test]
fn the_densest_job_the_intake_takes_stays_within_its_bend_budget() {
    let job = dense(MAX_TASKS, MAX_PRECEDENCE_IDS / MAX_TASKS);
    let l = layout(&job);
    let edges: usize = l
        .alternatives
        .iter()
        .map(|alts| {
            let mut all: Vec<usize> = alts.iter().flatten().copied().collect();
            all.sort_unstable();
            all.dedup();
            all.len()
        })
        .sum();
    let bends = l.column.len() - job.tasks.len();
    assert!(
        bends <= BENDS_PER_ELEMENT * (job.tasks.len() + edges),
        "{bends}"
    );
    assert!(bends > 0, "the short edges still get their bends");
    assert_eq!(l.columns, MAX_TASKS, "one long chain");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn a_dense_job_within_the_budget_is_laid_out_as_the_reference_lays_it_out(
        tasks in 1usize..40,
        ids in 1usize..6,
    ) {
        let job = dense(tasks, ids);
        let fast = layout(&job);
        let routed_all = fast.bends.iter().all(|(&(p, t), chain)| {
            chain.len() == fast.column[t].saturating_sub(fast.column[p] + 1)
        });
        prop_assume!(routed_all, "a job over the bend budget");
        prop_assert_eq!(fast, reference::layout(&job));
    }

    #[test]
    fn crossings_counted_as_inversions_are_the_pairs_that_cross(
        edges in proptest::collection::vec(
            proptest::collection::vec((0usize..6, 0usize..6), 0..12),
            1..4,
        ),
    ) {
        // Each column's places are its edges' ends; each end waits for one start.
        let mut by_column = Vec::new();
        let mut preds = Vec::new();
        let mut row = Vec::new();
        for column in &edges {
            let mut ends = Vec::new();
            for &(from, to) in column {
                let start = row.len();
                row.push(from);
                preds.push(Vec::new());
                let end = row.len();
                row.push(to);
                preds.push(vec![start]);
                ends.push(end);
            }
            by_column.push(ends);
        }
        prop_assert_eq!(
            inversions(&by_column, &preds, &row),
            pairwise(&by_column, &preds, &row)
        );
    }
}
