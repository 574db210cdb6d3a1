//! `cargo bench --bench pages`: the heavy work behind a job's pages (reading the stored
//! file, the drawing, the AND/OR analysis, a trial, a diff, the planner instance) on dense
//! generated jobs up to the largest the intake takes (docs/job-files.md: 2,000 tasks,
//! 16,000 task ids in the formulas). For the drawing's layout it times the straightforward
//! version the server first had (`layout::reference`, before) and the server's (after)
//! side by side, with the ratio; the before side is left out at 2,000 tasks unless
//! `PAGES_FULL=1`, as it takes minutes there. Each figure is the median of a few runs.
//!
//! Under `cargo test` (no `--bench`) it is a smoke run on small jobs.

use std::time::{Duration, Instant};

use tandem::core::analysis;
use tandem::core::diff::diff;
use tandem::core::generate::dense;
use tandem::core::graph::Graph;
use tandem::core::intake::{MAX_PRECEDENCE_IDS, MAX_TASKS};
use tandem::core::job::Job;
use tandem::core::jobfile;
use tandem::core::planning;
use tandem::core::sim::{self, Scenario};
use tandem::export::layout::{self, reference};

fn median(runs: usize, mut work: impl FnMut()) -> Duration {
    let mut times: Vec<Duration> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            work();
            start.elapsed()
        })
        .collect();
    times.sort();
    times[times.len() / 2]
}

fn ms(d: Duration) -> String {
    format!("{:9.1} ms", d.as_secs_f64() * 1000.0)
}

fn main() {
    let benching = std::env::args().any(|a| a == "--bench");
    let full = std::env::var("PAGES_FULL").is_ok_and(|v| v == "1");
    let ids = MAX_PRECEDENCE_IDS / MAX_TASKS;
    let (sizes, runs): (&[usize], usize) = if benching {
        (&[250, 500, 1000, MAX_TASKS], 3)
    } else {
        (&[20, 60], 1)
    };
    println!("layout of a dense job ({ids} task ids a formula), before and after:");
    println!(
        "{:>6} {:>12} {:>12} {:>8}",
        "tasks", "before", "after", "ratio"
    );
    for &tasks in sizes {
        let job = dense(tasks, ids);
        let after = median(runs, || drop(layout::layout(&job)));
        if tasks < MAX_TASKS || full || !benching {
            let before = median(1, || drop(reference::layout(&job)));
            let ratio = before.as_secs_f64() / after.as_secs_f64();
            println!("{tasks:>6} {} {} {ratio:7.0}x", ms(before), ms(after));
        } else {
            println!("{tasks:>6} {:>12} {}", "(skipped)", ms(after));
        }
    }
    let largest = *sizes.last().unwrap_or(&MAX_TASKS);
    let job = dense(largest, ids);
    println!("\nthe pages' work on the dense job of {largest} tasks, median of {runs}:");
    for (what, time) in pages(&job, runs) {
        println!("{what:>28} {}", ms(time));
    }
}

/// Each page's heavy work on `job`.
fn pages(job: &Job, runs: usize) -> Vec<(&'static str, Duration)> {
    let text = jobfile::write(job);
    let mut changed = job.clone();
    let middle = changed.tasks.len() / 2;
    changed.tasks[middle].description = "changed".into();
    let graph = Graph::of_job(job);
    vec![
        (
            "read the stored file",
            median(runs, || {
                jobfile::read_draft(&text).expect("readable");
            }),
        ),
        (
            "AND/OR analysis",
            median(runs, || {
                let points = analysis::or_points(&graph);
                drop(analysis::equivalent_groups(&points));
            }),
        ),
        (
            "drawing (layout, analysis)",
            median(runs, || {
                drop(tandem::export::draw(job));
            }),
        ),
        (
            "trial (simulate, Gantt)",
            median(runs, || {
                let outcome = sim::simulate(job, &Scenario::default()).expect("runs");
                let actors: Vec<_> = job.actors.iter().map(|a| (a.id.clone(), a.kind)).collect();
                drop(tandem::export::gantt(&actors, &outcome.executions, 900.0));
            }),
        ),
        (
            "diff of two versions",
            median(runs, || drop(diff(job, &changed))),
        ),
        (
            "planner instance",
            median(runs, || {
                drop(planning::instance(job).to_json());
            }),
        ),
    ]
}
