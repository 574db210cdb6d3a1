//! `/shifts?date=YYYY-MM-DD`: a day on the floor per cell (UTC; today without a date): the
//! runs finished, their median cycle time, the failures, and the runs that blocked or were
//! aborted, with their reasons. A run belongs to the day it started.

use askama::Template;
use axum::extract::{Query, State};
use axum::response::Html;
use serde::Deserialize;

use super::{dates, seconds};
use crate::auth::role::Role;
use crate::core::status::RunStatus;
use crate::db::now_ms;
use crate::db::review::RunQuery;
use crate::review::history::{self, median};
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::rules::{Routes, Rule};

pub(crate) fn routes() -> Routes {
    Routes::new().get("/shifts", Rule::Role(Role::Supervisor), shift)
}

#[derive(Debug, Deserialize)]
pub(crate) struct ShiftParams {
    pub date: Option<String>,
}

pub(crate) struct Stopped {
    pub run: i64,
    pub status: RunStatus,
    pub reason: String,
    pub operator: String,
    pub job: String,
}

pub(crate) struct CellShift {
    pub id: i64,
    pub name: String,
    pub runs: usize,
    pub finished: usize,
    pub median_cycle: String,
    pub failures: usize,
    pub stopped: Vec<Stopped>,
}

#[derive(Template)]
#[template(path = "shift.html")]
struct ShiftPage {
    date: String,
    previous: String,
    next: String,
    cells: Vec<CellShift>,
}

async fn shift(
    State(state): State<AppState>,
    Query(params): Query<ShiftParams>,
) -> Result<Html<String>, WebError> {
    let day = match params
        .date
        .as_deref()
        .map(str::trim)
        .filter(|d| !d.is_empty())
    {
        None => dates::parse_day(&dates::day(now_ms())).unwrap_or(0),
        Some(text) => dates::parse_day(text).ok_or_else(|| {
            WebError::BadRequest(format!(
                "The date must be a day written YYYY-MM-DD, not '{text}'."
            ))
        })?,
    };
    let mut cells = Vec::new();
    for cell in state.db.cells().await? {
        let query = RunQuery {
            cell: Some(cell.id),
            from: Some(day),
            until: Some(day + dates::day_ms()),
            ..RunQuery::default()
        };
        let mut reviews = Vec::new();
        for row in state.db.review_runs(&query, None).await? {
            reviews.push(history::review_row(&state.db, row).await?);
        }
        let finished: Vec<_> = reviews
            .iter()
            .filter(|r| r.status == RunStatus::Finished)
            .collect();
        let mut cycles: Vec<f64> = finished.iter().map(|r| r.fluency.makespan).collect();
        cells.push(CellShift {
            id: cell.id,
            name: cell.name,
            runs: reviews.len(),
            finished: finished.len(),
            median_cycle: median(&mut cycles).map_or_else(|| "—".to_string(), seconds),
            failures: reviews.iter().map(|r| r.fluency.failures).sum(),
            stopped: reviews
                .iter()
                .filter(|r| matches!(r.status, RunStatus::Blocked | RunStatus::Aborted))
                .map(|r| Stopped {
                    run: r.row.id,
                    status: r.status,
                    reason: r
                        .reason
                        .clone()
                        .unwrap_or_else(|| "no reason given".to_string()),
                    operator: r.row.operator.clone(),
                    job: r.row.job.clone(),
                })
                .collect(),
        });
    }
    let page = ShiftPage {
        date: dates::day(day),
        previous: dates::day(day - dates::day_ms()),
        next: dates::day(day + dates::day_ms()),
        cells,
    };
    Ok(Html(page.render()?))
}
