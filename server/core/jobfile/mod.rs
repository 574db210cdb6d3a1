//! Job files: the TOML format engineers write by hand. Owns reading a file into a [`Job`]
//! with every problem found (unknown keys, wrong types, and the rules of `validate`), each
//! with its line and column. Pure: it takes text, not paths.

use std::collections::HashMap;
use std::ops::Range;

mod write;

pub use write::write;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::core::intake::{self, MAX_FILE_BYTES};
use crate::core::job::{Actor, ActorKind, Job, OnFailure, RecoveryTemplate, RobotCommand, Task};
use crate::core::precedence::{Formula, is_id_char};
use crate::core::serial::{SerialNeed, SerialRule};
use crate::core::validate::{self, Problem};
use crate::core::warnings;

/// Reads a job file brought in (uploaded, checked, seeded): it must obey the job's rules
/// and what a new job must meet ([`intake`]: the id character set, the size limits). On
/// failure, all problems, in file order.
pub fn read(text: &str) -> Result<Job, Vec<Problem>> {
    if text.len() > MAX_FILE_BYTES {
        let message = format!(
            "the file has {} bytes, more than {MAX_FILE_BYTES} (1 MiB): split the job",
            text.len()
        );
        return Err(vec![Problem::new(None, None, message)]);
    }
    read_checked(text, true)
}

/// Reads a stored version: the job's rules only, not [`intake`]'s, so a version saved
/// before a limit existed still opens and runs.
pub fn read_stored(text: &str) -> Result<Job, Vec<Problem>> {
    read_checked(text, false)
}

fn read_checked(text: &str, taking_in: bool) -> Result<Job, Vec<Problem>> {
    let (job, mut reader) = load(text)?;
    let mut problems = validate::check(&job);
    if taking_in {
        problems.extend(intake::check(&job));
    }
    for mut problem in problems {
        problem.at = reader.spans_locate(&problem);
        reader.problems.push(problem);
    }
    let mut problems = reader.problems;
    if problems.is_empty() {
        Ok(job)
    } else {
        problems.sort_by_key(|p| p.at.unwrap_or((usize::MAX, 0)));
        Err(problems)
    }
}

/// Reads a draft: a job still being built may break the rules that concern the whole job
/// (no task yet, no final task yet). Returns the job with every rule it breaks, or, when the
/// text cannot be read into a job at all (TOML syntax, unknown keys, wrong types), those
/// problems. The web workbench stores drafts this way; [`read`] is for released jobs.
pub fn read_draft(text: &str) -> Result<(Job, Vec<Problem>), Vec<Problem>> {
    let (job, reader) = load(text)?;
    if !reader.problems.is_empty() {
        return Err(reader.problems);
    }
    let problems = validate::check(&job)
        .into_iter()
        .map(|mut problem| {
            problem.at = reader.spans_locate(&problem);
            problem
        })
        .collect();
    Ok((job, problems))
}

/// The warnings about a valid job file (see `core::warnings`), each with its place, in
/// file order; none for a file that is not a valid job (its problems come first).
pub fn warnings(text: &str) -> Vec<Problem> {
    let Ok((job, reader)) = load(text) else {
        return Vec::new();
    };
    if !reader.problems.is_empty() || !validate::check(&job).is_empty() {
        return Vec::new();
    }
    let mut warnings: Vec<Problem> = warnings::of(&job)
        .into_iter()
        .map(|mut warning| {
            warning.at = reader.spans_locate(&warning);
            warning
        })
        .collect();
    warnings.sort_by_key(|p| p.at.unwrap_or((usize::MAX, 0)));
    warnings
}

/// The text read into a job, with what the reader found wrong in its form and where each
/// field is written.
fn load(text: &str) -> Result<(Job, Reader<'_>), Vec<Problem>> {
    let root = DeTable::parse(text).map_err(|err| {
        let mut problem = Problem::new(None, None, err.message().trim().to_string());
        problem.at = err.span().map(|s| line_column(text, s.start));
        vec![problem]
    })?;
    let mut reader = Reader {
        text,
        problems: Vec::new(),
        spans: HashMap::new(),
    };
    let job = reader.job(root.get_ref(), root.span());
    Ok((job, reader))
}

/// 1-based line and column (in characters) of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

struct Reader<'t> {
    text: &'t str,
    problems: Vec<Problem>,
    /// (owner id, field) -> span of its value, to place the problems `validate` finds.
    spans: HashMap<(String, &'static str), Range<usize>>,
}

/// The entries of one TOML table, read field by field; unknown keys are reported at once.
struct Fields<'a, 'i> {
    table: &'a DeTable<'i>,
    span: Range<usize>,
    owner: Option<String>,
}

type Value<'a, 'i> = &'a Spanned<DeValue<'i>>;

impl<'t> Reader<'t> {
    fn problem(
        &mut self,
        owner: &Option<String>,
        field: Option<&'static str>,
        span: Range<usize>,
        message: String,
    ) {
        let mut problem = Problem::new(owner.as_deref(), field, message);
        problem.at = Some(line_column(self.text, span.start));
        self.problems.push(problem);
    }

    fn spans_locate(&self, problem: &Problem) -> Option<(usize, usize)> {
        let owner = problem.task.clone().unwrap_or_default();
        let field = problem.field.unwrap_or("id");
        let span = self
            .spans
            .get(&(owner.clone(), field))
            .or_else(|| self.spans.get(&(owner, "id")))?;
        let mut offset = span.start;
        if let Some(subject) = &problem.subject {
            // Point at the id inside the formula or list, not at the start of the string.
            let raw = &self.text[span.clone()];
            if let Some(at) = find_token(raw, subject, problem.nth) {
                offset += at;
            }
        }
        Some(line_column(self.text, offset))
    }

    fn fields<'a, 'i>(
        &mut self,
        value: Value<'a, 'i>,
        owner: Option<String>,
        what: &str,
        known: &[&str],
    ) -> Option<Fields<'a, 'i>> {
        let Some(table) = value.get_ref().as_table() else {
            self.problem(
                &owner,
                None,
                value.span(),
                format!("{what} must be a table"),
            );
            return None;
        };
        Some(self.table_fields(table, value.span(), owner, what, known))
    }

    fn table_fields<'a, 'i>(
        &mut self,
        table: &'a DeTable<'i>,
        span: Range<usize>,
        owner: Option<String>,
        what: &str,
        known: &[&str],
    ) -> Fields<'a, 'i> {
        for (key, _) in table.iter() {
            if !known.contains(&key.get_ref().as_ref()) {
                self.problem(
                    &owner,
                    None,
                    key.span(),
                    format!(
                        "unknown key '{}' in {what} (known keys: {})",
                        key.get_ref(),
                        known.join(", ")
                    ),
                );
            }
        }
        Fields { table, span, owner }
    }

    fn job(&mut self, root: &DeTable<'_>, span: Range<usize>) -> Job {
        let known = [
            "name",
            "description",
            "serial",
            "serial_pattern",
            "actors",
            "tasks",
            "recovery_tasks",
        ];
        let f = self.table_fields(root, span, None, "the job", &known);
        let name = self.string(&f, "name", true).unwrap_or_default();
        let description = self.string(&f, "description", false);
        let serial = self.serial(&f);
        let actors = self
            .array(&f, "actors")
            .into_iter()
            .filter_map(|v| self.actor(v))
            .collect();
        let tasks = self
            .array(&f, "tasks")
            .into_iter()
            .filter_map(|v| self.task(v))
            .collect();
        let recovery_tasks = self
            .array(&f, "recovery_tasks")
            .into_iter()
            .filter_map(|v| self.template(v))
            .collect();
        Job {
            name,
            description,
            actors,
            tasks,
            recovery_tasks,
            serial,
        }
    }

    /// `serial = "none" | "optional" | "required"` and `serial_pattern`.
    fn serial(&mut self, f: &Fields<'_, '_>) -> SerialRule {
        let mut rule = SerialRule::default();
        let span = |key| f.get(key).map_or(f.span.clone(), |v| v.span());
        if let Some(need) = self.string(f, "serial", false) {
            match SerialNeed::parse(&need) {
                Some(need) => rule.need = need,
                None => self.problem(
                    &f.owner,
                    Some("serial"),
                    span("serial"),
                    format!("serial '{need}' is none of none, optional, required"),
                ),
            }
        }
        if let Some(pattern) = self.string(f, "serial_pattern", false) {
            match SerialRule::check_pattern(&pattern) {
                Ok(()) => rule.pattern = Some(pattern),
                Err(message) => self.problem(
                    &f.owner,
                    Some("serial_pattern"),
                    span("serial_pattern"),
                    message,
                ),
            }
        }
        rule
    }

    fn actor(&mut self, value: Value<'_, '_>) -> Option<Actor> {
        let id = peek_id(value);
        let f = self.fields(value, id.clone(), "an actor", &["id", "kind"])?;
        let id = self.string(&f, "id", true)?;
        let kind = match self.string(&f, "kind", true)?.as_str() {
            "human" => ActorKind::Human,
            "robot" => ActorKind::Robot,
            other => {
                let span = f.get("kind").map_or(f.span.clone(), |v| v.span());
                self.problem(
                    &f.owner,
                    Some("kind"),
                    span,
                    format!("kind '{other}' is neither human nor robot"),
                );
                return None;
            }
        };
        Some(Actor { id, kind })
    }

    fn task(&mut self, value: Value<'_, '_>) -> Option<Task> {
        let known = [
            "id",
            "description",
            "instruction",
            "image",
            "actor",
            "precedence",
            "level",
            "duration",
            "final",
            "retries",
            "robot",
            "on_failure",
        ];
        let f = self.fields(value, peek_id(value), "a task", &known)?;
        let id = self.string(&f, "id", true)?;
        let mut task = Task::new(&id, "", "");
        task.description = self.string(&f, "description", true).unwrap_or_default();
        task.instruction = self.string(&f, "instruction", false);
        task.image = self.string(&f, "image", false);
        task.actor = self.string(&f, "actor", true).unwrap_or_default();
        task.precedence = self.precedence(&f);
        if let Some(level) = self.integer(&f, "level") {
            task.level = u32::try_from(level).unwrap_or_else(|_| {
                let span = f.get("level").map_or(f.span.clone(), |v| v.span());
                self.problem(
                    &f.owner,
                    Some("level"),
                    span,
                    format!("level {level} is below 1"),
                );
                1
            });
        }
        task.duration = self.seconds(&f, "duration").unwrap_or(task.duration);
        task.is_final = self.boolean(&f, "final").unwrap_or(false);
        if let Some(retries) = self.integer(&f, "retries") {
            task.retries = u32::try_from(retries).unwrap_or_else(|_| {
                let span = f.get("retries").map_or(f.span.clone(), |v| v.span());
                self.problem(
                    &f.owner,
                    Some("retries"),
                    span,
                    format!("retries {retries} is below 0"),
                );
                0
            });
        }
        task.robot = self.robot(&f);
        task.on_failure = self.on_failure(&f);
        Some(task)
    }

    fn template(&mut self, value: Value<'_, '_>) -> Option<RecoveryTemplate> {
        let known = [
            "id",
            "description",
            "instruction",
            "actor",
            "duration",
            "robot",
        ];
        let f = self.fields(value, peek_id(value), "a recovery task", &known)?;
        let id = self.string(&f, "id", true)?;
        Some(RecoveryTemplate {
            id,
            description: self.string(&f, "description", true).unwrap_or_default(),
            instruction: self.string(&f, "instruction", false),
            actor: self.string(&f, "actor", true).unwrap_or_default(),
            duration: self.seconds(&f, "duration").unwrap_or(1.0),
            robot: self.robot(&f),
        })
    }

    fn precedence(&mut self, f: &Fields<'_, '_>) -> Formula {
        let Some(value) = f.get("precedence") else {
            return Formula::True;
        };
        let Some(text) = self.string(f, "precedence", false) else {
            return Formula::True;
        };
        Formula::parse(&text).unwrap_or_else(|err| {
            // +1 skips the opening quote; exact for strings without escapes.
            let at = value.span().start + 1 + err.offset;
            self.problem(
                &f.owner,
                Some("precedence"),
                at..at,
                format!("{} (after '{}')", err.message, err.before(&text)),
            );
            Formula::True
        })
    }

    fn robot(&mut self, f: &Fields<'_, '_>) -> Option<RobotCommand> {
        let value = f.get("robot")?;
        self.note_span(f, "robot", value);
        let Some(table) = value.get_ref().as_table() else {
            self.problem(
                &f.owner,
                Some("robot"),
                value.span(),
                "robot must be a table like { skill = \"pick_place\" }".into(),
            );
            return None;
        };
        let mut params = serde_json::Map::new();
        let mut skill = None;
        for (key, v) in table.iter() {
            if key.get_ref() == "skill" {
                skill = v.get_ref().as_str().map(str::to_string);
            } else {
                params.insert(key.get_ref().to_string(), to_json(v.get_ref()));
            }
        }
        let Some(skill) = skill else {
            self.problem(
                &f.owner,
                Some("robot"),
                value.span(),
                "robot needs a skill (a string)".into(),
            );
            return None;
        };
        Some(RobotCommand { skill, params })
    }

    fn on_failure(&mut self, f: &Fields<'_, '_>) -> OnFailure {
        let Some(value) = f.get("on_failure") else {
            return OnFailure::default();
        };
        self.note_span(f, "on_failure", value);
        let Some(g) = self.fields(
            value,
            f.owner.clone(),
            "on_failure",
            &["restore", "correct"],
        ) else {
            return OnFailure::default();
        };
        OnFailure {
            restore: self.strings(&g, "restore"),
            correct: self.strings(&g, "correct"),
        }
    }

    /// Where a field's value is, to place the problems found later; the job's own fields
    /// (its name, its description) are filed under no owner ("").
    fn note_span(&mut self, f: &Fields<'_, '_>, field: &'static str, value: Value<'_, '_>) {
        let owner = f.owner.clone().unwrap_or_default();
        self.spans.entry((owner, field)).or_insert(value.span());
    }

    fn typed<T>(
        &mut self,
        f: &Fields<'_, '_>,
        key: &'static str,
        expected: &str,
        get: impl Fn(&DeValue<'_>) -> Option<T>,
    ) -> Option<T> {
        let value = f.get(key)?;
        if key == "id" {
            // The last occurrence of a repeated id is the one reported as the repeat.
            if let Some(id) = value.get_ref().as_str() {
                self.spans.insert((id.to_string(), "id"), value.span());
            }
        } else {
            self.note_span(f, key, value);
        }
        let got = get(value.get_ref());
        if got.is_none() {
            let found = value.get_ref().type_str();
            self.problem(
                &f.owner,
                Some(key),
                value.span(),
                format!("{key} must be {expected}, found {found}"),
            );
        }
        got
    }

    fn string(&mut self, f: &Fields<'_, '_>, key: &'static str, required: bool) -> Option<String> {
        if required && f.get(key).is_none() {
            self.problem(
                &f.owner,
                Some(key),
                f.span.clone(),
                format!("missing {key}"),
            );
            return None;
        }
        self.typed(f, key, "a string", |v| v.as_str().map(str::to_string))
    }

    fn integer(&mut self, f: &Fields<'_, '_>, key: &'static str) -> Option<i64> {
        self.typed(f, key, "a whole number", |v| {
            let int = v.as_integer()?;
            i64::from_str_radix(&int.as_str().replace('_', ""), int.radix()).ok()
        })
    }

    fn seconds(&mut self, f: &Fields<'_, '_>, key: &'static str) -> Option<f64> {
        self.typed(f, key, "a number of seconds", |v| match v {
            DeValue::Float(x) => x.as_str().replace('_', "").parse().ok(),
            DeValue::Integer(i) => i64::from_str_radix(&i.as_str().replace('_', ""), i.radix())
                .ok()
                .map(|i| i as f64),
            _ => None,
        })
    }

    fn boolean(&mut self, f: &Fields<'_, '_>, key: &'static str) -> Option<bool> {
        self.typed(f, key, "true or false", |v| v.as_bool())
    }

    fn strings(&mut self, f: &Fields<'_, '_>, key: &'static str) -> Option<Vec<String>> {
        self.typed(f, key, "a list of template ids", |v| {
            v.as_array()?
                .iter()
                .map(|s| s.get_ref().as_str().map(str::to_string))
                .collect()
        })
    }

    fn array<'a, 'i>(&mut self, f: &Fields<'a, 'i>, key: &'static str) -> Vec<Value<'a, 'i>> {
        let Some(value) = f.get(key) else {
            return Vec::new();
        };
        match value.get_ref().as_array() {
            Some(items) => items.iter().collect(),
            None => {
                self.problem(
                    &None,
                    Some(key),
                    value.span(),
                    format!("{key} must be an array of tables, written [[{key}]]"),
                );
                Vec::new()
            }
        }
    }
}

impl<'a, 'i> Fields<'a, 'i> {
    fn get(&self, key: &str) -> Option<Value<'a, 'i>> {
        self.table
            .iter()
            .find(|(k, _)| k.get_ref() == key)
            .map(|(_, v)| v)
    }
}

/// The id of a table, if it has a string one: owner of the problems found in it.
fn peek_id(value: Value<'_, '_>) -> Option<String> {
    let table = value.get_ref().as_table()?;
    let (_, id) = table.iter().find(|(k, _)| k.get_ref() == "id")?;
    id.get_ref().as_str().map(str::to_string)
}

/// Offset of the `nth` occurrence (from 0) of `token` as a whole id inside `raw`.
fn find_token(raw: &str, token: &str, nth: usize) -> Option<usize> {
    raw.match_indices(token)
        .map(|(at, _)| at)
        .filter(|&at| {
            let before = raw[..at].chars().next_back();
            let after = raw[at + token.len()..].chars().next();
            !before.is_some_and(is_id_char) && !after.is_some_and(is_id_char)
        })
        .nth(nth)
}

fn to_json(value: &DeValue<'_>) -> serde_json::Value {
    use serde_json::Value as J;
    match value {
        DeValue::String(s) => J::String(s.to_string()),
        DeValue::Integer(i) => {
            i64::from_str_radix(&i.as_str().replace('_', ""), i.radix()).map_or(J::Null, J::from)
        }
        DeValue::Float(x) => x
            .as_str()
            .replace('_', "")
            .parse::<f64>()
            .map_or(J::Null, J::from),
        DeValue::Boolean(b) => J::Bool(*b),
        DeValue::Datetime(d) => J::String(d.to_string()),
        DeValue::Array(items) => J::Array(items.iter().map(|v| to_json(v.get_ref())).collect()),
        DeValue::Table(t) => J::Object(
            t.iter()
                .map(|(k, v)| (k.get_ref().to_string(), to_json(v.get_ref())))
                .collect(),
        ),
    }
}
