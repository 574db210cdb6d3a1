//! Pictures and short videos for the station, by name (a job file's `image`): stored in
//! the database with their SHA-256, which is their ETag. A name uploaded again replaces its
//! bytes; the audit trail says who did it.

use sha2::{Digest, Sha256};

use super::audit::{self, Action, Author};
use super::{Db, now_ms};

/// A stored picture or video without its bytes.
#[derive(Debug, Clone, PartialEq, Eq, sqlx::FromRow)]
pub struct MediaRow {
    pub name: String,
    pub content_type: String,
    pub sha256: String,
    pub size: i64,
    pub created_at: i64,
    pub created_by: String,
}

/// A stored picture or video with its bytes, as read.
#[derive(sqlx::FromRow)]
struct Stored {
    #[sqlx(flatten)]
    row: MediaRow,
    bytes: Vec<u8>,
}

/// A picture or video to store.
#[derive(Debug, Clone)]
pub struct NewMedia<'a> {
    pub name: &'a str,
    pub content_type: &'a str,
    pub bytes: &'a [u8],
}

impl Db {
    /// Stores `media` under its name, replacing what the name held.
    pub async fn put_media(&self, media: &NewMedia<'_>, by: &Author) -> Result<(), sqlx::Error> {
        let sha = Sha256::digest(media.bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect::<String>();
        let mut tx = self.begin_write().await?;
        sqlx::query(
            "INSERT INTO media (name, content_type, sha256, size, bytes, created_at, created_by)
             VALUES (?, ?, ?, ?, ?, ?, ?)
             ON CONFLICT (name) DO UPDATE SET content_type = excluded.content_type,
               sha256 = excluded.sha256, size = excluded.size, bytes = excluded.bytes,
               created_at = excluded.created_at, created_by = excluded.created_by",
        )
        .bind(media.name)
        .bind(media.content_type)
        .bind(&sha)
        .bind(media.bytes.len() as i64)
        .bind(media.bytes)
        .bind(now_ms())
        .bind(&by.name)
        .execute(&mut *tx)
        .await?;
        let details =
            serde_json::json!({ "name": media.name, "sha256": sha, "size": media.bytes.len() });
        audit::record(&mut tx, by, Action::MediaUploaded, media.name, details).await?;
        tx.commit().await
    }

    /// Every stored picture and video, by name.
    pub async fn media_list(&self) -> Result<Vec<MediaRow>, sqlx::Error> {
        sqlx::query_as(
            "SELECT name, content_type, sha256, size, created_at, created_by FROM media ORDER BY name",
        )
        .fetch_all(&self.pool)
        .await
    }

    /// The names of `names` that are stored.
    pub async fn media_named(&self, names: &[&str]) -> Result<Vec<String>, sqlx::Error> {
        let mut found = Vec::new();
        for name in names {
            let row: Option<(String,)> = sqlx::query_as("SELECT name FROM media WHERE name = ?")
                .bind(name)
                .fetch_optional(&self.pool)
                .await?;
            found.extend(row.map(|(n,)| n));
        }
        Ok(found)
    }

    /// A stored picture or video with its bytes.
    pub async fn media(&self, name: &str) -> Result<Option<(MediaRow, Vec<u8>)>, sqlx::Error> {
        let stored: Option<Stored> = sqlx::query_as(
            "SELECT name, content_type, sha256, size, created_at, created_by, bytes
             FROM media WHERE name = ?",
        )
        .bind(name)
        .fetch_optional(&self.pool)
        .await?;
        Ok(stored.map(|s| (s.row, s.bytes)))
    }
}
