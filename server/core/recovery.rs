//! Recovery by local adaptation of the graph (docs/scheduling.md, recovery): the restoring path
//! that runs before a retry, and the corrective path that goes around a task that cannot be
//! completed. Owns the paths' tasks, ids and wiring; the scheduler decides when.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::graph::TaskIx;
use super::job::{ActorKind, RecoveryTemplate, RobotCommand, Task};
use super::precedence::Formula;
use super::scheduler::{ActorState, RunTask, TaskState};

/// The kind of failure an actor reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ErrorKind {
    Restorable,
    NonRestorable,
}

/// The kind of recovery path inserted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RecoveryKind {
    Restore,
    Correct,
}

impl RecoveryKind {
    pub fn as_str(self) -> &'static str {
        match self {
            RecoveryKind::Restore => "restore",
            RecoveryKind::Correct => "correct",
        }
    }

    /// The failure kind this recovery answers.
    pub fn error(self) -> ErrorKind {
        match self {
            RecoveryKind::Restore => ErrorKind::Restorable,
            RecoveryKind::Correct => ErrorKind::NonRestorable,
        }
    }
}

/// Inserts the recovery path for failed task `t` just before it in definition order, wires
/// it in, and returns the ids inserted. Restore: the path starts after the task's
/// predecessors and the task waits for it, then runs again. Correct: the path starts after
/// the task's predecessors and stands in for the task wherever it was needed; the task
/// is failed.
pub fn insert(
    tasks: &mut Vec<RunTask>,
    t: TaskIx,
    kind: RecoveryKind,
    templates: &[RecoveryTemplate],
    operator: Option<&str>,
    actors: &[ActorState],
) -> Vec<String> {
    let failed = tasks[t].task.clone();
    let number = 1 + tasks
        .iter()
        .filter(|rt| {
            rt.recovery_of
                .as_ref()
                .is_some_and(|(of, k)| *of == failed.id && *k == kind)
        })
        .filter(|rt| rt.task.id.ends_with("/1"))
        .count();
    let steps = path(&failed, kind, templates, operator, actors);
    let mut inserted: Vec<RunTask> = Vec::with_capacity(steps.len());
    let mut after = failed.precedence.clone();
    for (i, mut step) in steps.into_iter().enumerate() {
        step.id = format!("{}/{}-{number}/{}", failed.id, kind.as_str(), i + 1);
        step.precedence = after;
        after = Formula::Task(step.id.clone());
        inserted.push(RunTask {
            task: Arc::new(step),
            state: TaskState::Pending,
            actor: None,
            failures: 0,
            recovery_of: Some((failed.id.clone(), kind)),
        });
    }
    let ids: Vec<String> = inserted.iter().map(|rt| rt.task.id.clone()).collect();
    let Some(last) = ids.last().cloned() else {
        return ids;
    };
    match kind {
        RecoveryKind::Restore => {
            let own = &mut tasks[t];
            let task = Arc::make_mut(&mut own.task);
            task.precedence = task.precedence.clone().and(Formula::Task(last));
            own.state = TaskState::Pending;
        }
        RecoveryKind::Correct => {
            tasks[t].state = TaskState::Failed;
            let around = Formula::Or(vec![Formula::Task(failed.id.clone()), Formula::Task(last)]);
            for rt in tasks.iter_mut() {
                // Only a task that names the failed one changes (and is copied).
                if rt.task.precedence.task_ids().contains(&failed.id.as_str()) {
                    Arc::make_mut(&mut rt.task)
                        .precedence
                        .replace_task(&failed.id, &around);
                }
            }
            if failed.is_final {
                if let Some(end) = inserted.last_mut() {
                    Arc::make_mut(&mut end.task).is_final = true;
                }
            }
        }
    }
    tasks.splice(t..t, inserted);
    ids
}

/// The steps of the path: the task's templates, or the defaults.
fn path(
    failed: &Task,
    kind: RecoveryKind,
    templates: &[RecoveryTemplate],
    operator: Option<&str>,
    actors: &[ActorState],
) -> Vec<Task> {
    let named = match kind {
        RecoveryKind::Restore => &failed.on_failure.restore,
        RecoveryKind::Correct => &failed.on_failure.correct,
    };
    if let Some(names) = named {
        return names
            .iter()
            .filter_map(|n| templates.iter().find(|t| t.id == *n))
            .map(from_template)
            .collect();
    }
    let robot_failed = actors
        .iter()
        .any(|a| a.actor.id == failed.actor && a.actor.kind == ActorKind::Robot);
    let mut steps = match (kind, &failed.on_failure.restore) {
        // Without its own corrective path, a task's corrective path begins as its restoring one.
        (RecoveryKind::Correct, Some(_)) => {
            path(failed, RecoveryKind::Restore, templates, operator, actors)
        }
        _ => default_restore(failed, robot_failed, operator),
    };
    if kind == RecoveryKind::Correct {
        if let Some(op) = operator {
            let mut by_hand = Task::new("", &format!("Do '{}' by hand", failed.description), op);
            by_hand.duration = failed.duration;
            steps.push(by_hand);
        }
    }
    steps
}

fn default_restore(failed: &Task, robot_failed: bool, operator: Option<&str>) -> Vec<Task> {
    let mut steps = Vec::new();
    if let Some(op) = operator {
        let mut safe = Task::new("", "Check the cell is safe, then confirm", op);
        safe.duration = 3.0;
        steps.push(safe);
    }
    if robot_failed {
        let mut home = Task::new("", "Move to home", &failed.actor);
        home.duration = 4.0;
        home.robot = Some(RobotCommand {
            skill: "move_home".to_string(),
            params: serde_json::Map::new(),
        });
        steps.push(home);
    }
    steps
}

fn from_template(template: &RecoveryTemplate) -> Task {
    let mut task = Task::new("", &template.description, &template.actor);
    task.instruction = template.instruction.clone();
    task.duration = template.duration;
    task.robot = template.robot.clone();
    task
}
