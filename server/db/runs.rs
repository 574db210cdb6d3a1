//! Runs, their append-only event log and the task executions derived from it. An event and
//! everything it changes (executions started or ended, the run's outcome) are written
//! together, all or nothing, so the log and the executions never disagree. Appending goes
//! through the group-commit writer (`writer`), which writes them as `batch` says.

use sqlx::FromRow;

use super::Db;
use super::outbox::Outgoing;
use super::states::{ExecutionOutcome, FailureKind, RunOutcome};
use crate::core::expertise::Figures;
use crate::core::job::Job;
use crate::core::policy::Policy;
use crate::core::scheduler::Setup;
use crate::core::timings::Timings;

#[derive(Debug, Clone, FromRow)]
pub struct RunRow {
    pub id: i64,
    pub cell_id: i64,
    pub job_version_id: i64,
    pub operator_id: i64,
    pub level: i64,
    /// JSON array of actor ids.
    pub absent: String,
    pub outcome: RunOutcome,
    pub reason: Option<String>,
    pub policy: Policy,
    /// JSON object, see `Timings`.
    pub timings: String,
    /// ms.
    pub started_at: i64,
    /// The work order the run builds for, and the product's serial number (docs/plant.md).
    pub order_id: Option<i64>,
    pub serial: Option<String>,
}

impl RunRow {
    /// How the run was started, to replay it.
    pub fn setup(&self) -> Setup {
        setup(self.level, &self.absent, self.policy, &self.timings)
    }
}

/// A run's start as its row stores it. A row written by hand that does not parse falls back
/// to what rows had before policies existed: level 1, nobody absent, nominal.
pub fn setup(level: i64, absent: &str, policy: Policy, timings: &str) -> Setup {
    Setup {
        level: u32::try_from(level).unwrap_or(1),
        absent: serde_json::from_str(absent).unwrap_or_default(),
        policy,
        timings: serde_json::from_str(timings).unwrap_or_default(),
    }
}

#[derive(Debug, Clone, FromRow)]
pub struct EventRow {
    pub seq: i64,
    /// ms.
    pub at: i64,
    pub event: String,
}

#[derive(Debug, Clone, FromRow)]
pub struct ExecutionRow {
    pub instruction_id: String,
    pub task: String,
    pub actor: String,
    pub started_at: i64,
    pub ended_at: Option<i64>,
    pub outcome: ExecutionOutcome,
    pub error: Option<FailureKind>,
    /// The operator's note with a problem report.
    pub note: Option<String>,
}

/// A task handed to an actor.
#[derive(Debug, Clone)]
pub struct Started {
    pub instruction_id: String,
    pub task: String,
    pub actor: String,
}

/// A task execution that ended: outcome done, failed or cancelled.
#[derive(Debug, Clone)]
pub struct Ended {
    pub instruction_id: String,
    pub outcome: ExecutionOutcome,
    /// For a failure: the kind reported.
    pub error: Option<FailureKind>,
    pub note: Option<String>,
}

/// One event of a run and all it changes.
#[derive(Debug, Clone)]
pub struct EventRecord {
    pub run: i64,
    pub seq: i64,
    pub at: i64,
    pub event: String,
    pub started: Vec<Started>,
    pub ended: Vec<Ended>,
    /// The run ended.
    pub outcome: Option<RunEnd>,
    /// Messages for the plant's broker, written with the event (`outbox`).
    pub outbox: Vec<Outgoing>,
    /// The job response of a run that ended: written after `outbox`, with every step of the
    /// run as its `"steps"` (read inside the transaction, so it has this event's too).
    pub response: Option<Outgoing>,
}

/// How a run ended, written with its last event.
#[derive(Debug, Clone)]
pub struct RunEnd {
    /// Finished or aborted.
    pub outcome: RunOutcome,
    pub reason: Option<String>,
    /// What the expertise rule weighs of the run, so that it need not replay it.
    pub figures: Figures,
}

/// What a new run starts with.
#[derive(Debug, Clone)]
pub struct NewRun {
    pub cell: i64,
    pub job_version: i64,
    pub operator: i64,
    pub setup: Setup,
    pub at: i64,
    pub order: Option<i64>,
    pub serial: Option<String>,
}

/// What a run's start writes besides the run, given the new run's id: the executions it
/// dispatched, and the messages for the plant's broker that tell of it.
#[derive(Debug, Clone, Default)]
pub struct Opening {
    pub started: Vec<Started>,
    pub outbox: Vec<Outgoing>,
}

/// Names what a run's start wrote, given the new run's id.
pub(crate) type Naming = Box<dyn Fn(i64) -> Opening + Send + Sync>;

impl Db {
    /// Creates a run and the executions its start dispatched, all or nothing, through the
    /// group-commit writer (so it never waits on the event log's commits, nor they on it);
    /// `started` gets the new run's id to name the instructions.
    pub async fn create_run(
        &self,
        run: &NewRun,
        started: impl Fn(i64) -> Vec<Started> + Send + Sync + 'static,
    ) -> Result<i64, super::writer::WriteError> {
        let opening = move |id| Opening {
            started: started(id),
            outbox: Vec::new(),
        };
        self.create_run_with(run, opening).await
    }

    /// Creates a run as [`Db::create_run`] does, with the messages of its start.
    pub async fn create_run_with(
        &self,
        run: &NewRun,
        opening: impl Fn(i64) -> Opening + Send + Sync + 'static,
    ) -> Result<i64, super::writer::WriteError> {
        self.writer.create_run(run.clone(), Box::new(opening)).await
    }

    /// The newest run of a cell, open or not.
    pub async fn last_run(&self, cell: i64) -> Result<Option<RunRow>, sqlx::Error> {
        sqlx::query_as(
            "SELECT id, cell_id, job_version_id, operator_id, level, absent, outcome, reason,
                 policy, timings, started_at, order_id, serial
             FROM runs WHERE cell_id = ? ORDER BY id DESC LIMIT 1",
        )
        .bind(cell)
        .fetch_optional(&self.pool)
        .await
    }

    /// How many run events the log holds, over all runs.
    pub async fn events_logged(&self) -> Result<i64, sqlx::Error> {
        let (n,): (i64,) = sqlx::query_as("SELECT COUNT(*) FROM run_events")
            .fetch_one(&self.pool)
            .await?;
        Ok(n)
    }

    /// Every run of a cell, oldest first.
    pub async fn runs_of_cell(&self, cell: i64) -> Result<Vec<RunRow>, sqlx::Error> {
        sqlx::query_as(
            "SELECT id, cell_id, job_version_id, operator_id, level, absent, outcome, reason,
                 policy, timings, started_at, order_id, serial
             FROM runs WHERE cell_id = ? ORDER BY id",
        )
        .bind(cell)
        .fetch_all(&self.pool)
        .await
    }

    /// What the cell has logged of `job` (any version): the median time of each task's
    /// actor on it, over the executions done in the cell's ended runs.
    pub(crate) async fn logged_timings(
        &self,
        cell: i64,
        job_id: i64,
        job: &Job,
    ) -> Result<Timings, sqlx::Error> {
        let rows: Vec<(String, String, i64)> = sqlx::query_as(
            "SELECT e.task, e.actor, e.ended_at - e.started_at
             FROM task_executions e
             JOIN runs r ON r.id = e.run_id
             JOIN job_versions v ON v.id = r.job_version_id
             WHERE r.cell_id = ? AND v.job_id = ? AND r.outcome <> 'open'
                 AND e.outcome = 'done' AND e.ended_at IS NOT NULL",
        )
        .bind(cell)
        .bind(job_id)
        .fetch_all(&self.pool)
        .await?;
        let samples = rows
            .iter()
            .map(|(task, actor, ms)| (task.as_str(), actor.as_str(), *ms as f64 / 1000.0));
        Ok(Timings::from_samples(job, samples))
    }

    pub async fn run_events(&self, run: i64) -> Result<Vec<EventRow>, sqlx::Error> {
        sqlx::query_as("SELECT seq, at, event FROM run_events WHERE run_id = ? ORDER BY seq")
            .bind(run)
            .fetch_all(&self.pool)
            .await
    }

    /// The task executions of a run, in the order they started.
    pub async fn executions(&self, run: i64) -> Result<Vec<ExecutionRow>, sqlx::Error> {
        sqlx::query_as(
            "SELECT instruction_id, task, actor, started_at, ended_at, outcome, error, note
             FROM task_executions WHERE run_id = ? ORDER BY id",
        )
        .bind(run)
        .fetch_all(&self.pool)
        .await
    }
}
