//! Jobs and their versions: every saved version is kept, with its tasks and recovery
//! templates spread into rows for queries. The job file text of a version is the source
//! the core reads the job from again.

use sqlx::{FromRow, SqliteConnection};

use super::{Db, now_ms};
use crate::core::job::Job;
use crate::core::jobfile;

#[derive(Debug, Clone, FromRow)]
pub struct JobRow {
    pub id: i64,
    pub name: String,
    /// The id of the newest version.
    pub version_id: i64,
    pub version: i64,
}

impl Db {
    /// Saves a new version of a job (creating the job on its first version) and returns the
    /// version id. The caller has validated the source into `job`.
    pub async fn save_job(&self, source: &str, job: &Job) -> Result<i64, sqlx::Error> {
        let mut tx = self.pool.begin().await?;
        sqlx::query("INSERT INTO jobs (name) VALUES (?) ON CONFLICT (name) DO NOTHING")
            .bind(&job.name)
            .execute(&mut *tx)
            .await?;
        let (job_id,): (i64,) = sqlx::query_as("SELECT id FROM jobs WHERE name = ?")
            .bind(&job.name)
            .fetch_one(&mut *tx)
            .await?;
        let (version_id,): (i64,) = sqlx::query_as(
            "INSERT INTO job_versions (job_id, version, source, created_at)
             VALUES (?, (SELECT COALESCE(MAX(version), 0) + 1 FROM job_versions WHERE job_id = ?), ?, ?)
             RETURNING id",
        )
        .bind(job_id)
        .bind(job_id)
        .bind(source)
        .bind(now_ms())
        .fetch_one(&mut *tx)
        .await?;
        insert_rows(&mut tx, version_id, job).await?;
        tx.commit().await?;
        Ok(version_id)
    }

    /// Every job with its newest released version, by name: what cells can run. A job
    /// that only has a draft is not listed.
    pub async fn jobs(&self) -> Result<Vec<JobRow>, sqlx::Error> {
        sqlx::query_as(
            "SELECT j.id, j.name, v.id AS version_id, v.version
             FROM jobs j JOIN job_versions v ON v.job_id = j.id
             WHERE v.version = (SELECT MAX(version) FROM job_versions
                                WHERE job_id = j.id AND status = 'released')
             ORDER BY j.name",
        )
        .fetch_all(&self.pool)
        .await
    }

    /// The released jobs a cell offers on its station screen, by name.
    pub async fn offered_jobs(&self, cell: i64) -> Result<Vec<JobRow>, sqlx::Error> {
        sqlx::query_as(
            "SELECT j.id, j.name, v.id AS version_id, v.version
             FROM jobs j JOIN job_versions v ON v.job_id = j.id
             JOIN cell_jobs c ON c.job_id = j.id AND c.cell_id = ?
             WHERE v.version = (SELECT MAX(version) FROM job_versions
                                WHERE job_id = j.id AND status = 'released')
             ORDER BY j.name",
        )
        .bind(cell)
        .fetch_all(&self.pool)
        .await
    }

    /// The job a version belongs to.
    pub async fn job_of_version(&self, version_id: i64) -> Result<Option<i64>, sqlx::Error> {
        let row: Option<(i64,)> = sqlx::query_as("SELECT job_id FROM job_versions WHERE id = ?")
            .bind(version_id)
            .fetch_optional(&self.pool)
            .await?;
        Ok(row.map(|(id,)| id))
    }

    /// The job of a saved version, read again from its source.
    pub async fn job_version(&self, version_id: i64) -> Result<Option<Job>, sqlx::Error> {
        let row: Option<(String,)> = sqlx::query_as("SELECT source FROM job_versions WHERE id = ?")
            .bind(version_id)
            .fetch_optional(&self.pool)
            .await?;
        // A stored source was valid when saved and the reader does not change under it;
        // should it ever fail, the version is treated as missing and logged by the caller.
        Ok(row.and_then(|(source,)| jobfile::read_stored(&source).ok()))
    }
}

/// Spreads a version's tasks and recovery templates into rows, replacing any it had.
pub(super) async fn insert_rows(
    conn: &mut SqliteConnection,
    version_id: i64,
    job: &Job,
) -> Result<(), sqlx::Error> {
    sqlx::query("DELETE FROM tasks WHERE job_version_id = ?")
        .bind(version_id)
        .execute(&mut *conn)
        .await?;
    sqlx::query("DELETE FROM recovery_templates WHERE job_version_id = ?")
        .bind(version_id)
        .execute(&mut *conn)
        .await?;
    for (position, task) in job.tasks.iter().enumerate() {
        sqlx::query(
            "INSERT INTO tasks (job_version_id, position, task, description, instruction,
                 image, actor, precedence, level, duration, is_final, robot)
             VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(version_id)
        .bind(position as i64)
        .bind(&task.id)
        .bind(&task.description)
        .bind(&task.instruction)
        .bind(&task.image)
        .bind(&task.actor)
        .bind(task.precedence.to_string())
        .bind(i64::from(task.level))
        .bind(task.duration)
        .bind(task.is_final)
        .bind(
            task.robot
                .as_ref()
                .map(|r| serde_json::to_string(r).unwrap_or_default()),
        )
        .execute(&mut *conn)
        .await?;
    }
    for template in &job.recovery_tasks {
        sqlx::query(
            "INSERT INTO recovery_templates (job_version_id, template, description,
                 instruction, actor, duration, robot)
             VALUES (?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(version_id)
        .bind(&template.id)
        .bind(&template.description)
        .bind(&template.instruction)
        .bind(&template.actor)
        .bind(template.duration)
        .bind(
            template
                .robot
                .as_ref()
                .map(|r| serde_json::to_string(r).unwrap_or_default()),
        )
        .execute(&mut *conn)
        .await?;
    }
    Ok(())
}
