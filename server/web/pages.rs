//! The pages: `/` lists the cells, `/cells/{cell}/hmi` is the station screen (its live part
//! comes from static/hmi.js over the HMI WebSocket), and the 404 of a path no route has.

use askama::Template;
use axum::extract::State;
use axum::response::Html;

use super::AppState;
use super::error::WebError;
use super::paths::KnownCell;
use crate::web::identity::rules::{Routes, Rule};

pub fn routes() -> Routes {
    Routes::new()
        .get("/", Rule::Person, index)
        .get("/cells/{cell}/hmi", Rule::Station, hmi)
}

pub struct CellItem {
    pub id: i64,
    pub name: String,
    pub status: String,
}

#[derive(Template)]
#[template(path = "index.html")]
struct IndexPage {
    cells: Vec<CellItem>,
}

#[tracing::instrument(skip_all)]
async fn index(State(state): State<AppState>) -> Result<Html<String>, WebError> {
    let cells = state
        .cells
        .all()
        .into_iter()
        .map(|c| {
            let snapshot = c.watch().borrow().clone();
            let status = match snapshot.run {
                Some(run) => format!("{}: {}", run.job, run.status),
                None => "no run yet".to_string(),
            };
            CellItem {
                id: c.id,
                name: c.name(),
                status,
            }
        })
        .collect();
    Ok(Html(IndexPage { cells }.render()?))
}

pub struct Choice {
    pub id: i64,
    pub name: String,
}

#[derive(Template)]
#[template(path = "hmi.html")]
struct HmiPage {
    cell: i64,
    name: String,
    /// The station's timings, the server's: how often it sends a heartbeat, and how long a
    /// silent connection lasts before it makes a new one.
    heartbeat_ms: u128,
    silence_ms: u128,
    operators: Vec<Choice>,
    jobs: Vec<Choice>,
}

#[tracing::instrument(skip_all)]
async fn hmi(
    State(state): State<AppState>,
    KnownCell(cell): KnownCell,
) -> Result<Html<String>, WebError> {
    let operators = state
        .db
        .operators()
        .await?
        .into_iter()
        .map(|o| Choice {
            id: o.id,
            name: o.name,
        })
        .collect();
    let jobs = state
        .db
        .offered_jobs(cell.id)
        .await?
        .into_iter()
        .map(|j| Choice {
            id: j.id,
            name: j.name,
        })
        .collect();
    let page = HmiPage {
        cell: cell.id,
        name: cell.name(),
        heartbeat_ms: state.heartbeat.as_millis(),
        silence_ms: state.silence.as_millis(),
        operators,
        jobs,
    };
    Ok(Html(page.render()?))
}

pub async fn not_found() -> WebError {
    WebError::NotFound("There is no such page.".to_string())
}
