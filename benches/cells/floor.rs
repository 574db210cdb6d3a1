//! The floor: what one durable commit of one row costs on this disk, with the server's own
//! settings (SQLite in WAL mode, `synchronous = FULL`, through sqlx), one row per commit,
//! timed one by one. No server path can answer a report faster than the commit under it.

use std::str::FromStr;
use std::time::Instant;

use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqliteSynchronous};
use sqlx::{ConnectOptions, Connection};

/// The latencies (ms) of `commits` single-row commits, each alone, in a fresh database in
/// `dir` (the disk the benchmark's server writes to).
pub(crate) async fn commits(dir: &std::path::Path, commits: usize) -> Vec<f64> {
    let url = format!("sqlite://{}", dir.join("floor.db").display());
    let mut conn = SqliteConnectOptions::from_str(&url)
        .expect("a database address")
        .create_if_missing(true)
        .journal_mode(SqliteJournalMode::Wal)
        .synchronous(SqliteSynchronous::Full)
        .connect()
        .await
        .expect("the floor's database");
    sqlx::query(
        "CREATE TABLE IF NOT EXISTS floor (id INTEGER PRIMARY KEY, at INTEGER, event TEXT)",
    )
    .execute(&mut conn)
    .await
    .expect("the floor's table");
    let mut latencies = Vec::with_capacity(commits);
    for n in 0..commits {
        let started = Instant::now();
        sqlx::query("INSERT INTO floor (at, event) VALUES (?, ?)")
            .bind(n as i64)
            .bind(r#"{"type":"done","task":"T1"}"#)
            .execute(&mut conn)
            .await
            .expect("a commit");
        latencies.push(started.elapsed().as_secs_f64() * 1000.0);
    }
    conn.close().await.expect("the floor's database closes");
    latencies.sort_by(f64::total_cmp);
    latencies
}
