//! The edits of a job's tasks, recovery templates, description and actors, each posted by
//! a form and stored through [`super::apply::apply`]. A delete of a task that others wait
//! for asks first, and then takes it out of their precedence. Nothing stored is lost or
//! half-written on bad input.

use axum::Form;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::Response;
use serde::Deserialize;

use super::apply::{apply, page};
use super::forms::{self, FieldError, JobInput, TaskInput, TemplateInput, field_error};
use super::page::Extras;
use super::working;
use crate::auth::role::Role;
use crate::core::job::Job;
use crate::core::precedence::Formula;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::{JobId, TaskId, TemplateId};

pub(crate) fn routes() -> Routes {
    Routes::new()
        .post("/jobs/{job}/tasks", Rule::Role(Role::Engineer), save_task)
        .post(
            "/jobs/{job}/tasks/{task}/move",
            Rule::Role(Role::Engineer),
            move_task,
        )
        .post(
            "/jobs/{job}/tasks/{task}/duplicate",
            Rule::Role(Role::Engineer),
            duplicate_task,
        )
        .post(
            "/jobs/{job}/tasks/{task}/delete",
            Rule::Role(Role::Engineer),
            delete_task,
        )
        .post(
            "/jobs/{job}/templates",
            Rule::Role(Role::Engineer),
            save_template,
        )
        .post(
            "/jobs/{job}/templates/{template}/delete",
            Rule::Role(Role::Engineer),
            delete_template,
        )
        .post(
            "/jobs/{job}/job",
            Rule::Role(Role::Engineer),
            save_job_fields,
        )
        .post(
            "/jobs/{job}/release",
            Rule::Role(Role::Engineer),
            super::release::release,
        )
        .form_page(
            "/jobs/{job}/tasks",
            Rule::Role(Role::Engineer),
            "/jobs/{job}#task-form",
        )
        .form_page(
            "/jobs/{job}/tasks/{task}/move",
            Rule::Role(Role::Engineer),
            "/jobs/{job}#tasks",
        )
        .form_page(
            "/jobs/{job}/tasks/{task}/duplicate",
            Rule::Role(Role::Engineer),
            "/jobs/{job}#tasks",
        )
        .form_page(
            "/jobs/{job}/tasks/{task}/delete",
            Rule::Role(Role::Engineer),
            "/jobs/{job}#tasks",
        )
        .form_page(
            "/jobs/{job}/templates",
            Rule::Role(Role::Engineer),
            "/jobs/{job}#template-form",
        )
        .form_page(
            "/jobs/{job}/templates/{template}/delete",
            Rule::Role(Role::Engineer),
            "/jobs/{job}#template-form",
        )
        .form_page(
            "/jobs/{job}/job",
            Rule::Role(Role::Engineer),
            "/jobs/{job}#job-form",
        )
        .form_page(
            "/jobs/{job}/release",
            Rule::Role(Role::Engineer),
            "/jobs/{job}",
        )
}

async fn save_task(
    State(state): State<AppState>,
    person: Person,
    JobId(job): JobId,
    Form(input): Form<TaskInput>,
) -> Result<Response, WebError> {
    let opened = input.opened.clone();
    let subject = input.id.trim().to_string();
    let original = input.original.trim().to_string();
    let parsed = input.task();
    let extras = Extras {
        task_form: Some(input),
        errors_in: "task",
        ..Extras::default()
    };
    let what = format!("task {subject} saved");
    apply(
        &state,
        (&person, &what),
        job,
        &opened,
        Some(&subject),
        extras,
        move |job| {
            let task = parsed?;
            if original.is_empty() {
                if job.task(&task.id).is_some() {
                    return Err(vec![field_error(
                        "id",
                        format!("there is already a task '{}'", task.id),
                    )]);
                }
                job.tasks.push(task);
                return Ok(());
            }
            let Some(at) = job.tasks.iter().position(|t| t.id == original) else {
                return Err(vec![field_error(
                    "id",
                    format!("task '{original}' was deleted meanwhile; add it as a new task"),
                )]);
            };
            if task.id != original {
                if job.task(&task.id).is_some() {
                    return Err(vec![field_error(
                        "id",
                        format!("there is already a task '{}'", task.id),
                    )]);
                }
                // A renamed task keeps the tasks that wait for it waiting for it.
                let renamed = Formula::Task(task.id.clone());
                for other in &mut job.tasks {
                    other.precedence.replace_task(&original, &renamed);
                }
            }
            job.tasks[at] = task;
            Ok(())
        },
    )
    .await
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct MoveInput {
    opened: String,
    /// up or down.
    dir: String,
}

async fn move_task(
    State(state): State<AppState>,
    person: Person,
    JobId(job): JobId,
    TaskId(task): TaskId,
    Form(input): Form<MoveInput>,
) -> Result<Response, WebError> {
    let what = format!("task {task} moved {}", input.dir);
    apply(
        &state,
        (&person, &what),
        job,
        &input.opened,
        None,
        Extras::default(),
        |job| {
            let at = position(job, &task)?;
            let to = match input.dir.as_str() {
                "up" => at.checked_sub(1),
                _ => Some(at + 1).filter(|&i| i < job.tasks.len()),
            };
            if let Some(to) = to {
                job.tasks.swap(at, to);
            }
            Ok(())
        },
    )
    .await
}

/// A form that only says which revision it was opened at.
#[derive(Debug, Default, Deserialize)]
#[serde(default)]
pub(crate) struct OpenedInput {
    pub opened: String,
    /// For a delete that others depend on: "remove" takes it out of their precedence.
    pub then: String,
}

async fn duplicate_task(
    State(state): State<AppState>,
    person: Person,
    JobId(job): JobId,
    TaskId(task): TaskId,
    Form(input): Form<OpenedInput>,
) -> Result<Response, WebError> {
    let what = format!("task {task} duplicated");
    apply(
        &state,
        (&person, &what),
        job,
        &input.opened,
        None,
        Extras::default(),
        |job| {
            let at = position(job, &task)?;
            let mut copy = job.tasks[at].clone();
            copy.id = (2..)
                .map(|n| format!("{task}_{n}"))
                .find(|id| job.task(id).is_none())
                .unwrap_or_default();
            job.tasks.insert(at + 1, copy);
            Ok(())
        },
    )
    .await
}

async fn delete_task(
    State(state): State<AppState>,
    person: Person,
    JobId(job): JobId,
    TaskId(task): TaskId,
    Form(input): Form<OpenedInput>,
) -> Result<Response, WebError> {
    let w = working(&state, job).await?;
    let dependents: Vec<String> = w
        .job
        .tasks
        .iter()
        .filter(|t| t.precedence.task_ids().contains(&task.as_str()))
        .map(|t| t.id.clone())
        .collect();
    if !dependents.is_empty() && input.then != "remove" {
        // What each dependent's precedence would become, so nothing changes unseen.
        let outcome = dependents
            .iter()
            .filter_map(|d| w.job.task(d))
            .map(|t| {
                let after = t.precedence.without_task(&task);
                let after = match after.to_string() {
                    text if text.is_empty() => "no precedence: it could start at once".to_string(),
                    text => format!("'{text}'"),
                };
                format!("{}: '{}' becomes {after}", t.id, t.precedence)
            })
            .collect();
        let extras = Extras {
            confirm_delete: Some((task, dependents, outcome)),
            ..Extras::default()
        };
        return page(&state, &w, extras, StatusCode::OK).await;
    }
    let what = format!("task {task} deleted");
    apply(
        &state,
        (&person, &what),
        job,
        &input.opened,
        Some(&task),
        Extras::default(),
        |job| {
            let at = position(job, &task)?;
            job.tasks.remove(at);
            for other in &mut job.tasks {
                other.precedence = other.precedence.without_task(&task);
            }
            Ok(())
        },
    )
    .await
}

fn position(job: &Job, task: &str) -> Result<usize, Vec<FieldError>> {
    job.tasks.iter().position(|t| t.id == task).ok_or_else(|| {
        vec![field_error(
            "id",
            format!("there is no task '{task}' (deleted meanwhile?)"),
        )]
    })
}

async fn save_template(
    State(state): State<AppState>,
    person: Person,
    JobId(job): JobId,
    Form(input): Form<TemplateInput>,
) -> Result<Response, WebError> {
    let opened = input.opened.clone();
    let subject = input.id.trim().to_string();
    let original = input.original.trim().to_string();
    let parsed = input.template();
    let extras = Extras {
        template_form: Some(input),
        errors_in: "template",
        ..Extras::default()
    };
    let what = format!("recovery template {subject} saved");
    apply(
        &state,
        (&person, &what),
        job,
        &opened,
        Some(&subject),
        extras,
        move |job| {
            let template = parsed?;
            let taken = |job: &Job| {
                job.template(&template.id).is_some() || job.task(&template.id).is_some()
            };
            if original.is_empty() || template.id != original {
                if taken(job) {
                    return Err(vec![field_error(
                        "id",
                        format!("the id '{}' is already used", template.id),
                    )]);
                }
            }
            match job.recovery_tasks.iter().position(|t| t.id == original) {
                Some(at) if !original.is_empty() => job.recovery_tasks[at] = template,
                _ => job.recovery_tasks.push(template),
            }
            Ok(())
        },
    )
    .await
}

async fn delete_template(
    State(state): State<AppState>,
    person: Person,
    JobId(job): JobId,
    TemplateId(template): TemplateId,
    Form(input): Form<OpenedInput>,
) -> Result<Response, WebError> {
    let what = format!("recovery template {template} deleted");
    apply(
        &state,
        (&person, &what),
        job,
        &input.opened,
        None,
        // Back to the templates, where the delete was asked.
        Extras {
            errors_in: "template",
            ..Extras::default()
        },
        |job| {
            job.recovery_tasks.retain(|t| t.id != template);
            Ok(())
        },
    )
    .await
}

async fn save_job_fields(
    State(state): State<AppState>,
    person: Person,
    JobId(job): JobId,
    Form(input): Form<JobInput>,
) -> Result<Response, WebError> {
    let opened = input.opened.clone();
    let description = input.description.trim().to_string();
    let actors = forms::actors(&input.actors);
    let serial = forms::serial_rule(&input);
    let extras = Extras {
        job_form: Some(input),
        errors_in: "job",
        ..Extras::default()
    };
    let what = "description, actors and serial numbers saved".to_string();
    apply(
        &state,
        (&person, &what),
        job,
        &opened,
        None,
        extras,
        move |job| {
            job.actors = actors?;
            if let Some(serial) = serial? {
                job.serial = serial;
            }
            job.description = (!description.is_empty()).then_some(description);
            Ok(())
        },
    )
    .await
}
