//! The one way an edit of a job is stored. [`apply`] refuses a save of a revision someone
//! else has saved over (showing what they changed, the refused entry kept in its form),
//! refuses an edit that would break the job's rules (each problem next to its field, or
//! listed when it is about another task), and only then writes the new revision in one
//! transaction. A released version is never changed: the first edit makes a new draft.

use axum::http::StatusCode;
use axum::response::{IntoResponse, Redirect, Response};

use super::forms::{FieldError, field_error};
use super::page::{Extras, anchor_of, diff_lines, render};
use super::{Working, only_stops_release, parse_opened, working};
use crate::core::diff::diff;
use crate::core::intake;
use crate::core::job::Job;
use crate::core::jobfile;
use crate::core::validate;
use crate::db::audit::{Action, Record};
use crate::db::versions::Saved;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;

/// Checks and stores one edit of the job's working version (see the module comment).
/// `subject` is the task or template the form is about, to place its problems.
pub(crate) async fn apply(
    state: &AppState,
    (by, what): (&Person, &str),
    job_id: i64,
    opened: &str,
    subject: Option<&str>,
    mut extras: Extras,
    edit: impl FnOnce(&mut Job) -> Result<(), Vec<FieldError>>,
) -> Result<Response, WebError> {
    let w = working(state, job_id).await?;
    if parse_opened(opened) != Some((w.row.id, w.row.revision)) {
        return conflict(state, &w, opened, extras).await;
    }
    let mut job = w.job.clone();
    if let Err(errors) = edit(&mut job) {
        extras.errors = errors;
        return page(state, &w, extras, StatusCode::UNPROCESSABLE_ENTITY).await;
    }
    // A new save meets what a job taken in must (the id set, the size limits), even when
    // the version it edits was stored before those existed.
    let (problems, source) = state
        .heavy
        .run(move || {
            let problems: Vec<_> = validate::check(&job)
                .into_iter()
                .chain(intake::check(&job))
                .filter(|p| !only_stops_release(p))
                .collect();
            (problems, jobfile::write(&job))
        })
        .await?;
    if !problems.is_empty() {
        for p in problems {
            // The problem's own task, or one it involves (a cycle's other members).
            let about_subject = subject
                .is_some_and(|s| p.task.as_deref() == Some(s) || p.involves.iter().any(|t| t == s));
            match (extras.errors_in, p.field) {
                ("job", Some("description")) => extras
                    .errors
                    .push(field_error("description", p.message.clone())),
                ("job", _) => extras.errors.push(field_error("actors", p.to_string())),
                (_, Some(field)) if about_subject => {
                    let field = match field {
                        "robot" => "skill",
                        "on_failure" => "restore",
                        other => other,
                    };
                    extras.errors.push(field_error(field, p.message.clone()));
                }
                _ => extras.notices.push(p.to_string()),
            }
        }
        return page(state, &w, extras, StatusCode::UNPROCESSABLE_ENTITY).await;
    }
    let audit = edited(by, &w, what);
    match state
        .db
        .save_draft(job_id, (w.row.id, w.row.revision), &source, &audit)
        .await?
    {
        Saved::Saved { .. } => Ok(back_to_form(job_id, extras.errors_in)),
        Saved::Conflict => {
            let w = working(state, job_id).await?;
            conflict(state, &w, opened, extras).await
        }
    }
}

/// The job page after a saved edit, opened at the form that was used (the task form for
/// the next task, the table after a move).
fn back_to_form(job_id: i64, form: &str) -> Response {
    Redirect::to(&format!("/jobs/{job_id}#{}", anchor_of(form))).into_response()
}

/// The audit row of an edit of the working version `w`.
pub(crate) fn edited(by: &Person, w: &Working, what: &str) -> Record {
    Record::new(&by.author(), Action::JobEdited, &w.job.name).with(serde_json::json!({
        "job": w.job_id,
        "version": w.row.version,
        "edit": what,
    }))
}

/// The refusal of a save over someone else's: what they changed since `opened`, with the
/// refused form filled in again to resubmit on the new revision.
pub(crate) async fn conflict(
    state: &AppState,
    w: &Working,
    opened: &str,
    mut extras: Extras,
) -> Result<Response, WebError> {
    let mut lines = Vec::new();
    if let Some((version, revision)) = parse_opened(opened) {
        if let Some(source) = state.db.source_at(version, revision).await? {
            let after = w.job.clone();
            lines = state
                .heavy
                .run(move || match jobfile::read_draft(&source) {
                    Ok((before, _)) => diff_lines(&diff(&before, &after)),
                    Err(_) => Vec::new(),
                })
                .await?;
        }
    }
    if lines.is_empty() {
        lines.push("a newer version of the job was saved".to_string());
    }
    extras.conflict = Some(lines);
    page(state, w, extras, StatusCode::CONFLICT).await
}

pub(crate) async fn page(
    state: &AppState,
    w: &Working,
    extras: Extras,
    status: StatusCode,
) -> Result<Response, WebError> {
    let versions = state.db.versions(w.job_id).await?;
    let offered_by = state.db.cells_offering(w.job_id).await?;
    let w = w.clone();
    state
        .heavy
        .run(move || render(&w, (&versions, &offered_by), extras, status))
        .await?
}
