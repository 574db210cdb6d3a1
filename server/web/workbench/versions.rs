//! A version's page (its status, its tasks, its drawing and what changed since the previous
//! version) and its downloads: the job file as stored (which reads back as the same job),
//! the graph as Graphviz DOT and as SVG, and the planner's JSON instance (docs/planner.md).

use askama::Template;
use axum::extract::{Query, State};
use axum::http::{StatusCode, header};
use axum::response::{Html, IntoResponse, Response};
use serde::Deserialize;

use super::page::{diff_lines, run_by};
use super::read_version;
use crate::auth::role::Role;
use crate::core::diff::diff;
use crate::core::planning;
use crate::db::states::VersionStatus;
use crate::db::versions::VersionRow;
use crate::export::{self, Markup};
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
        .form_page(
            "/jobs/{job}/versions/{version}/retire",
            Rule::Role(Role::Engineer),
            "/jobs/{job}/versions/{version}",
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
    drawing: Markup,
    /// The cells that run this version, "" when none does.
    run_by: String,
    extras: VersionExtras,
}

/// What the version page shows besides the version.
#[derive(Default)]
pub(super) struct VersionExtras {
    /// Opened right after its release: say what was released and offer the next steps.
    pub released_now: bool,
    /// The copy form's name as typed, and its mistake.
    pub copy_name: String,
    pub copy_error: String,
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct VersionQuery {
    released: Option<String>,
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
    Query(query): Query<VersionQuery>,
) -> Result<Response, WebError> {
    let extras = VersionExtras {
        released_now: query.released.is_some(),
        ..VersionExtras::default()
    };
    version_response(&state, (&job, &version), extras, StatusCode::OK).await
}

/// The version page of `job`'s `version`, with `extras`.
pub(super) async fn version_response(
    state: &AppState,
    (job, version): (&JobId, &VersionNo),
    mut extras: VersionExtras,
    status: StatusCode,
) -> Result<Response, WebError> {
    let (versions, row) = find(state, job, version).await?;
    let offered_by = state.db.cells_offering(job.0).await?;
    let run_by = run_by(&versions, row.version, &offered_by);
    extras.released_now &= row.status == VersionStatus::Released;
    let previous = versions
        .into_iter()
        .filter(|v| v.version < row.version)
        .max_by_key(|v| v.version);
    let page = state.heavy.run(move || {
        let mut page = version_page(&row, previous.as_ref())?;
        if extras.copy_name.is_empty() {
            extras.copy_name = format!("{} (copy)", page.name);
        }
        page.run_by = run_by;
        page.extras = extras;
        Ok::<_, WebError>(page.render()?)
    });
    Ok((status, Html(page.await??)).into_response())
}

/// The version page: read both versions, what changed, the drawing (heavy work).
fn version_page(row: &VersionRow, previous: Option<&VersionRow>) -> Result<VersionPage, WebError> {
    let (job, _) = read_version(row)?;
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
            Markup::default()
        } else {
            export::draw(&job)
        },
        run_by: String::new(),
        extras: VersionExtras::default(),
    };
    Ok(page)
}

/// A file the browser saves rather than shows.
pub(super) fn download(
    kind: &'static str,
    name: String,
    body: impl Into<axum::body::Body>,
) -> Response {
    (
        [
            (header::CONTENT_TYPE, kind.to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{name}\""),
            ),
        ],
        body.into(),
    )
        .into_response()
}

pub(super) fn file_name(row: &VersionRow, name: &str, ext: &str) -> String {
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
    let (name, source) = state
        .heavy
        .run(move || {
            let (job, _) = read_version(&row)?;
            Ok::<_, WebError>((file_name(&row, &job.name, "toml"), row.source))
        })
        .await??;
    Ok(download("application/toml; charset=utf-8", name, source))
}

async fn dot(
    State(state): State<AppState>,
    job: JobId,
    version: VersionNo,
) -> Result<Response, WebError> {
    let (_, row) = find(&state, &job, &version).await?;
    let (name, dot) = state
        .heavy
        .run(move || {
            let (job, _) = read_version(&row)?;
            Ok::<_, WebError>((file_name(&row, &job.name, "dot"), export::dot(&job)))
        })
        .await??;
    Ok(download("text/vnd.graphviz; charset=utf-8", name, dot))
}

async fn svg(
    State(state): State<AppState>,
    job: JobId,
    version: VersionNo,
) -> Result<Response, WebError> {
    let (_, row) = find(&state, &job, &version).await?;
    let drawing = state
        .heavy
        .run(move || Ok::<_, WebError>(export::draw(&read_version(&row)?.0)))
        .await??;
    let svg = [(header::CONTENT_TYPE, "image/svg+xml")];
    Ok((svg, drawing.into_string()).into_response())
}

async fn planner(
    State(state): State<AppState>,
    job: JobId,
    version: VersionNo,
) -> Result<Response, WebError> {
    let (_, row) = find(&state, &job, &version).await?;
    let (name, instance) = state
        .heavy
        .run(move || {
            let (job, _) = read_version(&row)?;
            let instance = planning::instance(&job).map_err(|refused| {
                WebError::Unprocessable(format!("No planning instance of this version: {refused}."))
            })?;
            Ok::<_, WebError>((file_name(&row, &job.name, "json"), instance.to_json()))
        })
        .await??;
    Ok(download("application/json", name, instance))
}
