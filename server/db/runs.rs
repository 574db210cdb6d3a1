//! Runs, their append-only event log and the task executions derived from it. An event and
//! everything it changes (executions started or ended, the run's outcome) are written
//! together, all or nothing, so the log and the executions never disagree. Appending goes
//! through the group-commit writer (`writer`).

use sqlx::{FromRow, QueryBuilder};

use super::Db;
use super::outbox::{self, Outgoing};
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

/// Writes a new run and the executions its start dispatched inside `tx` (the writer's).
pub(super) async fn insert_run(
    tx: &mut sqlx::Transaction<'_, sqlx::Sqlite>,
    run: &NewRun,
    started: &Naming,
) -> Result<i64, sqlx::Error> {
    let (id,): (i64,) = sqlx::query_as(
        "INSERT INTO runs (cell_id, job_version_id, operator_id, level, absent, policy, timings,
             started_at, outcome, order_id, serial)
         VALUES (?, ?, ?, ?, ?, ?, ?, ?, 'open', ?, ?) RETURNING id",
    )
    .bind(run.cell)
    .bind(run.job_version)
    .bind(run.operator)
    .bind(i64::from(run.setup.level))
    .bind(serde_json::to_string(&run.setup.absent).unwrap_or_else(|_| "[]".into()))
    .bind(run.setup.policy)
    .bind(serde_json::to_string(&run.setup.timings).unwrap_or_else(|_| "{}".into()))
    .bind(run.at)
    .bind(run.order)
    .bind(&run.serial)
    .fetch_one(&mut **tx)
    .await?;
    let opening = started(id);
    for s in &opening.started {
        insert_started(tx, id, run.at, s).await?;
    }
    outbox::insert_all(tx, &opening.outbox, run.at).await?;
    Ok(id)
}

async fn insert_started(
    tx: &mut sqlx::Transaction<'_, sqlx::Sqlite>,
    run: i64,
    at: i64,
    s: &Started,
) -> Result<(), sqlx::Error> {
    sqlx::query(
        "INSERT INTO task_executions (run_id, instruction_id, task, actor, started_at, outcome)
         VALUES (?, ?, ?, ?, ?, 'running')",
    )
    .bind(run)
    .bind(&s.instruction_id)
    .bind(&s.task)
    .bind(&s.actor)
    .bind(at)
    .execute(&mut **tx)
    .await?;
    Ok(())
}

/// Writes events with their consequences inside `tx` (the group-commit writer's
/// transaction, see `writer`): the events, the executions started and the executions
/// ended in one statement each, the runs that ended one by one.
pub(super) async fn write_events(
    tx: &mut sqlx::Transaction<'_, sqlx::Sqlite>,
    records: &[&EventRecord],
) -> Result<(), sqlx::Error> {
    // SQLite allows 32766 bound values; a batch stays far below (512 x 4 or x 6). These
    // statements differ with the batch's size, so they are not kept in the connection's
    // statement cache, where they would push out the reads the cells repeat.
    let mut events =
        QueryBuilder::<sqlx::Sqlite>::new("INSERT INTO run_events (run_id, seq, at, event) ");
    events.push_values(records, |mut row, r| {
        row.push_bind(r.run)
            .push_bind(r.seq)
            .push_bind(r.at)
            .push_bind(r.event.clone());
    });
    events.build().persistent(false).execute(&mut **tx).await?;
    let started: Vec<(&EventRecord, &Started)> = records
        .iter()
        .flat_map(|r| r.started.iter().map(move |s| (*r, s)))
        .collect();
    if !started.is_empty() {
        let mut rows = QueryBuilder::<sqlx::Sqlite>::new(
            "INSERT INTO task_executions (run_id, instruction_id, task, actor, started_at, outcome) ",
        );
        rows.push_values(started, |mut row, (r, s)| {
            row.push_bind(r.run)
                .push_bind(s.instruction_id.clone())
                .push_bind(s.task.clone())
                .push_bind(s.actor.clone())
                .push_bind(r.at)
                .push_bind(ExecutionOutcome::Running);
        });
        rows.build().persistent(false).execute(&mut **tx).await?;
    }
    let ended: Vec<(&EventRecord, &Ended)> = records
        .iter()
        .flat_map(|r| r.ended.iter().map(move |e| (*r, e)))
        .collect();
    if !ended.is_empty() {
        // One UPDATE for the batch: the new values joined in as a VALUES table.
        let mut rows = QueryBuilder::<sqlx::Sqlite>::new(
            "UPDATE task_executions SET ended_at = v.column3, outcome = v.column4,
                 error = v.column5, note = v.column6 FROM (",
        );
        rows.push_values(ended, |mut row, (r, e)| {
            row.push_bind(r.run)
                .push_bind(e.instruction_id.clone())
                .push_bind(r.at)
                .push_bind(e.outcome)
                .push_bind(e.error)
                .push_bind(e.note.clone());
        });
        rows.push(
            ") AS v WHERE task_executions.run_id = v.column1
                 AND task_executions.instruction_id = v.column2
                 AND task_executions.outcome = 'running'",
        );
        rows.build().persistent(false).execute(&mut **tx).await?;
    }
    for record in records {
        if let Some(end) = &record.outcome {
            sqlx::query(
                "UPDATE runs SET outcome = ?, reason = ?, ended_at = ?, operator_failures = ?,
                     time_ratio = ?
                 WHERE id = ?",
            )
            .bind(end.outcome)
            .bind(&end.reason)
            .bind(record.at)
            .bind(i64::from(end.figures.operator_failures))
            .bind(end.figures.time_ratio)
            .bind(record.run)
            .execute(&mut **tx)
            .await?;
        }
        outbox::insert_all(tx, &record.outbox, record.at).await?;
        if let Some(response) = &record.response {
            let mut response = response.clone();
            let steps = run_steps(tx, record.run).await?;
            if let Some(object) = response.payload.as_object_mut() {
                object.insert("steps".into(), steps);
            }
            outbox::insert_all(tx, &[response], record.at).await?;
        }
    }
    Ok(())
}

/// Every task execution of a run as the job response lists it (docs/plant.md).
async fn run_steps(
    tx: &mut sqlx::Transaction<'_, sqlx::Sqlite>,
    run: i64,
) -> Result<serde_json::Value, sqlx::Error> {
    let rows: Vec<ExecutionRow> = sqlx::query_as(
        "SELECT instruction_id, task, actor, started_at, ended_at, outcome, error, note
         FROM task_executions WHERE run_id = ? ORDER BY id",
    )
    .bind(run)
    .fetch_all(&mut **tx)
    .await?;
    let steps = rows
        .iter()
        .map(|e| {
            serde_json::json!({
                "task": e.task,
                "actor": e.actor,
                "instruction_id": e.instruction_id,
                "started_at": e.started_at,
                "ended_at": e.ended_at,
                "outcome": e.outcome,
                "error": e.error,
                "note": e.note,
            })
        })
        .collect();
    Ok(serde_json::Value::Array(steps))
}
