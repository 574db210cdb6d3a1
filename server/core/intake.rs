//! What a job must meet to be taken in (a file read, a form saved), over the rules of
//! [`validate`](super::validate): actor ids in the id character set (task and template ids
//! are held to it by `validate`, since formulas name them), ids of at most
//! [`MAX_ID_CHARS`], texts without control characters, and the size limits that keep
//! every page of a job quick (docs/job-files.md). A stored version is not held to these: a
//! job saved before a limit existed still opens and runs, and its next save is checked.

use super::job::Job;
use super::validate::{Problem, id_problem};

/// The longest job file read, in bytes.
pub const MAX_FILE_BYTES: usize = 1 << 20;
pub const MAX_TASKS: usize = 2_000;
pub const MAX_TEMPLATES: usize = 500;
pub const MAX_ACTORS: usize = 64;
/// The longest id of a task, a recovery template or an actor, in characters.
pub const MAX_ID_CHARS: usize = 64;
/// Task ids one precedence formula may name (a repeat counts again).
pub const MAX_FORMULA_IDS: usize = 64;
/// Task ids the job's precedence formulas may name together.
pub const MAX_PRECEDENCE_IDS: usize = 16_000;

/// Every way `job` goes past what may be taken in; empty when it may.
pub fn check(job: &Job) -> Vec<Problem> {
    let mut problems = Vec::new();
    if let Some(message) = name_problem(&job.name) {
        problems.push(Problem::new(None, Some("name"), message));
    }
    if let Some(message) = job.description.as_deref().and_then(text_problem) {
        problems.push(Problem::new(None, Some("description"), message));
    }
    counts(job, &mut problems);
    for actor in &job.actors {
        if let Some(message) = actor_id_problem(&actor.id) {
            let message = format!("actor id '{}' {message}", actor.id);
            problems.push(Problem::new(Some(&actor.id), Some("id"), message));
        }
    }
    let mut named = 0;
    for task in &job.tasks {
        if let Some(message) = long_id(&task.id) {
            let message = format!("task id '{}' {message}", task.id);
            problems.push(Problem::new(Some(&task.id), Some("id"), message));
        }
        texts(
            &task.id,
            &task.description,
            task.instruction.as_deref(),
            &mut problems,
        );
        let ids = task.precedence.task_ids().len();
        if ids > MAX_FORMULA_IDS {
            problems.push(Problem::new(
                Some(&task.id),
                Some("precedence"),
                format!(
                    "the formula names {ids} tasks, more than {MAX_FORMULA_IDS}: wait for a task that gathers them"
                ),
            ));
        }
        let before = named;
        named += ids;
        if before <= MAX_PRECEDENCE_IDS && named > MAX_PRECEDENCE_IDS {
            problems.push(Problem::new(
                Some(&task.id),
                Some("precedence"),
                format!(
                    "with this task the job's formulas name more than {MAX_PRECEDENCE_IDS} tasks together"
                ),
            ));
        }
    }
    for template in &job.recovery_tasks {
        if let Some(message) = long_id(&template.id) {
            let message = format!("recovery template id '{}' {message}", template.id);
            problems.push(Problem::new(Some(&template.id), Some("id"), message));
        }
        let instruction = template.instruction.as_deref();
        texts(
            &template.id,
            &template.description,
            instruction,
            &mut problems,
        );
    }
    problems
}

/// Why `id` cannot be an actor's id (in a job or a cell), if it cannot.
pub fn actor_id_problem(id: &str) -> Option<String> {
    id_problem(id).or_else(|| long_id(id))
}

/// Why `name` (a job's, a cell's, an operator's, a person's) cannot be taken, if it cannot.
pub fn name_problem(name: &str) -> Option<String> {
    if name.chars().any(char::is_control) {
        return Some("a name may not hold control characters (a NUL, a line break, ...)".into());
    }
    None
}

/// Why a text of several lines (a description, an instruction, a note) cannot be taken.
pub fn text_problem(text: &str) -> Option<String> {
    if text
        .chars()
        .any(|c| c.is_control() && !matches!(c, '\n' | '\r' | '\t'))
    {
        return Some("the text may not hold control characters (a NUL, ...)".into());
    }
    None
}

fn long_id(id: &str) -> Option<String> {
    let n = id.chars().count();
    (n > MAX_ID_CHARS).then(|| format!("has {n} characters, more than {MAX_ID_CHARS}"))
}

fn texts(owner: &str, description: &str, instruction: Option<&str>, problems: &mut Vec<Problem>) {
    let fields = [
        ("description", Some(description)),
        ("instruction", instruction),
    ];
    for (field, text) in fields {
        if let Some(message) = text.and_then(text_problem) {
            problems.push(Problem::new(Some(owner), Some(field), message));
        }
    }
}

/// The counts, each named at the first entry past its limit.
fn counts(job: &Job, problems: &mut Vec<Problem>) {
    let over = |what: &str, n: usize, limit: usize| {
        format!("the job has {n} {what}, more than {limit}: split it into smaller jobs")
    };
    if let Some(task) = job.tasks.get(MAX_TASKS) {
        let message = over("tasks", job.tasks.len(), MAX_TASKS);
        problems.push(Problem::new(Some(&task.id), Some("id"), message));
    }
    if let Some(t) = job.recovery_tasks.get(MAX_TEMPLATES) {
        let message = over(
            "recovery templates",
            job.recovery_tasks.len(),
            MAX_TEMPLATES,
        );
        problems.push(Problem::new(Some(&t.id), Some("id"), message));
    }
    if let Some(actor) = job.actors.get(MAX_ACTORS) {
        let message = over("actors", job.actors.len(), MAX_ACTORS);
        problems.push(Problem::new(Some(&actor.id), Some("id"), message));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::job::{Actor, ActorKind, Task};
    use crate::core::precedence::Formula;

    fn job(actor: &str, tasks: usize) -> Job {
        let mut all: Vec<Task> = (0..tasks)
            .map(|i| Task::new(&format!("T{i}"), "do it", actor))
            .collect();
        if let Some(last) = all.last_mut() {
            last.is_final = true;
        }
        Job {
            name: "Box".into(),
            description: None,
            actors: vec![Actor {
                id: actor.into(),
                kind: ActorKind::Human,
            }],
            tasks: all,
            recovery_tasks: Vec::new(),
            serial: Default::default(),
        }
    }

    #[test]
    fn an_actor_id_with_markup_is_refused_by_name() {
        let problems = check(&job("<img src=x onerror=alert(1)>", 1));
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert_eq!(
            problems[0].task.as_deref(),
            Some("<img src=x onerror=alert(1)>")
        );
        assert_eq!(problems[0].field, Some("id"));
        assert!(
            problems[0]
                .message
                .contains("may only use letters, digits and _ - . :"),
            "{}",
            problems[0].message
        );
    }

    #[test]
    fn a_job_past_the_task_limit_is_refused_at_the_first_task_too_many() {
        assert!(check(&job("operator", MAX_TASKS)).is_empty());
        let problems = check(&job("operator", MAX_TASKS + 1));
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert_eq!(problems[0].task.as_deref(), Some("T2000"));
        assert!(problems[0].message.contains("2001 tasks, more than 2000"));
    }

    #[test]
    fn a_formula_naming_too_many_tasks_and_a_nul_in_a_text_are_refused_by_field() {
        let mut j = job("operator", 70);
        let ids: Vec<Formula> = (0..65).map(|i| Formula::Task(format!("T{i}"))).collect();
        j.tasks[69].precedence = Formula::And(ids);
        j.tasks[3].instruction = Some("press\0here".into());
        j.name = "Box\0".into();
        let problems = check(&j);
        let found: Vec<(Option<&str>, Option<&str>)> = problems
            .iter()
            .map(|p| (p.task.as_deref(), p.field))
            .collect();
        assert_eq!(
            found,
            [
                (None, Some("name")),
                (Some("T3"), Some("instruction")),
                (Some("T69"), Some("precedence"))
            ]
        );
    }
}
