//! What the station screen shows, built from a live run: the operator's current
//! instruction, progress along the path chosen, and what each robot is doing.

use std::collections::HashMap;

use super::live::LiveRun;
use crate::core::job::ActorKind;
use crate::core::scheduler::{RunTask, Status, TaskState};
use crate::protocol::{Instruction, RobotView, RobotWork, RunView};

/// The run as the screen shows it.
pub fn run_view(live: &LiveRun) -> RunView {
    let run = &live.run;
    let (status, reason) = match run.status() {
        Status::Running => ("running", None),
        Status::Blocked(why) => ("blocked", Some(why.clone())),
        Status::Finished => ("finished", None),
        Status::Aborted(why) => ("aborted", Some(why.clone())),
    };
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
            let merged = run.equivalents_of(&t.task.id).iter().any(|e| {
                run.task(e).is_some_and(|other| {
                    is_human(live, &other.task.actor) && other.task.level < t.task.level
                })
            });
            Some(Instruction {
                id: id.clone(),
                task: t.task.id.clone(),
                title: t.task.description.clone(),
                text: t.task.instruction_text().to_string(),
                image: t.task.image.clone(),
                kind: if merged { "merged" } else { "step" }.to_string(),
                recovery_of: t.recovery_of.as_ref().map(|(of, _)| of.clone()),
                recovery_kind: t.recovery_of.as_ref().map(|(_, k)| k.as_str().to_string()),
            })
        });
    let running: Vec<&RunTask> = run
        .tasks()
        .iter()
        .filter(|t| t.state == TaskState::Running)
        .collect();
    let phase = match (status, &instruction) {
        ("running", Some(i)) if i.recovery_of.is_some() => "recovery",
        ("running", Some(_)) => "operator",
        ("running", None) if running.iter().any(|t| t.recovery_of.is_some()) => "recovery",
        ("running", None) if !running.is_empty() => "robot",
        ("running", None) => "waiting",
        (other, _) => other,
    };
    RunView {
        phase: phase.to_string(),
        id: live.id,
        job: live.job.name.clone(),
        operator: live.operator.clone(),
        level: run.level(),
        status: status.to_string(),
        reason,
        instruction,
        step: (live.done.len() + 1).min(steps.max(1)),
        steps,
        done: live.done.clone(),
    }
}

/// A robot of the cell as the screen shows it.
pub fn robot_view(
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
