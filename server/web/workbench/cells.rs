//! `/cells`: managing cells: a cell's name, which released jobs its station offers, how it
//! picks among ready tasks (its policy, read when a run starts), and its actors: operator
//! slots and robots with the token their driver must give in its hello. A cell added here
//! gets its task (and station) at once; a changed name or actor is told to the cell's task.

use std::collections::HashSet;

use askama::Template;
use axum::Form;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Redirect, Response};
use serde::Deserialize;

use crate::auth::role::Role;
use crate::core::policy::Policy;
use crate::db::workbench_cells::ActorTokenRow;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::{ActorId, KnownCell};

pub fn routes() -> Routes {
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
}

pub struct Offer {
    pub id: i64,
    pub name: String,
    pub offered: bool,
}

pub struct CellView {
    pub id: i64,
    pub name: String,
    pub policy: String,
    pub offers: Vec<Offer>,
    pub actors: Vec<ActorTokenRow>,
}

#[derive(Template)]
#[template(path = "cells.html")]
struct CellsPage {
    cells: Vec<CellView>,
    error: String,
}

async fn page(state: &AppState, error: String, status: StatusCode) -> Result<Response, WebError> {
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
            actors: state.db.actors_with_tokens(cell.id).await?,
        });
    }
    Ok((status, Html(CellsPage { cells, error }.render()?)).into_response())
}

async fn list(State(state): State<AppState>) -> Result<Response, WebError> {
    page(&state, String::new(), StatusCode::OK).await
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
    Form(input): Form<NewCell>,
) -> Result<Response, WebError> {
    let name = input.name.trim();
    if name.is_empty() {
        return page(
            &state,
            "name: give the cell a name".into(),
            StatusCode::UNPROCESSABLE_ENTITY,
        )
        .await;
    }
    let id = state.db.add_cell(name).await?;
    state.cells.open(id).await?;
    Ok(back())
}

/// The cell form: `name`, `policy`, and `job` once for each job offered.
async fn save(
    State(state): State<AppState>,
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
    state.db.rename_cell(cell, &name).await?;
    state.db.set_offered_jobs(cell, &jobs).await?;
    state.db.set_cell_policy(cell, policy).await?;
    state.cells.reload(cell).await;
    Ok(back())
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct ActorInput {
    actor: String,
    kind: String,
    name: String,
    token: String,
}

async fn put_actor(
    State(state): State<AppState>,
    KnownCell(cell): KnownCell,
    Form(input): Form<ActorInput>,
) -> Result<Response, WebError> {
    let cell = cell.id;
    let actor = input.actor.trim().to_string();
    let error = if actor.is_empty() || actor.contains(char::is_whitespace) {
        "actor: give the actor an id without spaces, as the jobs name it (e.g. panda)"
    } else if input.kind != "human" && input.kind != "robot" {
        "kind: an actor is human or robot"
    } else {
        ""
    };
    if !error.is_empty() {
        return page(&state, error.into(), StatusCode::UNPROCESSABLE_ENTITY).await;
    }
    let token = input.token.trim();
    let row = ActorTokenRow {
        name: if input.name.trim().is_empty() {
            actor.clone()
        } else {
            input.name.trim().to_string()
        },
        actor,
        token: (input.kind == "robot" && !token.is_empty()).then(|| token.to_string()),
        kind: input.kind,
    };
    state.db.put_cell_actor(cell, &row).await?;
    state.cells.reload(cell).await;
    Ok(back())
}

async fn remove_actor(
    State(state): State<AppState>,
    KnownCell(cell): KnownCell,
    ActorId(actor): ActorId,
) -> Result<Response, WebError> {
    let cell = cell.id;
    state.db.remove_cell_actor(cell, &actor).await?;
    state.cells.reload(cell).await;
    Ok(back())
}
