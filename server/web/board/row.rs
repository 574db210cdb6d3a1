//! A cell as the board shows it, made from the cell's snapshot: its state in one word (the
//! most urgent first: waiting for a supervisor, blocked, robot offline, running, idle), the
//! run's order, serial, operator and step, when it started and its nominal cycle time, the
//! robots, and the open call for help. Pure: the socket sends it as JSON.

use serde::Serialize;

use crate::core::status::RunStatus;
use crate::protocol::{HelpView, Snapshot};

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct BoardCell {
    pub id: i64,
    pub name: String,
    /// `idle`, `running`, `blocked`, `waiting` or `robot-offline`.
    pub state: &'static str,
    /// The state in words, with the reason when the run stands still.
    pub words: String,
    pub run: Option<BoardRun>,
    pub robots: Vec<BoardRobot>,
    pub help: Option<HelpView>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct BoardRun {
    pub id: i64,
    pub job: String,
    pub operator: String,
    pub order: Option<String>,
    pub serial: Option<String>,
    pub step: usize,
    pub steps: usize,
    /// ms since 1970.
    pub started_at: i64,
    /// The job's cycle time on nominal durations at the run's level, once worked out.
    pub nominal_s: Option<f64>,
    /// Waiting for a supervisor: the task held, in the operator's words.
    pub held: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct BoardRobot {
    pub actor: String,
    pub connected: bool,
    /// What it is doing (or was, when it went).
    pub doing: Option<String>,
}

/// The board's line of a cell; `nominal`: the run's nominal cycle time, if known.
pub(crate) fn board_cell(snapshot: &Snapshot, nominal: Option<f64>) -> BoardCell {
    let open = snapshot
        .run
        .as_ref()
        .filter(|r| !matches!(r.status, RunStatus::Finished | RunStatus::Aborted));
    let offline: Vec<&str> = snapshot
        .robots
        .iter()
        .filter(|r| !r.connected)
        .map(|r| r.actor.as_str())
        .collect();
    let reason = open.and_then(|r| r.reason.clone()).unwrap_or_default();
    let (state, words) = match open.map(|r| r.status) {
        Some(RunStatus::WaitingForSupervisor) => {
            ("waiting", format!("Waiting for a supervisor: {reason}"))
        }
        Some(RunStatus::Blocked) => ("blocked", format!("Blocked: {reason}")),
        _ if !offline.is_empty() => (
            "robot-offline",
            format!("Robot offline: {}", offline.join(", ")),
        ),
        Some(_) => ("running", "Running".to_string()),
        None => ("idle", "Idle".to_string()),
    };
    BoardCell {
        id: snapshot.cell,
        name: snapshot.cell_name.clone(),
        state,
        words,
        run: open.map(|r| BoardRun {
            id: r.id,
            job: r.job.clone(),
            operator: r.operator.clone(),
            order: r.order.clone(),
            serial: r.serial.clone(),
            step: r.step,
            steps: r.steps,
            started_at: r.started_at,
            nominal_s: nominal,
            held: r.held.as_ref().map(|h| h.title.clone()),
        }),
        robots: snapshot
            .robots
            .iter()
            .map(|r| BoardRobot {
                actor: r.actor.clone(),
                connected: r.connected,
                doing: r.doing.as_ref().map(|d| d.title.clone()),
            })
            .collect(),
        help: snapshot.help.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::{RobotView, RunView};

    fn snapshot(status: RunStatus, connected: bool) -> Snapshot {
        Snapshot {
            cell: 3,
            cell_name: "Cell 3".into(),
            robots: vec![RobotView {
                actor: "panda".into(),
                connected,
                ..RobotView::default()
            }],
            run: Some(RunView {
                id: 9,
                status,
                reason: Some("K11 needs the robot".into()),
                ..RunView::default()
            }),
            ..Snapshot::default()
        }
    }

    #[test]
    fn the_most_urgent_state_shows() {
        let cases = [
            (RunStatus::WaitingForSupervisor, false, "waiting"),
            (RunStatus::Blocked, false, "blocked"),
            (RunStatus::Running, false, "robot-offline"),
            (RunStatus::Running, true, "running"),
            (RunStatus::Finished, true, "idle"),
            (RunStatus::Aborted, false, "robot-offline"),
        ];
        for (status, connected, state) in cases {
            let cell = board_cell(&snapshot(status, connected), None);
            assert_eq!(cell.state, state, "{status:?}, connected {connected}");
        }
        let blocked = board_cell(&snapshot(RunStatus::Blocked, true), Some(60.0));
        assert_eq!(blocked.words, "Blocked: K11 needs the robot");
        assert_eq!(blocked.run.unwrap().nominal_s, Some(60.0));
        assert!(
            board_cell(&snapshot(RunStatus::Finished, true), None)
                .run
                .is_none()
        );
    }
}
