//! `GET /jobs/{job}/compare?a=1&b=3`: any two versions of a job side by side, each change
//! a row with its value in the one and in the other (`core::diff`). Without `a` and `b`,
//! the newest version against the one before. Reads only.

use askama::Template;
use axum::extract::{Query, State};
use axum::response::Html;
use serde::Deserialize;

use super::read_version;
use crate::auth::role::Role;
use crate::core::diff::{Diff, diff};
use crate::core::job::Job;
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

/// One row of the comparison: what, its value in version a, its value in version b.
struct Row {
    what: String,
    a: String,
    b: String,
}

#[derive(Template)]
#[template(path = "job_compare.html")]
struct ComparePage {
    job_id: i64,
    name: String,
    numbers: Vec<i64>,
    a: i64,
    b: i64,
    rows: Vec<Row>,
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
            rows: rows(&before, &after, &diff(&before, &after)),
        };
        Ok::<_, WebError>(page.render()?)
    });
    Ok(Html(page.await??))
}

/// The diff as rows side by side; an added or removed task shows its description on the
/// side that has it.
fn rows(before: &Job, after: &Job, diff: &Diff) -> Vec<Row> {
    let described = |job: &Job, id: &str| {
        job.task(id)
            .map(|t| t.description.clone())
            .or_else(|| job.template(id).map(|t| t.description.clone()))
            .unwrap_or_default()
    };
    let mut rows: Vec<Row> = diff
        .job
        .iter()
        .map(|c| Row {
            what: format!("job {}", c.field),
            a: c.before.clone(),
            b: c.after.clone(),
        })
        .collect();
    rows.extend(diff.removed.iter().map(|id| Row {
        what: id.clone(),
        a: described(before, id),
        b: "(not in this version)".into(),
    }));
    rows.extend(diff.added.iter().map(|id| Row {
        what: id.clone(),
        a: "(not in this version)".into(),
        b: described(after, id),
    }));
    for t in &diff.changed {
        rows.extend(t.fields.iter().map(|c| Row {
            what: format!("{} {}", t.id, c.field),
            a: c.before.clone(),
            b: c.after.clone(),
        }));
    }
    rows
}
