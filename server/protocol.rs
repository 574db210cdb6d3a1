//! The wire protocol of the two WebSockets, shared by the server and the simulated Panda:
//! `/ws/robot/{cell}` (shaped like a ROS 2 action: goal, cancel, accepted/rejected,
//! feedback, result) and `/ws/hmi/{cell}` (snapshots down, operator actions up).
//! Every message is one JSON text frame, an object tagged by `"type"`; docs/protocol.md
//! shows each with an example. Plain data only: no sockets here.

use serde::{Deserialize, Serialize};

use crate::core::recovery::RecoveryKind;
use crate::core::status::{InstructionKind, RunStatus};
use crate::floor::help::HelpReason;

/// The largest text frame either side accepts; larger ones close the connection.
pub const MAX_MESSAGE_BYTES: usize = 64 * 1024;

/// The WebSocket read buffer: messages are small (a Done is under 100 bytes), and the
/// buffer is each connection's for as long as it is open: tungstenite fills its whole
/// capacity with zeros before a read, so all of it is resident. At 8 KiB it was over half
/// of what an idle station connection cost (14.4 KB; 7.4 KB at 1 KiB, `cargo bench --bench
/// cells -- memory`). A larger message grows it for as long as that message needs.
pub(crate) const READ_BUFFER_BYTES: usize = 1024;

/// Server -> robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ToRobot {
    /// The answer to `hello`: the robot is now the named actor of the cell.
    Welcome {
        actor: String,
        cell: i64,
    },
    /// Execute a task. Sent again, with the same `goal_id`, after a reconnect while the goal
    /// is still open: a robot that already has it must not run it twice.
    Goal {
        goal_id: String,
        task: String,
        skill: String,
        #[serde(default)]
        params: serde_json::Map<String, serde_json::Value>,
        /// Nominal seconds, a hint for simulators; real drivers may ignore it.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        nominal_duration: Option<f64>,
    },
    /// Stop a goal (the run was aborted).
    Cancel {
        goal_id: String,
    },
    Heartbeat,
    /// The last message could not be used; the connection stays open.
    Error {
        message: String,
    },
}

/// Robot -> server.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum FromRobot {
    /// The first message: which actor of the cell this robot is, with the token set for it
    /// on `/cells` (needed only when one is set).
    Hello {
        actor: String,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        token: Option<String>,
        /// The skills the robot's driver runs; a release checks robot tasks against them.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        skills: Option<Vec<String>>,
    },
    Accepted {
        goal_id: String,
    },
    Rejected {
        goal_id: String,
        reason: String,
    },
    Feedback {
        goal_id: String,
        /// 0.0 to 1.0.
        progress: f64,
    },
    Result {
        goal_id: String,
        status: GoalStatus,
        /// For `aborted`: can the task be retried? Missing means escalation decides.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        error: Option<RobotError>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        message: Option<String>,
    },
    Heartbeat,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalStatus {
    Succeeded,
    Aborted,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotError {
    Restorable,
    NonRestorable,
}

/// HMI -> server.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum FromHmi {
    /// Start a run of a job for the operator signed in at the station.
    StartRun {
        job: i64,
    },
    /// Start a run that builds one product: for a work order (by its number), with the
    /// product's serial number scanned or typed, or both (docs/plant.md).
    StartProduct {
        job: i64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        order: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        serial: Option<String>,
    },
    /// The current instruction is done. Counted once per `instruction_id`.
    Done {
        instruction_id: String,
    },
    /// The current instruction could not be completed.
    Problem {
        instruction_id: String,
        /// true: "Retry possible" (restorable); false: "Cannot complete" (non-restorable).
        retry: bool,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        note: Option<String>,
    },
    /// End the run now, with a reason that is logged.
    Abort {
        reason: String,
    },
    /// Call a supervisor (docs/floor.md): why, from the short list, and an optional note.
    CallHelp {
        reason: HelpReason,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        note: Option<String>,
    },
    /// The operator answered the inactivity warning: still here.
    StillHere,
    Heartbeat,
}

/// Server -> HMI.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ToHmi {
    /// The whole state of the station; sent on connect and after every change.
    Snapshot(Box<Snapshot>),
    Heartbeat,
    Error {
        message: String,
    },
    /// The operator signed in here has done nothing for a while: they are signed out in
    /// `seconds` unless they do something.
    IdleWarning {
        seconds: u64,
    },
    /// The operator signed in here was signed out (inactivity, or the session ended).
    SignedOut {
        reason: String,
    },
    /// Whether this screen confirms the cell's steps; `false`: another station of the cell
    /// does, and this one only shows the cell.
    Confirms {
        confirms: bool,
    },
}

/// What the station screen shows.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    pub cell: i64,
    pub cell_name: String,
    /// Robots of the cell and whether each is connected now.
    pub robots: Vec<RobotView>,
    /// The current or last run of the cell; `None` before the first.
    pub run: Option<RunView>,
    /// The station connection that confirms steps (an opaque number), if one does.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confirmer: Option<u64>,
    /// The cell's call for help not yet resolved (docs/floor.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub help: Option<HelpView>,
}

/// A call for help as the station and the board show it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HelpView {
    pub id: i64,
    pub reason: HelpReason,
    /// The reason in words.
    pub words: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    pub raised_by: String,
    /// ms since 1970.
    pub raised_at: i64,
    /// The supervisor who said they are coming.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coming: Option<String>,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RobotView {
    pub actor: String,
    pub connected: bool,
    /// What it is doing now (while offline: what it was doing when it went).
    pub doing: Option<RobotWork>,
    /// Offline with a task: whole seconds left until the task counts as not done.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grace_left_s: Option<u64>,
    /// Offline, its grace over: the title of the task it did not finish.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lost: Option<String>,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RobotWork {
    pub task: String,
    pub title: String,
    pub progress: f64,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RunView {
    pub id: i64,
    pub job: String,
    pub operator: String,
    pub level: u32,
    pub status: RunStatus,
    /// Why the run is blocked or was aborted.
    pub reason: Option<String>,
    pub phase: Phase,
    /// The operator's current instruction, if they have one.
    pub instruction: Option<Instruction>,
    /// Step n of the path chosen: tasks done so far + 1, and the tasks of the path.
    pub step: usize,
    pub steps: usize,
    /// Ids of the tasks done, in the order they were done.
    pub done: Vec<String>,
    /// The work order the run builds for, and the product's serial (docs/plant.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub order: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub serial: Option<String>,
    /// While the run waits for a supervisor: what for, and who was told.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held: Option<Held>,
    /// When the run started, ms since 1970.
    #[serde(default)]
    pub started_at: i64,
}

/// A run waiting for a supervisor (its `reason` says why).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Held {
    /// The task held, in the operator's words.
    pub title: String,
    /// The supervisors told, by name.
    pub told: Vec<String>,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Instruction {
    /// Send it back with `done` or `problem`.
    pub id: String,
    pub task: String,
    pub title: String,
    pub text: String,
    pub image: Option<String>,
    /// Merged when it stands for several step-by-step tasks.
    pub kind: InstructionKind,
    /// For a recovery task: the failed task and the kind of path.
    pub recovery_of: Option<String>,
    pub recovery_kind: Option<RecoveryKind>,
    /// For a recovery task: the failed task's title, to tell the operator what it is for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recovery_title: Option<String>,
}

/// Whose move it is: the operator's, the robot's (the operator waits), a recovery task's,
/// nobody's yet (waiting), or the run's status when it is not running.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    Operator,
    Robot,
    Recovery,
    #[default]
    Waiting,
    Blocked,
    /// The run waits for a supervisor to resume it.
    Supervisor,
    Finished,
    Aborted,
}

/// Parses one text frame, or says what is wrong with it.
pub fn parse<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, String> {
    serde_json::from_str(text).map_err(|err| format!("cannot read the message: {err}"))
}

/// One message as a text frame.
pub fn encode<T: Serialize>(message: &T) -> String {
    // Serializing these plain structs cannot fail (no maps with non-string keys).
    serde_json::to_string(message).unwrap_or_else(|_| String::from("{}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_result_reads_as_documented() {
        let text = r#"{"type":"result","goal_id":"g1","status":"aborted","error":"restorable","message":"gripper slipped"}"#;
        let msg: FromRobot = parse(text).unwrap();
        assert_eq!(
            msg,
            FromRobot::Result {
                goal_id: "g1".into(),
                status: GoalStatus::Aborted,
                error: Some(RobotError::Restorable),
                message: Some("gripper slipped".into()),
            }
        );
    }

    #[test]
    fn a_snapshot_writes_its_states_in_the_documented_words() {
        let run = RunView {
            status: RunStatus::Running,
            phase: Phase::Recovery,
            instruction: Some(Instruction {
                kind: InstructionKind::Merged,
                recovery_of: Some("T4".into()),
                recovery_kind: Some(RecoveryKind::Restore),
                ..Instruction::default()
            }),
            ..RunView::default()
        };
        let text = encode(&ToHmi::Snapshot(Box::new(Snapshot {
            run: Some(run.clone()),
            ..Snapshot::default()
        })));
        for words in [
            r#""status":"running""#,
            r#""phase":"recovery""#,
            r#""kind":"merged""#,
            r#""recovery_kind":"restore""#,
        ] {
            assert!(text.contains(words), "{words} in {text}");
        }
        let back: ToHmi = parse(&text).unwrap();
        assert_eq!(
            back,
            ToHmi::Snapshot(Box::new(Snapshot {
                run: Some(run),
                ..Snapshot::default()
            }))
        );
    }

    #[test]
    fn an_unknown_message_type_is_an_error_naming_it() {
        let err = parse::<FromRobot>(r#"{"type":"dance"}"#).unwrap_err();
        assert!(err.contains("dance"), "{err}");
    }
}
