//! Copying the write-ahead log back into the database file (SQLite's checkpoint) on a
//! connection of the pool, beside the writer rather than inside its commits. By default
//! the connection whose commit takes the log past 1,000 pages checkpoints in that commit,
//! and that was nearly always the writer: every cell waiting on that batch waited for the
//! pages to be copied and the database file synced too. The writer's own connection does
//! not checkpoint (`PRAGMA wal_autocheckpoint = 0`); it asks for one every
//! [`COMMITS_PER_CHECKPOINT`] commits, and this task makes it `PASSIVE`ly, never waiting
//! for a reader or a writer. Durability does not depend on it: a commit is on disk once
//! the log is (synchronous FULL), checkpointed or not.

use std::sync::Arc;

use sqlx::SqlitePool;
use tokio::sync::Notify;

/// How many of the writer's commits make one checkpoint: a few pages each, so the log
/// stays about as long as SQLite's default of 1,000 pages keeps it.
pub(super) const COMMITS_PER_CHECKPOINT: u32 = 200;

/// Starts the task; notifying the returned signal asks it for a checkpoint.
pub(super) fn start(pool: SqlitePool) -> Arc<Notify> {
    let signal = Arc::new(Notify::new());
    tokio::spawn(checkpoint_when_asked(pool, signal.clone()));
    signal
}

async fn checkpoint_when_asked(pool: SqlitePool, signal: Arc<Notify>) {
    loop {
        signal.notified().await;
        if let Err(err) = sqlx::query("PRAGMA wal_checkpoint(PASSIVE)")
            .execute(&pool)
            .await
        {
            tracing::warn!(%err, "the write-ahead log could not be checkpointed");
        }
    }
}
