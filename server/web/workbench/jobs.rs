//! `/jobs`: every job with its versions and status, the cells that offer it and its last
//! run; a form for a new job and an upload of a job file or a job's archive (with its
//! pictures and videos; an invalid file shows every problem with its line and stores
//! nothing). `GET /jobs/{job}` shows the job page.

use askama::Template;
use axum::Form;
use axum::extract::multipart::{MultipartError, MultipartRejection};
use axum::extract::{Multipart, Query, State};
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Response};
use serde::Deserialize;

use super::apply::page;
use super::bundle;
use super::forms::TaskInput;
use super::forms::TemplateInput;
use super::page::Extras;
use super::trial::{self, TrialInput};
use super::{problem_lines, to_job_page, working};
use crate::auth::role::Role;
use crate::core::intake::{self, name_problem};
use crate::core::job::{Actor, ActorKind, Job};
use crate::core::jobfile;
use crate::db::audit::{Action, Record};
use crate::db::versions::Saved;
use crate::export::archive;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::JobId;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/jobs", Rule::Role(Role::Engineer), list)
        .post("/jobs", Rule::Role(Role::Engineer), create)
        // Room for an archive with its pictures and videos.
        .post_upload(
            "/jobs/import",
            Rule::Role(Role::Engineer),
            import,
            IMPORT_LIMIT,
        )
        .form_page("/jobs/import", Rule::Role(Role::Engineer), "/jobs")
        .get("/jobs/{job}", Rule::Role(Role::Engineer), show)
}

/// The largest job file or archive an import takes, in bytes.
const IMPORT_LIMIT: usize = 64 * 1024 * 1024;

pub(crate) struct JobItem {
    pub id: i64,
    pub name: String,
    pub versions: String,
    pub cells: String,
    pub last_run: String,
}

#[derive(Template)]
#[template(path = "jobs.html")]
struct JobsPage {
    jobs: Vec<JobItem>,
    name: String,
    name_error: String,
    import_problems: Vec<String>,
}

async fn list_page(
    state: &AppState,
    name: String,
    name_error: String,
    import_problems: Vec<String>,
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
    let page = JobsPage {
        jobs,
        name,
        name_error,
        import_problems,
    };
    Ok((status, Html(page.render()?)).into_response())
}

async fn list(State(state): State<AppState>) -> Result<Response, WebError> {
    list_page(
        &state,
        String::new(),
        String::new(),
        Vec::new(),
        StatusCode::OK,
    )
    .await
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
        let error = format!("name: {problem}");
        return list_page(
            &state,
            name,
            error,
            Vec::new(),
            StatusCode::UNPROCESSABLE_ENTITY,
        )
        .await;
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
            let error = format!("name: there is already a job named '{name}'");
            list_page(
                &state,
                name,
                error,
                Vec::new(),
                StatusCode::UNPROCESSABLE_ENTITY,
            )
            .await
        }
    }
}

/// An uploaded job file (field `file`) or pasted text (field `source`). A valid file
/// becomes a new job's first draft, or the next draft of the job with its name.
async fn import(
    State(state): State<AppState>,
    person: Person,
    multipart: Result<Multipart, MultipartRejection>,
) -> Result<Response, WebError> {
    let read = match multipart {
        Ok(multipart) => upload(multipart).await,
        Err(rejection) => Err((
            rejection.status(),
            format!("the upload could not be read: {}", rejection.body_text()),
        )),
    };
    let source = match read {
        Ok(Upload::Text(source)) => source,
        // A job's archive brings its pictures and videos with it (`bundle`).
        Ok(Upload::Archive(bytes)) => match bundle::unpack(&state, &person, &bytes).await? {
            Ok(text) => text,
            Err(problems) => {
                return refuse_import(&state, problems, StatusCode::UNPROCESSABLE_ENTITY).await;
            }
        },
        Err((status, problem)) => return refuse_import(&state, vec![problem], status).await,
    };
    if source.trim().is_empty() {
        let problem = "choose a job file to upload".to_string();
        return refuse_import(&state, vec![problem], StatusCode::UNPROCESSABLE_ENTITY).await;
    }
    let (source, read) = state
        .heavy
        .run(move || {
            let read = jobfile::read(&source);
            (source, read)
        })
        .await?;
    let job = match read {
        Ok(job) => job,
        Err(problems) => {
            let problems = problem_lines(&problems);
            return refuse_import(&state, problems, StatusCode::UNPROCESSABLE_ENTITY).await;
        }
    };
    let imported = Record::new(&person.author(), Action::JobImported, &job.name);
    let existing = state.db.job_named(&job.name).await?;
    let id = match existing {
        None => match state.db.create_job(&source, &job, &imported).await? {
            Some(id) => id,
            None => {
                let problem = "the job was just created by someone else; upload again";
                return refuse_import(&state, vec![problem.into()], StatusCode::CONFLICT).await;
            }
        },
        Some(existing) => {
            let w = working(&state, existing.id).await?;
            match state
                .db
                .save_draft(existing.id, (w.row.id, w.row.revision), &source, &imported)
                .await?
            {
                Saved::Saved { .. } => existing.id,
                Saved::Conflict => {
                    let problem = "the job changed while uploading; upload again";
                    return refuse_import(&state, vec![problem.into()], StatusCode::CONFLICT).await;
                }
            }
        }
    };
    Ok(to_job_page(id))
}

/// What an import form brought.
enum Upload {
    /// A job file's text (empty when no field held one).
    Text(String),
    /// A job's archive (`export::archive`).
    Archive(Vec<u8>),
}

/// The job file or archive from the upload's `file` or `source` field (the last that is not
/// blank), or the status and the problem to show: a job file over its limit, a field that
/// is not UTF-8 (it is refused, not stored with replacement characters).
async fn upload(mut multipart: Multipart) -> Result<Upload, (StatusCode, String)> {
    let mut upload = Upload::Text(String::new());
    let unreadable = |err: MultipartError| {
        let problem = format!("the upload could not be read: {}", err.body_text());
        (err.status(), problem)
    };
    while let Some(field) = multipart.next_field().await.map_err(unreadable)? {
        let name = field.name().unwrap_or_default().to_string();
        let bytes = field.bytes().await.map_err(unreadable)?;
        if name != "file" && name != "source" {
            continue;
        }
        if archive::is_archive(&bytes) {
            upload = Upload::Archive(bytes.to_vec());
            continue;
        }
        if bytes.len() > intake::MAX_FILE_BYTES {
            let problem = format!(
                "the upload is too large: a job file may have at most {} bytes (1 MiB)",
                intake::MAX_FILE_BYTES
            );
            return Err((StatusCode::PAYLOAD_TOO_LARGE, problem));
        }
        let text = String::from_utf8(bytes.to_vec()).map_err(|err| {
            let at = err.utf8_error().valid_up_to();
            let problem = format!("{name}: the file is not text (UTF-8): byte {at} is not");
            (StatusCode::UNPROCESSABLE_ENTITY, problem)
        })?;
        if !text.trim().is_empty() {
            upload = Upload::Text(text);
        }
    }
    Ok(upload)
}

async fn refuse_import(
    state: &AppState,
    problems: Vec<String>,
    status: StatusCode,
) -> Result<Response, WebError> {
    list_page(state, String::new(), String::new(), problems, status).await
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
