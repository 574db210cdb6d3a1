//! How long each task is expected to take (docs/scheduling.md, the policy's durations): the
//! median of the logged times of its actor on it once a cell has logged runs of the job,
//! else the task's nominal duration. The cost-aware policy plans with these; the simulator
//! runs on them.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::expertise::median;
use super::job::{Job, Task};

/// Seconds by task id, for the tasks that have logged times; the rest take their nominal
/// duration. Serialised as a plain JSON object so a run can keep what it planned with.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Timings(BTreeMap<String, f64>);

impl Timings {
    /// Nominal durations only.
    pub fn nominal() -> Timings {
        Timings::default()
    }

    /// The median time of each task of `job` over `samples` (task id, actor, seconds) in
    /// which the task's own actor did it; a sample by another actor (the task has moved
    /// since) or not a finite positive time is left out.
    pub fn from_samples<'a>(
        job: &Job,
        samples: impl IntoIterator<Item = (&'a str, &'a str, f64)>,
    ) -> Timings {
        let mut times: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
        for (task, actor, seconds) in samples {
            let same_actor = job.task(task).is_some_and(|t| t.actor == actor);
            if same_actor && seconds.is_finite() && seconds > 0.0 {
                times.entry(task).or_default().push(seconds);
            }
        }
        Timings(
            times
                .into_iter()
                .filter_map(|(task, mut seconds)| Some((task.to_string(), median(&mut seconds)?)))
                .collect(),
        )
    }

    /// The seconds `task` is expected to take.
    pub fn of(&self, task: &Task) -> f64 {
        self.0.get(&task.id).copied().unwrap_or(task.duration)
    }

    /// How many tasks have a logged time.
    pub fn logged(&self) -> usize {
        self.0.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;

    fn reference() -> Job {
        jobfile::read(include_str!("../../examples/connector-box.toml")).unwrap()
    }

    #[test]
    fn the_median_of_the_tasks_own_actor_and_nominal_otherwise() {
        let job = reference();
        let samples = [
            ("T2", "operator", 12.0),
            ("T2", "operator", 30.0),
            ("T2", "operator", 14.0),
            ("T4", "panda", 5.0),
            ("T4", "panda", 7.0),
            ("T4", "operator", 100.0),
            ("T7", "operator", -1.0),
            ("nope", "operator", 3.0),
        ];
        let timings = Timings::from_samples(&job, samples);
        assert_eq!(timings.of(job.task("T2").unwrap()), 14.0);
        assert_eq!(timings.of(job.task("T4").unwrap()), 6.0);
        let t7 = job.task("T7").unwrap();
        assert_eq!(timings.of(t7), t7.duration);
        assert_eq!(timings.logged(), 2);
    }

    #[test]
    fn kept_as_a_json_object() {
        let job = reference();
        let timings = Timings::from_samples(&job, [("T3", "panda", 2.5)]);
        let json = serde_json::to_string(&timings).unwrap();
        assert_eq!(json, r#"{"T3":2.5}"#);
        assert_eq!(serde_json::from_str::<Timings>(&json).unwrap(), timings);
    }
}
