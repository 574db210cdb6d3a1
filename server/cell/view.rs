//! What the station screen shows, built from a live run: the operator's current
//! instruction, progress along the path chosen, and what each robot is doing.

use std::collections::HashMap;

use super::live::LiveRun;
use crate::core::job::ActorKind;
use crate::core::scheduler::{RunTask, TaskState};
use crate::core::status::{InstructionKind, RunStatus};
use crate::protocol::{Instruction, Phase, RobotView, RobotWork, RunView};

/// The run as the screen shows it.
pub(crate) fn run_view(live: &LiveRun) -> RunView {
    let run = &live.run;
    let status = run.status().kind();
    let steps = run
        .tasks()
        .iter()
        .filter(|t| !matches!(t.state, TaskState::Discarded | TaskState::Failed))
        .count();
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
        // The run's work order and serial are the cell's to add (`runtime::publish`).
        order: None,
        serial: None,
    }
}

/// A robot of the cell as the screen shows it.
pub(crate) fn robot_view(
    live: Option<&LiveRun>,
    actor: &str,
    connected: bool,
    progress: &HashMap<String, f64>,
) -> RobotView {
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
        doing,
    }
}

fn is_human(live: &LiveRun, actor: &str) -> bool {
    live.job
        .actor(actor)
        .is_some_and(|a| a.kind == ActorKind::Human)
}
