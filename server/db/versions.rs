//! Job versions as the workbench sees them: drafts (editable, each save counted in a
//! revision and kept, so a refused save can show what changed), released versions (never
//! changed again) and retired ones. Saving a draft checks the revision the engineer opened
//! inside the transaction that writes it: two saves of one revision cannot both win.

use sqlx::FromRow;

use super::audit::Record;
use super::states::VersionStatus;
use super::{Db, now_ms};
use crate::core::job::Job;

#[derive(Debug, Clone, FromRow)]
pub struct JobName {
    pub id: i64,
    pub name: String,
}

#[derive(Debug, Clone, FromRow)]
pub struct VersionRow {
    pub id: i64,
    pub job_id: i64,
    pub version: i64,
    pub status: VersionStatus,
    pub revision: i64,
    pub source: String,
    pub created_at: i64,
    pub released_at: Option<i64>,
}

impl VersionRow {
    pub fn is_draft(&self) -> bool {
        self.status == VersionStatus::Draft
    }
}

/// What a save of a draft came to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Saved {
    /// Saved as this version and revision.
    Saved { version_id: i64, revision: i64 },
    /// Someone saved since the given revision was opened: nothing was written.
    Conflict,
}

/// The query of a version row, with the rest of the statement appended.
macro_rules! version_sql {
    ($rest:literal) => {
        concat!(
            "SELECT id, job_id, version, status, revision, source, created_at, released_at
             FROM job_versions ",
            $rest
        )
    };
}

impl Db {
    /// Every job, drafts-only ones too, by name.
    pub async fn job_names(&self) -> Result<Vec<JobName>, sqlx::Error> {
        sqlx::query_as("SELECT id, name FROM jobs ORDER BY name")
            .fetch_all(&self.pool)
            .await
    }

    pub async fn job_named(&self, name: &str) -> Result<Option<JobName>, sqlx::Error> {
        sqlx::query_as("SELECT id, name FROM jobs WHERE name = ?")
            .bind(name)
            .fetch_optional(&self.pool)
            .await
    }

    pub async fn job_name(&self, job: i64) -> Result<Option<JobName>, sqlx::Error> {
        sqlx::query_as("SELECT id, name FROM jobs WHERE id = ?")
            .bind(job)
            .fetch_optional(&self.pool)
            .await
    }

    /// The versions of a job, newest first.
    pub async fn versions(&self, job: i64) -> Result<Vec<VersionRow>, sqlx::Error> {
        sqlx::query_as(version_sql!("WHERE job_id = ? ORDER BY version DESC"))
            .bind(job)
            .fetch_all(&self.pool)
            .await
    }

    pub async fn version(&self, version_id: i64) -> Result<Option<VersionRow>, sqlx::Error> {
        sqlx::query_as(version_sql!("WHERE id = ?"))
            .bind(version_id)
            .fetch_optional(&self.pool)
            .await
    }

    /// Version number `version` of a job.
    pub async fn numbered_version(
        &self,
        job: i64,
        version: i64,
    ) -> Result<Option<VersionRow>, sqlx::Error> {
        sqlx::query_as(version_sql!("WHERE job_id = ? AND version = ?"))
            .bind(job)
            .bind(version)
            .fetch_optional(&self.pool)
            .await
    }

    /// The version the job page edits: its draft if it has one, else its newest version.
    pub async fn working_version(&self, job: i64) -> Result<Option<VersionRow>, sqlx::Error> {
        working(&self.pool, job).await
    }

    /// The job file text of a version as it was at a revision (0: as created or released).
    pub async fn source_at(
        &self,
        version_id: i64,
        revision: i64,
    ) -> Result<Option<String>, sqlx::Error> {
        let kept: Option<(String,)> = sqlx::query_as(
            "SELECT source FROM draft_revisions WHERE job_version_id = ? AND revision = ?",
        )
        .bind(version_id)
        .bind(revision)
        .fetch_optional(&self.pool)
        .await?;
        match kept {
            Some((source,)) => Ok(Some(source)),
            None => Ok(self.version(version_id).await?.map(|v| v.source)),
        }
    }

    /// A new job whose first version is a draft; `None` when the name is taken.
    pub async fn create_job(
        &self,
        source: &str,
        job: &Job,
        audit: &Record,
    ) -> Result<Option<i64>, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let created: Option<(i64,)> = sqlx::query_as(
            "INSERT INTO jobs (name) VALUES (?) ON CONFLICT (name) DO NOTHING RETURNING id",
        )
        .bind(&job.name)
        .fetch_optional(&mut *tx)
        .await?;
        let Some((job_id,)) = created else {
            return Ok(None);
        };
        let (version_id,): (i64,) = sqlx::query_as(
            "INSERT INTO job_versions (job_id, version, source, created_at, status, revision)
             VALUES (?, 1, ?, ?, 'draft', 1) RETURNING id",
        )
        .bind(job_id)
        .bind(source)
        .bind(now_ms())
        .fetch_one(&mut *tx)
        .await?;
        keep_revision(&mut tx, version_id, 1, source).await?;
        audit.write(&mut tx).await?;
        tx.commit().await?;
        Ok(Some(job_id))
    }

    /// Saves an edit of the job's working version opened at `(version_id, revision)`. A
    /// released version is never changed: the edit becomes a new draft version.
    pub async fn save_draft(
        &self,
        job_id: i64,
        opened: (i64, i64),
        source: &str,
        audit: &Record,
    ) -> Result<Saved, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let working = working(&mut *tx, job_id).await?;
        let Some(working) = working.filter(|w| (w.id, w.revision) == opened) else {
            return Ok(Saved::Conflict);
        };
        let (version_id, revision) = if working.is_draft() {
            let updated = sqlx::query(
                "UPDATE job_versions SET source = ?, revision = revision + 1
                 WHERE id = ? AND revision = ? AND status = 'draft'",
            )
            .bind(source)
            .bind(working.id)
            .bind(working.revision)
            .execute(&mut *tx)
            .await?;
            if updated.rows_affected() != 1 {
                return Ok(Saved::Conflict);
            }
            (working.id, working.revision + 1)
        } else {
            let inserted = sqlx::query_as::<_, (i64,)>(
                "INSERT INTO job_versions (job_id, version, source, created_at, status, revision)
                 VALUES (?, ?, ?, ?, 'draft', 1) RETURNING id",
            )
            .bind(job_id)
            .bind(working.version + 1)
            .bind(source)
            .bind(now_ms())
            .fetch_one(&mut *tx)
            .await;
            match inserted {
                Ok((id,)) => (id, 1),
                // Another engineer's first edit made the draft (or the version) first.
                Err(sqlx::Error::Database(e)) if e.is_unique_violation() => {
                    return Ok(Saved::Conflict);
                }
                Err(other) => return Err(other),
            }
        };
        keep_revision(&mut tx, version_id, revision, source).await?;
        audit.write(&mut tx).await?;
        tx.commit().await?;
        Ok(Saved::Saved {
            version_id,
            revision,
        })
    }

    /// Releases a draft opened at `revision`; false when it changed or is not a draft. The
    /// caller has validated the whole job.
    pub async fn release(
        &self,
        version_id: i64,
        revision: i64,
        audit: &Record,
    ) -> Result<bool, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let done = sqlx::query(
            "UPDATE job_versions SET status = 'released', released_at = ?
             WHERE id = ? AND revision = ? AND status = 'draft'",
        )
        .bind(now_ms())
        .bind(version_id)
        .bind(revision)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() != 1 {
            return Ok(false);
        }
        audit.write(&mut tx).await?;
        tx.commit().await?;
        Ok(true)
    }

    /// Retires a released version: cells no longer start it (runs on it keep it).
    pub async fn retire(&self, version_id: i64, audit: &Record) -> Result<bool, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let done = sqlx::query(
            "UPDATE job_versions SET status = 'retired' WHERE id = ? AND status = 'released'",
        )
        .bind(version_id)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() != 1 {
            return Ok(false);
        }
        audit.write(&mut tx).await?;
        tx.commit().await?;
        Ok(true)
    }
}

/// The version a job page edits: its draft if it has one, else its newest version.
async fn working<'e>(
    executor: impl sqlx::SqliteExecutor<'e>,
    job: i64,
) -> Result<Option<VersionRow>, sqlx::Error> {
    sqlx::query_as(version_sql!(
        "WHERE job_id = ? ORDER BY status = 'draft' DESC, version DESC LIMIT 1"
    ))
    .bind(job)
    .fetch_optional(executor)
    .await
}

async fn keep_revision(
    conn: &mut sqlx::SqliteConnection,
    version_id: i64,
    revision: i64,
    source: &str,
) -> Result<(), sqlx::Error> {
    sqlx::query(
        "INSERT INTO draft_revisions (job_version_id, revision, source, saved_at)
         VALUES (?, ?, ?, ?)",
    )
    .bind(version_id)
    .bind(revision)
    .bind(source)
    .bind(now_ms())
    .execute(&mut *conn)
    .await?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Saved;
    use crate::core::jobfile;
    use crate::db::Db;
    use crate::db::audit::{Action, Author, Record};

    /// Engineers saving the same job at the same moment, each from the revision they read:
    /// every save is stored or told that someone saved first, none fails, and each stored
    /// one is a revision of its own.
    #[tokio::test(flavor = "multi_thread", worker_threads = 4)]
    async fn saves_at_the_same_moment_are_each_stored_or_told_of_the_conflict_never_failed() {
        let dir = tempfile::tempdir().expect("a temp dir");
        let url = format!("sqlite://{}", dir.path().join("t.db").display());
        let db = Db::open(&url).await.expect("the database opens");
        let source = include_str!("../../examples/connector-box.toml");
        let job = jobfile::read(source).expect("the example reads");
        let author = Author {
            account: None,
            name: "Erin Engineer".to_string(),
        };
        let audit = Record::new(&author, Action::JobEdited, &job.name);
        let id = db
            .create_job(source, &job, &audit)
            .await
            .expect("stored")
            .expect("a new job");
        let first = db
            .working_version(id)
            .await
            .expect("read")
            .expect("a draft");
        let engineers: Vec<_> = (0..8)
            .map(|engineer| {
                let (db, audit) = (db.clone(), audit.clone());
                tokio::spawn(async move {
                    let mut told = (0, 0, Vec::new());
                    for edit in 0..20 {
                        let w = db
                            .working_version(id)
                            .await
                            .expect("read")
                            .expect("a draft");
                        let text = format!("{source}\n# engineer {engineer}, edit {edit}\n");
                        match db.save_draft(id, (w.id, w.revision), &text, &audit).await {
                            Ok(Saved::Saved { .. }) => told.0 += 1,
                            Ok(Saved::Conflict) => told.1 += 1,
                            Err(err) => told.2.push(err.to_string()),
                        }
                    }
                    told
                })
            })
            .collect();
        let (mut saved, mut conflicts, mut failed) = (0, 0, Vec::new());
        for engineer in engineers {
            let (s, c, f) = engineer.await.expect("the engineer's task");
            saved += s;
            conflicts += c;
            failed.extend(f);
        }
        assert!(
            failed.is_empty(),
            "{} failed: {:?}",
            failed.len(),
            &failed[..1]
        );
        assert_eq!(saved + conflicts, 160);
        assert!(saved > 0);
        let last = db
            .working_version(id)
            .await
            .expect("read")
            .expect("a draft");
        assert_eq!(last.revision, first.revision + saved);
    }
}
