//! The engineer's workbench: author, check, release and version jobs in the browser,
//! manage the cells and operators that run them, and review what each agent would cost
//! for each action. Server-rendered pages that work without JavaScript; every form posts,
//! and a good post that changes something redirects back (post/redirect/get).
//!
//! - [`jobs`]: the job list, a new job; [`import`]: import of a job file or archive.
//! - [`page`]: the job page (task table, drawing, forms, try-it panel) and its view model.
//! - [`forms`]: reading the task, template and actor forms into the job model, each
//!   mistake named by field.
//! - [`edits`]: the edits themselves (add, change, move, duplicate, delete), all through
//!   [`apply`], which checks the revision the engineer opened and the job's rules before
//!   anything is stored. [`release`]: releasing a draft, retiring a version.
//! - [`versions`]: a version's page (what changed since the previous) and its downloads;
//!   [`compare`]: any two versions side by side ([`side_by_side`], a diff as rows);
//!   [`copy`]: a new job from a version;
//!   [`undo`]: a draft's last edit undone;
//!   [`bundle`]: a version with its pictures and videos as one archive, and its import.
//! - [`trial`]: the "try it" simulation. [`cells`], [`operators`]: management pages;
//!   [`robot_tokens`]: a robot's credential on `/cells`.
//! - [`capabilities`]: the capability-aware cost table of a pasted or uploaded capability
//!   file ([`capability_form`]); [`cost_link`]: its cheapest agents proposed as a job's
//!   actors, saved as an edit once confirmed.

pub(crate) mod apply;
pub(crate) mod bundle;
pub(crate) mod capabilities;
pub(crate) mod capability_form;
pub(crate) mod cells;
pub(crate) mod compare;
pub(crate) mod copy;
pub(crate) mod cost_link;
pub(crate) mod edits;
pub(crate) mod forms;
pub(crate) mod import;
pub(crate) mod jobs;
pub(crate) mod operators;
pub(crate) mod page;
pub(crate) mod release;
pub(crate) mod robot_tokens;
pub(crate) mod side_by_side;
pub(crate) mod trial;
pub(crate) mod undo;
pub(crate) mod versions;

use axum::response::{IntoResponse, Redirect, Response};

use super::AppState;
use super::error::WebError;
use crate::core::job::Job;
use crate::core::jobfile;
use crate::core::validate::Problem;
use crate::db::versions::VersionRow;
use crate::web::identity::rules::Routes;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .merge(jobs::routes())
        .merge(import::routes())
        .merge(edits::routes())
        .merge(versions::routes())
        .merge(compare::routes())
        .merge(copy::routes())
        .merge(undo::routes())
        .merge(bundle::routes())
        .merge(cells::routes())
        .merge(robot_tokens::routes())
        .merge(operators::routes())
        .merge(capabilities::routes())
        .merge(cost_link::routes())
}

/// The version a job page edits, read into the job model.
#[derive(Clone)]
pub(crate) struct Working {
    pub job_id: i64,
    pub row: VersionRow,
    pub job: Job,
    /// The rules the job still breaks (a draft may have no final task yet).
    pub problems: Vec<Problem>,
}

impl Working {
    /// The revision the page was opened at, sent back with every form.
    pub(crate) fn opened(&self) -> String {
        format!("{}:{}", self.row.id, self.row.revision)
    }
}

/// Parses the `opened` field of a form: "version id:revision".
pub(crate) fn parse_opened(text: &str) -> Option<(i64, i64)> {
    let (version, revision) = text.split_once(':')?;
    Some((version.trim().parse().ok()?, revision.trim().parse().ok()?))
}

/// A stored version's job. Stored text was checked when saved, so failing here is a bug.
pub(crate) fn read_version(row: &VersionRow) -> Result<(Job, Vec<Problem>), WebError> {
    jobfile::read_draft(&row.source).map_err(|problems| {
        tracing::error!(
            version = row.id,
            ?problems,
            "a stored job version cannot be read"
        );
        WebError::NotFound(format!(
            "Version {} of this job cannot be read; see the server log.",
            row.version
        ))
    })
}

/// The job's working version, read (and checked) as heavy work.
pub(crate) async fn working(state: &AppState, job_id: i64) -> Result<Working, WebError> {
    let row = state
        .db
        .working_version(job_id)
        .await?
        .ok_or_else(|| WebError::NotFound(format!("There is no job {job_id}.")))?;
    state
        .heavy
        .run(move || {
            let (job, problems) = read_version(&row)?;
            Ok(Working {
                job_id,
                row,
                job,
                problems,
            })
        })
        .await?
}

/// A file's problems as an engineer reads them: "line 10, column 1: A: actor: ...".
pub(crate) fn problem_lines(problems: &[Problem]) -> Vec<String> {
    problems
        .iter()
        .map(|p| match p.at {
            Some((line, column)) => {
                let mut p = p.clone();
                p.at = None;
                format!("line {line}, column {column}: {p}")
            }
            None => p.to_string(),
        })
        .collect()
}

/// Problems a draft may have while it is being built: they only stop a release.
pub(crate) fn only_stops_release(problem: &Problem) -> bool {
    problem.task.is_none() && problem.field.is_none()
}

pub(crate) fn to_job_page(job_id: i64) -> Response {
    Redirect::to(&format!("/jobs/{job_id}")).into_response()
}
