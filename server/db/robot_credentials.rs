//! Robot credentials: each robot actor's token, stored as its SHA-256 with when it was
//! made; a new one replaces the old at once (the cell reads it at each hello). A robot
//! never given one may connect only in a demo cell. Tokens stored in plain text by
//! earlier versions are moved to hashes once, at start.

use super::audit::{self, Action, Author};
use super::{Db, now_ms};
use crate::auth::secret::token_hash;

/// What a robot actor must show in its hello.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RobotCredential {
    pub token_hash: Option<Vec<u8>>,
    /// ms.
    pub set_at: Option<i64>,
    /// The cell is a demo cell: a robot without a token may connect.
    pub demo: bool,
}

impl Db {
    /// The credential of a robot of a cell; `None` when the cell has no robot so named.
    pub async fn robot_credential(
        &self,
        cell: i64,
        actor: &str,
    ) -> Result<Option<RobotCredential>, sqlx::Error> {
        let row: Option<(Option<Vec<u8>>, Option<i64>, bool)> = sqlx::query_as(
            "SELECT a.token_hash, a.token_set_at, c.demo FROM cell_actors a
             JOIN cells c ON c.id = a.cell_id
             WHERE a.cell_id = ? AND a.actor = ? AND a.kind = 'robot'",
        )
        .bind(cell)
        .bind(actor)
        .fetch_optional(&self.pool)
        .await?;
        Ok(row.map(|(token_hash, set_at, demo)| RobotCredential {
            token_hash,
            set_at,
            demo,
        }))
    }

    /// Stores a new token (its hash) for a robot, replacing the previous one. Whether the
    /// cell has a robot so named.
    pub async fn set_robot_token(
        &self,
        cell: i64,
        actor: &str,
        hash: &[u8],
        by: &Author,
    ) -> Result<bool, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let done = sqlx::query(
            "UPDATE cell_actors SET token_hash = ?, token_set_at = ?, token = NULL
             WHERE cell_id = ? AND actor = ? AND kind = 'robot'",
        )
        .bind(hash)
        .bind(now_ms())
        .bind(cell)
        .bind(actor)
        .execute(&mut *tx)
        .await?;
        if done.rows_affected() == 0 {
            return Ok(false);
        }
        let subject = format!("cell {cell} robot {actor}");
        let details = serde_json::json!({ "cell": cell, "actor": actor });
        audit::record(&mut tx, by, Action::RobotToken, &subject, details).await?;
        tx.commit().await?;
        Ok(true)
    }

    /// Whether a cell lets robots without a token connect.
    pub async fn mark_demo_cell(&self, cell: i64) -> Result<(), sqlx::Error> {
        sqlx::query("UPDATE cells SET demo = 1 WHERE id = ?")
            .bind(cell)
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    /// Moves tokens stored in plain text (before the accounts migration) to their hashes;
    /// how many there were. Each robot keeps working with the token it had.
    pub async fn hash_plain_robot_tokens(&self) -> Result<u64, sqlx::Error> {
        let mut tx = self.begin_write().await?;
        let plain: Vec<(i64, String, String)> =
            sqlx::query_as("SELECT cell_id, actor, token FROM cell_actors WHERE token IS NOT NULL")
                .fetch_all(&mut *tx)
                .await?;
        for (cell, actor, token) in &plain {
            sqlx::query(
                "UPDATE cell_actors SET token_hash = ?, token_set_at = ?, token = NULL
                 WHERE cell_id = ? AND actor = ?",
            )
            .bind(token_hash(token))
            .bind(now_ms())
            .bind(cell)
            .bind(actor)
            .execute(&mut *tx)
            .await?;
        }
        tx.commit().await?;
        Ok(plain.len() as u64)
    }
}
