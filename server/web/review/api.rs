//! The exports: `/runs.csv` and `/runs/{id}/tasks.csv` (the lists' filters apply), and the
//! same data as JSON under `/api/runs` and `/api/runs/{id}/tasks`. The column names are the
//! JSON field names, documented in docs/review.md; keep the three in step.

use axum::Json;
use axum::extract::{Query, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use serde_json::json;

use super::listing::{self, FilterParams, Filters, RunSummary};
use super::runs;
use crate::auth::role::Role;
use crate::core::job::ActorKind;
use crate::db::states::{ExecutionOutcome, FailureKind};
use crate::export::csv;
use crate::review::history::RunReview;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::RunId;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/runs.csv", Rule::Export(Role::Supervisor), runs_csv)
        .get(
            "/runs/{run}/tasks.csv",
            Rule::Export(Role::Supervisor),
            tasks_csv,
        )
        .get("/api/runs", Rule::Api(Role::Supervisor), runs_json)
        .get(
            "/api/runs/{run}/tasks",
            Rule::Api(Role::Supervisor),
            tasks_json,
        )
}

/// One task execution in the exports; times in seconds from the run's start.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub(crate) struct TaskExport {
    pub run: i64,
    pub instruction_id: String,
    pub task: String,
    pub actor: String,
    pub kind: ActorKind,
    pub recovery: bool,
    pub ready_s: f64,
    pub start_s: f64,
    pub end_s: Option<f64>,
    pub duration_s: Option<f64>,
    pub nominal_s: f64,
    pub outcome: ExecutionOutcome,
    pub error: Option<FailureKind>,
    pub note: Option<String>,
}

pub(crate) const RUN_COLUMNS: [&str; 21] = [
    "run",
    "cell",
    "job",
    "job_version",
    "operator",
    "operator_id",
    "level",
    "instructions",
    "policy",
    "outcome",
    "reason",
    "started_at",
    "ended_at",
    "makespan_s",
    "tasks",
    "failures",
    "recoveries",
    "h_idle",
    "r_idle",
    "c_act",
    "f_del",
];

pub(crate) const TASK_COLUMNS: [&str; 14] = [
    "run",
    "instruction_id",
    "task",
    "actor",
    "kind",
    "recovery",
    "ready_s",
    "start_s",
    "end_s",
    "duration_s",
    "nominal_s",
    "outcome",
    "error",
    "note",
];

fn tasks_of(review: &RunReview) -> Vec<TaskExport> {
    let round = |x: f64| (x * 1000.0).round() / 1000.0;
    review
        .tasks
        .iter()
        .map(|t| TaskExport {
            run: review.row.id,
            instruction_id: t.instruction_id.clone(),
            task: t.task.clone(),
            actor: t.actor.clone(),
            kind: t.kind,
            recovery: t.recovery,
            ready_s: round(t.ready),
            start_s: round(t.start),
            end_s: t.end.map(round),
            duration_s: t.end.map(|e| round(e - t.start)),
            nominal_s: t.nominal,
            outcome: t.outcome,
            error: t.error,
            note: t.note.clone(),
        })
        .collect()
}

pub(crate) fn csv_response(name: &str, body: String) -> Response {
    (
        [
            (header::CONTENT_TYPE, "text/csv; charset=utf-8".to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{name}\""),
            ),
        ],
        body,
    )
        .into_response()
}

async fn summaries(state: &AppState, params: &FilterParams) -> Result<Vec<RunSummary>, WebError> {
    let filters = Filters::parse(&state.clock, params)?;
    let listing = listing::list(&state.db, &filters, true).await?;
    Ok(listing
        .runs
        .iter()
        .map(|r| RunSummary::of(r, &state.clock))
        .collect())
}

#[tracing::instrument(skip_all)]
async fn runs_csv(
    State(state): State<AppState>,
    Query(params): Query<FilterParams>,
) -> Result<Response, WebError> {
    let rows = summaries(&state, &params).await?;
    Ok(csv_response("runs.csv", csv(&RUN_COLUMNS, &rows)))
}

#[tracing::instrument(skip_all)]
async fn runs_json(
    State(state): State<AppState>,
    Query(params): Query<FilterParams>,
) -> Result<Response, WebError> {
    let rows = summaries(&state, &params).await?;
    Ok(Json(json!({ "total": rows.len(), "runs": rows })).into_response())
}

#[tracing::instrument(skip_all)]
async fn tasks_csv(State(state): State<AppState>, id: RunId) -> Result<Response, WebError> {
    let review = runs::find(&state, &id).await?;
    let name = format!("run-{}-tasks.csv", review.row.id);
    Ok(csv_response(&name, csv(&TASK_COLUMNS, &tasks_of(&review))))
}

#[tracing::instrument(skip_all)]
async fn tasks_json(State(state): State<AppState>, id: RunId) -> Result<Response, WebError> {
    let review = runs::find(&state, &id).await?;
    let tasks = tasks_of(&review);
    Ok(Json(json!({ "run": review.row.id, "tasks": tasks })).into_response())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Row {
        who: String,
        note: String,
        delta: f64,
    }

    #[test]
    fn a_field_a_spreadsheet_would_run_as_a_formula_stays_text() {
        let rows = [Row {
            who: "=HYPERLINK(\"http://evil\",\"x\")".into(),
            note: "@SUM(A1), +1, -2".into(),
            delta: -0.5,
        }];
        let text = csv(&["who", "note", "delta"], &rows);
        let line = text.lines().nth(1).unwrap();
        assert_eq!(
            line,
            "\"'=HYPERLINK(\"\"http://evil\"\",\"\"x\"\")\",\"'@SUM(A1), +1, -2\",-0.5"
        );
    }
}
