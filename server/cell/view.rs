//! What the station screen shows, built from a live run: the operator's current
//! instruction, progress along the path chosen, and what each robot is doing.

use std::collections::HashMap;

use super::live::LiveRun;
use crate::core::job::ActorKind;
use crate::core::scheduler::{RunTask, Status, TaskState};
use crate::core::status::{InstructionKind, RunStatus};
use crate::db::help_calls::HelpCallRow;
use crate::protocol::{Held, HelpView, Instruction, Phase, RobotView, RobotWork, RunView};

/// The run as the screen shows it; `told`: the supervisors told that it waits for one.
pub(crate) fn run_view(live: &LiveRun, told: &[String]) -> RunView {
    let run = &live.run;
    let status = run.status().kind();
    // The tasks done and those the way being followed still needs.
    let steps = live.done.len() + live.steps_left;
    let instruction = run
        .tasks()
        .iter()
        .filter(|t| t.state == TaskState::Running)
        .find(|t| is_human(live, &t.task.actor))
        .and_then(|t| {
            let id = live.running.get(&t.task.id)?;
            Some(Instruction {
                id: id.clone(),
                task: t.task.id.clone(),
                title: t.task.description.clone(),
                text: t.task.instruction_text().to_string(),
                image: t.task.image.clone(),
                kind: InstructionKind::of(run, &t.task.id),
                recovery_of: t.recovery_of.as_ref().map(|(of, _)| of.clone()),
                recovery_kind: t.recovery_of.as_ref().map(|(_, k)| *k),
                recovery_title: t
                    .recovery_of
                    .as_ref()
                    .and_then(|(of, _)| run.task(of))
                    .map(|of| of.task.description.clone()),
            })
        });
    let running: Vec<&RunTask> = run
        .tasks()
        .iter()
        .filter(|t| t.state == TaskState::Running)
        .collect();
    let phase = match (status, &instruction) {
        (RunStatus::Running, Some(i)) if i.recovery_of.is_some() => Phase::Recovery,
        (RunStatus::Running, Some(_)) => Phase::Operator,
        (RunStatus::Running, None) if running.iter().any(|t| t.recovery_of.is_some()) => {
            Phase::Recovery
        }
        (RunStatus::Running, None) if !running.is_empty() => Phase::Robot,
        (RunStatus::Running, None) => Phase::Waiting,
        (RunStatus::Blocked, _) => Phase::Blocked,
        (RunStatus::WaitingForSupervisor, _) => Phase::Supervisor,
        (RunStatus::Finished, _) => Phase::Finished,
        (RunStatus::Aborted, _) => Phase::Aborted,
    };
    RunView {
        phase,
        id: live.id,
        job: live.job.name.clone(),
        operator: live.operator.clone(),
        level: run.level(),
        status,
        reason: run.status().reason().map(str::to_string),
        instruction,
        step: (live.done.len() + 1).min(steps.max(1)),
        steps,
        done: live.done.clone(),
        held: match run.status() {
            Status::Held { task, .. } => Some(Held {
                title: run
                    .task(task)
                    .map_or_else(|| task.clone(), |t| t.task.description.clone()),
                told: told.to_vec(),
            }),
            _ => None,
        },
        // The run's work order and serial are the cell's to add (`runtime::publish`).
        order: None,
        serial: None,
        started_at: live.started_at,
    }
}

/// How a robot of the cell stands, besides its run's tasks: connected, the grace it has
/// left while it is away with a task (s, on the run's clock), the task it lost when it ran
/// out, and the feedback of goals.
pub(crate) struct RobotLink<'a> {
    pub connected: bool,
    pub grace_left: Option<f64>,
    pub lost: Option<&'a str>,
    pub progress: &'a HashMap<String, f64>,
}

/// A robot of the cell as the screen shows it.
pub(crate) fn robot_view(live: Option<&LiveRun>, actor: &str, link: RobotLink<'_>) -> RobotView {
    let RobotLink {
        connected,
        grace_left,
        lost,
        progress,
    } = link;
    let doing = live.filter(|l| l.is_open()).and_then(|l| {
        l.run
            .tasks()
            .iter()
            .find(|t| t.state == TaskState::Running && t.task.actor == actor)
            .map(|t| RobotWork {
                task: t.task.id.clone(),
                title: t.task.description.clone(),
                progress: l
                    .running
                    .get(&t.task.id)
                    .and_then(|goal| progress.get(goal))
                    .copied()
                    .unwrap_or(0.0),
            })
    });
    RobotView {
        actor: actor.to_string(),
        connected,
        grace_left_s: grace_left
            .filter(|_| !connected && doing.is_some())
            .map(|s| s.max(0.0).ceil() as u64),
        lost: lost.filter(|_| !connected).map(str::to_string),
        doing,
    }
}

fn is_human(live: &LiveRun, actor: &str) -> bool {
    live.job
        .actor(actor)
        .is_some_and(|a| a.kind == ActorKind::Human)
}

/// The cell's open call for help as the screens show it.
pub(crate) fn help_view(call: &HelpCallRow) -> HelpView {
    HelpView {
        id: call.id,
        reason: call.reason,
        words: call.reason.words().to_string(),
        note: call.note.clone(),
        raised_by: call.raised_by.clone(),
        raised_at: call.raised_at,
        coming: call.acknowledged_by.clone(),
    }
}
