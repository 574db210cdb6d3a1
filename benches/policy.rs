//! The two policies side by side (docs/scheduling.md, the policy): definition order ("paper") and
//! the planner's quickest plan to the end ("fastest"), on the example jobs and on generated
//! assembly lines, robot present and absent, on nominal durations and on logged ones (a cell
//! whose robot took 15 s per connector). Prints makespan, functional delay and idle time per
//! actor for each, and the ratio of makespans.

use tandem::core::fluency::{self, Fluency};
use tandem::core::generate::assembly_line;
use tandem::core::job::Job;
use tandem::core::jobfile;
use tandem::core::policy::Policy;
use tandem::core::sim::{self, Ending, Scenario};
use tandem::core::timings::Timings;

fn jobs() -> Vec<(String, Job, Timings)> {
    let read = |text: &str| jobfile::read(text).expect("example jobs are valid");
    let reference = read(include_str!("../examples/connector-box.toml"));
    let slow_robot = Timings::from_samples(
        &reference,
        ["T4", "T5", "T6"].map(|task| (task, "panda", 15.0)),
    );
    let nominal = vec![
        (
            "connector-box".into(),
            read(include_str!("../examples/connector-box.toml")),
        ),
        (
            "connector-box-x2".into(),
            read(include_str!("../examples/connector-box-x2.toml")),
        ),
        (
            "connector-box-x2-manual".into(),
            read(include_str!("../examples/connector-box-x2-manual.toml")),
        ),
        (
            "gearbox-cover".into(),
            read(include_str!("../examples/gearbox-cover.toml")),
        ),
        ("line of 3 stations".into(), assembly_line(3)),
        ("line of 6 stations".into(), assembly_line(6)),
    ];
    let mut jobs: Vec<(String, Job, Timings)> = nominal
        .into_iter()
        .map(|(name, job)| (name, job, Timings::nominal()))
        .collect();
    jobs.insert(1, ("connector-box, logged".into(), reference, slow_robot));
    jobs
}

fn figures(job: &Job, scenario: &Scenario) -> Option<Fluency> {
    let outcome = sim::simulate(job, scenario).ok()?;
    (outcome.ending == Ending::Finished).then(|| fluency::metrics(&outcome.executions))
}

fn idle(f: &Fluency) -> String {
    f.per_actor
        .iter()
        .map(|(a, x)| format!("{a} {:.0}", x.idle))
        .collect::<Vec<_>>()
        .join(", ")
}

fn main() {
    println!(
        "{:<24} {:<7} {:>6} | {:>8} {:>6} {:<22} | {:>8} {:>6} {:<22} | {:>6}",
        "job", "robot", "level", "paper T", "F-DEL", "idle s", "fast T", "F-DEL", "idle s", "ratio"
    );
    for (name, job, timings) in jobs() {
        for (robot, without) in [("present", vec![]), ("absent", vec!["panda".to_string()])] {
            for level in [1, 2] {
                let scenario = Scenario {
                    level,
                    without: without.clone(),
                    timings: timings.clone(),
                    ..Scenario::default()
                };
                let paper = figures(&job, &scenario);
                let fastest = figures(
                    &job,
                    &Scenario {
                        policy: Policy::Fastest,
                        ..scenario
                    },
                );
                match (paper, fastest) {
                    (Some(p), Some(f)) => println!(
                        "{name:<24} {robot:<7} {level:>6} | {:>8.1} {:>6.2} {:<22} | {:>8.1} {:>6.2} {:<22} | {:>6.3}",
                        p.makespan,
                        p.f_del,
                        idle(&p),
                        f.makespan,
                        f.f_del,
                        idle(&f),
                        f.makespan / p.makespan
                    ),
                    _ => println!(
                        "{name:<24} {robot:<7} {level:>6} | blocked (the job needs the robot)"
                    ),
                }
            }
        }
    }
}
