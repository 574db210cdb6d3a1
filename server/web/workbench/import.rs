//! `POST /jobs/import`: a job file or a job's archive (with its pictures and videos) taken
//! in. An invalid file shows every problem with its line and stores nothing. A valid file
//! whose job name is new becomes that job's first draft; one whose name a job has already
//! asks first: the next version of that job, or a new job under another name. The file
//! goes back and forth in the question's forms, so nothing is stored until it is answered.

use axum::extract::multipart::{MultipartError, MultipartRejection};
use axum::extract::{Multipart, State};
use axum::http::StatusCode;
use axum::response::Response;

use super::bundle;
use super::jobs::{ImportQuestion, ListExtras, list_page};
use super::{problem_lines, to_job_page, working};
use crate::auth::role::Role;
use crate::core::intake::{self, name_problem};
use crate::core::jobfile;
use crate::db::audit::{Action, Record};
use crate::db::versions::Saved;
use crate::export::archive;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};

pub(crate) fn routes() -> Routes {
    Routes::new()
        // Room for an archive with its pictures and videos.
        .post_upload(
            "/jobs/import",
            Rule::Role(Role::Engineer),
            import,
            IMPORT_LIMIT,
        )
        .form_page("/jobs/import", Rule::Role(Role::Engineer), "/jobs")
}

/// The largest job file or archive an import takes, in bytes.
const IMPORT_LIMIT: usize = 64 * 1024 * 1024;

/// The answer to the question an existing name asks (form field `as`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Answer {
    /// Not asked yet.
    Unasked,
    /// The next draft of the job with the file's name.
    NextVersion,
    /// A new job, named by the form's `name`.
    NewJob,
}

/// What an import form brought.
enum Upload {
    /// A job file's text (empty when no field held one).
    Text(String),
    /// A job's archive (`export::archive`).
    Archive(Vec<u8>),
}

/// The whole import form: the file, and the answer to the question when it was asked.
struct Posted {
    upload: Upload,
    answer: Answer,
    name: String,
}

/// An uploaded job file (field `file`) or its text sent back by the question (field
/// `source`), with the answer to the question (`as`: `version` or `new`, and `name`).
async fn import(
    State(state): State<AppState>,
    person: Person,
    multipart: Result<Multipart, MultipartRejection>,
) -> Result<Response, WebError> {
    let read = match multipart {
        Ok(multipart) => posted(multipart).await,
        Err(rejection) => Err((
            rejection.status(),
            format!("the upload could not be read: {}", rejection.body_text()),
        )),
    };
    let Posted {
        upload,
        answer,
        name,
    } = match read {
        Ok(posted) => posted,
        Err((status, problem)) => return refuse_import(&state, vec![problem], status).await,
    };
    let source = match upload {
        Upload::Text(source) => source,
        // A job's archive brings its pictures and videos with it (`bundle`).
        Upload::Archive(bytes) => match bundle::unpack(&state, &person, &bytes).await? {
            Ok(text) => text,
            Err(problems) => {
                return refuse_import(&state, problems, StatusCode::UNPROCESSABLE_ENTITY).await;
            }
        },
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
    let mut job = match read {
        Ok(job) => job,
        Err(problems) => {
            let problems = problem_lines(&problems);
            return refuse_import(&state, problems, StatusCode::UNPROCESSABLE_ENTITY).await;
        }
    };
    let existing = state.db.job_named(&job.name).await?;
    let (source, existing) = match (existing, answer) {
        (None, _) => (source, None),
        (Some(existing), Answer::NextVersion) => (source, Some(existing)),
        (Some(existing), Answer::Unasked) => {
            let new_name = format!("{} (copy)", job.name);
            return ask(
                &state,
                existing.id,
                &job.name,
                source,
                new_name,
                String::new(),
            )
            .await;
        }
        (Some(existing), Answer::NewJob) => {
            let new_name = name.trim().to_string();
            let problem = match name_problem(&new_name) {
                _ if new_name.is_empty() => Some("give the new job a name".to_string()),
                _ if state.db.job_named(&new_name).await?.is_some() => {
                    Some(format!("there is already a job named '{new_name}'"))
                }
                problem => problem,
            };
            if let Some(problem) = problem {
                let error = format!("name: {problem}");
                return ask(&state, existing.id, &job.name, source, new_name, error).await;
            }
            // The file's own text is kept but for its name: the job file writer makes it.
            job.name = new_name;
            (jobfile::write(&job), None)
        }
    };
    let imported = Record::new(&person.author(), Action::JobImported, &job.name);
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

/// The jobs page asking what a file of an existing job's name should become.
async fn ask(
    state: &AppState,
    job_id: i64,
    name: &str,
    source: String,
    new_name: String,
    new_name_error: String,
) -> Result<Response, WebError> {
    let status = if new_name_error.is_empty() {
        StatusCode::OK
    } else {
        StatusCode::UNPROCESSABLE_ENTITY
    };
    let question = ImportQuestion {
        job_id,
        name: name.to_string(),
        source,
        new_name,
        new_name_error,
    };
    let extras = ListExtras {
        question: Some(question),
        ..ListExtras::default()
    };
    list_page(state, extras, status).await
}

/// The import form's fields: the job file or archive from its `file` or `source` field
/// (the last that is not blank), and the answer to the question; or the status and the
/// problem to show: a job file over its limit, a field that is not UTF-8 (it is refused,
/// not stored with replacement characters).
async fn posted(mut multipart: Multipart) -> Result<Posted, (StatusCode, String)> {
    let mut posted = Posted {
        upload: Upload::Text(String::new()),
        answer: Answer::Unasked,
        name: String::new(),
    };
    let unreadable = |err: MultipartError| {
        let problem = format!("the upload could not be read: {}", err.body_text());
        (err.status(), problem)
    };
    while let Some(field) = multipart.next_field().await.map_err(unreadable)? {
        let name = field.name().unwrap_or_default().to_string();
        let bytes = field.bytes().await.map_err(unreadable)?;
        match name.as_str() {
            "file" | "source" => {}
            "as" => {
                posted.answer = match &bytes[..] {
                    b"version" => Answer::NextVersion,
                    b"new" => Answer::NewJob,
                    _ => Answer::Unasked,
                };
                continue;
            }
            "name" => {
                posted.name = String::from_utf8_lossy(&bytes).into_owned();
                continue;
            }
            _ => continue,
        }
        if archive::is_archive(&bytes) {
            posted.upload = Upload::Archive(bytes.to_vec());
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
            posted.upload = Upload::Text(text);
        }
    }
    Ok(posted)
}

async fn refuse_import(
    state: &AppState,
    import_problems: Vec<String>,
    status: StatusCode,
) -> Result<Response, WebError> {
    let extras = ListExtras {
        import_problems,
        ..ListExtras::default()
    };
    list_page(state, extras, status).await
}
