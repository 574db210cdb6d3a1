//! A logged run made reviewable: its task executions joined with the replay of its events
//! (when each task became ready, its nominal time, whether it was a recovery task), the
//! fluency metrics of `core::fluency`, the recovery paths, and whether an open run is
//! running or blocked. Reads the database, decides nothing; the arithmetic is the core's.

use std::collections::{BTreeMap, HashMap};

use serde::Serialize;

pub(crate) use crate::core::expertise::median;
use crate::core::expertise::{Attempt, Figures, Outcome, RunRecord};
use crate::core::fluency::{self, Execution, Fluency};
use crate::core::job::ActorKind;
use crate::core::replay::{self, Dispatch};
use crate::core::scheduler::Status;
use crate::core::status::{InstructionKind, RunStatus};
use crate::db::review::{ReviewRow, RuleRow};
use crate::db::runs::{EventRow, ExecutionRow};
use crate::db::states::{ExecutionOutcome, FailureKind, RunOutcome};
use crate::db::{Db, events};

/// One task execution as the review shows it; times in seconds from the run's start.
#[derive(Debug, Clone, Serialize)]
pub struct TaskReview {
    pub instruction_id: String,
    pub task: String,
    pub actor: String,
    pub kind: ActorKind,
    pub ready: f64,
    /// Since when its actor was there (it may have left and come back).
    pub available: f64,
    pub start: f64,
    pub end: Option<f64>,
    pub nominal: f64,
    pub outcome: ExecutionOutcome,
    pub recovery: bool,
    pub error: Option<FailureKind>,
    pub note: Option<String>,
}

/// A run with everything the review pages need.
#[derive(Debug, Clone)]
pub struct RunReview {
    pub row: ReviewRow,
    pub status: RunStatus,
    /// Why it was blocked or aborted.
    pub reason: Option<String>,
    pub tasks: Vec<TaskReview>,
    pub fluency: Fluency,
    pub recoveries: usize,
    /// When it stood still, blocked or waiting for a supervisor: seconds from its start,
    /// from and until (`None`: it still does).
    pub stopped: Vec<(f64, Option<f64>)>,
    pub actors: Vec<(String, ActorKind)>,
    pub events: Vec<EventRow>,
    /// Merged when the operator got a merged instruction in the run, else step.
    pub instructions: InstructionKind,
}

impl RunReview {
    /// The executions that ended, for the metrics and the Gantt.
    pub fn executions(&self) -> Vec<Execution> {
        executions(&self.tasks)
    }

    /// The run as the expertise rule sees it, from its replay: `None` while it is open.
    pub fn record(&self) -> Option<RunRecord> {
        let outcome = ended(self.status.into())?;
        let attempts = self
            .tasks
            .iter()
            .filter(|t| t.kind == ActorKind::Human)
            .map(|t| match (t.outcome, t.end) {
                // As the live tally weighs it: a recovery task's failure is not the operator's.
                (ExecutionOutcome::Failed, _) if !t.recovery => Attempt::Failed,
                (ExecutionOutcome::Done, Some(end)) => Attempt::Done {
                    actual: end - t.start,
                    nominal: t.nominal,
                },
                _ => Attempt::Neither,
            });
        Some(run_record(
            &RuleRow::from(&self.row),
            outcome,
            Figures::of(attempts),
        ))
    }
}

/// How a run ended, from its stored outcome; `None` while it is open.
fn ended(outcome: RunOutcome) -> Option<Outcome> {
    match outcome {
        RunOutcome::Finished => Some(Outcome::Finished),
        RunOutcome::Aborted => Some(Outcome::Aborted),
        RunOutcome::Open => None,
    }
}

fn run_record(row: &RuleRow, outcome: Outcome, figures: Figures) -> RunRecord {
    RunRecord {
        run: row.id,
        at: row.ended_at.unwrap_or(row.started_at) as f64 / 1000.0,
        level: u32::try_from(row.level).unwrap_or(1),
        outcome,
        operator_failures: figures.operator_failures,
        time_ratio: figures.time_ratio,
    }
}

/// An ended run as the expertise rule sees it: from the figures stored when it ended, or,
/// for a run ended before they were stored (or stored unreadably), from its replay.
pub async fn rule_record(db: &Db, row: RuleRow) -> Result<Option<RunRecord>, sqlx::Error> {
    // Stored figures always have the failures; the ratio is NULL when the operator did
    // none of their tasks.
    let stored = row.operator_failures.and_then(|f| u32::try_from(f).ok());
    match (ended(row.outcome), stored) {
        (Some(outcome), Some(operator_failures)) => {
            let figures = Figures {
                operator_failures,
                time_ratio: row.time_ratio,
            };
            Ok(Some(run_record(&row, outcome, figures)))
        }
        _ => Ok(review(db, row.id).await?.and_then(|r| r.record())),
    }
}

fn executions(tasks: &[TaskReview]) -> Vec<Execution> {
    tasks
        .iter()
        .filter_map(|t| {
            Some(Execution {
                task: t.task.clone(),
                actor: t.actor.clone(),
                kind: t.kind,
                start: t.start,
                end: t.end?,
                ready: t.ready,
                available: t.available,
                failed: t.outcome == ExecutionOutcome::Failed,
            })
        })
        .collect()
}

/// The review of run `id`; `None` when there is no such run.
pub async fn review(db: &Db, id: i64) -> Result<Option<RunReview>, sqlx::Error> {
    match db.review_run(id).await? {
        Some(row) => Ok(Some(review_row(db, row).await?)),
        None => Ok(None),
    }
}

/// The review of a run already read.
pub(crate) async fn review_row(db: &Db, row: ReviewRow) -> Result<RunReview, sqlx::Error> {
    let events = db.run_events(row.id).await?;
    let rows = db.executions(row.id).await?;
    let job = db.job_version(row.job_version_id).await?;
    let seconds = |ms: i64| (ms - row.started_at) as f64 / 1000.0;
    let decoded: Result<Vec<_>, _> = events
        .iter()
        .map(|e| events::decode(&e.event).map(|ev| (seconds(e.at), ev)))
        .collect();
    // A log that cannot be replayed still shows its executions, without ready times.
    let replayed = match (&job, decoded) {
        (Some(job), Ok(events)) => match replay::replay(job, row.setup(), events) {
            Ok(replayed) => Some(replayed),
            Err(err) => {
                tracing::warn!(run = row.id, %err, "the run's log does not replay");
                None
            }
        },
        _ => {
            tracing::warn!(run = row.id, "the run's job or log cannot be read");
            None
        }
    };
    let actors: Vec<(String, ActorKind)> = job
        .as_ref()
        .map(|j| j.actors.iter().map(|a| (a.id.clone(), a.kind)).collect())
        .unwrap_or_default();
    let dispatches = replayed.as_ref().map_or(&[][..], |r| &r.dispatches[..]);
    let tasks = join(&rows, dispatches, &actors, seconds);
    // The stored outcome says whether the run ended; only the replay tells an open run
    // blocked from one running.
    let (status, reason) = match (row.outcome, replayed.as_ref().map(|r| &r.status)) {
        (RunOutcome::Finished, _) => (RunStatus::Finished, None),
        (RunOutcome::Aborted, _) => (RunStatus::Aborted, row.reason.clone()),
        (RunOutcome::Open, Some(Status::Blocked(why))) => (RunStatus::Blocked, Some(why.clone())),
        (RunOutcome::Open, Some(held @ Status::Held { reason, .. })) => {
            (held.kind(), Some(reason.clone()))
        }
        (RunOutcome::Open, _) => (RunStatus::Running, None),
    };
    let merged = dispatches
        .iter()
        .any(|d| d.instruction == InstructionKind::Merged);
    Ok(RunReview {
        status,
        reason,
        fluency: fluency::metrics(&executions(&tasks)),
        recoveries: replayed.as_ref().map_or(0, |r| r.recoveries),
        stopped: replayed
            .as_ref()
            .map_or_else(Vec::new, |r| r.stopped.clone()),
        tasks,
        actors,
        events,
        instructions: if merged {
            InstructionKind::Merged
        } else {
            InstructionKind::Step
        },
        row,
    })
}

/// Pairs the k-th logged execution of a task with the k-th dispatch of it in the replay.
fn join(
    rows: &[ExecutionRow],
    dispatches: &[Dispatch],
    actors: &[(String, ActorKind)],
    seconds: impl Fn(i64) -> f64,
) -> Vec<TaskReview> {
    let mut by_task: HashMap<&str, Vec<&Dispatch>> = HashMap::new();
    for d in dispatches.iter().rev() {
        by_task.entry(d.task.as_str()).or_default().push(d);
    }
    let kinds: BTreeMap<&str, ActorKind> = actors.iter().map(|(a, k)| (a.as_str(), *k)).collect();
    rows.iter()
        .map(|r| {
            let start = seconds(r.started_at);
            let dispatch = by_task.get_mut(r.task.as_str()).and_then(Vec::pop);
            TaskReview {
                instruction_id: r.instruction_id.clone(),
                task: r.task.clone(),
                actor: r.actor.clone(),
                kind: kinds
                    .get(r.actor.as_str())
                    .copied()
                    .unwrap_or(ActorKind::Human),
                ready: dispatch.map_or(start, |d| d.ready.min(start)),
                available: dispatch.map_or(0.0, |d| d.available.min(start)),
                start,
                end: r.ended_at.map(&seconds),
                nominal: dispatch.map_or(0.0, |d| d.nominal),
                outcome: r.outcome,
                recovery: dispatch.is_some_and(|d| d.recovery),
                error: r.error,
                note: r.note.clone(),
            }
        })
        .collect()
}
