//! A version's page (its status, its tasks, its drawing and what changed since the previous
//! version) and its downloads: the job file as stored (which reads back as the same job),
//! the graph as Graphviz DOT and as SVG, and the planner's JSON instance (docs/planner.md).

use askama::Template;
use axum::extract::State;
use axum::http::header;
use axum::response::{Html, IntoResponse, Response};

use super::page::diff_lines;
use super::read_version;
use crate::auth::role::Role;
use crate::core::diff::diff;
use crate::core::planning;
use crate::db::states::VersionStatus;
use crate::db::versions::VersionRow;
use crate::export;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::{JobId, VersionNo};

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get(
            "/jobs/{job}/versions/{version}",
            Rule::Role(Role::Engineer),
            show,
        )
        .get(
            "/jobs/{job}/versions/{version}/job.toml",
            Rule::Export(Role::Engineer),
            toml,
        )
        .get(
            "/jobs/{job}/versions/{version}/graph.dot",
            Rule::Export(Role::Engineer),
            dot,
        )
        .get(
            "/jobs/{job}/versions/{version}/drawing.svg",
            Rule::Export(Role::Engineer),
            svg,
        )
        .get(
            "/jobs/{job}/versions/{version}/planner.json",
            Rule::Export(Role::Engineer),
            planner,
        )
        .post(
            "/jobs/{job}/versions/{version}/retire",
            Rule::Role(Role::Engineer),
            super::release::retire,
        )
}

#[derive(Template)]
#[template(path = "job_version.html")]
struct VersionPage {
    job_id: i64,
    name: String,
    version: i64,
    status: VersionStatus,
    previous: i64,
    changes: Vec<String>,
    tasks: Vec<(String, String, String, String)>,
    drawing: String,
}

/// The versions of the job and the one the path names.
pub(super) async fn find(
    state: &AppState,
    job: &JobId,
    version: &VersionNo,
) -> Result<(Vec<VersionRow>, VersionRow), WebError> {
    let versions = state.db.versions(job.0).await?;
    let row = versions
        .iter()
        .find(|v| v.version == version.0)
        .cloned()
        .ok_or_else(|| {
            WebError::NotFound(format!("Job {} has no version {}.", job.0, version.0))
        })?;
    Ok((versions, row))
}

async fn show(
    State(state): State<AppState>,
    job: JobId,
    version: VersionNo,
) -> Result<Html<String>, WebError> {
    let (versions, row) = find(&state, &job, &version).await?;
    let (job, _) = read_version(&row)?;
    let previous = versions
        .iter()
        .filter(|v| v.version < row.version)
        .max_by_key(|v| v.version);
    let changes = match previous {
        Some(p) => {
            let (before, _) = read_version(p)?;
            diff_lines(&diff(&before, &job))
        }
        None => Vec::new(),
    };
    let page = VersionPage {
        job_id: row.job_id,
        name: job.name.clone(),
        version: row.version,
        status: row.status,
        previous: previous.map_or(0, |p| p.version),
        changes,
        tasks: job
            .tasks
            .iter()
            .map(|t| {
                (
                    t.id.clone(),
                    t.description.clone(),
                    t.actor.clone(),
                    t.precedence.to_string(),
                )
            })
            .collect(),
        drawing: if job.tasks.is_empty() {
            String::new()
        } else {
            export::draw(&job)
        },
    };
    Ok(Html(page.render()?))
}

/// A file the browser saves rather than shows.
pub(super) fn download(kind: &'static str, name: String, body: String) -> Response {
    (
        [
            (header::CONTENT_TYPE, kind.to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{name}\""),
            ),
        ],
        body,
    )
        .into_response()
}

fn file_name(row: &VersionRow, name: &str, ext: &str) -> String {
    let stem: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    format!("{stem}-v{}.{ext}", row.version)
}

async fn toml(
    State(state): State<AppState>,
    job: JobId,
    version: VersionNo,
) -> Result<Response, WebError> {
    let (_, row) = find(&state, &job, &version).await?;
    let (job, _) = read_version(&row)?;
    let name = file_name(&row, &job.name, "toml");
    Ok(download(
        "application/toml; charset=utf-8",
        name,
        row.source,
    ))
}

async fn dot(
    State(state): State<AppState>,
    job: JobId,
    version: VersionNo,
) -> Result<Response, WebError> {
    let (_, row) = find(&state, &job, &version).await?;
    let (job, _) = read_version(&row)?;
    let name = file_name(&row, &job.name, "dot");
    Ok(download(
        "text/vnd.graphviz; charset=utf-8",
        name,
        export::dot(&job),
    ))
}

async fn svg(
    State(state): State<AppState>,
    job: JobId,
    version: VersionNo,
) -> Result<Response, WebError> {
    let (_, row) = find(&state, &job, &version).await?;
    let (job, _) = read_version(&row)?;
    Ok((
        [(header::CONTENT_TYPE, "image/svg+xml")],
        export::draw(&job),
    )
        .into_response())
}

async fn planner(
    State(state): State<AppState>,
    job: JobId,
    version: VersionNo,
) -> Result<Response, WebError> {
    let (_, row) = find(&state, &job, &version).await?;
    let (job, _) = read_version(&row)?;
    let name = file_name(&row, &job.name, "json");
    let instance = planning::instance(&job)
        .map_err(|refused| {
            WebError::Unprocessable(format!("No planning instance of this version: {refused}."))
        })?
        .to_json();
    Ok(download("application/json", name, instance))
}
