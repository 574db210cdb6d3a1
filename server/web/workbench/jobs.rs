//! `/jobs`: every job with its versions and status, the cells that offer it and its last
//! run; a form for a new job and the import form ([`super::import`]). `GET /jobs/{job}`
//! shows the job page.

use askama::Template;
use axum::Form;
use axum::extract::{Query, State};
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Response};
use serde::Deserialize;

use super::apply::page;
use super::forms::TaskInput;
use super::forms::TemplateInput;
use super::page::Extras;
use super::trial::{self, TrialInput};
use super::{to_job_page, working};
use crate::auth::role::Role;
use crate::core::intake::name_problem;
use crate::core::job::{Actor, ActorKind, Job};
use crate::core::jobfile;
use crate::db::audit::{Action, Record};
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::JobId;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/jobs", Rule::Role(Role::Engineer), list)
        .post("/jobs", Rule::Role(Role::Engineer), create)
        .get("/jobs/{job}", Rule::Role(Role::Engineer), show)
}

pub(crate) struct JobItem {
    pub id: i64,
    pub name: String,
    pub versions: String,
    pub cells: String,
    pub last_run: String,
}

/// What the jobs page shows besides the list: the new job's name as typed and its
/// mistake, an import's problems, or the question an import of an existing job's name asks.
#[derive(Default)]
pub(super) struct ListExtras {
    pub name: String,
    pub name_error: String,
    pub import_problems: Vec<String>,
    pub question: Option<ImportQuestion>,
}

/// An imported file names a job that exists: a new version of it, or a new job?
pub(super) struct ImportQuestion {
    /// The job that has the name.
    pub job_id: i64,
    pub name: String,
    /// The file's text, sent again with the answer.
    pub source: String,
    /// The other name offered (or typed, with its mistake).
    pub new_name: String,
    pub new_name_error: String,
}

#[derive(Template)]
#[template(path = "jobs.html")]
struct JobsPage {
    jobs: Vec<JobItem>,
    extras: ListExtras,
}

pub(super) async fn list_page(
    state: &AppState,
    extras: ListExtras,
    status: StatusCode,
) -> Result<Response, WebError> {
    let last_runs = state.db.last_runs().await?;
    let mut jobs = Vec::new();
    for job in state.db.job_names().await? {
        let versions = state
            .db
            .versions(job.id)
            .await?
            .iter()
            .map(|v| format!("v{} {}", v.version, v.status))
            .collect::<Vec<_>>()
            .join(", ");
        let cells = state.db.cells_offering(job.id).await?.join(", ");
        let last_run = last_runs.iter().find(|r| r.job_id == job.id).map_or_else(
            || "never run".to_string(),
            |r| format!("v{} in {}: {}", r.version, r.cell, r.outcome),
        );
        jobs.push(JobItem {
            id: job.id,
            name: job.name,
            versions,
            cells: if cells.is_empty() {
                "none".into()
            } else {
                cells
            },
            last_run,
        });
    }
    let page = JobsPage { jobs, extras };
    Ok((status, Html(page.render()?)).into_response())
}

async fn list(State(state): State<AppState>) -> Result<Response, WebError> {
    list_page(&state, ListExtras::default(), StatusCode::OK).await
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct NewJob {
    name: String,
}

/// A new job: a draft with an operator slot and a Panda, and no task yet.
async fn create(
    State(state): State<AppState>,
    person: Person,
    Form(input): Form<NewJob>,
) -> Result<Response, WebError> {
    let name = input.name.trim().to_string();
    let problem = match name_problem(&name) {
        _ if name.is_empty() => Some("give the job a name".to_string()),
        problem => problem,
    };
    if let Some(problem) = problem {
        let extras = ListExtras {
            name_error: format!("name: {problem}"),
            name,
            ..ListExtras::default()
        };
        return list_page(&state, extras, StatusCode::UNPROCESSABLE_ENTITY).await;
    }
    let job = Job {
        name: name.clone(),
        description: None,
        actors: vec![
            Actor {
                id: "operator".into(),
                kind: ActorKind::Human,
            },
            Actor {
                id: "panda".into(),
                kind: ActorKind::Robot,
            },
        ],
        tasks: Vec::new(),
        recovery_tasks: Vec::new(),
        serial: Default::default(),
    };
    let audit = Record::new(&person.author(), Action::JobCreated, &name);
    match state
        .db
        .create_job(&jobfile::write(&job), &job, &audit)
        .await?
    {
        Some(id) => Ok(to_job_page(id)),
        None => {
            let extras = ListExtras {
                name_error: format!("name: there is already a job named '{name}'"),
                name,
                ..ListExtras::default()
            };
            list_page(&state, extras, StatusCode::UNPROCESSABLE_ENTITY).await
        }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct ShowQuery {
    /// A task to edit in the task form.
    edit: Option<String>,
    /// A recovery template to edit in its form.
    template: Option<String>,
    #[serde(flatten)]
    trial: TrialInput,
}

async fn show(
    State(state): State<AppState>,
    JobId(job): JobId,
    Query(query): Query<ShowQuery>,
) -> Result<Response, WebError> {
    let w = working(&state, job).await?;
    let mut extras = Extras::default();
    if let Some(task) = query.edit.as_deref().and_then(|t| w.job.task(t)) {
        extras.task_form = Some(TaskInput::of(task));
    }
    if let Some(t) = query.template.as_deref().and_then(|t| w.job.template(t)) {
        extras.template_form = Some(TemplateInput::of(t));
    }
    if query.trial.tried.is_some() {
        extras.trial = Some(match w.problems.first() {
            None => {
                let (job, input) = (w.job.clone(), query.trial.clone());
                state.heavy.run(move || trial::run(&job, &input)).await?
            }
            Some(problem) => trial::refused(format!("the job cannot run yet: {problem}")),
        });
    }
    extras.trial_input = query.trial;
    page(&state, &w, extras, StatusCode::OK).await
}
