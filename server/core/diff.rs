//! What changed between two versions of a job: tasks and recovery templates added and
//! removed, and, for those in both, each field that differs with its old and new value;
//! also the job's name, description, actors and the order of its tasks.

use serde::Serialize;

use super::job::{Job, RecoveryTemplate, RobotCommand, Task};

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct Diff {
    /// Changes to the job itself (name, description, actors, task order).
    pub job: Vec<FieldChange>,
    pub added: Vec<String>,
    pub removed: Vec<String>,
    pub changed: Vec<TaskChange>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct TaskChange {
    pub id: String,
    pub fields: Vec<FieldChange>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct FieldChange {
    pub field: String,
    pub before: String,
    pub after: String,
}

impl Diff {
    #[cfg(test)]
    fn is_empty(&self) -> bool {
        self.job.is_empty()
            && self.added.is_empty()
            && self.removed.is_empty()
            && self.changed.is_empty()
    }
}

pub(crate) fn diff(before: &Job, after: &Job) -> Diff {
    let mut job = Vec::new();
    push(&mut job, "name", before.name.clone(), after.name.clone());
    push(
        &mut job,
        "description",
        opt(&before.description),
        opt(&after.description),
    );
    let actors = |j: &Job| {
        j.actors
            .iter()
            .map(|a| format!("{} ({})", a.id, a.kind.as_str()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    push(&mut job, "actors", actors(before), actors(after));
    let common_order = |a: &Job, b: &Job| {
        a.tasks
            .iter()
            .filter(|t| b.task(&t.id).is_some())
            .map(|t| t.id.clone())
            .collect::<Vec<_>>()
            .join(" ")
    };
    push(
        &mut job,
        "task order",
        common_order(before, after),
        common_order(after, before),
    );

    let mut out = Diff {
        job,
        added: Vec::new(),
        removed: Vec::new(),
        changed: Vec::new(),
    };
    for task in &after.tasks {
        match before.task(&task.id) {
            None => out.added.push(task.id.clone()),
            Some(old) => {
                let fields = task_fields(old, task);
                if !fields.is_empty() {
                    out.changed.push(TaskChange {
                        id: task.id.clone(),
                        fields,
                    });
                }
            }
        }
    }
    out.removed = before
        .tasks
        .iter()
        .filter(|t| after.task(&t.id).is_none())
        .map(|t| t.id.clone())
        .collect();
    for template in &after.recovery_tasks {
        match before.template(&template.id) {
            None => out.added.push(format!("recovery template {}", template.id)),
            Some(old) => {
                let fields = template_fields(old, template);
                if !fields.is_empty() {
                    out.changed.push(TaskChange {
                        id: format!("recovery template {}", template.id),
                        fields,
                    });
                }
            }
        }
    }
    for template in &before.recovery_tasks {
        if after.template(&template.id).is_none() {
            out.removed
                .push(format!("recovery template {}", template.id));
        }
    }
    out
}

fn push(fields: &mut Vec<FieldChange>, field: &str, before: String, after: String) {
    if before != after {
        fields.push(FieldChange {
            field: field.to_string(),
            before,
            after,
        });
    }
}

fn opt(text: &Option<String>) -> String {
    text.clone().unwrap_or_default()
}

fn task_fields(a: &Task, b: &Task) -> Vec<FieldChange> {
    let mut f = Vec::new();
    push(
        &mut f,
        "description",
        a.description.clone(),
        b.description.clone(),
    );
    push(
        &mut f,
        "instruction",
        opt(&a.instruction),
        opt(&b.instruction),
    );
    push(&mut f, "image", opt(&a.image), opt(&b.image));
    push(&mut f, "actor", a.actor.clone(), b.actor.clone());
    push(
        &mut f,
        "precedence",
        a.precedence.to_string(),
        b.precedence.to_string(),
    );
    push(&mut f, "level", a.level.to_string(), b.level.to_string());
    push(
        &mut f,
        "duration",
        a.duration.to_string(),
        b.duration.to_string(),
    );
    push(
        &mut f,
        "final",
        a.is_final.to_string(),
        b.is_final.to_string(),
    );
    push(
        &mut f,
        "retries",
        a.retries.to_string(),
        b.retries.to_string(),
    );
    push(&mut f, "robot", robot(&a.robot), robot(&b.robot));
    let list = |l: &Option<Vec<String>>| {
        l.as_ref()
            .map(|l| l.join(", "))
            .unwrap_or_else(|| "(default)".to_string())
    };
    push(
        &mut f,
        "on_failure.restore",
        list(&a.on_failure.restore),
        list(&b.on_failure.restore),
    );
    push(
        &mut f,
        "on_failure.correct",
        list(&a.on_failure.correct),
        list(&b.on_failure.correct),
    );
    f
}

/// A robot command as one comparable line (its JSON).
fn robot(command: &Option<RobotCommand>) -> String {
    command
        .as_ref()
        .map(|r| serde_json::to_string(r).unwrap_or_default())
        .unwrap_or_default()
}

fn template_fields(a: &RecoveryTemplate, b: &RecoveryTemplate) -> Vec<FieldChange> {
    let mut f = Vec::new();
    push(
        &mut f,
        "description",
        a.description.clone(),
        b.description.clone(),
    );
    push(
        &mut f,
        "instruction",
        opt(&a.instruction),
        opt(&b.instruction),
    );
    push(&mut f, "actor", a.actor.clone(), b.actor.clone());
    push(
        &mut f,
        "duration",
        a.duration.to_string(),
        b.duration.to_string(),
    );
    push(&mut f, "robot", robot(&a.robot), robot(&b.robot));
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;
    use crate::core::precedence::Formula;

    #[test]
    fn a_diff_lists_added_removed_and_changed_fields() {
        let before = jobfile::read(include_str!("../../examples/connector-box.toml")).unwrap();
        let mut after = before.clone();
        after.tasks.retain(|t| t.id != "T13");
        after.tasks[13].precedence = Formula::parse("T12 | T14").unwrap(); // T15
        after.tasks[1].duration = 9.5;
        let mut extra = Task::new("T16", "Label the box", "operator");
        extra.precedence = Formula::parse("T15").unwrap();
        after.tasks.push(extra);
        let d = diff(&before, &after);
        assert_eq!(d.added, ["T16"]);
        assert_eq!(d.removed, ["T13"]);
        let t2 = d.changed.iter().find(|c| c.id == "T2").unwrap();
        assert_eq!(
            t2.fields,
            [FieldChange {
                field: "duration".into(),
                before: "8".into(),
                after: "9.5".into()
            }]
        );
        let t15 = d.changed.iter().find(|c| c.id == "T15").unwrap();
        assert_eq!(
            (t15.fields[0].before.as_str(), t15.fields[0].after.as_str()),
            ("T13 | T14", "T12 | T14")
        );
        assert!(diff(&before, &before).is_empty());
    }
}
