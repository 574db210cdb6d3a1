//! Group commit for the run event log. Every cell waits for its event to be on disk before
//! it tells anyone; with many cells, one fsync per event would queue them all behind the
//! disk (and behind SQLite's busy waits). One writer task takes every event waiting, writes
//! them in one transaction, commits once, then answers each cell. Durability is unchanged: nobody hears of an event before the
//! commit that holds it.

use sqlx::{Acquire, SqlitePool};
use tokio::sync::{mpsc, oneshot};

use super::runs::{EventRecord, write_events};

/// The most events one commit carries.
const MAX_BATCH: usize = 512;

type Job = (EventRecord, oneshot::Sender<Result<(), String>>);

#[derive(Debug, Clone)]
pub struct Writer {
    tx: mpsc::Sender<Job>,
}

impl Writer {
    pub fn start(pool: SqlitePool) -> Writer {
        let (tx, rx) = mpsc::channel(4096);
        tokio::spawn(write_all(pool, rx));
        Writer { tx }
    }

    /// Appends one event; returns once it is committed.
    pub async fn append(&self, record: EventRecord) -> Result<(), String> {
        let (reply, answer) = oneshot::channel();
        self.tx
            .send((record, reply))
            .await
            .map_err(|_| "the database writer has stopped".to_string())?;
        answer
            .await
            .unwrap_or_else(|_| Err("the database writer has stopped".to_string()))
    }
}

async fn write_all(pool: SqlitePool, mut rx: mpsc::Receiver<Job>) {
    while let Some(first) = rx.recv().await {
        let mut batch = vec![first];
        while batch.len() < MAX_BATCH {
            match rx.try_recv() {
                Ok(job) => batch.push(job),
                Err(_) => break,
            }
        }
        match commit(&pool, &batch).await {
            Ok(results) => {
                for ((_, reply), result) in batch.into_iter().zip(results) {
                    let _ = reply.send(result);
                }
            }
            Err(err) => {
                tracing::error!(%err, events = batch.len(), "the event log commit failed");
                for (_, reply) in batch {
                    let _ = reply.send(Err(err.to_string()));
                }
            }
        }
    }
}

/// Writes a batch in one transaction, rows of a kind in one statement; if that fails, each
/// event is written in its own transaction so that a bad one fails alone.
async fn commit(pool: &SqlitePool, batch: &[Job]) -> Result<Vec<Result<(), String>>, sqlx::Error> {
    let records: Vec<&EventRecord> = batch.iter().map(|(r, _)| r).collect();
    match write_batch(pool, &records).await {
        Ok(()) => return Ok(vec![Ok(()); batch.len()]),
        Err(err) if batch.len() == 1 => return Ok(vec![Err(err.to_string())]),
        Err(err) => tracing::warn!(%err, "a batch failed; writing its events one by one"),
    }
    let mut results = Vec::with_capacity(batch.len());
    for record in records {
        results.push(write_batch(pool, &[record]).await.map_err(|err| {
            tracing::error!(run = record.run, seq = record.seq, %err, "an event could not be logged");
            err.to_string()
        }));
    }
    Ok(results)
}

async fn write_batch(pool: &SqlitePool, records: &[&EventRecord]) -> Result<(), sqlx::Error> {
    let mut conn = pool.acquire().await?;
    let mut tx = conn.begin().await?;
    write_events(&mut tx, records).await?;
    tx.commit().await
}
