//! The supervisor's live board (docs/floor.md): `/board` shows every cell at a glance and
//! keeps it live over `/ws/board` ([`socket`]); a waiting run is resumed or aborted from it
//! (the run page's forms, sent back here), and a station's call for help is acknowledged
//! and resolved here (`POST /board/help/{call}/acknowledge`, `.../resolve`).
//!
//! - [`row`]: a cell as the board shows it. [`nominal`]: a run's nominal cycle time.

pub(crate) mod nominal;
pub(crate) mod row;
mod socket;

use askama::Template;
use axum::extract::State;
use axum::response::{Html, IntoResponse, Redirect, Response};

use crate::auth::role::Role;
use crate::cell::Command;
use crate::db::help_calls::HelpStep;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::CallId;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/board", Rule::Role(Role::Supervisor), page)
        .get("/ws/board", Rule::Role(Role::Supervisor), socket::upgrade)
        .post(
            "/board/help/{call}/acknowledge",
            Rule::Role(Role::Supervisor),
            acknowledge,
        )
        .post(
            "/board/help/{call}/resolve",
            Rule::Role(Role::Supervisor),
            resolve,
        )
}

#[derive(Template)]
#[template(path = "board.html")]
struct BoardPage {
    silence_ms: u128,
    zone: String,
}

async fn page(State(state): State<AppState>) -> Result<Html<String>, WebError> {
    let page = BoardPage {
        silence_ms: state.silence.as_millis(),
        zone: state.clock.zone_name().to_string(),
    };
    Ok(Html(page.render()?))
}

async fn acknowledge(
    state: State<AppState>,
    person: Person,
    call: CallId,
) -> Result<Response, WebError> {
    answer(state, person, call, HelpStep::Acknowledge).await
}

async fn resolve(
    state: State<AppState>,
    person: Person,
    call: CallId,
) -> Result<Response, WebError> {
    answer(state, person, call, HelpStep::Resolve).await
}

/// A supervisor's answer to a call, told to its cell (which stores it and tells the
/// station), then back to the board.
async fn answer(
    State(state): State<AppState>,
    person: Person,
    CallId(call): CallId,
    step: HelpStep,
) -> Result<Response, WebError> {
    let row = state
        .db
        .help_call(call)
        .await?
        .ok_or_else(|| WebError::NotFound(format!("There is no call for help '{call}'.")))?;
    let cell = state
        .cells
        .get(row.cell_id)
        .ok_or_else(|| WebError::NotFound(format!("There is no cell {}.", row.cell_id)))?;
    let by = person.author();
    cell.ask(|reply| Command::AnswerHelp {
        call,
        step,
        by,
        reply,
    })
    .await
    .map_err(|err| WebError::BadRequest(err.to_string()))?;
    Ok(Redirect::to("/board").into_response())
}
