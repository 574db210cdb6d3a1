//! Waiting for a supervisor (docs/scheduling.md, recovery that ends): the failures that no
//! path inserted by the scheduler should answer, and how a supervisor resumes the run. A
//! recovery task that fails is not recovered by another copy of its path, and an operator
//! who says they cannot complete their own task is not told to do it "by hand": the run is
//! held on that task, nothing new is dispatched, and a supervisor decides (retry it, mark it
//! done by hand, or abort). Pure: the scheduler asks, the shell tells the people.

use serde::{Deserialize, Serialize};

use super::job::ActorKind;
use super::recovery::RecoveryKind;
use super::scheduler::{ActorState, RunTask};

/// How a supervisor resumes a held run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "how", rename_all = "snake_case")]
pub enum Resume {
    /// The held task is given again (a new instruction).
    Retry,
    /// The held task counts as done: someone did it by hand; the note says who and how.
    DoneByHand { note: String },
}

/// Should a failure of `failed`, which escalation made `kind`, hold the run for a
/// supervisor rather than insert a recovery path? Yes for a task of a recovery path
/// (whatever the failure), and for a corrective path of an operator's own task that the
/// job does not name (the default would tell them to do by hand what they cannot do).
pub(crate) fn holds(failed: &RunTask, kind: RecoveryKind, actors: &[ActorState]) -> bool {
    if failed.recovery_of.is_some() {
        return true;
    }
    let human = actors
        .iter()
        .any(|a| a.actor.id == failed.task.actor && a.actor.kind == ActorKind::Human);
    kind == RecoveryKind::Correct && human && failed.task.on_failure.correct.is_none()
}

/// Why the run waits, in the operator's words: what could not be done.
pub(crate) fn reason(failed: &RunTask, tasks: &[RunTask]) -> String {
    let of = failed
        .recovery_of
        .as_ref()
        .and_then(|(of, _)| tasks.iter().find(|t| t.task.id == *of));
    match of {
        Some(of) => format!(
            "“{}” could not be done while recovering from “{}”.",
            failed.task.description, of.task.description
        ),
        None => format!("“{}” cannot be completed.", failed.task.description),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;
    use crate::core::recovery::ErrorKind;
    use crate::core::scheduler::{Decision, Event, Run, Status};

    fn reference() -> crate::core::job::Job {
        jobfile::read(include_str!("../../examples/connector-box.toml")).expect("a valid job")
    }

    fn held(decisions: &[Decision]) -> Option<&str> {
        decisions.iter().find_map(|d| match d {
            Decision::Held { task, .. } => Some(task.as_str()),
            _ => None,
        })
    }

    #[test]
    fn an_operator_who_cannot_complete_their_task_waits_for_a_supervisor_not_a_copy_of_it() {
        let (mut run, _) = Run::start(&reference(), 1, &[]).expect("a start");
        let decisions = run
            .handle(Event::Failed {
                task: "T1".into(),
                error: Some(ErrorKind::NonRestorable),
            })
            .expect("handled");
        assert_eq!(held(&decisions), Some("T1"));
        assert!(
            !decisions
                .iter()
                .any(|d| matches!(d, Decision::Recovery { .. } | Decision::Dispatch { .. })),
            "{decisions:?}"
        );
        assert!(matches!(run.status(), Status::Held { task, .. } if task == "T1"));
        assert!(
            run.tasks()
                .iter()
                .all(|t| !t.task.description.contains("by hand"))
        );
    }

    #[test]
    fn a_failed_recovery_task_holds_the_run_and_a_retry_gives_it_again() {
        let (mut run, _) = Run::start(&reference(), 1, &[]).expect("a start");
        run.handle(Event::Failed {
            task: "T1".into(),
            error: Some(ErrorKind::Restorable),
        })
        .expect("a restoring path");
        let safe = "T1/restore-1/1";
        let decisions = run
            .handle(Event::Failed {
                task: safe.into(),
                error: Some(ErrorKind::NonRestorable),
            })
            .expect("held");
        assert_eq!(held(&decisions), Some(safe));
        let Status::Held { reason, .. } = run.status() else {
            panic!("held: {:?}", run.status());
        };
        assert_eq!(
            reason,
            "“Check the cell is safe, then confirm” could not be done while recovering from “Start the job”."
        );
        // Nothing new starts while it waits, whatever else happens.
        let later = run
            .handle(Event::LevelChanged { level: 2 })
            .expect("handled");
        assert!(later.is_empty(), "{later:?}");
        let resumed = run
            .handle(Event::Resume {
                task: safe.into(),
                how: Resume::Retry,
            })
            .expect("resumed");
        assert!(resumed.contains(&Decision::Dispatch {
            task: safe.into(),
            actor: "operator".into()
        }));
        assert_eq!(run.status(), &Status::Running);
    }

    #[test]
    fn marking_the_held_task_done_by_hand_goes_on_with_the_next_one() {
        let (mut run, _) = Run::start(&reference(), 1, &[]).expect("a start");
        run.handle(Event::Failed {
            task: "T1".into(),
            error: Some(ErrorKind::NonRestorable),
        })
        .expect("held");
        let refused = run.handle(Event::Resume {
            task: "T2".into(),
            how: Resume::Retry,
        });
        assert!(refused.is_err(), "only the held task resumes");
        let resumed = run
            .handle(Event::Resume {
                task: "T1".into(),
                how: Resume::DoneByHand {
                    note: "the supervisor started it".into(),
                },
            })
            .expect("resumed");
        assert!(resumed.contains(&Decision::Dispatch {
            task: "T2".into(),
            actor: "operator".into()
        }));
    }
}
