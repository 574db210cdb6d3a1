//! Calls for help from a station (docs/floor.md): raised, acknowledged and resolved, each
//! step stored with its time and who took it, and with the messages for the plant's broker
//! and the audit trail's row in the same transaction (the outbox). A cell has at most one call not yet resolved (a
//! unique index): a second raise while one is open is refused by the database too.

use sqlx::FromRow;

use super::Db;
use super::audit::Record;
use super::outbox::{self, Outgoing};
use crate::floor::help::HelpReason;

/// A call as stored.
#[derive(Debug, Clone, PartialEq, FromRow)]
pub struct HelpCallRow {
    pub id: i64,
    pub cell_id: i64,
    pub run_id: Option<i64>,
    #[sqlx(try_from = "String")]
    pub reason: HelpReason,
    pub note: Option<String>,
    pub raised_at: i64,
    pub raised_by: String,
    pub acknowledged_at: Option<i64>,
    pub acknowledged_by: Option<String>,
    pub resolved_at: Option<i64>,
    pub resolved_by: Option<String>,
}

/// A call being raised.
#[derive(Debug, Clone)]
pub struct NewHelpCall<'a> {
    pub cell: i64,
    pub run: Option<i64>,
    pub reason: HelpReason,
    pub note: Option<&'a str>,
    pub at: i64,
    pub by: &'a str,
}

/// A step of a call after its raise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HelpStep {
    Acknowledge,
    Resolve,
}

/// The query of calls, with the rest appended.
macro_rules! call_sql {
    ($rest:literal) => {
        concat!(
            "SELECT id, cell_id, run_id, reason, note, raised_at, raised_by, acknowledged_at,
             acknowledged_by, resolved_at, resolved_by FROM help_calls ",
            $rest
        )
    };
}

impl Db {
    /// Stores a new call with `messages` and its audit row (each made from the call's id
    /// once it is known).
    pub async fn raise_help(
        &self,
        call: &NewHelpCall<'_>,
        messages: impl FnOnce(i64) -> Vec<Outgoing>,
        audit: impl FnOnce(i64) -> Record,
    ) -> Result<i64, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let (id,): (i64,) = sqlx::query_as(
            "INSERT INTO help_calls (cell_id, run_id, reason, note, raised_at, raised_by)
             VALUES (?, ?, ?, ?, ?, ?) RETURNING id",
        )
        .bind(call.cell)
        .bind(call.run)
        .bind(call.reason.name())
        .bind(call.note)
        .bind(call.at)
        .bind(call.by)
        .fetch_one(&mut *tx)
        .await?;
        let messages = messages(id);
        outbox::insert_all(&mut tx, &messages, call.at).await?;
        audit(id).write(&mut tx).await?;
        tx.commit().await?;
        self.signal_outbox(&messages);
        Ok(id)
    }

    /// Acknowledges or resolves call `id` at `at`, as the author of `audit` (its row is
    /// written with the step); false when the call is not open (resolved already, or no
    /// such call) or, to acknowledge, acknowledged already.
    pub async fn help_step(
        &self,
        id: i64,
        step: HelpStep,
        at: i64,
        messages: &[Outgoing],
        audit: &Record,
    ) -> Result<bool, sqlx::Error> {
        let sql = match step {
            HelpStep::Acknowledge => {
                "UPDATE help_calls SET acknowledged_at = ?, acknowledged_by = ?
                 WHERE id = ? AND resolved_at IS NULL AND acknowledged_at IS NULL"
            }
            // A call resolved without an acknowledgement was acknowledged by its resolving.
            HelpStep::Resolve => {
                "UPDATE help_calls SET resolved_at = ?1, resolved_by = ?2,
                     acknowledged_at = COALESCE(acknowledged_at, ?1),
                     acknowledged_by = COALESCE(acknowledged_by, ?2)
                 WHERE id = ?3 AND resolved_at IS NULL"
            }
        };
        let mut tx = self.begin_write().await?;
        let changed = sqlx::query(sql)
            .bind(at)
            .bind(&audit.by.name)
            .bind(id)
            .execute(&mut *tx)
            .await?
            .rows_affected()
            == 1;
        if changed {
            outbox::insert_all(&mut tx, messages, at).await?;
            audit.write(&mut tx).await?;
        }
        tx.commit().await?;
        if changed {
            self.signal_outbox(messages);
        }
        Ok(changed)
    }

    /// The cell's call not yet resolved, if it has one.
    pub async fn open_help_call(&self, cell: i64) -> Result<Option<HelpCallRow>, sqlx::Error> {
        sqlx::query_as(call_sql!("WHERE cell_id = ? AND resolved_at IS NULL"))
            .bind(cell)
            .fetch_optional(&self.pool)
            .await
    }

    pub async fn help_call(&self, id: i64) -> Result<Option<HelpCallRow>, sqlx::Error> {
        sqlx::query_as(call_sql!("WHERE id = ?"))
            .bind(id)
            .fetch_optional(&self.pool)
            .await
    }

    /// The calls raised in `[from, until)` (ms), oldest first.
    pub async fn help_calls_between(
        &self,
        from: i64,
        until: i64,
    ) -> Result<Vec<HelpCallRow>, sqlx::Error> {
        sqlx::query_as(call_sql!(
            "WHERE raised_at >= ? AND raised_at < ? ORDER BY raised_at, id"
        ))
        .bind(from)
        .bind(until)
        .fetch_all(&self.pool)
        .await
    }

    fn signal_outbox(&self, messages: &[Outgoing]) {
        if !messages.is_empty() {
            self.writer.outbox_signal().notify_one();
        }
    }
}
