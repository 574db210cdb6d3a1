//! `/cells`: managing cells: a cell's name, which released jobs its station offers, how it
//! picks among ready tasks (its policy, read when a run starts), its actors (operator slots
//! and robots), its enrolled stations (revocable), and for an admin a robot's new token,
//! shown once on the page that made it (only when a token was made is ever shown after).
//! A cell added here gets its task (and station screen) at once; a changed name or actor
//! is told to the cell's task. Every change is in the audit trail.

use std::collections::HashSet;

use askama::Template;
use axum::Form;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Redirect, Response};
use serde::Deserialize;

use crate::auth::role::Role;
use crate::core::intake::{actor_id_problem, name_problem};
use crate::core::job::ActorKind;
use crate::core::policy::Policy;
use crate::db::audit::{Action, Record};
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::{ActorId, KnownCell};

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/cells", Rule::Role(Role::Engineer), list)
        .post("/cells", Rule::Role(Role::Engineer), create)
        .post("/cells/{cell}", Rule::Role(Role::Engineer), save)
        .post(
            "/cells/{cell}/actors",
            Rule::Role(Role::Engineer),
            put_actor,
        )
        .post(
            "/cells/{cell}/actors/{actor}/delete",
            Rule::Role(Role::Engineer),
            remove_actor,
        )
        .form_page(
            "/cells/{cell}",
            Rule::Role(Role::Engineer),
            "/cells#cell-{cell}",
        )
        .form_page(
            "/cells/{cell}/actors",
            Rule::Role(Role::Engineer),
            "/cells#cell-{cell}",
        )
        .form_page(
            "/cells/{cell}/actors/{actor}/delete",
            Rule::Role(Role::Engineer),
            "/cells#cell-{cell}",
        )
}

pub(crate) struct Offer {
    pub id: i64,
    pub name: String,
    pub offered: bool,
}

pub(crate) struct ActorView {
    pub actor: String,
    pub kind: ActorKind,
    pub name: String,
    /// For a robot: "token made 2026-12-16 18:00:00", "no token: connects without one (demo
    /// cell)" or "no token: cannot connect yet".
    pub credential: String,
}

pub(crate) struct StationView {
    pub id: i64,
    pub enrolled: String,
    pub last_seen: String,
}

pub(crate) struct CellView {
    pub id: i64,
    pub name: String,
    pub policy: Policy,
    pub offers: Vec<Offer>,
    pub actors: Vec<ActorView>,
    pub stations: Vec<StationView>,
}

#[derive(Template)]
#[template(path = "cells.html")]
struct CellsPage {
    cells: Vec<CellView>,
    error: String,
    is_admin: bool,
    /// A robot token just made: (cell, actor, token), shown this once.
    new_token: Option<(i64, String, String)>,
}

async fn page(state: &AppState, error: String, status: StatusCode) -> Result<Response, WebError> {
    render(state, None, error, None, status).await
}

pub(super) async fn render(
    state: &AppState,
    person: Option<&Person>,
    error: String,
    new_token: Option<(i64, String, String)>,
    status: StatusCode,
) -> Result<Response, WebError> {
    let stations = state.db.stations().await?;
    let released = state.db.jobs().await?;
    let mut cells = Vec::new();
    for cell in state.db.cells().await? {
        let offered: HashSet<i64> = state
            .db
            .offered_job_ids(cell.id)
            .await?
            .into_iter()
            .collect();
        cells.push(CellView {
            id: cell.id,
            name: cell.name,
            policy: cell.policy,
            offers: released
                .iter()
                .map(|j| Offer {
                    id: j.id,
                    name: j.name.clone(),
                    offered: offered.contains(&j.id),
                })
                .collect(),
            actors: state
                .db
                .actors(cell.id)
                .await?
                .into_iter()
                .map(|a| ActorView {
                    credential: super::robot_tokens::credential(&a, cell.demo, &state.clock),
                    actor: a.actor,
                    kind: a.kind,
                    name: a.name,
                })
                .collect(),
            stations: stations
                .iter()
                .filter(|s| s.cell_id == cell.id)
                .map(|s| StationView {
                    id: s.id,
                    enrolled: format!("{} by {}", state.clock.moment(s.created_at), s.enrolled_by),
                    last_seen: s
                        .last_seen_at
                        .map_or_else(|| "never".into(), |at| state.clock.moment(at)),
                })
                .collect(),
        });
    }
    let page = CellsPage {
        cells,
        error,
        is_admin: person.is_some_and(|p| p.0.roles.allow(Role::Admin)),
        new_token,
    };
    Ok((status, Html(page.render()?)).into_response())
}

async fn list(State(state): State<AppState>, person: Person) -> Result<Response, WebError> {
    render(&state, Some(&person), String::new(), None, StatusCode::OK).await
}

fn back() -> Response {
    Redirect::to("/cells").into_response()
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct NewCell {
    name: String,
}

async fn create(
    State(state): State<AppState>,
    person: Person,
    Form(input): Form<NewCell>,
) -> Result<Response, WebError> {
    let name = input.name.trim();
    let error = match name_problem(name) {
        _ if name.is_empty() => "give the cell a name".to_string(),
        Some(problem) => problem,
        None => String::new(),
    };
    if !error.is_empty() {
        let error = format!("name: {error}");
        return page(&state, error, StatusCode::UNPROCESSABLE_ENTITY).await;
    }
    let audit = Record::new(&person.author(), Action::CellCreated, name);
    let id = state.db.create_cell(name, &audit).await?;
    state.cells.open(id).await?;
    Ok(back())
}

/// The cell form: `name`, `policy`, and `job` once for each job offered.
async fn save(
    State(state): State<AppState>,
    person: Person,
    KnownCell(cell): KnownCell,
    Form(fields): Form<Vec<(String, String)>>,
) -> Result<Response, WebError> {
    let cell = cell.id;
    let field = |name: &str| {
        fields
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.trim().to_string())
    };
    let name = field("name").unwrap_or_default();
    let refuse = |error: String| page(&state, error, StatusCode::UNPROCESSABLE_ENTITY);
    if name.is_empty() {
        return refuse("name: a cell needs a name".into()).await;
    }
    if let Some(problem) = name_problem(&name) {
        return refuse(format!("name: {problem}")).await;
    }
    // A form without the field (an older page) keeps the cell's policy.
    let policy = match field("policy") {
        None => state.db.cell_policy(cell).await?,
        Some(text) => match Policy::named(&text) {
            Some(policy) => policy,
            None => {
                let error = format!("policy: '{text}' is not a policy; choose paper or fastest");
                return refuse(error).await;
            }
        },
    };
    let released: HashSet<i64> = state.db.jobs().await?.iter().map(|j| j.id).collect();
    let jobs: Vec<i64> = fields
        .iter()
        .filter(|(k, _)| k == "job")
        .filter_map(|(_, v)| v.parse().ok())
        .filter(|j| released.contains(j))
        .collect();
    let audit = Record::new(&person.author(), Action::CellChanged, &name).with(serde_json::json!({
        "cell": cell,
        "policy": policy.name(),
        "jobs": jobs,
    }));
    state
        .db
        .save_cell(cell, &name, &jobs, policy, &audit)
        .await?;
    state.cells.reload(cell).await;
    Ok(back())
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct ActorInput {
    actor: String,
    kind: String,
    name: String,
}

async fn put_actor(
    State(state): State<AppState>,
    person: Person,
    KnownCell(cell): KnownCell,
    Form(input): Form<ActorInput>,
) -> Result<Response, WebError> {
    let cell = cell.id;
    let actor = input.actor.trim().to_string();
    let error = if actor.is_empty() {
        "actor: give the actor an id, as the jobs name it (e.g. panda)".to_string()
    } else if let Some(problem) = actor_id_problem(&actor) {
        format!("actor: the id '{actor}' {problem}")
    } else if let Some(problem) = name_problem(&input.name) {
        format!("name: {problem}")
    } else {
        String::new()
    };
    if !error.is_empty() {
        return page(&state, error, StatusCode::UNPROCESSABLE_ENTITY).await;
    }
    let Some(kind) = ActorKind::named(&input.kind) else {
        let error = "kind: an actor is human or robot";
        return page(&state, error.into(), StatusCode::UNPROCESSABLE_ENTITY).await;
    };
    let name = match input.name.trim() {
        "" => actor.clone(),
        name => name.to_string(),
    };
    let audit = Record::new(
        &person.author(),
        Action::ActorPut,
        format!("cell {cell} {actor}"),
    )
    .with(serde_json::json!({ "cell": cell, "actor": actor, "kind": kind.as_str(), "name": name }));
    state
        .db
        .put_cell_actor(cell, (&actor, kind, &name), &audit)
        .await?;
    state.cells.reload(cell).await;
    Ok(back())
}

async fn remove_actor(
    State(state): State<AppState>,
    person: Person,
    KnownCell(cell): KnownCell,
    ActorId(actor): ActorId,
) -> Result<Response, WebError> {
    let cell = cell.id;
    let audit = Record::new(
        &person.author(),
        Action::ActorRemoved,
        format!("cell {cell} {actor}"),
    )
    .with(serde_json::json!({ "cell": cell, "actor": actor }));
    state.db.remove_cell_actor(cell, &actor, &audit).await?;
    state.cells.reload(cell).await;
    Ok(back())
}
