//! The job page: the task table in definition order, the drawing of the AND/OR graph, the
//! forms (filled again with what was typed, each mistake next to its field), the version
//! list and the try-it panel. Owns the view model and its rendering, not the edits.

use askama::Template;
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Response};

use super::Working;
use super::forms::{FieldError, JobInput, TaskInput, TemplateInput, actors_text};
use super::trial::{TrialInput, TrialView};
use crate::core::diff::Diff;
use crate::core::job::Job;
use crate::core::jobfile;
use crate::db::states::VersionStatus;
use crate::db::versions::VersionRow;
use crate::export::{self, Markup};
use crate::web::error::WebError;

/// What the page shows besides the job: forms being filled, refusals, the trial.
#[derive(Default)]
pub(crate) struct Extras {
    pub task_form: Option<TaskInput>,
    pub template_form: Option<TemplateInput>,
    pub job_form: Option<JobInput>,
    pub errors: Vec<FieldError>,
    /// Which form the errors belong to: task, template or job.
    pub errors_in: &'static str,
    /// Problems of a refused edit that are not about one field of the form.
    pub notices: Vec<String>,
    pub release_problems: Vec<String>,
    /// A save refused because someone saved first: what they changed.
    pub conflict: Option<Vec<String>>,
    /// A delete that others depend on: the task, who depends on it, and what each one's
    /// precedence would become.
    pub confirm_delete: Option<(String, Vec<String>, Vec<String>)>,
    pub trial: Option<TrialView>,
    pub trial_input: TrialInput,
}

/// One line of the summary above the page: a mistake and the field it links to (empty
/// when it is about no field of the form).
pub(crate) struct ErrorLink {
    pub target: String,
    pub text: String,
}

/// Where a saved form's page opens again: at the form that was used.
pub(crate) fn anchor_of(form: &str) -> &'static str {
    match form {
        "task" => "task-form",
        "template" => "template-form",
        "job" => "job-form",
        _ => "tasks",
    }
}

pub(crate) struct TaskRow {
    pub id: String,
    pub description: String,
    pub actor: String,
    pub level: u32,
    pub duration: f64,
    pub precedence: String,
    pub is_final: bool,
    pub recovery: String,
    pub first: bool,
    pub last: bool,
}

pub(crate) struct TemplateRow {
    pub id: String,
    pub description: String,
    pub actor: String,
    pub duration: f64,
}

pub(crate) struct VersionItem {
    pub version: i64,
    pub status: VersionStatus,
    pub current: bool,
    /// The cells that run this version (each cell offering the job runs its newest
    /// released version), "" for any other.
    pub run_by: String,
}

/// The version cells start when they run the job: its newest released one.
pub(crate) fn running_version(versions: &[VersionRow]) -> Option<i64> {
    versions
        .iter()
        .filter(|v| v.status == VersionStatus::Released)
        .map(|v| v.version)
        .max()
}

/// The cells that run `version` of a job offered by `offered_by`, as a page says it.
pub(crate) fn run_by(versions: &[VersionRow], version: i64, offered_by: &[String]) -> String {
    if running_version(versions) == Some(version) {
        offered_by.join(", ")
    } else {
        String::new()
    }
}

#[derive(Template)]
#[template(path = "job.html")]
pub(crate) struct JobPage {
    pub job_id: i64,
    pub name: String,
    pub description: String,
    pub version: i64,
    pub status: VersionStatus,
    pub opened: String,
    /// A draft with an edit to undo (a revision before the one shown).
    pub can_undo: bool,
    pub versions: Vec<VersionItem>,
    pub tasks: Vec<TaskRow>,
    pub templates: Vec<TemplateRow>,
    /// Each actor's id and kind (human or robot): the task form shows the fields of the
    /// chosen actor's kind.
    pub actors: Vec<(String, &'static str)>,
    /// The job's task ids, offered as the precedence is typed.
    pub task_ids: Vec<String>,
    pub actors_text: String,
    /// The serial rule as the form shows it: none, optional or required, and the pattern.
    pub serial: String,
    pub serial_pattern: String,
    pub drawing: Markup,
    pub task_form: TaskInput,
    pub template_form: TemplateInput,
    pub editing_task: bool,
    pub editing_template: bool,
    pub draft_problems: Vec<String>,
    /// What in the version does nothing (never stops a release).
    pub warnings: Vec<String>,
    pub extras: Extras,
}

impl JobPage {
    /// The mistakes shown next to one field of one form.
    pub(crate) fn errors_for(&self, form: &str, field: &str) -> Vec<String> {
        if self.extras.errors_in != form {
            return Vec::new();
        }
        self.extras
            .errors
            .iter()
            .filter(|e| e.field == field)
            .map(|e| e.message.clone())
            .collect()
    }

    /// The page id of a field of the form the errors belong to: `task-precedence`.
    fn field_id(&self, field: &str) -> String {
        format!("{}-{}", self.extras.errors_in, field.replace('_', "-"))
    }

    /// Every mistake of the refused form, each linking to its field, in the form's order.
    pub(crate) fn error_summary(&self) -> Vec<ErrorLink> {
        self.extras
            .errors
            .iter()
            .map(|e| ErrorLink {
                target: if self.extras.errors_in.is_empty() {
                    String::new()
                } else {
                    self.field_id(&e.field)
                },
                text: format!("{}: {}", e.field.replace('_', " "), e.message),
            })
            .collect()
    }

    /// Whether this field is the first the refused form got wrong: it takes the focus.
    pub(crate) fn is_first_error(&self, form: &str, field: &str) -> bool {
        self.extras.errors_in == form
            && self.extras.errors.first().is_some_and(|e| e.field == field)
    }

    pub(crate) fn is_draft(&self) -> bool {
        self.status == VersionStatus::Draft
    }

    /// Whether releasing the draft would go through: no problem left, and a task at least.
    pub(crate) fn ready(&self) -> bool {
        self.draft_problems.is_empty() && !self.tasks.is_empty()
    }
}

pub(crate) fn render(
    working: &Working,
    (versions, offered_by): (&[VersionRow], &[String]),
    mut extras: Extras,
    status: StatusCode,
) -> Result<Response, WebError> {
    let job = &working.job;
    let task_form = extras.task_form.take().unwrap_or_default();
    let template_form = extras.template_form.take().unwrap_or_default();
    let job_form = extras.job_form.take();
    let page = JobPage {
        job_id: working.job_id,
        name: job.name.clone(),
        description: job_form.as_ref().map_or_else(
            || job.description.clone().unwrap_or_default(),
            |f| f.description.clone(),
        ),
        version: working.row.version,
        status: working.row.status,
        opened: working.opened(),
        can_undo: working.row.is_draft() && working.row.revision > 1,
        versions: versions
            .iter()
            .map(|v| VersionItem {
                version: v.version,
                status: v.status,
                current: v.id == working.row.id,
                run_by: run_by(versions, v.version, offered_by),
            })
            .collect(),
        tasks: task_rows(job),
        templates: job
            .recovery_tasks
            .iter()
            .map(|t| TemplateRow {
                id: t.id.clone(),
                description: t.description.clone(),
                actor: t.actor.clone(),
                duration: t.duration,
            })
            .collect(),
        actors: job
            .actors
            .iter()
            .map(|a| (a.id.clone(), a.kind.as_str()))
            .collect(),
        task_ids: job.tasks.iter().map(|t| t.id.clone()).collect(),
        serial: job_form
            .as_ref()
            .and_then(|f| f.serial.clone())
            .unwrap_or_else(|| job.serial.need.name().to_string()),
        serial_pattern: job_form
            .as_ref()
            .and_then(|f| f.serial_pattern.clone())
            .unwrap_or_else(|| job.serial.pattern.clone().unwrap_or_default()),
        actors_text: job_form.map_or_else(|| actors_text(&job.actors), |f| f.actors),
        drawing: if job.tasks.is_empty() {
            Markup::default()
        } else {
            export::draw(job)
        },
        editing_task: !task_form.original.is_empty(),
        editing_template: !template_form.original.is_empty(),
        task_form,
        template_form,
        draft_problems: working.problems.iter().map(ToString::to_string).collect(),
        warnings: jobfile::warnings(&working.row.source)
            .iter()
            .map(ToString::to_string)
            .collect(),
        extras,
    };
    Ok((status, Html(page.render()?)).into_response())
}

fn task_rows(job: &Job) -> Vec<TaskRow> {
    let n = job.tasks.len();
    job.tasks
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let mut recovery = Vec::new();
            if let Some(r) = &t.on_failure.restore {
                recovery.push(format!("restore: {}", r.join(", ")));
            }
            if let Some(c) = &t.on_failure.correct {
                recovery.push(format!("correct: {}", c.join(", ")));
            }
            TaskRow {
                id: t.id.clone(),
                description: t.description.clone(),
                actor: t.actor.clone(),
                level: t.level,
                duration: t.duration,
                precedence: t.precedence.to_string(),
                is_final: t.is_final,
                recovery: recovery.join("; "),
                first: i == 0,
                last: i + 1 == n,
            }
        })
        .collect()
}

/// A diff in lines a person reads: added, removed, and each changed field.
pub(crate) fn diff_lines(diff: &Diff) -> Vec<String> {
    let mut lines = Vec::new();
    for c in &diff.job {
        lines.push(format!("job {}: '{}' → '{}'", c.field, c.before, c.after));
    }
    for id in &diff.added {
        lines.push(format!("added {id}"));
    }
    for id in &diff.removed {
        lines.push(format!("removed {id}"));
    }
    for t in &diff.changed {
        for c in &t.fields {
            lines.push(format!(
                "{} {}: '{}' → '{}'",
                t.id, c.field, c.before, c.after
            ));
        }
    }
    lines
}
