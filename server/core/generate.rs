//! Generated jobs of any size, for benchmarks: an assembly line of stations in a row, each
//! built like the reference job (a part placed by the robot or by the operator, wiring one
//! by one or at once), so the scheduler meets real OR choices all the way along.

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
}
