//! `POST /runs/{run}/resume`: the supervisor resumes a run waiting for them (core::hold)
//! from its page: retry the held task, or mark it done by hand with a note (aborting is
//! the page's abort). Signed with the account, in the run's log and the audit trail.

use axum::Form;
use axum::extract::State;
use axum::response::{IntoResponse, Response};
use serde::Deserialize;

use super::runs::{back_to, find};
use crate::auth::role::Role;
use crate::cell::Command;
use crate::core::hold::Resume;
use crate::core::status::RunStatus;
use crate::db::audit::{Action, Record};
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::RunId;

pub(crate) fn routes() -> Routes {
    Routes::new().post("/runs/{run}/resume", Rule::Role(Role::Supervisor), resume)
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct ResumeForm {
    /// `retry` or `done_by_hand`.
    how: String,
    note: String,
    /// `board`: the form was sent from the board, which it goes back to.
    back: String,
}

#[tracing::instrument(skip_all)]
async fn resume(
    State(state): State<AppState>,
    person: Person,
    id: RunId,
    Form(form): Form<ResumeForm>,
) -> Result<Response, WebError> {
    let review = find(&state, &id).await?;
    let run = review.row.id;
    let name = &person.0.name;
    let note = form.note.trim();
    let how = match form.how.as_str() {
        "retry" => Resume::Retry,
        "done_by_hand" if note.is_empty() => {
            return Err(WebError::BadRequest(
                "note: say who did the task by hand, and how.".into(),
            ));
        }
        "done_by_hand" => Resume::DoneByHand {
            note: format!("done by hand, marked by {name}: {note}"),
        },
        other => {
            return Err(WebError::BadRequest(format!(
                "how: '{other}' is neither retry nor done_by_hand"
            )));
        }
    };
    let cell = state.cells.get(review.row.cell_id);
    let (RunStatus::WaitingForSupervisor, Some(cell)) = (review.status, cell) else {
        return Err(WebError::BadRequest(format!(
            "Run {run} is {}, not waiting for a supervisor.",
            review.status.words()
        )));
    };
    let detail = serde_json::json!({ "run": run, "cell": review.row.cell_id, "how": form.how, "note": note });
    cell.ask(|reply| Command::Resume { run, how, reply })
        .await
        .map_err(|err| WebError::BadRequest(err.to_string()))?;
    // The resume is in the run's own log, committed by the cell; the trail's row follows it.
    let audit =
        Record::new(&person.author(), Action::RunResumed, format!("run {run}")).with(detail);
    state.db.record(&audit).await?;
    Ok(back_to(run, &form.back).into_response())
}
