//! `POST /jobs/{job}/undo`: the last edit of a draft undone. Every saved revision of a
//! draft is kept (`draft_revisions`); the undo saves the revision before the one opened as
//! a new revision, through [`apply`] like any edit (the opened revision checked, the
//! job's rules checked, the audit trail written), so an undo can itself be undone. A
//! draft's first revision has nothing before it: a released version is never changed.

use axum::Form;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::Response;

use super::apply::{apply, page};
use super::edits::OpenedInput;
use super::forms::field_error;
use super::page::Extras;
use super::{parse_opened, working};
use crate::auth::role::Role;
use crate::core::jobfile;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::JobId;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .post("/jobs/{job}/undo", Rule::Role(Role::Engineer), undo)
        .form_page(
            "/jobs/{job}/undo",
            Rule::Role(Role::Engineer),
            "/jobs/{job}",
        )
}

async fn undo(
    State(state): State<AppState>,
    person: Person,
    JobId(job): JobId,
    Form(input): Form<OpenedInput>,
) -> Result<Response, WebError> {
    let w = working(&state, job).await?;
    let before = match parse_opened(&input.opened) {
        Some((version, revision)) if w.row.is_draft() && revision > 1 => {
            state.db.source_at(version, revision - 1).await?
        }
        _ => None,
    };
    let Some(before) = before else {
        let extras = Extras {
            notices: vec!["there is no edit of this draft to undo".to_string()],
            ..Extras::default()
        };
        return page(&state, &w, extras, StatusCode::UNPROCESSABLE_ENTITY).await;
    };
    let before = state
        .heavy
        .run(move || jobfile::read_draft(&before).map(|(job, _)| job))
        .await?;
    let what = format!("undo: back to revision {}", w.row.revision - 1);
    apply(
        &state,
        (&person, &what),
        job,
        &input.opened,
        None,
        Extras::default(),
        move |job| {
            *job = before.map_err(|_| {
                let message = "the revision before this one cannot be read".to_string();
                vec![field_error("revision", message)]
            })?;
            Ok(())
        },
    )
    .await
}
