//! Stations: enrolling a device as a cell's station (by an engineer or admin signed in on
//! it, or by the one-time link `tandem stations enrol` prints), revoking one on `/cells`,
//! and the operator's badge or PIN sign-in and sign-out at the station. The station's
//! credential is the device's cookie; the operator's is a session made at that station.

use askama::Template;
use axum::Form;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{Html, IntoResponse, Redirect, Response};
use serde::Deserialize;

use super::AppState;
use super::error::WebError;
use super::identity::access::{ClientAddress, Person, Station};
use super::identity::cookies::{self, SESSION, STATION};
use super::identity::gate::Refusal;
use super::identity::rules::{Routes, Rule};
use super::paths::{KnownCell, StationId};
use crate::auth::role::Role;
use crate::auth::secret::{new_token, presented_hash, token_hash};
use crate::db::audit::Author;

pub(crate) fn routes() -> Routes {
    let engineer = Rule::Role(Role::Engineer);
    Routes::new()
        .get("/stations/enrol/{code}", Rule::Public, link)
        .post("/stations/enrol/{code}", Rule::Public, enrol_by_link)
        .post("/cells/{cell}/stations", engineer, enrol_here)
        .post("/cells/{cell}/stations/{station}/revoke", engineer, revoke)
        .post("/cells/{cell}/hmi/sign-in", Rule::Station, sign_in)
        .post("/cells/{cell}/hmi/sign-out", Rule::Station, sign_out)
}

fn hmi(cell: i64) -> String {
    format!("/cells/{cell}/hmi")
}

/// How a device is made a station.
enum Enrolment<'a> {
    /// By an engineer or admin signed in on it.
    Here { cell: i64, by: Author },
    /// By a one-time link's code (the audit names the link's maker).
    Link(&'a [u8]),
}

/// Makes this device a station: a new credential in its cookie; a station it was before
/// is revoked, as a device is one station. `None` when the link is spent.
async fn enrol(
    state: &AppState,
    headers: &HeaderMap,
    how: Enrolment<'_>,
) -> Result<Option<Response>, WebError> {
    let token = new_token();
    let hash = token_hash(&token);
    let (cell, by) = match how {
        Enrolment::Link(code) => match state.db.redeem_enrolment(code, &hash).await? {
            Some(station) => (station.cell_id, Author::command_line()),
            None => return Ok(None),
        },
        Enrolment::Here { cell, by } => {
            state.db.enrol_station(cell, &hash, &by).await?;
            (cell, by)
        }
    };
    let old = headers
        .get_all(header::COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok());
    if let Some(old) = cookies::find(old, STATION).and_then(presented_hash) {
        if let Some(before) = state.db.station_by_token(&old).await? {
            state.db.revoke_station(before.id, &by).await?;
        }
    }
    let cookie = cookies::set(STATION, &token, state.gate.settings().secure_cookies);
    let to = Redirect::to(&hmi(cell));
    Ok(Some(([(header::SET_COOKIE, cookie)], to).into_response()))
}

#[derive(Template)]
#[template(path = "enrol.html")]
struct EnrolPage {
    code: String,
    cell: Option<(i64, String)>,
}

async fn link(
    State(state): State<AppState>,
    Path(code): Path<String>,
) -> Result<Response, WebError> {
    let cell = match presented_hash(&code) {
        Some(hash) => state.db.enrolment(&hash).await?,
        None => None,
    };
    let status = if cell.is_some() {
        StatusCode::OK
    } else {
        StatusCode::NOT_FOUND
    };
    let page = EnrolPage {
        cell: cell.map(|c| {
            (
                c,
                state
                    .cells
                    .get(c)
                    .map_or_else(|| format!("cell {c}"), |h| h.name()),
            )
        }),
        code,
    };
    Ok((status, Html(page.render()?)).into_response())
}

async fn enrol_by_link(
    State(state): State<AppState>,
    Path(code): Path<String>,
    headers: HeaderMap,
) -> Result<Response, WebError> {
    let spent = || {
        WebError::NotFound(
            "This enrolment link is used or expired: make a new one with `tandem stations enrol`."
                .to_string(),
        )
    };
    let hash = presented_hash(&code).ok_or_else(spent)?;
    enrol(&state, &headers, Enrolment::Link(&hash))
        .await?
        .ok_or_else(spent)
}

async fn enrol_here(
    State(state): State<AppState>,
    person: Person,
    KnownCell(cell): KnownCell,
    headers: HeaderMap,
) -> Result<Response, WebError> {
    let how = Enrolment::Here {
        cell: cell.id,
        by: person.author(),
    };
    let enrolled = enrol(&state, &headers, how).await?;
    enrolled.ok_or_else(|| WebError::NotFound(format!("There is no cell '{}'.", cell.id)))
}

async fn revoke(
    State(state): State<AppState>,
    person: Person,
    KnownCell(cell): KnownCell,
    StationId(station): StationId,
) -> Result<Response, WebError> {
    let cell = cell.id;
    let known = state
        .db
        .station(station)
        .await?
        .filter(|s| s.cell_id == cell);
    if known.is_none() || !state.db.revoke_station(station, &person.author()).await? {
        return Err(WebError::NotFound(format!(
            "Cell {cell} has no station {station}."
        )));
    }
    Ok(Redirect::to("/cells").into_response())
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct CodeForm {
    code: String,
}

async fn sign_in(
    State(state): State<AppState>,
    station: Station,
    ClientAddress(from): ClientAddress,
    Form(form): Form<CodeForm>,
) -> Result<Response, WebError> {
    let cell = station.station.cell_id;
    match state
        .gate
        .badge_or_pin(&station.station, &form.code, from)
        .await
    {
        Ok(session) => {
            let cookie = cookies::set(
                SESSION,
                &session.token,
                state.gate.settings().secure_cookies,
            );
            Ok(([(header::SET_COOKIE, cookie)], Redirect::to(&hmi(cell))).into_response())
        }
        Err(refusal) => {
            let why = match refusal {
                Refusal::TooMany(minutes) => format!("wait&minutes={minutes}"),
                _ => "unknown".to_string(),
            };
            Ok(Redirect::to(&format!("{}?refused={why}", hmi(cell))).into_response())
        }
    }
}

async fn sign_out(State(state): State<AppState>, station: Station) -> Result<Response, WebError> {
    if let Some(token) = &station.session {
        state.gate.sign_out(token).await?;
    }
    let cookie = cookies::clear(SESSION, state.gate.settings().secure_cookies);
    let to = hmi(station.station.cell_id);
    Ok(([(header::SET_COOKIE, cookie)], Redirect::to(&to)).into_response())
}
