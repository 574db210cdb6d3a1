//! The pages: `/` lists the cells, `/cells/{cell}/hmi` is the station screen (its live part
//! comes from static/hmi.js over the HMI WebSocket), and the 404 of a path no route has.

use askama::Template;
use axum::extract::{Query, State};
use axum::response::Html;
use serde::Deserialize;

use super::AppState;
use super::error::WebError;
use super::identity::access::Station;
use super::identity::gate::Refusal;
use super::paths::KnownCell;
use crate::core::scheduler::Run;
use crate::db::orders::OrderRow;
use crate::floor::help::HelpReason;
use crate::web::identity::rules::{Routes, Rule};

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/", Rule::Person, index)
        .get("/cells/{cell}/hmi", Rule::Station, hmi)
}

pub(crate) struct CellItem {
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

pub(crate) struct Choice {
    pub id: i64,
    pub name: String,
    /// The robots the job cannot be finished without, space-separated: the start form
    /// warns when one of them is not connected.
    pub needs: String,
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
    /// How long a new instruction shows before its Done counts.
    confirm_ms: u128,
    /// The operator signed in at this station; "" for none (the sign-in shows).
    operator: String,
    /// Why the last sign-in was refused, if it was.
    refused: String,
    jobs: Vec<Choice>,
    /// The work orders the station may build for (docs/plant.md).
    orders: Vec<OrderRow>,
    /// The reasons for a call for help: (sent, shown).
    help_reasons: Vec<(&'static str, &'static str)>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct HmiQuery {
    /// `unknown` or `wait`, after a refused sign-in (with `minutes` to wait).
    refused: String,
    minutes: u64,
}

/// The station screen: the badge or PIN sign-in when nobody is signed in here, else the
/// operator's work.
#[tracing::instrument(skip_all)]
async fn hmi(
    State(state): State<AppState>,
    KnownCell(cell): KnownCell,
    station: Station,
    Query(query): Query<HmiQuery>,
) -> Result<Html<String>, WebError> {
    let mut jobs = Vec::new();
    for j in state.db.offered_jobs(cell.id).await? {
        let job = state.db.job_version(j.version_id).await?;
        jobs.push(Choice {
            id: j.id,
            name: j.name,
            needs: job
                .map(|job| Run::robots_needed(&job).join(" "))
                .unwrap_or_default(),
        });
    }
    let refused = match query.refused.as_str() {
        "" => String::new(),
        "wait" => Refusal::TooMany(query.minutes.max(1)).to_string(),
        _ => Refusal::Code.to_string(),
    };
    let page = HmiPage {
        cell: cell.id,
        name: cell.name(),
        heartbeat_ms: state.heartbeat.as_millis(),
        silence_ms: state.silence.as_millis(),
        confirm_ms: state.confirm_after.as_millis(),
        operator: station.operator.map(|o| o.name).unwrap_or_default(),
        refused,
        jobs,
        orders: state.db.open_orders(cell.id).await?,
        help_reasons: HelpReason::ALL.map(|r| (r.name(), r.words())).to_vec(),
    };
    Ok(Html(page.render()?))
}

pub(crate) async fn not_found() -> WebError {
    WebError::NotFound("There is no such page.".to_string())
}
