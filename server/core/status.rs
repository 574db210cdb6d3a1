//! A run's state and an instruction's kind as everything outside the core names them: the
//! station screen (docs/protocol.md), the review pages and their exports (docs/review.md).
//! One definition each, serde-mapped to the words those documents use, so that a string
//! appears only at the edge (a template, a JSON field).

use std::fmt;

use serde::{Deserialize, Serialize};

use super::job::ActorKind;
use super::scheduler::{Run, Status};

/// Where a run stands: the scheduler's [`Status`] without its reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    #[default]
    Running,
    Blocked,
    /// Held until a supervisor resumes it (core::hold).
    #[serde(rename = "waiting_for_supervisor")]
    WaitingForSupervisor,
    Finished,
    Aborted,
}

impl RunStatus {
    /// In the order the review's filter offers them.
    pub const ALL: [RunStatus; 5] = [
        RunStatus::Finished,
        RunStatus::Blocked,
        RunStatus::WaitingForSupervisor,
        RunStatus::Aborted,
        RunStatus::Running,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            RunStatus::Running => "running",
            RunStatus::Blocked => "blocked",
            RunStatus::WaitingForSupervisor => "waiting_for_supervisor",
            RunStatus::Finished => "finished",
            RunStatus::Aborted => "aborted",
        }
    }

    /// The status a word names; `None` for anything else.
    pub fn named(name: &str) -> Option<RunStatus> {
        RunStatus::ALL.into_iter().find(|s| s.as_str() == name)
    }

    /// Running, blocked or waiting for a supervisor: the run has not ended.
    pub(crate) fn is_open(self) -> bool {
        matches!(
            self,
            RunStatus::Running | RunStatus::Blocked | RunStatus::WaitingForSupervisor
        )
    }

    /// The status in a person's words, for the pages.
    pub fn words(self) -> &'static str {
        match self {
            RunStatus::WaitingForSupervisor => "waiting for a supervisor",
            other => other.as_str(),
        }
    }
}

impl fmt::Display for RunStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Status {
    pub fn kind(&self) -> RunStatus {
        match self {
            Status::Running => RunStatus::Running,
            Status::Blocked(_) => RunStatus::Blocked,
            Status::Held { .. } => RunStatus::WaitingForSupervisor,
            Status::Finished => RunStatus::Finished,
            Status::Aborted(_) => RunStatus::Aborted,
        }
    }

    /// Why the run is blocked, waits for a supervisor or was aborted.
    pub fn reason(&self) -> Option<&str> {
        match self {
            Status::Blocked(why) | Status::Aborted(why) | Status::Held { reason: why, .. } => {
                Some(why)
            }
            Status::Running | Status::Finished => None,
        }
    }
}

/// How the operator gets a task: as one step, or as the merged instruction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InstructionKind {
    #[default]
    Step,
    Merged,
}

impl InstructionKind {
    /// The one definition of a merged instruction (docs/scheduling.md, the level rule): a
    /// human task that stands for step-by-step tasks, i.e. one of its equivalent tasks is a
    /// human task of a lower level (T14, "connect all the wires", for T10..T13). A task above
    /// level 1 with no easier alternative is a step: it is simply a harder one. A task the
    /// run does not know, or a robot's, is a step.
    pub fn of(run: &Run, task: &str) -> InstructionKind {
        let human = |id: &str| {
            run.task(id).is_some_and(|t| {
                run.actors()
                    .iter()
                    .any(|a| a.actor.id == t.task.actor && a.actor.kind == ActorKind::Human)
            })
        };
        let Some(this) = run.task(task).filter(|_| human(task)) else {
            return InstructionKind::Step;
        };
        let merged = run.equivalents_of(task).into_iter().any(|e| {
            human(e)
                && run
                    .task(e)
                    .is_some_and(|other| other.task.level < this.task.level)
        });
        if merged {
            InstructionKind::Merged
        } else {
            InstructionKind::Step
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            InstructionKind::Step => "step",
            InstructionKind::Merged => "merged",
        }
    }
}

impl fmt::Display for InstructionKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;
    use crate::core::scheduler::Event;

    fn reference() -> crate::core::job::Job {
        jobfile::read(include_str!("../../examples/connector-box.toml")).expect("a valid job")
    }

    #[test]
    fn the_experts_wiring_task_is_merged_and_the_single_wires_are_steps() {
        let job = reference();
        let (run, _) = Run::start(&job, 2, &[]).expect("a start");
        assert_eq!(InstructionKind::of(&run, "T14"), InstructionKind::Merged);
        for step in ["T10", "T11", "T2", "T15"] {
            assert_eq!(
                InstructionKind::of(&run, step),
                InstructionKind::Step,
                "{step}"
            );
        }
        assert_eq!(InstructionKind::of(&run, "T4"), InstructionKind::Step);
    }

    #[test]
    fn a_hard_task_without_an_easier_alternative_is_a_step() {
        let mut job = reference();
        // The casing now needs level 2, and nothing else places it.
        job.tasks
            .iter_mut()
            .find(|t| t.id == "T2")
            .expect("T2")
            .level = 2;
        let (run, _) = Run::start(&job, 2, &[]).expect("a start");
        assert_eq!(InstructionKind::of(&run, "T2"), InstructionKind::Step);
    }

    #[test]
    fn a_status_names_its_kind_and_its_reason() {
        let job = reference();
        let (mut run, _) = Run::start(&job, 1, &[]).expect("a start");
        assert_eq!(run.status().kind(), RunStatus::Running);
        run.handle(Event::Abort {
            reason: "safety".into(),
        })
        .expect("aborted");
        assert_eq!(run.status().kind(), RunStatus::Aborted);
        assert_eq!(run.status().reason(), Some("safety"));
        assert!(!run.status().kind().is_open());
        assert_eq!(RunStatus::named("blocked"), Some(RunStatus::Blocked));
        assert_eq!(RunStatus::named("open"), None);
    }
}
