//! What the workbench manages around jobs: which released jobs a cell offers, its policy, its actors
//! (a robot's token is `robot_credentials`'), operators' levels set by hand (each change
//! recorded with who and why), and the "who runs it, when last" facts of the job list.

use sqlx::{FromRow, SqliteConnection};

use super::audit::Record;
use super::levels::NewLevelChange;
use super::states::RunOutcome;
use super::{Db, now_ms};
use crate::core::job::ActorKind;
use crate::core::policy::Policy;

/// An actor of a cell as `/cells` shows it: a robot's token only as when it was made.
#[derive(Debug, Clone, FromRow)]
pub struct ActorRow {
    pub actor: String,
    pub kind: ActorKind,
    pub name: String,
    /// ms; `None` for a robot never given a token (and for operator slots).
    pub token_set_at: Option<i64>,
}

#[derive(Debug, Clone, FromRow)]
pub struct LevelRow {
    pub job_id: i64,
    pub level: i64,
}

#[derive(Debug, Clone, FromRow)]
pub(crate) struct LastRunRow {
    pub job_id: i64,
    pub version: i64,
    pub cell: String,
    pub outcome: RunOutcome,
}

impl Db {
    /// The ids of the jobs a cell offers.
    pub async fn offered_job_ids(&self, cell: i64) -> Result<Vec<i64>, sqlx::Error> {
        let rows: Vec<(i64,)> = sqlx::query_as("SELECT job_id FROM cell_jobs WHERE cell_id = ?")
            .bind(cell)
            .fetch_all(&self.pool)
            .await?;
        Ok(rows.into_iter().map(|(id,)| id).collect())
    }

    /// Saves a cell's form: its name, the jobs it offers, its policy, in one transaction
    /// with the audit row.
    pub async fn save_cell(
        &self,
        cell: i64,
        name: &str,
        jobs: &[i64],
        policy: Policy,
        audit: &Record,
    ) -> Result<(), sqlx::Error> {
        let mut tx = self.begin_write().await?;
        sqlx::query("UPDATE cells SET name = ?, policy = ? WHERE id = ?")
            .bind(name)
            .bind(policy.name())
            .bind(cell)
            .execute(&mut *tx)
            .await?;
        offer(&mut tx, cell, jobs).await?;
        audit.write(&mut tx).await?;
        tx.commit().await
    }

    /// Replaces the jobs a cell offers.
    pub async fn set_offered_jobs(&self, cell: i64, jobs: &[i64]) -> Result<(), sqlx::Error> {
        let mut tx = self.begin_write().await?;
        offer(&mut tx, cell, jobs).await?;
        tx.commit().await
    }

    /// The names of the cells that offer a job.
    pub(crate) async fn cells_offering(&self, job: i64) -> Result<Vec<String>, sqlx::Error> {
        let rows: Vec<(String,)> = sqlx::query_as(
            "SELECT c.name FROM cells c JOIN cell_jobs o ON o.cell_id = c.id
             WHERE o.job_id = ? ORDER BY c.id",
        )
        .bind(job)
        .fetch_all(&self.pool)
        .await?;
        Ok(rows.into_iter().map(|(name,)| name).collect())
    }

    /// How the cell picks among ready tasks; paper for a cell that is not there.
    pub async fn cell_policy(&self, cell: i64) -> Result<Policy, sqlx::Error> {
        let row: Option<(Policy,)> = sqlx::query_as("SELECT policy FROM cells WHERE id = ?")
            .bind(cell)
            .fetch_optional(&self.pool)
            .await?;
        Ok(row.map(|(policy,)| policy).unwrap_or_default())
    }

    pub async fn set_cell_policy(&self, cell: i64, policy: Policy) -> Result<(), sqlx::Error> {
        sqlx::query("UPDATE cells SET policy = ? WHERE id = ?")
            .bind(policy)
            .bind(cell)
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    /// A cell's actors, robots with when their token was made.
    pub async fn actors(&self, cell: i64) -> Result<Vec<ActorRow>, sqlx::Error> {
        sqlx::query_as(
            "SELECT actor, kind, name, token_set_at FROM cell_actors
             WHERE cell_id = ? ORDER BY actor",
        )
        .bind(cell)
        .fetch_all(&self.pool)
        .await
    }

    /// Adds a cell; its id.
    pub async fn create_cell(&self, name: &str, audit: &Record) -> Result<i64, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let (id,): (i64,) = sqlx::query_as("INSERT INTO cells (name) VALUES (?) RETURNING id")
            .bind(name)
            .fetch_one(&mut *tx)
            .await?;
        audit.write(&mut tx).await?;
        tx.commit().await?;
        Ok(id)
    }

    /// Adds or changes a cell's actor; a robot keeps its token.
    pub async fn put_cell_actor(
        &self,
        cell: i64,
        (actor, kind, name): (&str, ActorKind, &str),
        audit: &Record,
    ) -> Result<(), sqlx::Error> {
        let mut tx = self.begin_write().await?;
        sqlx::query(
            "INSERT INTO cell_actors (cell_id, actor, kind, name) VALUES (?, ?, ?, ?)
             ON CONFLICT (cell_id, actor) DO UPDATE SET kind = excluded.kind, name = excluded.name",
        )
        .bind(cell)
        .bind(actor)
        .bind(kind)
        .bind(name)
        .execute(&mut *tx)
        .await?;
        audit.write(&mut tx).await?;
        tx.commit().await
    }

    pub(crate) async fn remove_cell_actor(
        &self,
        cell: i64,
        actor: &str,
        audit: &Record,
    ) -> Result<(), sqlx::Error> {
        let mut tx = self.begin_write().await?;
        sqlx::query("DELETE FROM cell_actors WHERE cell_id = ? AND actor = ?")
            .bind(cell)
            .bind(actor)
            .execute(&mut *tx)
            .await?;
        audit.write(&mut tx).await?;
        tx.commit().await
    }

    pub async fn levels(&self, operator: i64) -> Result<Vec<LevelRow>, sqlx::Error> {
        sqlx::query_as("SELECT job_id, level FROM operator_levels WHERE operator_id = ?")
            .bind(operator)
            .fetch_all(&self.pool)
            .await
    }

    /// Sets an operator's level for a job by hand, recording who and why in the same audit
    /// trail as the expertise rule (so the rule treats it as an override).
    pub(crate) async fn set_level_by_hand(
        &self,
        operator: i64,
        job: i64,
        level: u32,
        why: &str,
        audit: &Record,
    ) -> Result<(), sqlx::Error> {
        let from = self.level(operator, job).await?;
        let change = NewLevelChange {
            operator,
            job,
            from,
            to: level,
            reason: why.to_string(),
            evidence: "{}".to_string(),
            who: audit.by.name.clone(),
            at: now_ms(),
        };
        self.change_level(&change, Some(audit)).await.map(|_| ())
    }

    /// The newest run of each job: which version, where, how it ended.
    pub(crate) async fn last_runs(&self) -> Result<Vec<LastRunRow>, sqlx::Error> {
        sqlx::query_as(
            "SELECT v.job_id, v.version, c.name AS cell, r.outcome
             FROM runs r JOIN job_versions v ON v.id = r.job_version_id
             JOIN cells c ON c.id = r.cell_id
             WHERE r.id = (SELECT MAX(r2.id) FROM runs r2
                           JOIN job_versions v2 ON v2.id = r2.job_version_id
                           WHERE v2.job_id = v.job_id)",
        )
        .fetch_all(&self.pool)
        .await
    }
}

async fn offer(conn: &mut SqliteConnection, cell: i64, jobs: &[i64]) -> Result<(), sqlx::Error> {
    sqlx::query("DELETE FROM cell_jobs WHERE cell_id = ?")
        .bind(cell)
        .execute(&mut *conn)
        .await?;
    for job in jobs {
        sqlx::query("INSERT INTO cell_jobs (cell_id, job_id) VALUES (?, ?)")
            .bind(cell)
            .bind(job)
            .execute(&mut *conn)
            .await?;
    }
    Ok(())
}
