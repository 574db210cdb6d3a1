//! `GET /jobs/{job}/compare?a=1&b=3`: any two versions of a job side by side, each change
//! a row with its value in the one and in the other ([`SideBySide`]). Without `a` and `b`,
//! the newest version against the one before. Reads only.

use askama::Template;
use axum::extract::{Query, State};
use axum::response::Html;
use serde::Deserialize;

use super::read_version;
use super::side_by_side::SideBySide;
use crate::auth::role::Role;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::JobId;

pub(crate) fn routes() -> Routes {
    Routes::new().get("/jobs/{job}/compare", Rule::Role(Role::Engineer), compare)
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct CompareQuery {
    a: Option<i64>,
    b: Option<i64>,
}

#[derive(Template)]
#[template(path = "job_compare.html")]
struct ComparePage {
    job_id: i64,
    name: String,
    numbers: Vec<i64>,
    a: i64,
    b: i64,
    side: SideBySide,
}

async fn compare(
    State(state): State<AppState>,
    JobId(job): JobId,
    Query(query): Query<CompareQuery>,
) -> Result<Html<String>, WebError> {
    // Newest first.
    let versions = state.db.versions(job).await?;
    let newest = versions
        .first()
        .ok_or_else(|| WebError::NotFound(format!("There is no job {job}.")))?;
    let b = query.b.unwrap_or(newest.version);
    let a = query.a.unwrap_or_else(|| (b - 1).max(1));
    let pick = |n: i64| {
        versions
            .iter()
            .find(|v| v.version == n)
            .cloned()
            .ok_or_else(|| WebError::NotFound(format!("Job {job} has no version {n}.")))
    };
    let (row_a, row_b) = (pick(a)?, pick(b)?);
    let numbers = versions.iter().rev().map(|v| v.version).collect();
    let page = state.heavy.run(move || {
        let (before, _) = read_version(&row_a)?;
        let (after, _) = read_version(&row_b)?;
        let page = ComparePage {
            job_id: job,
            name: after.name.clone(),
            numbers,
            a,
            b,
            side: SideBySide::new(
                (format!("Version {a}"), format!("Version {b}")),
                &before,
                &after,
            ),
        };
        Ok::<_, WebError>(page.render()?)
    });
    Ok(Html(page.await??))
}
