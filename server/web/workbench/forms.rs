//! The workbench's forms, read into the job model. Every field arrives as text and is
//! parsed here, so a mistake becomes a message next to its field instead of a rejected
//! request; the text typed is kept to show again. Nothing here touches the database.

use serde::Deserialize;

use crate::core::job::{Actor, ActorKind, OnFailure, RecoveryTemplate, RobotCommand, Task};
use crate::core::jobfile;
use crate::core::precedence::Formula;
use crate::core::serial::{SerialNeed, SerialRule};

/// A mistake in one field of a form.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct FieldError {
    pub field: String,
    pub message: String,
}

pub(crate) fn field_error(field: &str, message: String) -> FieldError {
    FieldError {
        field: field.to_string(),
        message,
    }
}

/// The task form as posted (and as shown again after a mistake).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(default)]
pub(crate) struct TaskInput {
    pub opened: String,
    /// The id of the task being edited; empty when adding one.
    pub original: String,
    pub id: String,
    pub description: String,
    pub instruction: String,
    pub image: String,
    pub actor: String,
    pub precedence: String,
    pub level: String,
    pub duration: String,
    #[serde(rename = "final")]
    pub is_final: Option<String>,
    pub retries: String,
    pub skill: String,
    pub params: String,
    pub restore: String,
    pub correct: String,
}

impl TaskInput {
    /// The form filled in with a stored task.
    pub(crate) fn of(task: &Task) -> TaskInput {
        let (skill, params) = robot_text(task.robot.as_ref());
        TaskInput {
            opened: String::new(),
            original: task.id.clone(),
            id: task.id.clone(),
            description: task.description.clone(),
            instruction: task.instruction.clone().unwrap_or_default(),
            image: task.image.clone().unwrap_or_default(),
            actor: task.actor.clone(),
            precedence: task.precedence.to_string(),
            level: task.level.to_string(),
            duration: task.duration.to_string(),
            is_final: task.is_final.then(|| "on".to_string()),
            retries: task.retries.to_string(),
            skill,
            params,
            restore: list_text(task.on_failure.restore.as_ref()),
            correct: list_text(task.on_failure.correct.as_ref()),
        }
    }

    pub(crate) fn checked(&self) -> bool {
        self.is_final.is_some()
    }

    /// The task the form describes, or every mistake in it.
    pub(crate) fn task(&self) -> Result<Task, Vec<FieldError>> {
        let mut errors = Vec::new();
        let id = self.id.trim();
        if id.is_empty() {
            errors.push(field_error("id", "give the task an id, e.g. T7".into()));
        }
        let description = self.description.trim();
        if description.is_empty() {
            errors.push(field_error(
                "description",
                "describe the task in one line".into(),
            ));
        }
        let mut task = Task::new(id, description, self.actor.trim());
        task.instruction = optional(&self.instruction);
        task.image = optional(&self.image);
        match precedence(id, &self.precedence) {
            Ok(formula) => task.precedence = formula,
            Err(message) => errors.push(field_error("precedence", message)),
        }
        match whole(&self.level, "level", 1) {
            Ok(level) if level >= 1 => task.level = level,
            Ok(level) => errors.push(field_error(
                "level",
                format!("level {level} is below 1: the lowest level is 1"),
            )),
            Err(e) => errors.push(e),
        }
        match seconds(&self.duration) {
            Ok(duration) => task.duration = duration,
            Err(e) => errors.push(e),
        }
        match whole(&self.retries, "retries", 1) {
            Ok(retries) => task.retries = retries,
            Err(e) => errors.push(e),
        }
        task.is_final = self.checked();
        match robot(&self.skill, &self.params) {
            Ok(command) => task.robot = command,
            Err(e) => errors.push(e),
        }
        task.on_failure = OnFailure {
            restore: list(&self.restore),
            correct: list(&self.correct),
        };
        if errors.is_empty() {
            Ok(task)
        } else {
            Err(errors)
        }
    }
}

/// The recovery template form.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(default)]
pub(crate) struct TemplateInput {
    pub opened: String,
    pub original: String,
    pub id: String,
    pub description: String,
    pub instruction: String,
    pub actor: String,
    pub duration: String,
    pub skill: String,
    pub params: String,
}

impl TemplateInput {
    pub(crate) fn of(template: &RecoveryTemplate) -> TemplateInput {
        let (skill, params) = robot_text(template.robot.as_ref());
        TemplateInput {
            opened: String::new(),
            original: template.id.clone(),
            id: template.id.clone(),
            description: template.description.clone(),
            instruction: template.instruction.clone().unwrap_or_default(),
            actor: template.actor.clone(),
            duration: template.duration.to_string(),
            skill,
            params,
        }
    }

    pub(crate) fn template(&self) -> Result<RecoveryTemplate, Vec<FieldError>> {
        let mut errors = Vec::new();
        let id = self.id.trim().to_string();
        if id.is_empty() {
            errors.push(field_error(
                "id",
                "give the template an id, e.g. home".into(),
            ));
        }
        let description = self.description.trim().to_string();
        if description.is_empty() {
            errors.push(field_error("description", "describe it in one line".into()));
        }
        let duration = seconds(&self.duration).unwrap_or_else(|e| {
            errors.push(e);
            0.0
        });
        let robot = robot(&self.skill, &self.params).unwrap_or_else(|e| {
            errors.push(e);
            None
        });
        if !errors.is_empty() {
            return Err(errors);
        }
        Ok(RecoveryTemplate {
            id,
            description,
            instruction: optional(&self.instruction),
            actor: self.actor.trim().to_string(),
            duration,
            robot,
        })
    }
}

/// The job's own form: its description, its actors, one `id kind` a line, and its serial
/// rule (docs/plant.md); a form without the serial fields leaves the rule as it is.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(default)]
pub(crate) struct JobInput {
    pub opened: String,
    pub description: String,
    pub actors: String,
    pub serial: Option<String>,
    pub serial_pattern: Option<String>,
}

/// The serial rule the job form gives, `None` when it gives none.
pub(crate) fn serial_rule(input: &JobInput) -> Result<Option<SerialRule>, Vec<FieldError>> {
    let Some(need) = &input.serial else {
        return Ok(None);
    };
    let need = SerialNeed::parse(need.trim()).ok_or_else(|| {
        vec![field_error(
            "serial",
            format!("'{need}' is none of none, optional, required"),
        )]
    })?;
    let pattern = input
        .serial_pattern
        .as_deref()
        .map(str::trim)
        .filter(|p| !p.is_empty());
    if let Some(pattern) = pattern {
        SerialRule::check_pattern(pattern).map_err(|m| vec![field_error("serial_pattern", m)])?;
    }
    Ok(Some(SerialRule {
        need,
        pattern: pattern.map(str::to_string),
    }))
}

pub(crate) fn actors_text(actors: &[Actor]) -> String {
    actors
        .iter()
        .map(|a| format!("{} {}", a.id, a.kind.as_str()))
        .collect::<Vec<_>>()
        .join("\n")
}

pub(crate) fn actors(text: &str) -> Result<Vec<Actor>, Vec<FieldError>> {
    let mut actors = Vec::new();
    let mut errors = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        let kind = match words.as_slice() {
            [] => continue,
            [_, "human"] => ActorKind::Human,
            [_, "robot"] => ActorKind::Robot,
            _ => {
                errors.push(field_error(
                    "actors",
                    format!(
                        "line {}: '{}' should be an id and its kind, human or robot (e.g. panda robot)",
                        n + 1,
                        line.trim()
                    ),
                ));
                continue;
            }
        };
        actors.push(Actor {
            id: words[0].to_string(),
            kind,
        });
    }
    if errors.is_empty() {
        Ok(actors)
    } else {
        Err(errors)
    }
}

/// Task `task`'s precedence formula, or where and why it does not parse, in words.
pub(crate) fn precedence(task: &str, text: &str) -> Result<Formula, String> {
    Formula::parse(text).map_err(|err| {
        let (line, column) = jobfile::line_column(text, err.offset);
        format!(
            "the precedence of {task} does not parse at line {line}, column {column} (after '{}'): {}",
            err.before(text),
            err.message
        )
    })
}

fn optional(text: &str) -> Option<String> {
    let text = text.trim();
    (!text.is_empty()).then(|| text.to_string())
}

fn whole(text: &str, field: &str, default: u32) -> Result<u32, FieldError> {
    let text = text.trim();
    if text.is_empty() {
        return Ok(default);
    }
    text.parse::<i64>()
        .ok()
        .and_then(|n| u32::try_from(n.max(0)).ok())
        .ok_or_else(|| field_error(field, format!("'{text}' is not a whole number")))
}

fn seconds(text: &str) -> Result<f64, FieldError> {
    let text = text.trim();
    if text.is_empty() {
        return Ok(1.0);
    }
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s >= 0.0 => Ok(s),
        _ => Err(field_error(
            "duration",
            format!("'{text}' is not a number of seconds (0 or more)"),
        )),
    }
}

fn robot(skill: &str, params: &str) -> Result<Option<RobotCommand>, FieldError> {
    let skill = skill.trim();
    let params = params.trim();
    if skill.is_empty() {
        if !params.is_empty() {
            return Err(field_error(
                "skill",
                "parameters need a skill: name the skill the robot runs".into(),
            ));
        }
        return Ok(None);
    }
    let params = if params.is_empty() {
        serde_json::Map::new()
    } else {
        match serde_json::from_str::<serde_json::Value>(params) {
            Ok(serde_json::Value::Object(map)) => map,
            _ => {
                return Err(field_error(
                    "params",
                    "write the parameters as a JSON object, e.g. {\"object\": \"connector_1\", \"slot\": 1}"
                        .into(),
                ));
            }
        }
    };
    Ok(Some(RobotCommand {
        skill: skill.to_string(),
        params,
    }))
}

fn robot_text(robot: Option<&RobotCommand>) -> (String, String) {
    match robot {
        None => (String::new(), String::new()),
        Some(r) if r.params.is_empty() => (r.skill.clone(), String::new()),
        Some(r) => (
            r.skill.clone(),
            serde_json::Value::Object(r.params.clone()).to_string(),
        ),
    }
}

fn list(text: &str) -> Option<Vec<String>> {
    let items: Vec<String> = text
        .split([',', ' '])
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect();
    (!items.is_empty()).then_some(items)
}

fn list_text(items: Option<&Vec<String>>) -> String {
    items.map(|l| l.join(", ")).unwrap_or_default()
}
