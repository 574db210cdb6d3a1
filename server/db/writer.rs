//! Group commit for the run event log and the runs it belongs to. Every cell waits for its
//! event to be on disk before it tells anyone; with many cells, one fsync per event would
//! queue them all behind the disk. One writer task takes every write waiting (events, and
//! new runs with their first executions), writes them in one transaction, commits once,
//! then answers each cell. Being the only writer of these tables, it never sleeps in
//! SQLite's busy wait behind another writer. Durability is unchanged: nobody hears of an
//! event or a run before the commit that holds it.

use std::sync::Arc;

use sqlx::{Acquire, SqlitePool};
use tokio::sync::{Notify, mpsc, oneshot};

use super::runs::{EventRecord, Naming, NewRun, insert_run, write_events};

/// The most writes one commit carries.
const MAX_BATCH: usize = 512;

/// What a write can fail with. One database error answers every write of a failed batch
/// made alone, hence shared.
#[derive(Debug, Clone, thiserror::Error)]
pub enum WriteError {
    #[error("the database writer has stopped")]
    Stopped,
    #[error(transparent)]
    Database(Arc<sqlx::Error>),
}

type Reply<T> = oneshot::Sender<Result<T, WriteError>>;

enum Job {
    Event(EventRecord, Reply<()>),
    Run(NewRun, Naming, Reply<i64>),
}

#[derive(Debug, Clone)]
pub(crate) struct Writer {
    tx: mpsc::Sender<Job>,
    /// Notified after a commit that put messages in the MQTT outbox.
    outbox: Arc<Notify>,
}

impl Writer {
    pub(crate) fn start(pool: SqlitePool) -> Writer {
        let (tx, rx) = mpsc::channel(4096);
        let outbox = Arc::new(Notify::new());
        tokio::spawn(write_all(pool, rx, outbox.clone()));
        Writer { tx, outbox }
    }

    pub(crate) fn outbox_signal(&self) -> Arc<Notify> {
        self.outbox.clone()
    }

    /// Appends one event; returns once it is committed.
    pub(crate) async fn append(&self, record: EventRecord) -> Result<(), WriteError> {
        let (reply, answer) = oneshot::channel();
        self.send(Job::Event(record, reply)).await?;
        answer.await.unwrap_or(Err(WriteError::Stopped))
    }

    /// Creates a run; returns its id once it is committed.
    pub(crate) async fn create_run(&self, run: NewRun, started: Naming) -> Result<i64, WriteError> {
        let (reply, answer) = oneshot::channel();
        self.send(Job::Run(run, started, reply)).await?;
        answer.await.unwrap_or(Err(WriteError::Stopped))
    }

    async fn send(&self, job: Job) -> Result<(), WriteError> {
        self.tx.send(job).await.map_err(|_| WriteError::Stopped)
    }
}

async fn write_all(pool: SqlitePool, mut rx: mpsc::Receiver<Job>, outbox: Arc<Notify>) {
    while let Some(first) = rx.recv().await {
        let mut batch = vec![first];
        while batch.len() < MAX_BATCH {
            match rx.try_recv() {
                Ok(job) => batch.push(job),
                Err(_) => break,
            }
        }
        let messages = batch.iter().any(|job| match job {
            Job::Event(record, _) => !record.outbox.is_empty() || record.response.is_some(),
            // A start's messages are known only inside the commit; a wake-up too many
            // costs one empty read.
            Job::Run(..) => true,
        });
        commit(&pool, batch).await;
        if messages {
            outbox.notify_one();
        }
    }
}

/// Writes a batch in one transaction, rows of a kind in one statement; if that fails, each
/// write is made in its own transaction so that a bad one fails alone.
async fn commit(pool: &SqlitePool, batch: Vec<Job>) {
    let err = match write_batch(pool, &batch).await {
        Ok(ids) => return answer(batch, ids),
        Err(err) => err,
    };
    if batch.len() == 1 {
        return answer_error(batch, err);
    }
    tracing::warn!(%err, "a batch failed; making its writes one by one");
    for job in batch {
        let one = [job];
        match write_batch(pool, &one).await {
            Ok(ids) => answer(one.into(), ids),
            Err(err) => {
                if let Job::Event(record, _) = &one[0] {
                    tracing::error!(run = record.run, seq = record.seq, %err, "an event could not be logged");
                } else {
                    tracing::error!(%err, "a run could not be created");
                }
                answer_error(one.into(), err);
            }
        }
    }
}

/// Tells each writer of the batch it is committed; `ids` are the new runs', in order.
fn answer(batch: Vec<Job>, ids: Vec<i64>) {
    let mut ids = ids.into_iter();
    for job in batch {
        match job {
            Job::Event(_, reply) => {
                let _ = reply.send(Ok(()));
            }
            Job::Run(_, _, reply) => {
                let _ = reply.send(ids.next().ok_or(WriteError::Stopped));
            }
        }
    }
}

fn answer_error(batch: Vec<Job>, err: sqlx::Error) {
    let err = WriteError::Database(Arc::new(err));
    for job in batch {
        match job {
            Job::Event(_, reply) => {
                let _ = reply.send(Err(err.clone()));
            }
            Job::Run(_, _, reply) => {
                let _ = reply.send(Err(err.clone()));
            }
        }
    }
}

/// The new runs first (no event of a run can wait in the same batch as its creation: a
/// cell hears of its run before it logs an event), then the events; returns the runs' ids.
async fn write_batch(pool: &SqlitePool, batch: &[Job]) -> Result<Vec<i64>, sqlx::Error> {
    let mut conn = pool.acquire().await?;
    let mut tx = conn.begin().await?;
    let mut ids = Vec::new();
    let mut events = Vec::new();
    for job in batch {
        match job {
            Job::Run(run, started, _) => ids.push(insert_run(&mut tx, run, started).await?),
            Job::Event(record, _) => events.push(record),
        }
    }
    if !events.is_empty() {
        write_events(&mut tx, &events).await?;
    }
    tx.commit().await?;
    Ok(ids)
}
