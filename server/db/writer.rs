//! Group commit for the run event log and the runs it belongs to (and the marks of
//! sessions used, which ride along). Every cell waits for its event to be on disk before it
//! tells anyone; with many cells, one fsync per event would queue them all behind the disk.
//! One writer task takes every write waiting (events, and new runs with their first
//! executions), writes them in one transaction, commits once, then answers each cell. Durability is unchanged: nobody hears of an event or a run
//! before the commit that holds it.
//!
//! The writer has a connection of its own, not one of the pool's: it never waits for one
//! (nor pings it, as the pool does before lending one), and its statement cache holds only
//! its own scripts. A batch is one script sent to SQLite's thread in one go (`batch`): one
//! round trip instead of one per statement. Being the only writer of runs and events, it
//! never sleeps in SQLite's busy wait behind another writer of them. When it is idle a
//! write is committed at once; writes that come while a batch commits make the next batch,
//! with those of tasks already woken (`gather`).

use std::sync::Arc;

use sqlx::SqliteConnection;
use tokio::sync::{Notify, mpsc, oneshot};

use super::batch::{self, Rows};
use super::checkpoint::COMMITS_PER_CHECKPOINT;
use super::runs::{EventRecord, Naming, NewRun};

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
    /// A session was used at this time (ms): nobody waits for it.
    Touch(Vec<u8>, i64),
}

#[derive(Debug, Clone)]
pub(crate) struct Writer {
    tx: mpsc::Sender<Job>,
    /// Notified after a commit that put messages in the MQTT outbox.
    outbox: Arc<Notify>,
}

impl Writer {
    /// Starts the writer on `conn`, its own connection to the database, which does not
    /// checkpoint: every [`COMMITS_PER_CHECKPOINT`] commits it notifies `checkpoints`.
    pub(crate) fn start(conn: SqliteConnection, checkpoints: Arc<Notify>) -> Writer {
        let (tx, rx) = mpsc::channel(4096);
        let outbox = Arc::new(Notify::new());
        let signals = Signals {
            outbox: outbox.clone(),
            checkpoints,
        };
        tokio::spawn(write_all(conn, rx, signals));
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

    /// Marks the session of `token_hash` used at `at` (ms) in the next commit. Nobody waits
    /// for it; with the queue full it is left out, and the next use marks it again.
    pub(crate) fn touch(&self, token_hash: Vec<u8>, at: i64) {
        if self.tx.try_send(Job::Touch(token_hash, at)).is_err() {
            tracing::debug!("the writer is full: a session's use is not marked this time");
        }
    }

    async fn send(&self, job: Job) -> Result<(), WriteError> {
        self.tx.send(job).await.map_err(|_| WriteError::Stopped)
    }
}

/// Whom the writer wakes after a commit: the MQTT publisher when it put messages in the
/// outbox, the checkpoint task now and then.
struct Signals {
    outbox: Arc<Notify>,
    checkpoints: Arc<Notify>,
}

async fn write_all(mut conn: SqliteConnection, mut rx: mpsc::Receiver<Job>, signals: Signals) {
    let mut waiting = Vec::with_capacity(MAX_BATCH);
    let mut commits = 0;
    let mut busy = false;
    while rx.recv_many(&mut waiting, MAX_BATCH).await > 0 {
        if busy {
            gather(&mut rx, &mut waiting).await;
        }
        let batch = std::mem::take(&mut waiting);
        busy = batch.len() > 1;
        let messages = batch.iter().any(|job| match job {
            Job::Event(record, _) => !record.outbox.is_empty() || record.response.is_some(),
            // A start's messages are known only inside the commit; a wake-up too many
            // costs one empty read.
            Job::Run(..) => true,
            Job::Touch(..) => false,
        });
        commit(&mut conn, batch).await;
        if messages {
            signals.outbox.notify_one();
        }
        commits = (commits + 1) % COMMITS_PER_CHECKPOINT;
        if commits == 0 {
            signals.checkpoints.notify_one();
        }
    }
}

/// While the cells are busy (the last batch carried more than one write), more writes are
/// on their way from tasks already woken: yielding to the runtime (which polls the sockets
/// before it resumes a task that yielded) until a turn brings none lets them join this
/// batch, so that a burst of reports takes fewer commits. No timer: alone, a write is
/// committed at once.
async fn gather(rx: &mut mpsc::Receiver<Job>, waiting: &mut Vec<Job>) {
    loop {
        let before = waiting.len();
        tokio::task::yield_now().await;
        while waiting.len() < MAX_BATCH {
            match rx.try_recv() {
                Ok(job) => waiting.push(job),
                Err(_) => break,
            }
        }
        if waiting.len() == before || waiting.len() >= MAX_BATCH {
            return;
        }
    }
}

/// Writes a batch in one transaction, rows of a kind in one statement; if that fails, each
/// write is made in its own transaction so that a bad one fails alone.
async fn commit(conn: &mut SqliteConnection, batch: Vec<Job>) {
    let err = match write_batch(conn, &batch).await {
        Ok(ids) => return answer(batch, ids),
        Err(err) => err,
    };
    if batch.len() == 1 {
        return answer_error(batch, err);
    }
    tracing::warn!(%err, "a batch failed; making its writes one by one");
    for job in batch {
        let one = [job];
        match write_batch(conn, &one).await {
            Ok(ids) => answer(one.into(), ids),
            Err(err) => {
                match &one[0] {
                    Job::Event(record, _) => {
                        tracing::error!(run = record.run, seq = record.seq, %err, "an event could not be logged")
                    }
                    Job::Run(..) => tracing::error!(%err, "a run could not be created"),
                    Job::Touch(..) => tracing::warn!(%err, "a session's use could not be marked"),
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
            Job::Touch(..) => {}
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
            Job::Touch(..) => {}
        }
    }
}

/// The new runs first (no event of a run can wait in the same batch as its creation: a
/// cell hears of its run before it logs an event), then the events; returns the runs' ids.
/// Whatever fails, the transaction is rolled back: nothing of the batch is written.
async fn write_batch(conn: &mut SqliteConnection, batch: &[Job]) -> Result<Vec<i64>, sqlx::Error> {
    let written = write_runs_and_events(conn, batch).await;
    if written.is_err() {
        batch::rollback(conn).await;
    }
    written
}

async fn write_runs_and_events(
    conn: &mut SqliteConnection,
    batch: &[Job],
) -> Result<Vec<i64>, sqlx::Error> {
    let runs: Vec<(&NewRun, &Naming)> = batch
        .iter()
        .filter_map(|job| match job {
            Job::Run(run, naming, _) => Some((run, naming)),
            Job::Event(..) | Job::Touch(..) => None,
        })
        .collect();
    let begun = !runs.is_empty();
    let ids = if begun {
        let new: Vec<&NewRun> = runs.iter().map(|(run, _)| *run).collect();
        batch::begin_with_runs(conn, &new).await?
    } else {
        Vec::new()
    };
    let openings: Vec<_> = runs
        .iter()
        .zip(&ids)
        .map(|((run, naming), &id)| (id, run.at, naming(id)))
        .collect();
    let mut rows = Rows::default();
    for (id, at, opening) in &openings {
        rows.opening(*id, *at, opening);
    }
    for job in batch {
        match job {
            Job::Event(record, _) => rows.event(record),
            Job::Touch(hash, at) => rows.touch(hash, *at),
            Job::Run(..) => {}
        }
    }
    rows.commit(conn, begun).await?;
    Ok(ids)
}
