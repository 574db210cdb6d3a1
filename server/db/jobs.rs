//! Jobs and their versions: every saved version is kept. The job file text of a version
//! is the source the core reads the job from again, and the one copy of it.

use std::sync::Arc;

use sqlx::FromRow;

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

/// A released job as a cell about to start it sees it.
#[derive(Debug, Clone, FromRow)]
pub struct CellJobRow {
    #[sqlx(flatten)]
    pub job: JobRow,
    /// Whether the cell offers it.
    pub offered: bool,
}

/// The query of the jobs with their newest released version, with the rest appended.
macro_rules! released_sql {
    ($rest:literal) => {
        concat!(
            "SELECT j.id, j.name, v.id AS version_id, v.version
             FROM jobs j JOIN job_versions v ON v.job_id = j.id
             WHERE v.version = (SELECT MAX(version) FROM job_versions
                                WHERE job_id = j.id AND status = 'released') ",
            $rest
        )
    };
}

impl Db {
    /// Saves a new version of a job (creating the job on its first version) and returns the
    /// version id. The caller has validated the source into `job`.
    pub async fn save_job(&self, source: &str, job: &Job) -> Result<i64, sqlx::Error> {
        let mut tx = self.begin_write().await?;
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
        tx.commit().await?;
        Ok(version_id)
    }

    /// Every job with its newest released version, by name: what cells can run. A job
    /// that only has a draft is not listed.
    pub async fn jobs(&self) -> Result<Vec<JobRow>, sqlx::Error> {
        sqlx::query_as(released_sql!("ORDER BY j.name"))
            .fetch_all(&self.pool)
            .await
    }

    /// A job with its newest released version; `None` when it has none (or no such job).
    pub async fn job(&self, id: i64) -> Result<Option<JobRow>, sqlx::Error> {
        // `+?`: see `sessions::SESSION`.
        sqlx::query_as(released_sql!("AND j.id = +?"))
            .bind(id)
            .fetch_optional(&self.pool)
            .await
    }

    /// A released job and whether `cell` offers it: what starting a run of it checks, in
    /// one read.
    pub async fn cell_job(&self, cell: i64, id: i64) -> Result<Option<CellJobRow>, sqlx::Error> {
        sqlx::query_as(
            // `+?`: see `sessions::SESSION` (every run's start asks this).
            "SELECT j.id, j.name, v.id AS version_id, v.version,
                 EXISTS (SELECT 1 FROM cell_jobs c WHERE c.cell_id = +? AND c.job_id = j.id)
                     AS offered
             FROM jobs j JOIN job_versions v ON v.job_id = j.id
             WHERE j.id = +? AND v.version = (SELECT MAX(version) FROM job_versions
                                             WHERE job_id = j.id AND status = 'released')",
        )
        .bind(cell)
        .bind(id)
        .fetch_optional(&self.pool)
        .await
    }

    /// The released jobs a cell offers on its station screen, by name.
    pub async fn offered_jobs(&self, cell: i64) -> Result<Vec<JobRow>, sqlx::Error> {
        sqlx::query_as(
            // `+?`: see `sessions::SESSION`.
            "SELECT j.id, j.name, v.id AS version_id, v.version
             FROM jobs j JOIN job_versions v ON v.job_id = j.id
             JOIN cell_jobs c ON c.job_id = j.id AND c.cell_id = +?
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

    /// The job of a saved version, read from its source (once while the source stays the
    /// same: `parsed`).
    pub async fn job_version(&self, version_id: i64) -> Result<Option<Arc<Job>>, sqlx::Error> {
        let row: Option<(String,)> = sqlx::query_as("SELECT source FROM job_versions WHERE id = ?")
            .bind(version_id)
            .fetch_optional(&self.pool)
            .await?;
        // A stored source was valid when saved and the reader does not change under it;
        // should it ever fail, the version is treated as missing and logged by the caller.
        Ok(row.and_then(|(source,)| {
            self.parsed
                .get_or_read(version_id, source, |s| jobfile::read_stored(s).ok())
        }))
    }
}
