//! Changes of an operator's level for a job: the level itself (in `operator_levels`) and
//! its audit row (in `level_changes`) are written in one transaction, so no change is ever
//! made without its reason, evidence and author.

use sqlx::FromRow;

use super::Db;
use super::audit::Record;

/// Who changes a level: the expertise rule's audit rows say `RULE`.
pub(crate) const RULE: &str = "rule";

/// A change about to be made.
#[derive(Debug, Clone, PartialEq)]
pub struct NewLevelChange {
    pub operator: i64,
    pub job: i64,
    pub from: u32,
    pub to: u32,
    pub reason: String,
    /// JSON.
    pub evidence: String,
    /// [`RULE`] or the name of the account that made it.
    pub who: String,
    /// ms.
    pub at: i64,
}

/// A change made, with its job's name.
#[derive(Debug, Clone, FromRow, PartialEq)]
pub struct LevelChangeRow {
    pub id: i64,
    pub operator_id: i64,
    pub job_id: i64,
    pub job: String,
    pub old_level: i64,
    pub new_level: i64,
    pub reason: String,
    pub evidence: String,
    pub who: String,
    pub at: i64,
}

impl Db {
    /// Sets the level and writes its audit row, atomically; returns the row's id. A change
    /// a person made also gets its row in the audit trail (`audit`), in the same commit.
    pub async fn change_level(
        &self,
        change: &NewLevelChange,
        audit: Option<&Record>,
    ) -> Result<i64, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        sqlx::query(
            "INSERT INTO operator_levels (operator_id, job_id, level) VALUES (?, ?, ?)
             ON CONFLICT (operator_id, job_id) DO UPDATE SET level = excluded.level",
        )
        .bind(change.operator)
        .bind(change.job)
        .bind(i64::from(change.to))
        .execute(&mut *tx)
        .await?;
        let (id,): (i64,) = sqlx::query_as(
            "INSERT INTO level_changes
                 (operator_id, job_id, old_level, new_level, reason, evidence, who, at)
             VALUES (?, ?, ?, ?, ?, ?, ?, ?) RETURNING id",
        )
        .bind(change.operator)
        .bind(change.job)
        .bind(i64::from(change.from))
        .bind(i64::from(change.to))
        .bind(&change.reason)
        .bind(&change.evidence)
        .bind(&change.who)
        .bind(change.at)
        .fetch_one(&mut *tx)
        .await?;
        if let Some(audit) = audit {
            audit.write(&mut tx).await?;
        }
        tx.commit().await?;
        Ok(id)
    }

    /// Every change of an operator's levels, oldest first.
    pub async fn level_changes(&self, operator: i64) -> Result<Vec<LevelChangeRow>, sqlx::Error> {
        sqlx::query_as(
            "SELECT l.id, l.operator_id, l.job_id, j.name AS job, l.old_level, l.new_level,
                 l.reason, l.evidence, l.who, l.at
             FROM level_changes l JOIN jobs j ON j.id = l.job_id
             WHERE l.operator_id = ? ORDER BY l.at, l.id",
        )
        .bind(operator)
        .fetch_all(&self.pool)
        .await
    }

    /// When the operator's level for the job last changed (ms), by anyone.
    pub(crate) async fn last_level_change(
        &self,
        operator: i64,
        job: i64,
    ) -> Result<Option<i64>, sqlx::Error> {
        let row: (Option<i64>,) = sqlx::query_as(
            // `+?`: see `sessions::SESSION` (a run's start and end ask this).
            "SELECT MAX(at) FROM level_changes WHERE operator_id = +? AND job_id = +?",
        )
        .bind(operator)
        .bind(job)
        .fetch_one(&self.pool)
        .await?;
        Ok(row.0)
    }
}
