//! Writing a job back as a job file, in the same layout engineers write by hand: what
//! [`super::read`] reads back into the same job. Defaults are left out.

use toml::Value;

use crate::core::job::{Job, OnFailure, RobotCommand};
use crate::core::precedence::Formula;
use crate::core::serial::SerialNeed;

/// The job as TOML text.
pub fn write(job: &Job) -> String {
    let mut out = String::new();
    line(&mut out, "name", &job.name);
    if let Some(description) = &job.description {
        line(&mut out, "description", description);
    }
    if job.serial.need != SerialNeed::None {
        line(&mut out, "serial", job.serial.need.name());
    }
    optional(&mut out, "serial_pattern", &job.serial.pattern);
    for actor in &job.actors {
        out += "\n[[actors]]\n";
        line(&mut out, "id", &actor.id);
        line(&mut out, "kind", actor.kind.as_str());
    }
    for task in &job.tasks {
        out += "\n[[tasks]]\n";
        line(&mut out, "id", &task.id);
        line(&mut out, "description", &task.description);
        optional(&mut out, "instruction", &task.instruction);
        optional(&mut out, "image", &task.image);
        line(&mut out, "actor", &task.actor);
        if task.precedence != Formula::True {
            line(&mut out, "precedence", &task.precedence.to_string());
        }
        if task.level != 1 {
            out += &format!("level = {}\n", task.level);
        }
        out += &format!("duration = {}\n", Value::Float(task.duration));
        if task.is_final {
            out += "final = true\n";
        }
        if task.retries != 1 {
            out += &format!("retries = {}\n", task.retries);
        }
        robot(&mut out, &task.robot);
        on_failure(&mut out, &task.on_failure);
    }
    for template in &job.recovery_tasks {
        out += "\n[[recovery_tasks]]\n";
        line(&mut out, "id", &template.id);
        line(&mut out, "description", &template.description);
        optional(&mut out, "instruction", &template.instruction);
        line(&mut out, "actor", &template.actor);
        out += &format!("duration = {}\n", Value::Float(template.duration));
        robot(&mut out, &template.robot);
    }
    out
}

fn line(out: &mut String, key: &str, text: &str) {
    *out += &format!("{key} = {}\n", Value::String(text.to_string()));
}

fn optional(out: &mut String, key: &str, text: &Option<String>) {
    if let Some(text) = text {
        line(out, key, text);
    }
}

fn robot(out: &mut String, robot: &Option<RobotCommand>) {
    let Some(robot) = robot else { return };
    let mut parts = vec![format!("skill = {}", Value::String(robot.skill.clone()))];
    for (key, value) in &robot.params {
        // JSON null has no TOML form; a parameter set to null is left out.
        if let Ok(value) = Value::try_from(value) {
            parts.push(format!("{} = {value}", bare_or_quoted(key)));
        }
    }
    *out += &format!("robot = {{ {} }}\n", parts.join(", "));
}

fn on_failure(out: &mut String, on_failure: &OnFailure) {
    let list = |ids: &[String]| {
        let quoted: Vec<String> = ids
            .iter()
            .map(|i| Value::String(i.clone()).to_string())
            .collect();
        format!("[{}]", quoted.join(", "))
    };
    let mut parts = Vec::new();
    if let Some(restore) = &on_failure.restore {
        parts.push(format!("restore = {}", list(restore)));
    }
    if let Some(correct) = &on_failure.correct {
        parts.push(format!("correct = {}", list(correct)));
    }
    if !parts.is_empty() {
        *out += &format!("on_failure = {{ {} }}\n", parts.join(", "));
    }
}

fn bare_or_quoted(key: &str) -> String {
    let bare = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        key.to_string()
    } else {
        Value::String(key.to_string()).to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile::read;

    #[test]
    fn every_example_reads_back_as_the_same_job() {
        for text in [
            include_str!("../../../examples/connector-box.toml"),
            include_str!("../../../examples/connector-box-x2.toml"),
            include_str!("../../../examples/gearbox-cover.toml"),
        ] {
            let job = read(text).unwrap();
            let written = write(&job);
            assert_eq!(read(&written).unwrap(), job, "{written}");
        }
    }

    #[test]
    fn strings_with_quotes_and_odd_parameters_survive() {
        let text = r#"name = "Say \"hi\" and go"
[[actors]]
id = "r"
kind = "robot"
[[tasks]]
id = "A"
description = "Tab\there\nand a new line"
actor = "r"
final = true
duration = 2.5
robot = { skill = "move", "odd key" = [1, 2.5, "x"], nested = { a = true } }
"#;
        let job = read(text).unwrap();
        assert_eq!(read(&write(&job)).unwrap(), job);
    }
}
