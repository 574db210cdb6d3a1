//! One batch of the group-commit writer (`writer`) as SQLite gets it. Every statement takes
//! its rows from one JSON array bound to it (`json_each`), so the SQL is the same text
//! whatever the batch holds: prepared once on the writer's connection, never planned again,
//! and the whole batch (the events, the executions they start and end, the runs they end,
//! the MQTT outbox, the sessions marked used) goes to SQLite's thread as one script,
//! `COMMIT` included: one round trip per batch. New runs need their ids back before their
//! executions and messages can be named, so a batch with new runs takes one round trip
//! more, which begins the transaction.

use serde::Serialize;
use sqlx::SqliteConnection;

use super::outbox::Outgoing;
use super::runs::{EventRecord, NewRun, Opening};
use super::states::{ExecutionOutcome, FailureKind};

/// Begins the transaction and writes the new runs, in order.
const RUNS: &str = "BEGIN IMMEDIATE;
INSERT INTO runs (cell_id, job_version_id, operator_id, level, absent, policy, timings,
    started_at, outcome, order_id, serial)
SELECT r.value->>'cell', r.value->>'version', r.value->>'operator', r.value->>'level',
    r.value->>'absent', r.value->>'policy', r.value->>'timings', r.value->>'at', 'open',
    r.value->>'order', r.value->>'serial'
FROM json_each(?) AS r ORDER BY r.key
RETURNING id";

/// The rows of a batch, then `COMMIT`. A job response's `steps` (docs/plant.md) are read
/// here, after this batch's executions are written, so they include its event's own.
macro_rules! rows_then_commit {
    () => {
        "INSERT INTO run_events (run_id, seq, at, event)
SELECT e.value->>'run', e.value->>'seq', e.value->>'at', e.value->>'event'
FROM json_each(?) AS e;
INSERT INTO task_executions (run_id, instruction_id, task, actor, started_at, outcome)
SELECT s.value->>'run', s.value->>'id', s.value->>'task', s.value->>'actor', s.value->>'at',
    'running'
FROM json_each(?) AS s ORDER BY s.key;
UPDATE task_executions SET ended_at = v.value->>'at', outcome = v.value->>'outcome',
    error = v.value->>'error', note = v.value->>'note'
FROM json_each(?) AS v
WHERE task_executions.instruction_id = v.value->>'id'
    AND task_executions.run_id = v.value->>'run' AND task_executions.outcome = 'running';
UPDATE runs SET outcome = v.value->>'outcome', reason = v.value->>'reason',
    ended_at = v.value->>'at', operator_failures = v.value->>'failures',
    time_ratio = v.value->>'ratio'
FROM json_each(?) AS v WHERE runs.id = v.value->>'run';
INSERT INTO mqtt_outbox (topic, payload, retain, created_at)
SELECT m.value->>'topic',
    CASE WHEN m.value->>'steps' IS NULL THEN m.value->>'payload'
    ELSE json_set(m.value->>'payload', '$.steps', json((
        SELECT json_group_array(json_object('task', x.task, 'actor', x.actor,
            'instruction_id', x.instruction_id, 'started_at', x.started_at,
            'ended_at', x.ended_at, 'outcome', x.outcome, 'error', x.error, 'note', x.note)
            ORDER BY x.id)
        FROM task_executions AS x WHERE x.run_id = m.value->>'steps')))
    END,
    m.value->>'retain', m.value->>'at'
FROM json_each(?) AS m ORDER BY m.key;
UPDATE sessions SET last_seen_at = max(last_seen_at, t.value->>'at')
FROM json_each(?) AS t WHERE sessions.token_hash = unhex(t.value->>'hash');
COMMIT"
    };
}

/// The rows of a batch whose transaction `RUNS` began.
const ROWS: &str = rows_then_commit!();

/// A batch without new runs: the transaction, its rows and the commit in one script.
const BEGIN_AND_ROWS: &str = concat!("BEGIN IMMEDIATE;\n", rows_then_commit!());

#[derive(Serialize)]
struct RunRow<'a> {
    cell: i64,
    version: i64,
    operator: i64,
    level: u32,
    absent: String,
    policy: &'static str,
    timings: String,
    at: i64,
    order: Option<i64>,
    serial: Option<&'a str>,
}

#[derive(Serialize)]
struct EventRow<'a> {
    run: i64,
    seq: i64,
    at: i64,
    event: &'a str,
}

#[derive(Serialize)]
struct StartedRow<'a> {
    run: i64,
    id: &'a str,
    task: &'a str,
    actor: &'a str,
    at: i64,
}

#[derive(Serialize)]
struct EndedRow<'a> {
    run: i64,
    id: &'a str,
    at: i64,
    outcome: ExecutionOutcome,
    error: Option<FailureKind>,
    note: Option<&'a str>,
}

#[derive(Serialize)]
struct RunEndRow<'a> {
    run: i64,
    at: i64,
    outcome: &'static str,
    reason: Option<&'a str>,
    failures: u32,
    ratio: Option<f64>,
}

#[derive(Serialize)]
struct TouchRow {
    /// The session's token hash, in hex.
    hash: String,
    at: i64,
}

#[derive(Serialize)]
struct MessageRow<'a> {
    topic: &'a str,
    /// The JSON object as text, stored as it is.
    payload: String,
    retain: bool,
    at: i64,
    /// The run whose executions the message lists as its `steps` (a job response).
    steps: Option<i64>,
}

impl<'a> MessageRow<'a> {
    fn new(message: &'a Outgoing, at: i64, steps: Option<i64>) -> MessageRow<'a> {
        MessageRow {
            topic: &message.topic,
            payload: message.payload.to_string(),
            retain: message.retain,
            at,
            steps,
        }
    }
}

/// The rows of one batch, gathered in the order they are written.
#[derive(Default)]
pub(super) struct Rows<'a> {
    events: Vec<EventRow<'a>>,
    started: Vec<StartedRow<'a>>,
    ended: Vec<EndedRow<'a>>,
    run_ends: Vec<RunEndRow<'a>>,
    outbox: Vec<MessageRow<'a>>,
    touches: Vec<TouchRow>,
}

impl<'a> Rows<'a> {
    /// What a new run's start writes besides the run: its executions and messages.
    pub(super) fn opening(&mut self, run: i64, at: i64, opening: &'a Opening) {
        self.started
            .extend(opening.started.iter().map(|s| StartedRow {
                run,
                id: &s.instruction_id,
                task: &s.task,
                actor: &s.actor,
                at,
            }));
        self.outbox
            .extend(opening.outbox.iter().map(|m| MessageRow::new(m, at, None)));
    }

    /// An event and all it changes.
    pub(super) fn event(&mut self, r: &'a EventRecord) {
        self.events.push(EventRow {
            run: r.run,
            seq: r.seq,
            at: r.at,
            event: &r.event,
        });
        self.started.extend(r.started.iter().map(|s| StartedRow {
            run: r.run,
            id: &s.instruction_id,
            task: &s.task,
            actor: &s.actor,
            at: r.at,
        }));
        self.ended.extend(r.ended.iter().map(|e| EndedRow {
            run: r.run,
            id: &e.instruction_id,
            at: r.at,
            outcome: e.outcome,
            error: e.error,
            note: e.note.as_deref(),
        }));
        if let Some(end) = &r.outcome {
            self.run_ends.push(RunEndRow {
                run: r.run,
                at: r.at,
                outcome: end.outcome.as_str(),
                reason: end.reason.as_deref(),
                failures: end.figures.operator_failures,
                ratio: end.figures.time_ratio,
            });
        }
        self.outbox
            .extend(r.outbox.iter().map(|m| MessageRow::new(m, r.at, None)));
        if let Some(response) = &r.response {
            self.outbox
                .push(MessageRow::new(response, r.at, Some(r.run)));
        }
    }

    /// A session used at `at`.
    pub(super) fn touch(&mut self, token_hash: &[u8], at: i64) {
        let hash = token_hash.iter().map(|b| format!("{b:02x}")).collect();
        self.touches.push(TouchRow { hash, at });
    }

    /// Writes the rows and commits; `begun`: `begin_with_runs` began the transaction. Each
    /// statement has one unnamed parameter, bound in the statements' order: sqlx binds a
    /// script's unnamed parameters in turn, but numbered ones only in its first statements.
    pub(super) async fn commit(
        self,
        conn: &mut SqliteConnection,
        begun: bool,
    ) -> Result<(), sqlx::Error> {
        let script = if begun { ROWS } else { BEGIN_AND_ROWS };
        sqlx::query(script)
            .bind(json(&self.events))
            .bind(json(&self.started))
            .bind(json(&self.ended))
            .bind(json(&self.run_ends))
            .bind(json(&self.outbox))
            .bind(json(&self.touches))
            .execute(conn)
            .await?;
        Ok(())
    }
}

/// Begins the batch's transaction with its new runs; returns their ids, in order.
pub(super) async fn begin_with_runs(
    conn: &mut SqliteConnection,
    runs: &[&NewRun],
) -> Result<Vec<i64>, sqlx::Error> {
    let rows: Vec<RunRow> = runs
        .iter()
        .map(|run| RunRow {
            cell: run.cell,
            version: run.job_version,
            operator: run.operator,
            level: run.setup.level,
            absent: serde_json::to_string(&run.setup.absent).unwrap_or_else(|_| "[]".into()),
            policy: run.setup.policy.name(),
            timings: serde_json::to_string(&run.setup.timings).unwrap_or_else(|_| "{}".into()),
            at: run.at,
            order: run.order,
            serial: run.serial.as_deref(),
        })
        .collect();
    let mut ids: Vec<i64> = sqlx::query_scalar(RUNS)
        .bind(json(&rows))
        .fetch_all(conn)
        .await?;
    if ids.len() != runs.len() {
        return Err(sqlx::Error::Protocol(format!(
            "{} runs written, {} ids returned",
            runs.len(),
            ids.len()
        )));
    }
    // The order RETURNING gives is not promised; the ids are, as each insert takes the
    // next rowid while the transaction holds the write lock.
    ids.sort_unstable();
    Ok(ids)
}

/// Rolls back the batch's transaction after a failure, if one is still open (a failing
/// statement may have ended it already, which is what the error from here would say).
pub(super) async fn rollback(conn: &mut SqliteConnection) {
    let _ = sqlx::query("ROLLBACK").execute(conn).await;
}

fn json<T: Serialize>(rows: &[T]) -> String {
    serde_json::to_string(rows).unwrap_or_else(|_| "[]".into())
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use crate::core::expertise::Figures;
    use crate::core::scheduler::Setup;
    use crate::db::Db;
    use crate::db::outbox::Outgoing;
    use crate::db::runs::{Ended, EventRecord, NewRun, Opening, RunEnd, Started};
    use crate::db::states::{ExecutionOutcome, RunOutcome};

    fn message(topic: &str) -> Outgoing {
        Outgoing {
            topic: topic.to_string(),
            payload: json!({ "topic": topic }),
            retain: false,
        }
    }

    fn started(run: i64, task: &str, actor: &str) -> Started {
        Started {
            instruction_id: format!("r{run}-{task}-1"),
            task: task.to_string(),
            actor: actor.to_string(),
        }
    }

    #[tokio::test]
    async fn a_run_and_its_last_event_write_every_row_they_change() {
        let dir = tempfile::tempdir().expect("a temp dir");
        let url = format!("sqlite://{}", dir.path().join("t.db").display());
        let db = Db::open(&url).await.expect("the database");
        db.seed_demo_if_empty().await.expect("the demo");
        let (operator,): (i64,) = sqlx::query_as("SELECT MIN(id) FROM operators")
            .fetch_one(db.pool())
            .await
            .expect("an operator");
        let (version,): (i64,) = sqlx::query_as("SELECT MIN(id) FROM job_versions")
            .fetch_one(db.pool())
            .await
            .expect("a job version");
        let new = NewRun {
            cell: 1,
            job_version: version,
            operator,
            setup: Setup {
                level: 2,
                ..Setup::default()
            },
            at: 1_000,
            order: None,
            serial: Some("SN-1".into()),
        };
        let run = db
            .create_run_with(&new, |id| Opening {
                started: vec![started(id, "T1", "operator"), started(id, "T2", "panda")],
                outbox: vec![message("started")],
            })
            .await
            .expect("a run");
        let end = EventRecord {
            run,
            seq: 1,
            at: 2_000,
            event: r#"{"type":"abort","reason":"a test"}"#.into(),
            started: Vec::new(),
            ended: ["T1", "T2"]
                .map(|task| Ended {
                    instruction_id: format!("r{run}-{task}-1"),
                    outcome: ExecutionOutcome::Cancelled,
                    error: None,
                    note: Some("stopped".into()),
                })
                .into(),
            outcome: Some(RunEnd {
                outcome: RunOutcome::Aborted,
                reason: Some("a test".into()),
                figures: Figures {
                    operator_failures: 1,
                    time_ratio: Some(0.5),
                },
            }),
            outbox: vec![message("aborted")],
            response: Some(message("response")),
        };
        db.append_event(&end).await.expect("the event");

        let row = db.last_run(1).await.expect("read").expect("the run");
        assert_eq!(
            (row.id, row.level, row.outcome),
            (run, 2, RunOutcome::Aborted)
        );
        assert_eq!(row.reason.as_deref(), Some("a test"));
        assert_eq!(row.serial.as_deref(), Some("SN-1"));
        let (ended, failures, ratio): (i64, i64, f64) =
            sqlx::query_as("SELECT ended_at, operator_failures, time_ratio FROM runs WHERE id = ?")
                .bind(run)
                .fetch_one(db.pool())
                .await
                .expect("the figures");
        assert_eq!((ended, failures, ratio), (2_000, 1, 0.5));
        let executions = db.executions(run).await.expect("read");
        let seen: Vec<_> = executions
            .iter()
            .map(|e| (e.task.as_str(), e.started_at, e.ended_at, e.outcome))
            .collect();
        assert_eq!(
            seen,
            [
                ("T1", 1_000, Some(2_000), ExecutionOutcome::Cancelled),
                ("T2", 1_000, Some(2_000), ExecutionOutcome::Cancelled),
            ]
        );
        assert!(
            executions
                .iter()
                .all(|e| e.note.as_deref() == Some("stopped"))
        );
        assert_eq!(db.run_events(run).await.expect("read").len(), 1);
        let outbox = db.outbox_after(0, 10).await.expect("read");
        let topics: Vec<&str> = outbox.iter().map(|m| m.topic.as_str()).collect();
        assert_eq!(topics, ["started", "aborted", "response"]);
        let response: serde_json::Value =
            serde_json::from_str(&outbox[2].payload).expect("a JSON object");
        assert_eq!(response["topic"], "response");
        let steps: Vec<&str> = response["steps"]
            .as_array()
            .expect("the steps")
            .iter()
            .map(|s| s["outcome"].as_str().expect("an outcome"))
            .collect();
        assert_eq!(steps, ["cancelled", "cancelled"]);
    }
}
