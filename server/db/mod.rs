//! The task database: the only place with SQL. sqlx on SQLite in WAL mode, the schema in
//! `migrations/` applied at start. Submodules own one area each: [`jobs`], [`cells`]
//! (cells, their actors, operators and levels), [`runs`] (runs, their event log and the
//! task executions derived from it), [`seed`] (the demo on an empty database), [`writer`]
//! (group commit of the event log) with [`batch`] (one batch as SQLite gets it) and
//! [`checkpoint`] (the log copied into the database file beside it),
//! [`review`] (runs as a supervisor reads them), [`levels`] (changes of level and their
//! audit rows), [`versions`] (drafts, releases, revisions) and [`workbench_cells`] (what
//! cells offer, levels set by hand); [`states`]: the states stored as text, as types;
//! [`media`]: the station's pictures and videos.
//! Who may do what (docs/security.md): [`accounts`] (names, roles, operator profiles),
//! [`credentials`] (password hashes, badges and PINs), [`sessions`], [`stations`], [`robot_credentials`],
//! [`api_tokens`], [`secrets`] (the server's own keys) and [`audit`] (who changed what).
//! The plant (docs/plant.md): [`orders`] (work orders, serials, a product's trace) and
//! [`outbox`] (messages for the MQTT broker, written with the events they tell of).
//! The floor (docs/floor.md): [`help_calls`] (calls for help from the stations).

pub mod accounts;
pub mod api_tokens;
pub mod audit;
mod batch;
pub(crate) mod cells;
mod checkpoint;
pub(crate) mod credentials;
pub(crate) mod events;
pub mod help_calls;
pub(crate) mod jobs;
pub mod levels;
pub mod media;
pub mod orders;
pub mod outbox;
mod parsed;
pub(crate) mod review;
pub mod robot_credentials;
pub mod runs;
pub(crate) mod secrets;
pub(crate) mod seed;
pub mod sessions;
pub mod states;
pub mod stations;
pub(crate) mod versions;
pub mod workbench_cells;
pub(crate) mod writer;

#[cfg(test)]
mod auth_tests;

use std::str::FromStr;
use std::sync::Arc;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePoolOptions, SqliteSynchronous};
use sqlx::{ConnectOptions, SqlitePool};

/// A handle on the database, cheap to clone.
#[derive(Clone, Debug)]
pub struct Db {
    pool: SqlitePool,
    writer: writer::Writer,
    parsed: Arc<parsed::ParsedJobs>,
}

impl Db {
    /// Opens (creating the file if missing) and migrates the database at `url`.
    pub async fn open(url: &str) -> Result<Db, OpenError> {
        let options = SqliteConnectOptions::from_str(url)
            .map_err(|err| OpenError::Url(url.to_string(), err.to_string()))?
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            // FULL: a commit is on disk before anyone is told of the event, which survives
            // power loss too, not only a killed process (NORMAL would, at less cost).
            .synchronous(SqliteSynchronous::Full)
            .foreign_keys(true)
            .busy_timeout(Duration::from_secs(5));
        let pool = SqlitePoolOptions::new()
            .max_connections(4)
            // A connection is a thread of this process, not a socket that may have died:
            // the ping before each lending was a round trip to it for every read.
            .test_before_acquire(false)
            .connect_with(options.clone())
            .await
            .map_err(|err| OpenError::Connect(url.to_string(), err))?;
        sqlx::migrate!("./migrations")
            .run(&pool)
            .await
            .map_err(OpenError::Migrate)?;
        let writer_conn = options
            .pragma("wal_autocheckpoint", "0")
            .connect()
            .await
            .map_err(|err| OpenError::Connect(url.to_string(), err))?;
        let checkpoints = checkpoint::start(pool.clone());
        let writer = writer::Writer::start(writer_conn, checkpoints);
        let db = Db {
            pool,
            writer,
            parsed: Arc::default(),
        };
        // Robot tokens kept in plain text before the accounts migration: hashed once.
        let moved = db
            .hash_plain_robot_tokens()
            .await
            .map_err(|err| OpenError::Connect(url.to_string(), err))?;
        if moved > 0 {
            tracing::info!(
                robots = moved,
                "robot tokens stored in plain text are now stored hashed"
            );
        }
        Ok(db)
    }

    pub fn pool(&self) -> &SqlitePool {
        &self.pool
    }

    /// A transaction that writes. It takes SQLite's write lock at its start (`BEGIN
    /// IMMEDIATE`), waiting its turn behind another writer for the busy timeout. A
    /// deferred one (sqlx's `begin`) that read first cannot write once another connection
    /// has committed since its read: SQLite refuses it at once, busy timeout or not, and
    /// the page that saved failed.
    async fn begin_write(&self) -> Result<sqlx::Transaction<'static, sqlx::Sqlite>, sqlx::Error> {
        self.pool.begin_with("BEGIN IMMEDIATE").await
    }

    /// SQLite's own check of the whole file (`PRAGMA integrity_check`): `["ok"]` when the
    /// file is sound, else each problem it found.
    pub async fn integrity_check(&self) -> Result<Vec<String>, sqlx::Error> {
        let rows: Vec<(String,)> = sqlx::query_as("PRAGMA integrity_check")
            .fetch_all(&self.pool)
            .await?;
        Ok(rows.into_iter().map(|(line,)| line).collect())
    }

    /// Appends one run event with all it changes; returns once it is committed.
    pub async fn append_event(&self, record: &runs::EventRecord) -> Result<(), writer::WriteError> {
        self.writer.append(record.clone()).await
    }
}

#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    #[error("the database address '{0}' is not valid: {1}")]
    Url(String, String),
    #[error("cannot open the database '{0}': {1}")]
    Connect(String, sqlx::Error),
    #[error("cannot apply the migrations: {0}")]
    Migrate(sqlx::migrate::MigrateError),
}

/// Milliseconds since the Unix epoch: how times are stored.
pub fn now_ms() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| i64::try_from(d.as_millis()).unwrap_or(i64::MAX))
}
