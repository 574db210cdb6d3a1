//! A live run: the core's `Run` plus what the shell adds around it (the run id, the
//! instruction id of every running task, the log position). Changes come in two steps,
//! `plan` (ask the core, on a copy) and `commit` (after the log has the event), so the state
//! in memory never gets ahead of the database. `replay` rebuilds a run from its log.

use std::collections::{HashMap, HashSet};
use std::sync::Arc;

use super::tally::Tally;
use crate::core::job::{ActorKind, Job};
use crate::core::scheduler::{Decision, Event, Run, RunError, Setup};
use crate::db::events;
use crate::db::runs::{Ended, EventRecord, RunEnd, Started};
use crate::db::states::{ExecutionOutcome, FailureKind};

#[derive(Debug, Clone)]
pub struct LiveRun {
    pub id: i64,
    /// Shared: a plan clones the run, not the job.
    pub job: Arc<Job>,
    pub job_id: i64,
    pub operator: String,
    pub run: Run,
    /// When the run started, ms; the policy's clock counts from it.
    pub started_at: i64,
    /// The events logged so far.
    pub seq: i64,
    /// Running task -> its instruction (or goal) id.
    pub running: HashMap<String, String>,
    /// Instruction ids that have ended: a late or repeated report of one is ignored.
    pub ended: HashSet<String>,
    /// How often each task was dispatched, to name the next instruction.
    attempts: HashMap<String, u32>,
    /// Tasks done, in order.
    pub done: Vec<String>,
    /// The tasks the way being followed still needs (`Run::steps_left`), as of the last
    /// event: worked out once per event, not per snapshot.
    pub steps_left: usize,
    /// The operator's executions, for the rule's figures when the run ends.
    tally: Tally,
}

/// A change worked out but not yet logged.
pub struct Planned {
    pub next: LiveRun,
    pub record: EventRecord,
    pub decisions: Vec<Decision>,
}

impl LiveRun {
    /// A run that the core has just started, with the decisions of its start.
    pub fn new(
        id: i64,
        job: impl Into<Arc<Job>>,
        job_id: i64,
        operator: String,
        run: Run,
        started_at: i64,
        first: &[Decision],
    ) -> (LiveRun, Vec<Started>) {
        let mut live = LiveRun {
            id,
            job: job.into(),
            job_id,
            operator,
            run,
            started_at,
            seq: 0,
            running: HashMap::new(),
            ended: HashSet::new(),
            attempts: HashMap::new(),
            done: Vec::new(),
            steps_left: 0,
            tally: Tally::default(),
        };
        live.steps_left = live.run.steps_left();
        let started = live.dispatched(first, started_at);
        (live, started)
    }

    /// The instruction id the next dispatch of `task` gets in run `run`.
    pub fn instruction_id(run: i64, task: &str, attempt: u32) -> String {
        format!("r{run}-{task}-{attempt}")
    }

    /// The executions a run's start begins (every first dispatch is attempt 1).
    pub fn first_started(run: i64, first: &[Decision]) -> Vec<Started> {
        first
            .iter()
            .filter_map(|d| match d {
                Decision::Dispatch { task, actor } => Some(Started {
                    instruction_id: LiveRun::instruction_id(run, task, 1),
                    task: task.clone(),
                    actor: actor.clone(),
                }),
                _ => None,
            })
            .collect()
    }

    /// Works out what `event`, at `at` ms, changes, without changing anything.
    pub fn plan(&self, event: Event, note: Option<String>, at: i64) -> Result<Planned, RunError> {
        let mut next = self.clone();
        next.run.set_clock((at - self.started_at) as f64 / 1000.0);
        let decisions = next.run.handle(event.clone())?;
        let mut ended = Vec::new();
        match &event {
            Event::Done { task } | Event::Failed { task, .. } => {
                if let Some(id) = next.running.remove(task) {
                    let (outcome, error) = match &event {
                        Event::Failed { error, .. } => {
                            (ExecutionOutcome::Failed, Some(FailureKind::from(*error)))
                        }
                        _ => {
                            next.done.push(task.clone());
                            (ExecutionOutcome::Done, None)
                        }
                    };
                    next.ended.insert(id.clone());
                    ended.push(Ended {
                        instruction_id: id,
                        outcome,
                        error,
                        note,
                    });
                }
            }
            Event::Abort { .. } => {
                for (_, id) in next.running.drain() {
                    next.ended.insert(id.clone());
                    ended.push(Ended {
                        instruction_id: id,
                        outcome: ExecutionOutcome::Cancelled,
                        error: None,
                        note: note.clone(),
                    });
                }
            }
            _ => {}
        }
        let clock = next.seconds(at);
        for e in &ended {
            next.tally.ended(&e.instruction_id, e.outcome, clock);
        }
        let started = next.dispatched(&decisions, at);
        next.steps_left = next.run.steps_left();
        next.seq += 1;
        let status = next.run.status();
        let outcome = (!status.kind().is_open()).then(|| RunEnd {
            outcome: status.kind().into(),
            reason: status.reason().map(str::to_string),
            figures: next.tally.figures(),
        });
        let record = EventRecord {
            run: self.id,
            seq: next.seq,
            at,
            event: events::encode(&event),
            started,
            ended,
            outcome,
            outbox: Vec::new(),
            response: None,
        };
        Ok(Planned {
            next,
            record,
            decisions,
        })
    }

    /// Rebuilds a run from how it started and its logged events, each with its time (ms).
    pub fn replay(
        id: i64,
        job: Arc<Job>,
        job_id: i64,
        operator: String,
        setup: Setup,
        started_at: i64,
        events: impl IntoIterator<Item = (i64, Event)>,
    ) -> Result<LiveRun, RunError> {
        let (run, first) = Run::start_with(&job, setup)?;
        let (mut live, _) = LiveRun::new(id, job, job_id, operator, run, started_at, &first);
        for (at, event) in events {
            live = live.plan(event, None, at)?.next;
        }
        Ok(live)
    }

    pub(crate) fn is_open(&self) -> bool {
        self.run.status().kind().is_open()
    }

    /// The task an instruction id names, if it is running now.
    pub(crate) fn running_task(&self, instruction_id: &str) -> Option<&str> {
        self.running
            .iter()
            .find(|(_, id)| id.as_str() == instruction_id)
            .map(|(task, _)| task.as_str())
    }

    /// A time of the run (ms) on the run's clock, which the review and the grace periods
    /// use too: seconds from the run's start.
    pub fn seconds(&self, at: i64) -> f64 {
        (at - self.started_at) as f64 / 1000.0
    }

    /// A moment on the run's clock as a time (ms), not before it.
    pub fn moment(&self, seconds: f64) -> i64 {
        self.started_at + (seconds * 1000.0).ceil() as i64
    }

    /// The tasks `decisions` dispatch at `at` (ms), each under its new instruction id.
    fn dispatched(&mut self, decisions: &[Decision], at: i64) -> Vec<Started> {
        let mut started = Vec::new();
        for decision in decisions {
            if let Decision::Dispatch { task, actor } = decision {
                let attempt = self.attempts.entry(task.clone()).or_insert(0);
                *attempt += 1;
                let id = LiveRun::instruction_id(self.id, task, *attempt);
                // An actor the job does not name counts as the operator, as in the review.
                let human = self
                    .job
                    .actor(actor)
                    .is_none_or(|a| a.kind == ActorKind::Human);
                if human {
                    let known = self.run.task(task);
                    let nominal = known.map_or(0.0, |t| t.task.duration);
                    let recovery = known.is_some_and(|t| t.recovery_of.is_some());
                    self.tally.started(&id, self.seconds(at), nominal, recovery);
                }
                self.running.insert(task.clone(), id.clone());
                started.push(Started {
                    instruction_id: id,
                    task: task.clone(),
                    actor: actor.clone(),
                });
            }
        }
        started
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;
    use crate::core::recovery::ErrorKind;

    fn reference_job() -> Job {
        jobfile::read(include_str!("../../examples/connector-box.toml")).expect("a valid job")
    }

    #[test]
    fn replaying_the_log_gives_the_state_the_run_had_live() {
        let job = reference_job();
        let (run, first) = Run::start(&job, 1, &[]).expect("a start");
        let (mut live, started) = LiveRun::new(7, job.clone(), 1, "Nora".into(), run, 0, &first);
        assert_eq!(started[0].instruction_id, "r7-T1-1");
        let mut log = Vec::new();
        let events = [
            Event::Done { task: "T1".into() },
            Event::Done { task: "T2".into() },
            Event::ActorLeft {
                actor: "panda".into(),
            },
            Event::Failed {
                task: "T3".into(),
                error: Some(ErrorKind::Restorable),
            },
        ];
        for event in events {
            let planned = live.plan(event, None, 0).expect("a plan");
            log.push(planned.record.event.clone());
            live = planned.next;
        }
        let setup = Setup {
            level: 1,
            ..Setup::default()
        };
        let replayed = LiveRun::replay(
            7,
            Arc::new(job),
            1,
            "Nora".into(),
            setup,
            0,
            log.iter()
                .map(|e| (0, events::decode(e).expect("an event"))),
        )
        .expect("a replay");
        assert_eq!(replayed.seq, live.seq);
        assert_eq!(replayed.running, live.running);
        assert_eq!(replayed.ended, live.ended);
        assert_eq!(replayed.done, live.done);
        assert_eq!(replayed.run.status(), live.run.status());
        assert_eq!(
            replayed.running.get("T7").map(String::as_str),
            Some("r7-T7-1")
        );
    }

    #[test]
    fn a_report_for_an_ended_instruction_changes_nothing() {
        let job = reference_job();
        let (run, first) = Run::start(&job, 1, &[]).expect("a start");
        let (live, _) = LiveRun::new(1, job, 1, "Nora".into(), run, 0, &first);
        let next = live
            .plan(Event::Done { task: "T1".into() }, None, 0)
            .expect("a plan")
            .next;
        assert!(next.ended.contains("r1-T1-1"));
        assert!(next.running_task("r1-T1-1").is_none());
        assert!(
            next.plan(Event::Done { task: "T1".into() }, None, 0)
                .is_err()
        );
    }
}
