//! `/shifts?date=YYYY-MM-DD&shift=NAME`: one shift on the floor, in the plant's shift hours
//! and time zone (docs/floor.md; the shift now without a date). Per cell: the runs started,
//! finished, their median cycle time, failures, the time runs stood still (blocked or
//! waiting for a supervisor), the calls for help with their response times, and the runs
//! that blocked or were aborted; per job: the products built against their orders. A run
//! and a call belong to the shift they started in; a night shift to the day it starts on.

use std::collections::BTreeMap;

use askama::Template;
use axum::extract::{Query, State};
use axum::response::Html;
use serde::Deserialize;

use super::seconds;
use crate::auth::role::Role;
use crate::core::expertise::median;
use crate::core::status::RunStatus;
use crate::db::help_calls::HelpCallRow;
use crate::db::now_ms;
use crate::db::review::RunQuery;
use crate::floor::clock::{PlantClock, ShiftOn};
use crate::review::history::{self, RunReview};
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::rules::{Routes, Rule};

pub(crate) fn routes() -> Routes {
    Routes::new().get("/shifts", Rule::Role(Role::Supervisor), shift)
}

#[derive(Debug, Deserialize)]
pub(crate) struct ShiftParams {
    pub date: Option<String>,
    pub shift: Option<String>,
}

pub(crate) struct Stopped {
    pub run: i64,
    pub status: RunStatus,
    pub reason: String,
    pub operator: String,
    pub job: String,
}

/// A call for help as the shift lists it.
pub(crate) struct CallLine {
    pub raised: String,
    pub reason: &'static str,
    pub note: String,
    pub raised_by: String,
    pub acknowledged: String,
    pub resolved: String,
}

pub(crate) struct CellShift {
    pub id: i64,
    pub name: String,
    pub runs: usize,
    pub finished: usize,
    pub median_cycle: String,
    pub failures: usize,
    /// Blocked or waiting for a supervisor, within the shift.
    pub stood_still: String,
    pub calls: Vec<CallLine>,
    /// Median time from a call to its acknowledgement, and to its resolution.
    pub median_answer: String,
    pub median_resolve: String,
    pub stopped: Vec<Stopped>,
}

/// A job's output in the shift.
pub(crate) struct JobShift {
    pub job: String,
    pub built: usize,
    pub median_cycle: String,
    pub orders: Vec<OrderShift>,
}

/// An order built in the shift: this shift's products, all of them, how many it asks for.
pub(crate) struct OrderShift {
    pub number: String,
    pub built_here: usize,
    pub built: i64,
    pub quantity: i64,
}

pub(crate) struct ShiftChoice {
    pub name: String,
    pub hours: String,
    pub chosen: bool,
}

#[derive(Template)]
#[template(path = "shift.html")]
struct ShiftPage {
    date: String,
    name: String,
    hours: String,
    zone: String,
    choices: Vec<ShiftChoice>,
    previous: String,
    next: String,
    cells: Vec<CellShift>,
    jobs: Vec<JobShift>,
}

/// The page of a shift: `/shifts?date=..&shift=..`.
fn link(clock: &PlantClock, shift: Option<ShiftOn>) -> String {
    shift.map_or_else(String::new, |s| {
        let query = [
            ("date", s.day.to_string()),
            ("shift", clock.shifts()[s.index].name.clone()),
        ];
        format!(
            "/shifts?{}",
            serde_urlencoded::to_string(query).unwrap_or_default()
        )
    })
}

/// The shift the query names, or the one now (the day's first when the hours leave now out).
fn chosen(clock: &PlantClock, params: &ShiftParams) -> Result<ShiftOn, WebError> {
    let given = |v: &Option<String>| {
        v.as_deref()
            .map(str::trim)
            .filter(|v| !v.is_empty())
            .map(str::to_string)
    };
    let day = match given(&params.date) {
        None => None,
        Some(text) => Some(text.parse::<jiff::civil::Date>().map_err(|_| {
            WebError::BadRequest(format!("date: a day written YYYY-MM-DD, not '{text}'."))
        })?),
    };
    let index = match given(&params.shift) {
        None => None,
        Some(name) => Some(
            clock
                .shifts()
                .iter()
                .position(|s| s.name == name)
                .ok_or_else(|| {
                    let names: Vec<&str> = clock.shifts().iter().map(|s| s.name.as_str()).collect();
                    WebError::BadRequest(format!(
                        "shift: '{name}' is not one of the plant's shifts ({}).",
                        names.join(", ")
                    ))
                })?,
        ),
    };
    let now = now_ms();
    let found = match (day, index) {
        (None, None) => clock
            .shift_at(now)
            .or_else(|| clock.shift_on(clock.date_of(now), 0)),
        (day, index) => clock.shift_on(
            day.unwrap_or_else(|| clock.date_of(now)),
            index.unwrap_or(0),
        ),
    };
    found.ok_or_else(|| WebError::BadRequest("The plant has no shift hours set.".into()))
}

async fn shift(
    State(state): State<AppState>,
    Query(params): Query<ShiftParams>,
) -> Result<Html<String>, WebError> {
    let clock = &state.clock;
    let on = chosen(clock, &params)?;
    let now = now_ms();
    let calls = state.db.help_calls_between(on.from, on.until).await?;
    let query = RunQuery {
        from: Some(on.from),
        until: Some(on.until),
        ..RunQuery::default()
    };
    let mut reviews = Vec::new();
    for row in state.db.review_runs(&query, None).await? {
        reviews.push(history::review_row(&state.db, row).await?);
    }
    let mut cells = Vec::new();
    for cell in state.db.cells().await? {
        let mine: Vec<&RunReview> = reviews
            .iter()
            .filter(|r| r.row.cell_id == cell.id)
            .collect();
        let their_calls: Vec<&HelpCallRow> =
            calls.iter().filter(|c| c.cell_id == cell.id).collect();
        cells.push(cell_shift(
            clock,
            (cell.id, cell.name),
            &mine,
            &their_calls,
            &on,
            now,
        ));
    }
    let shift = &clock.shifts()[on.index];
    let page = ShiftPage {
        date: on.day.to_string(),
        name: shift.name.clone(),
        hours: shift.hours(),
        zone: clock.zone_name().to_string(),
        choices: clock
            .shifts()
            .iter()
            .enumerate()
            .map(|(i, s)| ShiftChoice {
                name: s.name.clone(),
                hours: s.hours(),
                chosen: i == on.index,
            })
            .collect(),
        previous: link(clock, clock.neighbour(&on, false)),
        next: link(clock, clock.neighbour(&on, true)),
        jobs: job_shifts(&state, &reviews).await?,
        cells,
    };
    Ok(Html(page.render()?))
}

fn median_of(mut values: Vec<f64>) -> String {
    median(&mut values).map_or_else(|| "—".to_string(), seconds)
}

fn cell_shift(
    clock: &PlantClock,
    (id, name): (i64, String),
    reviews: &[&RunReview],
    calls: &[&HelpCallRow],
    on: &ShiftOn,
    now: i64,
) -> CellShift {
    let finished: Vec<_> = reviews
        .iter()
        .filter(|r| r.status == RunStatus::Finished)
        .collect();
    // Standing still is counted within the shift: a run that was still blocked at its end
    // counts up to then (or up to now).
    let stood_still: f64 = reviews
        .iter()
        .flat_map(|r| {
            let start = r.row.started_at;
            r.stopped.iter().map(move |&(from, until)| {
                let from = start + (from * 1000.0) as i64;
                let until = until.map_or(now, |u| start + (u * 1000.0) as i64);
                (until.min(on.until) - from.max(on.from)).max(0) as f64 / 1000.0
            })
        })
        .sum();
    let after = |at: Option<i64>, raised: i64| at.map(|at| (at - raised) as f64 / 1000.0);
    CellShift {
        id,
        name,
        runs: reviews.len(),
        finished: finished.len(),
        median_cycle: median_of(finished.iter().map(|r| r.fluency.makespan).collect()),
        failures: reviews.iter().map(|r| r.fluency.failures).sum(),
        stood_still: seconds(stood_still),
        median_answer: median_of(
            calls
                .iter()
                .filter_map(|c| after(c.acknowledged_at, c.raised_at))
                .collect(),
        ),
        median_resolve: median_of(
            calls
                .iter()
                .filter_map(|c| after(c.resolved_at, c.raised_at))
                .collect(),
        ),
        calls: calls
            .iter()
            .map(|c| {
                let step = |at: Option<i64>, by: &Option<String>, not_yet: &str| match (at, by) {
                    (Some(at), Some(by)) => {
                        format!(
                            "{by}, after {}",
                            seconds((at - c.raised_at) as f64 / 1000.0)
                        )
                    }
                    _ => not_yet.to_string(),
                };
                CallLine {
                    raised: clock.moment(c.raised_at),
                    reason: c.reason.words(),
                    note: c.note.clone().unwrap_or_default(),
                    raised_by: c.raised_by.clone(),
                    acknowledged: step(c.acknowledged_at, &c.acknowledged_by, "not yet"),
                    resolved: step(c.resolved_at, &c.resolved_by, "open"),
                }
            })
            .collect(),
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
    }
}

/// Each job's products built in the shift, with the orders they were built for.
async fn job_shifts(state: &AppState, reviews: &[RunReview]) -> Result<Vec<JobShift>, WebError> {
    let orders = state.db.orders().await?;
    let mut jobs: BTreeMap<&str, (Vec<f64>, BTreeMap<i64, usize>)> = BTreeMap::new();
    for r in reviews.iter().filter(|r| r.status == RunStatus::Finished) {
        let (cycles, by_order) = jobs.entry(&r.row.job).or_default();
        cycles.push(r.fluency.makespan);
        if let Some(order) = r.row.order_id {
            *by_order.entry(order).or_default() += 1;
        }
    }
    Ok(jobs
        .into_iter()
        .map(|(job, (cycles, by_order))| JobShift {
            job: job.to_string(),
            built: cycles.len(),
            median_cycle: median_of(cycles),
            orders: by_order
                .into_iter()
                .filter_map(|(id, built_here)| {
                    let order = orders.iter().find(|o| o.id == id)?;
                    Some(OrderShift {
                        number: order.number.clone(),
                        built_here,
                        built: order.built,
                        quantity: order.quantity,
                    })
                })
                .collect(),
        })
        .collect())
}
