//! The cell runtime: one tokio task per cell owns that cell's run. Web handlers talk to it
//! through a [`CellHandle`] (commands in on an mpsc channel, the station's snapshot out on a
//! watch channel); nothing else touches a run, so there are no locks around it.
//!
//! - [`runtime`]: the task itself: asks the core, logs the event, then tells people.
//! - [`operator`]: starting runs, Done and problem reports, aborts. [`robots`]: robot
//!   connections and goals. [`supervisor`]: a run waiting for a supervisor, resumed.
//!   [`plant`]: a run's work order and serial, and the messages for the plant's broker.
//!   [`help`]: the station's call for help, answered from the board.
//! - [`live`]: a run plus the shell's bookkeeping (instruction ids), planned then committed;
//!   [`tally`]: the operator's executions weighed for the expertise rule as they end.
//! - [`view`]: what the station screen shows. [`error`]: what a command can fail with.
//!   [`confirmer`]: the one station connection that confirms steps.
//!
//! The operator's level is re-estimated when a run ends or starts by `review::levels`.

pub(crate) mod confirmer;
pub(crate) mod error;
pub(crate) mod help;
pub mod live;
pub(crate) mod operator;
pub(crate) mod plant;
pub(crate) mod robots;
pub(crate) mod runtime;
pub(crate) mod supervisor;
pub(crate) mod tally;
pub(crate) mod view;

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, RwLock, RwLockReadGuard, RwLockWriteGuard};
use std::time::Duration;

use tokio::sync::{mpsc, oneshot, watch};

pub(crate) use self::error::CellError;
use crate::core::expertise::Rule;
use crate::core::hold::Resume;
use crate::db::Db;
use crate::db::audit::Author;
use crate::db::help_calls::HelpStep;
use crate::floor::help::HelpReason;
use crate::plant::messages::Topics;
use crate::protocol::{FromRobot, Snapshot, ToRobot};

/// How a cell behaves; the defaults are the server's settings' (`crate::settings`).
#[derive(Debug, Clone)]
pub struct CellSettings {
    /// How long a robot that left may take to come back and report a running goal before
    /// the goal counts as a restorable failure.
    pub robot_grace: Duration,
    /// The expertise rule's numbers, used when a run starts and when it ends.
    pub rule: Rule,
    /// Where the run events go when the plant's broker is configured (docs/plant.md);
    /// `None`: no messages are made.
    pub topics: Option<Topics>,
}

impl CellSettings {
    /// The default of `robot_grace` (`cell.robot_grace_s`).
    pub const ROBOT_GRACE: Duration = Duration::from_secs(10);
}

/// The answer to a command: `Err` says the person or robot that sent it why it failed.
pub type Reply = oneshot::Sender<Result<(), CellError>>;

/// What the web side asks of a cell.
#[derive(Debug)]
pub enum Command {
    /// The cell's name or actors changed: read them again.
    Reload,
    StartRun {
        operator: i64,
        job: i64,
        /// The work order's number and the product's serial (docs/plant.md).
        order: Option<String>,
        serial: Option<String>,
        reply: Reply,
    },
    Done {
        instruction_id: String,
        reply: Reply,
    },
    Problem {
        instruction_id: String,
        retry: bool,
        note: Option<String>,
        reply: Reply,
    },
    Abort {
        reason: String,
        reply: Reply,
    },
    /// A supervisor resumes run `run`, waiting for them (core::hold).
    Resume {
        run: i64,
        how: Resume,
        reply: Reply,
    },
    /// The operator at the station calls for help (docs/floor.md).
    CallHelp {
        by: Author,
        reason: HelpReason,
        note: Option<String>,
        reply: Reply,
    },
    /// A supervisor acknowledges or resolves the cell's call for help `call`.
    AnswerHelp {
        call: i64,
        step: HelpStep,
        by: Author,
        reply: Reply,
    },
    /// A station's connection `conn` asks to be the one that confirms the cell's steps.
    Claim {
        station: i64,
        conn: u64,
        reply: oneshot::Sender<bool>,
    },
    /// A station's connection closed.
    Release {
        conn: u64,
    },
    /// A robot connection introduced itself as `actor`; the cell sends to it through `tx`.
    RobotHello {
        actor: String,
        token: Option<String>,
        skills: Option<Vec<String>>,
        conn: u64,
        tx: mpsc::UnboundedSender<ToRobot>,
        reply: Reply,
    },
    RobotMessage {
        actor: String,
        conn: u64,
        message: FromRobot,
        reply: Reply,
    },
    /// A robot connection closed (or stopped sending heartbeats).
    RobotGone {
        actor: String,
        conn: u64,
    },
    /// A new token was made for the robot `actor`: its connection, made with the old one,
    /// is closed.
    NewToken {
        actor: String,
    },
    /// An operator's level for a job was set by hand: their open run of that job, if any,
    /// takes it at once (docs/scheduling.md: a level change is an event of the run).
    LevelSet {
        operator: i64,
        job: i64,
        level: u32,
    },
}

/// The way to one cell's task.
#[derive(Debug, Clone)]
pub(crate) struct CellHandle {
    pub id: i64,
    tx: mpsc::Sender<Command>,
    snapshot: watch::Receiver<Snapshot>,
}

impl CellHandle {
    /// Sends a command and waits for its answer.
    pub(crate) async fn ask(
        &self,
        command: impl FnOnce(Reply) -> Command,
    ) -> Result<(), CellError> {
        let (reply, answer) = oneshot::channel();
        self.tx
            .send(command(reply))
            .await
            .map_err(|_| CellError::ShuttingDown)?;
        answer.await.unwrap_or(Err(CellError::ShuttingDown))
    }

    /// Sends a command that has no answer.
    pub(crate) async fn tell(&self, command: Command) {
        let _ = self.tx.send(command).await;
    }

    /// The station's state now and from now on.
    pub(crate) fn watch(&self) -> watch::Receiver<Snapshot> {
        self.snapshot.clone()
    }

    /// The cell's name as its task knows it.
    pub(crate) fn name(&self) -> String {
        self.snapshot.borrow().cell_name.clone()
    }
}

/// Every cell of the server, by id; cells added on `/cells` join while it runs.
#[derive(Debug, Clone)]
pub(crate) struct Cells {
    cells: Arc<RwLock<BTreeMap<i64, CellHandle>>>,
    db: Db,
    settings: CellSettings,
    /// The current token of each robot driven from inside this process (the simulated
    /// Panda of `serve --with-panda`), by (cell, actor): a token made on `/cells` reaches
    /// it here, as only the token's hash is stored.
    in_process: Arc<Mutex<TokenFeeds>>,
    /// Told each time a cell joins (a board open then adds its line).
    joined: Arc<watch::Sender<()>>,
}

/// The current token of each in-process robot, by (cell, actor).
type TokenFeeds = BTreeMap<(i64, String), watch::Sender<Option<String>>>;

impl Cells {
    /// Starts one task per cell in the database; each rebuilds its open run from the log.
    pub(crate) async fn start(db: &Db, settings: &CellSettings) -> Result<Cells, sqlx::Error> {
        let cells = Cells {
            cells: Arc::default(),
            db: db.clone(),
            settings: settings.clone(),
            in_process: Arc::default(),
            joined: Arc::new(watch::Sender::new(())),
        };
        for row in db.cells().await? {
            cells.open(row.id).await?;
        }
        Ok(cells)
    }

    /// Starts the task of a cell just added to the database.
    pub(crate) async fn open(&self, id: i64) -> Result<(), sqlx::Error> {
        let handle = runtime::spawn(self.db.clone(), self.settings.clone(), id).await?;
        self.write().insert(id, handle);
        self.joined.send_replace(());
        Ok(())
    }

    /// Changes each time a cell joins.
    pub(crate) fn joined(&self) -> watch::Receiver<()> {
        self.joined.subscribe()
    }

    /// Tells a cell its name or actors changed on `/cells`.
    pub(crate) async fn reload(&self, id: i64) {
        if let Some(cell) = self.get(id) {
            cell.tell(Command::Reload).await;
        }
    }

    /// Tells every cell that an operator's level for a job is now `level`; the cell running
    /// that operator on that job applies it.
    pub(crate) async fn level_set(&self, operator: i64, job: i64, level: u32) {
        for cell in self.all() {
            cell.tell(Command::LevelSet {
                operator,
                job,
                level,
            })
            .await;
        }
    }

    /// The token of a robot this process drives, `token` now and each new one made on
    /// `/cells` from now on.
    pub(crate) fn in_process_robot(
        &self,
        cell: i64,
        actor: &str,
        token: Option<String>,
    ) -> watch::Receiver<Option<String>> {
        let (feed, current) = watch::channel(token);
        self.in_process
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert((cell, actor.to_string()), feed);
        current
    }

    /// A robot of a cell has the new `token`: a robot this process drives learns it, and
    /// the connection made with the old one is closed (the robot has the grace period to
    /// come back with the new one before its run learns it left).
    pub(crate) async fn new_token(&self, cell: i64, actor: &str, token: &str) {
        if let Some(feed) = self
            .in_process
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(&(cell, actor.to_string()))
        {
            feed.send_replace(Some(token.to_string()));
        }
        if let Some(handle) = self.get(cell) {
            handle
                .tell(Command::NewToken {
                    actor: actor.to_string(),
                })
                .await;
        }
    }

    pub(crate) fn get(&self, id: i64) -> Option<CellHandle> {
        self.read().get(&id).cloned()
    }

    pub(crate) fn all(&self) -> Vec<CellHandle> {
        self.read().values().cloned().collect()
    }

    // Only single inserts happen under the write lock, so a lock poisoned by a panic
    // elsewhere still holds a whole map and is used as it is.
    fn read(&self) -> RwLockReadGuard<'_, BTreeMap<i64, CellHandle>> {
        self.cells.read().unwrap_or_else(|e| e.into_inner())
    }

    fn write(&self) -> RwLockWriteGuard<'_, BTreeMap<i64, CellHandle>> {
        self.cells.write().unwrap_or_else(|e| e.into_inner())
    }
}
