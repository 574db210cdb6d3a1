//! Generated jobs of any size, for benchmarks: an assembly line of stations in a row, each
//! built like the reference job (a part placed by the robot or by the operator, wiring one
//! by one or at once), so the scheduler meets real OR choices all the way along; and the
//! densest job the intake takes, the worst case for the pages that draw and analyse a job.

use super::job::{Actor, ActorKind, Job, Task};
use super::precedence::Formula;

/// Tasks per station.
pub const STATION: usize = 10;

/// A job of `stations` stations in a row: `STATION * stations` tasks.
pub fn assembly_line(stations: usize) -> Job {
    let mut tasks = Vec::with_capacity(stations * STATION);
    let mut previous: Option<String> = None;
    for s in 1..=stations {
        let id = |name: &str| format!("S{s}.{name}");
        let after = |ids: &[String]| {
            ids.iter()
                .map(|i| Formula::Task(i.clone()))
                .reduce(|a, b| Formula::Or(vec![a, b]))
                .unwrap_or(Formula::True)
        };
        let mut add = |name: &str, actor: &str, precedence: Formula, level: u32, duration: f64| {
            let mut task = Task::new(&id(name), &format!("Station {s}: {name}"), actor);
            task.precedence = precedence;
            task.level = level;
            task.duration = duration;
            tasks.push(task);
        };
        add(
            "place",
            "operator",
            after(&previous.iter().cloned().collect::<Vec<_>>()),
            1,
            6.0,
        );
        add("robot1", "panda", after(&[id("place")]), 1, 5.0);
        add("robot2", "panda", after(&[id("robot1")]), 1, 5.0);
        add("robot3", "panda", after(&[id("robot2")]), 1, 5.0);
        add("hand1", "operator", after(&[id("place")]), 1, 8.0);
        add("hand2", "operator", after(&[id("hand1")]), 1, 8.0);
        add(
            "wire1",
            "operator",
            after(&[id("robot3"), id("hand2")]),
            1,
            4.0,
        );
        add("wire2", "operator", after(&[id("wire1")]), 1, 4.0);
        add(
            "wires",
            "operator",
            after(&[id("robot3"), id("hand2")]),
            2,
            7.0,
        );
        add(
            "check",
            "operator",
            after(&[id("wire2"), id("wires")]),
            1,
            2.0,
        );
        previous = Some(id("check"));
    }
    if let Some(last) = tasks.last_mut() {
        last.is_final = true;
    }
    Job {
        name: format!("Assembly line of {stations} stations"),
        description: None,
        actors: vec![
            Actor {
                id: "operator".into(),
                kind: ActorKind::Human,
            },
            Actor {
                id: "panda".into(),
                kind: ActorKind::Robot,
            },
        ],
        tasks,
        recovery_tasks: Vec::new(),
        serial: Default::default(),
    }
}

/// A job of `tasks` tasks whose precedence is as dense as `ids` task ids per formula make
/// it: each task waits for one of two ANDs over earlier tasks, the task just before it and
/// others near and far back (drawn by a fixed pseudo-random sequence), so the graph is one
/// long chain of columns crossed by long edges, with OR points everywhere. Half the tasks
/// are the robot's. At `intake::MAX_TASKS` and 8 ids it is the worst job the intake takes.
pub fn dense(tasks: usize, ids: usize) -> Job {
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut draw = |below: usize| {
        // Knuth's MMIX LCG: deterministic, no crate needed.
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((seed >> 33) as usize) % below.max(1)
    };
    let id = |i: usize| format!("T{i}");
    let mut all = Vec::with_capacity(tasks);
    for i in 0..tasks {
        let actor = if i % 2 == 0 { "operator" } else { "panda" };
        let mut task = Task::new(&id(i), &format!("Step {i}"), actor);
        if i > 0 {
            let mut picked = vec![i - 1];
            while picked.len() < ids.min(i) {
                let near = draw(4) > 0;
                let back = if near {
                    1 + draw(8.min(i))
                } else {
                    1 + draw(i)
                };
                let p = i - back.min(i);
                if !picked.contains(&p) {
                    picked.push(p);
                }
            }
            let and =
                |part: &[usize]| Formula::And(part.iter().map(|&p| Formula::Task(id(p))).collect());
            let half = picked.len().div_ceil(2);
            task.precedence = if picked.len() > 1 {
                Formula::Or(vec![and(&picked[..half]), and(&picked[half..])])
            } else {
                Formula::Task(id(picked[0]))
            };
        }
        task.duration = 1.0 + (i % 7) as f64;
        all.push(task);
    }
    if let Some(last) = all.last_mut() {
        last.is_final = true;
    }
    let mut job = assembly_line(0);
    job.name = format!("Dense job of {tasks} tasks");
    job.tasks = all;
    job
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::sim::{self, Ending, Scenario};
    use crate::core::validate;

    #[test]
    fn a_generated_line_is_valid_and_runs_to_the_end() {
        let job = assembly_line(3);
        assert_eq!(job.tasks.len(), 3 * STATION);
        assert!(validate::check(&job).is_empty());
        let outcome = sim::simulate(
            &job,
            &Scenario {
                level: 2,
                ..Scenario::default()
            },
        )
        .unwrap();
        assert_eq!(outcome.ending, Ending::Finished);
    }

    #[test]
    fn a_dense_job_at_the_limits_is_taken_in() {
        use crate::core::intake::{self, MAX_PRECEDENCE_IDS, MAX_TASKS};
        let job = dense(MAX_TASKS, MAX_PRECEDENCE_IDS / MAX_TASKS);
        assert!(validate::check(&job).is_empty());
        assert!(intake::check(&job).is_empty());
        let named: usize = job
            .tasks
            .iter()
            .map(|t| t.precedence.task_ids().len())
            .sum();
        assert!(named > MAX_PRECEDENCE_IDS * 9 / 10, "{named}");
    }

    // Nearly every derivation of a dense job holds a task another route makes up for: the
    // exact search once gave up on all of them and blocked the job at once.
    #[test]
    fn a_small_dense_job_runs_to_the_end() {
        let small = dense(60, 8);
        let scenario = Scenario {
            level: 1,
            ..Scenario::default()
        };
        let outcome = sim::simulate(&small, &scenario).unwrap();
        assert_eq!(outcome.ending, Ending::Finished);
    }

    // One derivation of a job this size is longer than the exact search's budget alone: a
    // plain job of ANDs at the limits was blocked before its first step.
    #[test]
    fn a_job_of_ands_at_the_limits_starts() {
        use crate::core::intake::{MAX_PRECEDENCE_IDS, MAX_TASKS};
        use crate::core::scheduler::{Decision, Run};
        let mut job = dense(MAX_TASKS, MAX_PRECEDENCE_IDS / MAX_TASKS);
        for task in &mut job.tasks {
            if let Formula::Or(parts) = &task.precedence {
                task.precedence = Formula::And(parts.clone());
            }
        }
        let scenario = Scenario {
            level: 1,
            ..Scenario::default()
        };
        let (_, first) = Run::start_with(&job, scenario.setup()).unwrap();
        let started = |d: &Decision| matches!(d, Decision::Dispatch { task, .. } if task == "T0");
        assert!(first.iter().any(started), "{first:?}");
    }
}
