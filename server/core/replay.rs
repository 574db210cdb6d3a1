//! A logged run replayed through the scheduler, for review: each dispatch stamped with the
//! time of the event that led to it and the moment its task's precedence became true (what
//! the fluency metrics call `ready`), the recovery paths inserted, and where the run stands
//! after its last event. Pure: the caller reads the log and gives times in seconds from the
//! run's start; nothing here touches the database or a clock.

use std::collections::HashMap;

use super::fluency::ready_time;
use super::hold::Resume;
use super::job::{ActorKind, Job};
use super::scheduler::{Decision, Event, Run, RunError, Setup, Status};
use super::status::InstructionKind;

/// One task handed to an actor, in the order of the log.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Dispatch {
    pub task: String,
    pub actor: String,
    pub kind: ActorKind,
    /// When it was dispatched, seconds from the run's start.
    pub at: f64,
    /// When its precedence became true (never after `at`).
    pub ready: f64,
    /// Since when its actor was there: 0, or when it last joined the run.
    pub available: f64,
    /// Nominal seconds of the task (or of the recovery task inserted).
    pub nominal: f64,
    /// An inserted recovery task rather than one of the job's.
    pub recovery: bool,
    /// Whether the operator got it as the merged instruction.
    pub instruction: InstructionKind,
}

/// What the replay found.
#[derive(Debug, Clone)]
pub(crate) struct Replayed {
    pub dispatches: Vec<Dispatch>,
    /// Recovery paths inserted (one per failure handled).
    pub recoveries: usize,
    /// The run after its last logged event: running, blocked, finished or aborted.
    pub status: Status,
    /// When the run stood still: blocked or waiting for a supervisor, from and until
    /// (seconds from the start; `None`: it still does).
    pub stopped: Vec<(f64, Option<f64>)>,
}

/// Notes the run's standing still or going on after an event at `at`.
fn note_stopped(run: &Run, at: f64, stopped: &mut Vec<(f64, Option<f64>)>) {
    let still = matches!(run.status(), Status::Blocked(_) | Status::Held { .. });
    match stopped.last_mut() {
        Some((_, end @ None)) if !still => *end = Some(at),
        Some((_, None)) => {}
        _ if still => stopped.push((at, None)),
        _ => {}
    }
}

/// When `task` of `run` became ready, given when tasks ended; `now` if its precedence is
/// not true by that record (or the task is unknown). The simulator stamps with it too.
pub(crate) fn ready_at(
    run: &Run,
    task: &str,
    ended: &impl Fn(&str) -> Option<f64>,
    now: f64,
) -> f64 {
    run.task(task)
        .and_then(|t| ready_time(&t.task.precedence, ended))
        .unwrap_or(now)
}

/// Replays a run of `job` started as `setup` says, through `events` (each with its time in
/// seconds from the start, which is also the clock the policy was told).
pub(crate) fn replay(
    job: &Job,
    setup: Setup,
    events: impl IntoIterator<Item = (f64, Event)>,
) -> Result<Replayed, RunError> {
    let (mut run, first) = Run::start_with(job, setup)?;
    let mut ended: HashMap<String, f64> = HashMap::new();
    let mut joined: HashMap<String, f64> = HashMap::new();
    let mut out = Replayed {
        dispatches: Vec::new(),
        recoveries: 0,
        status: run.status().clone(),
        stopped: Vec::new(),
    };
    stamp(&run, &first, 0.0, (&ended, &joined), &mut out);
    note_stopped(&run, 0.0, &mut out.stopped);
    for (at, event) in events {
        match &event {
            Event::Done { task }
            | Event::Resume {
                task,
                how: Resume::DoneByHand { .. },
            } => {
                ended.insert(task.clone(), at);
            }
            Event::ActorJoined { actor } => {
                joined.insert(actor.clone(), at);
            }
            _ => {}
        }
        run.set_clock(at);
        let decisions = run.handle(event)?;
        stamp(&run, &decisions, at, (&ended, &joined), &mut out);
        note_stopped(&run, at, &mut out.stopped);
    }
    out.status = run.status().clone();
    Ok(out)
}

/// Stamps each dispatch with when its task became ready, given when each task ended, and
/// since when its actor was there, given when each actor last joined.
fn stamp(
    run: &Run,
    decisions: &[Decision],
    at: f64,
    (ended, joined): (&HashMap<String, f64>, &HashMap<String, f64>),
    out: &mut Replayed,
) {
    for decision in decisions {
        match decision {
            Decision::Dispatch { task, actor } => {
                let known = run.task(task);
                let kind = run
                    .actors()
                    .iter()
                    .find(|a| &a.actor.id == actor)
                    .map_or(ActorKind::Human, |a| a.actor.kind);
                let ready = ready_at(run, task, &|id| ended.get(id).copied(), at);
                out.dispatches.push(Dispatch {
                    task: task.clone(),
                    actor: actor.clone(),
                    kind,
                    at,
                    ready: ready.min(at),
                    available: joined.get(actor).copied().unwrap_or(0.0).min(at),
                    nominal: known.map_or(0.0, |t| t.task.duration),
                    recovery: known.is_some_and(|t| t.recovery_of.is_some()),
                    instruction: InstructionKind::of(run, task),
                });
            }
            Decision::Recovery { .. } => out.recoveries += 1,
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;

    fn reference() -> Job {
        jobfile::read(include_str!("../../examples/connector-box.toml")).unwrap()
    }

    fn level_1() -> Setup {
        Setup {
            level: 1,
            ..Setup::default()
        }
    }

    fn done(at: f64, task: &str) -> (f64, Event) {
        (at, Event::Done { task: task.into() })
    }

    /// The start of the job, the casing and the robot's three connectors, each done.
    fn robot_connectors() -> [(f64, Event); 6] {
        [
            done(2.0, "T1"),
            done(10.0, "T2"),
            done(14.0, "T3"),
            done(20.0, "T4"),
            done(26.0, "T5"),
            done(32.0, "T6"),
        ]
    }

    #[test]
    fn each_dispatch_is_stamped_with_its_event_time_and_when_it_became_ready() {
        let replayed = replay(&reference(), level_1(), robot_connectors()).unwrap();
        let t10 = replayed
            .dispatches
            .iter()
            .find(|d| d.task == "T10")
            .unwrap();
        assert_eq!(
            (t10.at, t10.ready, t10.actor.as_str()),
            (32.0, 32.0, "operator")
        );
        let t3 = replayed.dispatches.iter().find(|d| d.task == "T3").unwrap();
        assert_eq!((t3.at, t3.ready, t3.kind), (10.0, 10.0, ActorKind::Robot));
        assert_eq!(t3.nominal, 4.0);
        assert_eq!(replayed.status, Status::Running);
        assert_eq!(replayed.recoveries, 0);
        assert!(
            replayed
                .dispatches
                .iter()
                .all(|d| d.instruction == InstructionKind::Step)
        );
    }

    #[test]
    fn the_experts_wiring_is_stamped_as_the_merged_instruction() {
        let expert = Setup {
            level: 2,
            ..Setup::default()
        };
        let replayed = replay(&reference(), expert, robot_connectors()).unwrap();
        let t14 = replayed
            .dispatches
            .iter()
            .find(|d| d.task == "T14")
            .unwrap();
        assert_eq!(t14.instruction, InstructionKind::Merged);
    }

    #[test]
    fn a_robot_that_came_back_is_there_from_its_return() {
        // The robot leaves before T3 can start and is back at 30.
        let events = [
            done(2.0, "T1"),
            (
                5.0,
                Event::ActorLeft {
                    actor: "panda".into(),
                },
            ),
            (
                30.0,
                Event::ActorJoined {
                    actor: "panda".into(),
                },
            ),
            done(35.0, "T2"),
        ];
        let replayed = replay(&reference(), level_1(), events).unwrap();
        let first = |task: &str| replayed.dispatches.iter().find(|d| d.task == task).unwrap();
        assert_eq!(first("T1").available, 0.0);
        let after = replayed
            .dispatches
            .iter()
            .filter(|d| d.actor == "panda")
            .collect::<Vec<_>>();
        assert!(
            !after.is_empty() && after.iter().all(|d| d.available == 30.0 && d.at >= 30.0),
            "{:?}",
            replayed.dispatches
        );
    }

    #[test]
    fn a_failure_counts_a_recovery_path_and_its_tasks_are_marked() {
        let events = [
            done(2.0, "T1"),
            done(10.0, "T2"),
            done(14.0, "T3"),
            (
                16.0,
                Event::Failed {
                    task: "T4".into(),
                    error: None,
                },
            ),
        ];
        let replayed = replay(&reference(), level_1(), events).unwrap();
        assert_eq!(replayed.recoveries, 1);
        assert!(
            replayed
                .dispatches
                .iter()
                .any(|d| d.recovery && d.at == 16.0)
        );
    }
}
