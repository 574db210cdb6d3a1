//! One scheduler decision (an event in, the decisions out) on jobs of 15, 100 and 1,000
//! tasks: the reference job and generated assembly lines. The run is taken to its middle
//! first, so the decision meets done work, running work, discarded alternatives and a long
//! way still to go. After criterion's figures it prints the cost per task against the
//! 100-task job measured in the same run: about 1.0 means the cost grows linearly.

use std::time::{Duration, Instant};

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group};
use tandem::core::generate::{STATION, assembly_line};
use tandem::core::job::Job;
use tandem::core::jobfile;
use tandem::core::scheduler::{Event, Run};
use tandem::core::sim::{self, Scenario, What};

fn jobs() -> Vec<(usize, Job)> {
    let reference = jobfile::read(include_str!("../examples/connector-box.toml")).expect("valid");
    vec![
        (15, reference),
        (100, assembly_line(100 / STATION)),
        (1000, assembly_line(1000 / STATION)),
    ]
}

/// The run just before the middle robot result of a simulated run, and that result.
fn midway(job: &Job) -> (Run, Event) {
    let scenario = Scenario {
        level: 2,
        ..Scenario::default()
    };
    let trace = sim::simulate(job, &scenario).expect("simulates").trace;
    let inputs: Vec<Event> = trace
        .iter()
        .filter_map(|l| match &l.what {
            What::Done { task, .. } => Some(Event::Done { task: task.clone() }),
            _ => None,
        })
        .collect();
    let robot_results: Vec<usize> = trace
        .iter()
        .filter(|l| matches!(&l.what, What::Done { actor, .. } if actor == "panda"))
        .map(|l| {
            inputs
                .iter()
                .position(|e| {
                    *e == Event::Done {
                        task: task_of(&l.what),
                    }
                })
                .unwrap_or(0)
        })
        .collect();
    let at = robot_results[robot_results.len() / 2];
    let (mut run, _) = Run::start(job, scenario.level, &[]).expect("starts");
    for event in &inputs[..at] {
        run.handle(event.clone()).expect("replays");
    }
    (run, inputs[at].clone())
}

fn task_of(what: &What) -> String {
    match what {
        What::Done { task, .. } => task.clone(),
        _ => String::new(),
    }
}

fn decision(c: &mut Criterion) {
    let mut group = c.benchmark_group("scheduler decision");
    for (size, job) in jobs() {
        let (run, event) = midway(&job);
        group.throughput(Throughput::Elements(size as u64));
        group.bench_with_input(BenchmarkId::from_parameter(size), &size, |b, _| {
            // The run is handed back so that dropping it is not timed.
            b.iter_batched(
                || run.clone(),
                |mut run| {
                    let decisions = run.handle(event.clone());
                    (run, decisions)
                },
                BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

/// Median time of one decision, measured apart from criterion for the summary table.
fn median(run: &Run, event: &Event) -> Duration {
    let mut samples: Vec<Duration> = (0..201)
        .map(|_| {
            let mut copy = run.clone();
            let start = Instant::now();
            let _ = copy.handle(event.clone());
            start.elapsed()
        })
        .collect();
    samples.sort();
    samples[samples.len() / 2]
}

fn summary() {
    let measured: Vec<(usize, Duration)> = jobs()
        .into_iter()
        .map(|(size, job)| {
            let (run, event) = midway(&job);
            (size, median(&run, &event))
        })
        .collect();
    let per_task = |(size, d): (usize, Duration)| d.as_nanos() as f64 / size as f64;
    let baseline = per_task(measured[1]);
    println!(
        "\n{:>6}  {:>12}  {:>10}  {:>22}",
        "tasks", "median", "ns/task", "per-task vs 100 tasks"
    );
    for &m in &measured {
        println!(
            "{:>6}  {:>12.1?}  {:>10.0}  {:>22.2}",
            m.0,
            m.1,
            per_task(m),
            per_task(m) / baseline
        );
    }
}

criterion_group!(benches, decision);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    summary();
}
