//! A product's trace by its serial number (docs/plant.md), for supervisors: every run that built it, oldest
//! first, with its work order, job version, cell, operator account, robots, and every task
//! with its actor, times, outcome, error and note, recovery tasks marked, and how the run
//! ended (an abort's reason). `/trace/{serial}` is the printable page, `/trace/{serial}/
//! steps.csv` the same steps as CSV (escaped against formulas), `/api/trace/{serial}` JSON.

use askama::Template;
use axum::Json;
use axum::extract::{Query, State};
use axum::response::{Html, IntoResponse, Redirect, Response};
use serde::{Deserialize, Serialize};
use serde_json::json;

use super::AppState;
use super::error::WebError;
use super::identity::rules::{Routes, Rule};
use super::paths::Serial;
use super::review::api::csv_response;
use crate::auth::role::Role;
use crate::core::job::ActorKind;
use crate::export::csv;
use crate::review::history::{self, RunReview};

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/trace", Rule::Role(Role::Supervisor), find)
        .get("/trace/{serial}", Rule::Role(Role::Supervisor), page)
        .get(
            "/trace/{serial}/steps.csv",
            Rule::Export(Role::Supervisor),
            steps_csv,
        )
        .get("/api/trace/{serial}", Rule::Api(Role::Supervisor), api)
}

/// One run of the product.
#[derive(Debug, Clone, Serialize)]
struct TracedRun {
    run: i64,
    order: Option<String>,
    cell: String,
    job: String,
    job_version: i64,
    operator: String,
    level: i64,
    robots: Vec<String>,
    /// ms since the epoch, UTC.
    started_at: i64,
    ended_at: Option<i64>,
    outcome: String,
    reason: Option<String>,
    steps: Vec<Step>,
}

/// One task execution; times in seconds from the run's start.
#[derive(Debug, Clone, Serialize)]
struct Step {
    serial: String,
    run: i64,
    order: Option<String>,
    task: String,
    actor: String,
    kind: ActorKind,
    recovery: bool,
    start_s: f64,
    end_s: Option<f64>,
    duration_s: Option<f64>,
    outcome: String,
    error: Option<String>,
    note: Option<String>,
    instruction_id: String,
}

const STEP_COLUMNS: [&str; 14] = [
    "serial",
    "run",
    "order",
    "task",
    "actor",
    "kind",
    "recovery",
    "start_s",
    "end_s",
    "duration_s",
    "outcome",
    "error",
    "note",
    "instruction_id",
];

fn traced(serial: &str, order: Option<String>, review: RunReview) -> TracedRun {
    let round = |x: f64| (x * 1000.0).round() / 1000.0;
    let row = &review.row;
    let steps = review
        .tasks
        .iter()
        .map(|t| Step {
            serial: serial.to_string(),
            run: row.id,
            order: order.clone(),
            task: t.task.clone(),
            actor: t.actor.clone(),
            kind: t.kind,
            recovery: t.recovery,
            start_s: round(t.start),
            end_s: t.end.map(round),
            duration_s: t.end.map(|e| round(e - t.start)),
            outcome: t.outcome.to_string(),
            error: t.error.map(|e| e.to_string()),
            note: t.note.clone(),
            instruction_id: t.instruction_id.clone(),
        })
        .collect();
    TracedRun {
        run: row.id,
        order,
        cell: row.cell.clone(),
        job: row.job.clone(),
        job_version: row.version,
        operator: row.operator.clone(),
        level: row.level,
        robots: review
            .actors
            .iter()
            .filter(|(_, kind)| *kind == ActorKind::Robot)
            .map(|(actor, _)| actor.clone())
            .collect(),
        started_at: row.started_at,
        ended_at: row.ended_at,
        outcome: review.status.to_string(),
        reason: review.reason.clone(),
        steps,
    }
}

/// Every run of the serial, or the 404 when none built it.
async fn trace(state: &AppState, serial: &Serial) -> Result<Vec<TracedRun>, WebError> {
    let mut runs = Vec::new();
    for found in state.db.serial_runs(&serial.0).await? {
        if let Some(review) = history::review(&state.db, found.run).await? {
            runs.push(traced(&serial.0, found.order, review));
        }
    }
    if runs.is_empty() {
        return Err(serial.missing());
    }
    Ok(runs)
}

#[derive(Deserialize)]
struct Find {
    #[serde(default)]
    serial: String,
}

/// The search box's answer: the serial's trace.
async fn find(Query(find): Query<Find>) -> Response {
    let serial = find.serial.trim();
    if serial.is_empty() {
        return Redirect::to("/runs").into_response();
    }
    let path: String = url_segment(serial);
    Redirect::to(&format!("/trace/{path}")).into_response()
}

/// A serial as one path segment (percent-encoded but for letters, digits and `-._~`).
fn url_segment(text: &str) -> String {
    text.bytes()
        .map(|b| match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' => {
                (b as char).to_string()
            }
            _ => format!("%{b:02X}"),
        })
        .collect()
}

struct RunView {
    run: TracedRun,
    started: String,
    ended: String,
}

#[derive(Template)]
#[template(path = "trace.html")]
struct TracePage {
    serial: String,
    link: String,
    runs: Vec<RunView>,
}

async fn page(State(state): State<AppState>, serial: Serial) -> Result<Response, WebError> {
    let runs = trace(&state, &serial)
        .await?
        .into_iter()
        .map(|run| RunView {
            started: state.clock.moment(run.started_at),
            ended: run
                .ended_at
                .map_or_else(|| "not yet".into(), |at| state.clock.moment(at)),
            run,
        })
        .collect();
    let page = TracePage {
        link: url_segment(&serial.0),
        serial: serial.0,
        runs,
    };
    Ok(Html(page.render()?).into_response())
}

async fn steps_csv(State(state): State<AppState>, serial: Serial) -> Result<Response, WebError> {
    let steps: Vec<Step> = trace(&state, &serial)
        .await?
        .into_iter()
        .flat_map(|r| r.steps)
        .collect();
    let name = format!("trace-{}.csv", url_segment(&serial.0));
    Ok(csv_response(&name, csv(&STEP_COLUMNS, &steps)))
}

async fn api(State(state): State<AppState>, serial: Serial) -> Result<Response, WebError> {
    let runs = trace(&state, &serial).await?;
    Ok(Json(json!({ "serial": serial.0, "runs": runs })).into_response())
}
