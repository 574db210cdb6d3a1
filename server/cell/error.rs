//! What a cell command can fail with. Each message is what the station or the robot that
//! sent the command reads in its `error` message (docs/protocol.md quotes several), so the
//! texts are kept as they are; the WebSocket handlers send `to_string()` of it.

use thiserror::Error;

use crate::core::scheduler::RunError;
use crate::db::writer::WriteError;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum CellError {
    #[error("the cell is shutting down")]
    ShuttingDown,
    #[error("there is no run in this cell")]
    NoRun,
    #[error("a run is already in progress in this cell")]
    AlreadyRunning,
    #[error("there is no job {0}")]
    NoJob(i64),
    /// The job, by name, is not one the cell offers.
    #[error("{0} is not offered in this cell")]
    NotOffered(String),
    #[error("there is no operator {0}")]
    NoOperator(i64),
    #[error("job {0} cannot be read")]
    UnreadableJob(i64),
    #[error("instruction '{0}' is not the current one")]
    NotCurrent(String),
    #[error("say why the run is aborted")]
    NoReason,
    #[error("run {0} is not waiting for a supervisor")]
    NotWaiting(i64),
    #[error("help was called already; the board shows it")]
    HelpOpen,
    #[error("call {0} for help is not open here (answered or resolved already)")]
    NoSuchCall(i64),
    #[error("{0}")]
    BadHelp(String),
    /// The database refused or failed the write (or a read it needed); the details are in
    /// the log, the sender may try again.
    #[error("the change could not be saved; try again")]
    NotSaved,
    /// The core refused the event (a task that is not running, a run that has ended).
    #[error(transparent)]
    Refused(#[from] RunError),
    #[error("'{actor}' is not a robot of cell {cell}; its robots are: {}", .robots.join(", "))]
    NotARobot {
        actor: String,
        cell: i64,
        robots: Vec<String>,
    },
    #[error("robot '{0}' needs its token in hello")]
    TokenMissing(String),
    /// A robot never given a token, outside the demo cell (docs/security.md).
    #[error(
        "robot '{actor}' has no token yet: make one with `tandem robots token --cell {cell} --actor {actor}` or on /cells"
    )]
    NoToken { actor: String, cell: i64 },
    #[error("wrong token for robot '{0}'")]
    WrongToken(String),
    /// A newer connection said hello as the same robot.
    #[error("this connection no longer speaks for the robot")]
    Replaced,
    #[error("this robot has already said hello")]
    AlreadyHello,
    #[error("goal '{goal}' was not given to {actor}; report refused")]
    GoalNotGiven { goal: String, actor: String },
    #[error("there is no work order {0}")]
    NoOrder(String),
    #[error("work order {order} is {state}: no more runs for it")]
    OrderClosed { order: String, state: &'static str },
    #[error("work order {order} builds version {version} of its job, which is retired")]
    OrderRetired { order: String, version: i64 },
    #[error("work order {order} is for {job}")]
    OrderOfJob { order: String, job: String },
    /// The job's serial rule refused it (`core::serial` says why).
    #[error("{0}")]
    Serial(String),
    #[error("serial number {serial} is not one of work order {order}'s")]
    SerialNotListed { serial: String, order: String },
    #[error("serial number {serial} is being built in cell {cell} now")]
    SerialInWork { serial: String, cell: i64 },
    #[error(
        "serial number {serial} was built already (run {run}); only a rework order builds it again"
    )]
    SerialBuilt { serial: String, run: i64 },
}

/// A database error becomes the message the sender can act on; what went wrong is logged
/// here, where it is dropped.
impl From<sqlx::Error> for CellError {
    fn from(err: sqlx::Error) -> CellError {
        tracing::error!(%err, "database error");
        CellError::NotSaved
    }
}

impl From<WriteError> for CellError {
    fn from(err: WriteError) -> CellError {
        tracing::error!(%err, "the change could not be written");
        CellError::NotSaved
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_messages_are_the_ones_the_peers_read() {
        let not_a_robot = CellError::NotARobot {
            actor: "kuka".into(),
            cell: 1,
            robots: vec!["panda".into(), "ur5".into()],
        };
        assert_eq!(
            not_a_robot.to_string(),
            "'kuka' is not a robot of cell 1; its robots are: panda, ur5"
        );
        assert_eq!(
            CellError::TokenMissing("panda".into()).to_string(),
            "robot 'panda' needs its token in hello"
        );
        assert_eq!(
            CellError::Refused(RunError::NotRunning("T4".into())).to_string(),
            "task 'T4' is not running"
        );
    }
}
