//! The "try it" panel: the job simulated through the core scheduler for a chosen operator
//! level, with the robots present or away and failures injected, shown as a timeline with
//! its makespan. This is how an engineer checks the four situations before a release.

use serde::Deserialize;

use crate::core::fluency;
use crate::core::job::{ActorKind, Job};
use crate::core::recovery::ErrorKind;
use crate::core::sim::{self, Ending, Scenario};
use crate::export::{self, Markup};

/// The panel's form (a GET on the job page, so a trial can be linked).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(default)]
pub(crate) struct TrialInput {
    /// Present when the panel was submitted.
    #[serde(rename = "try")]
    pub tried: Option<String>,
    pub level: String,
    /// "absent" takes the robots away.
    pub robot: String,
    /// Tasks to fail, e.g. "T4, T4:non-restorable".
    pub fail: String,
}

impl TrialInput {
    pub(crate) fn robot_absent(&self) -> bool {
        self.robot == "absent"
    }

    pub(crate) fn level_or_1(&self) -> String {
        if self.level.trim().is_empty() {
            "1".to_string()
        } else {
            self.level.clone()
        }
    }
}

pub(crate) struct TrialView {
    pub timeline: Markup,
    pub makespan: String,
    pub ending: String,
    pub error: String,
}

pub(crate) fn run(job: &Job, input: &TrialInput) -> TrialView {
    scenario(job, input)
        .and_then(|s| simulate(job, &s))
        .unwrap_or_else(refused)
}

/// A trial that could not run, and why.
pub(crate) fn refused(error: String) -> TrialView {
    TrialView {
        timeline: Markup::default(),
        makespan: String::new(),
        ending: String::new(),
        error,
    }
}

fn scenario(job: &Job, input: &TrialInput) -> Result<Scenario, String> {
    let level_text = input.level_or_1();
    let level = level_text
        .trim()
        .parse::<u32>()
        .ok()
        .filter(|l| *l >= 1)
        .ok_or_else(|| format!("level: '{}' is not a level (1 or more)", level_text.trim()))?;
    let without = if input.robot_absent() {
        job.actors
            .iter()
            .filter(|a| a.kind == ActorKind::Robot)
            .map(|a| a.id.clone())
            .collect()
    } else {
        Vec::new()
    };
    let mut failures = Vec::new();
    for item in input
        .fail
        .split([',', ' '])
        .filter(|s| !s.trim().is_empty())
    {
        let (task, kind) = item.trim().split_once(':').unwrap_or((item.trim(), ""));
        let kind = match kind {
            "" => None,
            "restorable" => Some(ErrorKind::Restorable),
            "non-restorable" => Some(ErrorKind::NonRestorable),
            other => {
                return Err(format!(
                    "failures: '{other}' is neither restorable nor non-restorable"
                ));
            }
        };
        if job.task(task).is_none() {
            return Err(format!("failures: there is no task '{task}' to fail"));
        }
        failures.push((task.to_string(), kind));
    }
    Ok(Scenario {
        level,
        without,
        failures,
        ..Scenario::default()
    })
}

fn simulate(job: &Job, scenario: &Scenario) -> Result<TrialView, String> {
    let outcome = sim::simulate(job, scenario).map_err(|e| format!("the run cannot start: {e}"))?;
    let actors: Vec<(String, ActorKind)> =
        job.actors.iter().map(|a| (a.id.clone(), a.kind)).collect();
    let metrics = fluency::metrics(&outcome.executions);
    Ok(TrialView {
        timeline: export::gantt(&actors, &outcome.executions, 900.0),
        makespan: format!("{:.1} s", metrics.makespan),
        ending: match outcome.ending {
            Ending::Finished => "finished".to_string(),
            Ending::Blocked(why) => format!("blocked: {why}"),
            Ending::Held { reason, .. } => format!("waiting for a supervisor: {reason}"),
        },
        error: String::new(),
    })
}
