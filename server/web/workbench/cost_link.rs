//! A cost table linked to the job it is for (docs/workbench.md, "A cost table for a job"):
//! the cost table's page offers the jobs with a task of its actions ([`offers`]);
//! `POST /jobs/{job}/costs/proposal` shows what the table's cheapest agents as the actors
//! of the job's working version would change (a [`SideBySide`], like the comparison of two
//! versions); `POST /jobs/{job}/costs/confirm` saves it through [`apply`], as any edit. The
//! capability file travels with the forms (nothing is stored until the confirm), and its
//! table is worked out again each time, under the cost tables' bound.

use askama::Template;
use axum::Form;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Response};
use serde::Deserialize;

use super::apply::apply;
use super::capabilities::{Costed, costed};
use super::page::Extras;
use super::side_by_side::SideBySide;
use super::{Working, parse_opened, read_version, working};
use crate::auth::role::Role;
use crate::capability::Table;
use crate::capability::assignment::{self, Coverage, Proposal};
use crate::db::states::VersionStatus;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::JobId;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .post(
            "/jobs/{job}/costs/proposal",
            Rule::Role(Role::Engineer),
            propose,
        )
        .form_page(
            "/jobs/{job}/costs/proposal",
            Rule::Role(Role::Engineer),
            "/capabilities",
        )
        .post(
            "/jobs/{job}/costs/confirm",
            Rule::Role(Role::Engineer),
            confirm,
        )
        .form_page(
            "/jobs/{job}/costs/confirm",
            Rule::Role(Role::Engineer),
            "/jobs/{job}",
        )
}

/// A job the cost table's page offers: one with a task of the table's actions.
pub(crate) struct Offer {
    pub job_id: i64,
    pub name: String,
    pub version: i64,
    pub status: VersionStatus,
    pub coverage: Coverage,
}

/// The jobs whose working version has a task of `table`'s actions, by name.
pub(crate) async fn offers(state: &AppState, table: &Table) -> Result<Vec<Offer>, WebError> {
    let mut versions = Vec::new();
    for job in state.db.job_names().await? {
        if let Some(row) = state.db.working_version(job.id).await? {
            versions.push((job.name, row));
        }
    }
    let table = table.clone();
    state
        .heavy
        .run(move || {
            versions
                .into_iter()
                .filter_map(|(name, row)| {
                    // A stored version that does not read is logged there, and not offered.
                    let (job, _) = read_version(&row).ok()?;
                    let coverage = assignment::coverage(&table, &job);
                    (coverage.matched > 0).then_some(Offer {
                        job_id: row.job_id,
                        name,
                        version: row.version,
                        status: row.status,
                        coverage,
                    })
                })
                .collect()
        })
        .await
}

/// The proposal's and the confirm's form: the capability file, and the revision of the job
/// the proposal was made against (empty for a proposal).
#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct Linked {
    text: String,
    opened: String,
}

struct KeptRow {
    task: String,
    actor: String,
    reason: &'static str,
}

#[derive(Template)]
#[template(path = "cost_proposal.html")]
struct ProposalPage {
    job_id: i64,
    name: String,
    /// The version proposed against: "version 3 (draft, revision 5)".
    against: String,
    /// What a confirm saves: "revision 6 of draft version 3", or "draft version 4".
    makes: String,
    opened: String,
    text: String,
    /// The job was saved between the proposal and its confirm: this is the new proposal.
    stale: bool,
    refusals: Vec<String>,
    matched: usize,
    actions: usize,
    without_row: Vec<String>,
    side: SideBySide,
    kept: Vec<KeptRow>,
}

/// The page of the table's proposal for the working version `w` (its refusals instead
/// when there is none).
fn proposal_page(w: &Working, costed: &Costed, text: String, stale: bool) -> ProposalPage {
    let proposal: Result<Proposal, Vec<String>> =
        assignment::propose(&costed.cell, &costed.table, &w.job)
            .map_err(|refusals| refusals.iter().map(ToString::to_string).collect());
    let mut after = w.job.clone();
    if let Ok(p) = &proposal {
        p.apply(&mut after);
    }
    let version = w.row.version;
    let (against, makes) = if w.row.is_draft() {
        (
            format!("version {version} (draft, revision {})", w.row.revision),
            format!("revision {} of draft version {version}", w.row.revision + 1),
        )
    } else {
        (
            format!("version {version} ({})", w.row.status),
            format!("draft version {}", version + 1),
        )
    };
    let (coverage, kept) = match &proposal {
        Ok(p) => (Some(&p.coverage), p.kept.as_slice()),
        Err(_) => (None, &[][..]),
    };
    ProposalPage {
        job_id: w.job_id,
        name: w.job.name.clone(),
        against,
        makes,
        opened: w.opened(),
        text,
        stale,
        refusals: proposal.as_ref().err().cloned().unwrap_or_default(),
        matched: coverage.map_or(0, |c| c.matched),
        actions: coverage.map_or(0, |c| c.actions),
        without_row: coverage.map(|c| c.without_row.clone()).unwrap_or_default(),
        side: SideBySide::new(
            (
                format!("Version {version} now"),
                "With the cheapest agents".into(),
            ),
            &w.job,
            &after,
        ),
        kept: kept
            .iter()
            .map(|(task, why)| KeptRow {
                actor: w
                    .job
                    .task(task)
                    .map(|t| t.actor.clone())
                    .unwrap_or_default(),
                task: task.to_string(),
                reason: why.reason(),
            })
            .collect(),
    }
}

/// The page of the table's proposal for the job as it is now, rendered as heavy work (a
/// diff grows with the job). `status` unless there is no proposal (422).
async fn respond(
    state: &AppState,
    w: Working,
    costed: Costed,
    text: String,
    stale: bool,
    status: StatusCode,
) -> Result<Response, WebError> {
    state
        .heavy
        .run(move || {
            let page = proposal_page(&w, &costed, text, stale);
            let status = if page.refusals.is_empty() {
                status
            } else {
                StatusCode::UNPROCESSABLE_ENTITY
            };
            Ok((status, Html(page.render()?)).into_response())
        })
        .await?
}

#[tracing::instrument(skip_all)]
async fn propose(
    State(state): State<AppState>,
    JobId(job): JobId,
    Form(input): Form<Linked>,
) -> Result<Response, WebError> {
    let w = working(&state, job).await?;
    let costed = match costed(&state, input.text.clone()).await? {
        Ok(costed) => costed,
        Err(refused) => return Ok(refused),
    };
    respond(&state, w, costed, input.text, false, StatusCode::OK).await
}

#[tracing::instrument(skip_all)]
async fn confirm(
    State(state): State<AppState>,
    person: Person,
    JobId(job): JobId,
    Form(input): Form<Linked>,
) -> Result<Response, WebError> {
    let w = working(&state, job).await?;
    let costed = match costed(&state, input.text.clone()).await? {
        Ok(costed) => costed,
        Err(refused) => return Ok(refused),
    };
    if parse_opened(&input.opened) != Some((w.row.id, w.row.revision)) {
        let status = StatusCode::CONFLICT;
        return respond(&state, w, costed, input.text, true, status).await;
    }
    let proposal = assignment::propose(&costed.cell, &costed.table, &w.job);
    let proposal = match proposal {
        Ok(proposal) if !proposal.moves.is_empty() => proposal,
        // Refused, or nothing to change: the page says which; nothing is saved.
        _ => {
            let status = StatusCode::UNPROCESSABLE_ENTITY;
            return respond(&state, w, costed, input.text, false, status).await;
        }
    };
    let moves: Vec<String> = proposal
        .moves
        .iter()
        .map(|m| format!("{} to {}", m.task, m.to))
        .collect();
    let what = format!("actors from a cost table: {}", moves.join(", "));
    let edit = move |job: &mut _| {
        proposal.apply(job);
        Ok(())
    };
    apply(
        &state,
        (&person, &what),
        job,
        &input.opened,
        None,
        Extras::default(),
        edit,
    )
    .await
}
