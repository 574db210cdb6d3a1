//! `/capabilities`: the capability-aware cost table (docs/capabilities.md) for a capability file
//! pasted into a form, prefilled with the reference cell. Each action's T, D, V and cost per
//! agent, its cheapest agent, or every problem of the file with its line. Models must be
//! built in: the page reads no files from the server's disk. Tables are worked out off the
//! async threads, a few at once ([`CostTables`]); beyond that the page says to try again.
//! Below a table, the jobs it can be for ([`super::cost_link`]).

use std::sync::Arc;

use askama::Template;
use axum::extract::{Request, State};
use axum::http::{StatusCode, header};
use axum::response::{Html, IntoResponse, Response};
use tokio::sync::Semaphore;

use super::capability_form::posted_text;
use super::cost_link::{Offer, offers};
use super::problem_lines;
use super::versions::download;
use crate::auth::role::Role;
use crate::capability::{self, Capabilities, ReachCache, Table, file};
use crate::core::validate::Problem;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::rules::{Routes, Rule};

/// The reference cell, what the form holds when it opens.
const EXAMPLE: &str = include_str!("../../../examples/aluminium-structure.capabilities.toml");

/// The longest text worked out; the reference file is under 3 KiB.
const MAX_TEXT: usize = 256 * 1024;

/// Tables worked out at once at most. One at the file limits keeps every core busy for
/// seconds, and the cells' stations and robots are served from those cores; a burst of
/// requests is told to come back rather than queued, so it cannot line up minutes of work.
const TABLES_AT_ONCE: usize = 2;

/// What the cost tables share for the server's life: the reachability worked out (a
/// second table of the same cell reuses it; it costs seconds), and the permits to work one
/// out.
pub(crate) struct CostTables {
    reach: ReachCache,
    permits: Arc<Semaphore>,
}

impl Default for CostTables {
    fn default() -> CostTables {
        CostTables {
            reach: ReachCache::default(),
            permits: Arc::new(Semaphore::new(TABLES_AT_ONCE)),
        }
    }
}

/// A capability file read, and its table.
pub(crate) struct Costed {
    pub cell: Capabilities,
    pub table: Table,
}

/// How a request for a table ended.
enum Outcome {
    Table(Costed),
    Refused(Vec<Problem>),
    /// As many tables as allowed are being worked out.
    Busy,
}

impl CostTables {
    /// Reads `text` and works out its table on a blocking thread, holding a permit until
    /// it is done (even if the browser has gone meanwhile).
    async fn work_out(self: &Arc<CostTables>, text: String) -> Result<Outcome, WebError> {
        let Ok(permit) = self.permits.clone().try_acquire_owned() else {
            return Ok(Outcome::Busy);
        };
        let tables = self.clone();
        let outcome = tokio::task::spawn_blocking(move || {
            let _permit = permit;
            match file::read(&text, not_built_in) {
                Ok(cell) => Outcome::Table(Costed {
                    table: capability::table(&cell, &tables.reach),
                    cell,
                }),
                Err(problems) => Outcome::Refused(problems),
            }
        });
        Ok(outcome.await?)
    }
}

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/capabilities", Rule::Role(Role::Engineer), show)
        .post("/capabilities", Rule::Role(Role::Engineer), work_out)
        .post(
            "/capabilities/instance",
            Rule::Role(Role::Engineer),
            download_instance,
        )
        .form_page(
            "/capabilities/instance",
            Rule::Role(Role::Engineer),
            "/capabilities",
        )
}

pub(crate) struct EntryView {
    pub complexity: &'static str,
    pub dexterity: String,
    /// "–" where V is not defined (the agent cannot do the action).
    pub effort: String,
    pub cost: String,
    pub cheapest: bool,
}

pub(crate) struct RowView {
    pub action: String,
    pub entries: Vec<EntryView>,
    /// The cheapest agent's id; None when no agent can do the action.
    pub agent: Option<String>,
}

pub(crate) struct TableView {
    pub agents: Vec<String>,
    pub rows: Vec<RowView>,
}

#[derive(Template)]
#[template(path = "capabilities.html")]
struct CapabilitiesPage {
    /// What the form holds: the example, or the text submitted.
    text: String,
    problems: Vec<String>,
    table: Option<TableView>,
    /// As many tables as allowed are being worked out: try again.
    busy: bool,
    /// With a table: the jobs with a task of its actions, to propose its agents for.
    jobs: Vec<Offer>,
}

impl CapabilitiesPage {
    /// The form holding `text`, nothing worked out yet.
    fn new(text: String) -> CapabilitiesPage {
        CapabilitiesPage {
            text,
            problems: Vec::new(),
            table: None,
            busy: false,
            jobs: Vec::new(),
        }
    }

    fn refused(text: String, problems: Vec<String>) -> CapabilitiesPage {
        CapabilitiesPage {
            problems,
            ..CapabilitiesPage::new(text)
        }
    }

    fn respond(&self, status: StatusCode) -> Result<Response, WebError> {
        Ok((status, Html(self.render()?)).into_response())
    }
}

async fn show() -> Result<Response, WebError> {
    CapabilitiesPage::new(EXAMPLE.to_string()).respond(StatusCode::OK)
}

fn too_long() -> Vec<String> {
    vec![format!(
        "the text is longer than {} KiB; a capability file describes one cell and one job",
        MAX_TEXT / 1024
    )]
}

#[tracing::instrument(skip_all)]
async fn work_out(State(state): State<AppState>, request: Request) -> Result<Response, WebError> {
    let text = match posted(request).await? {
        Ok(text) => text,
        Err(refused) => return Ok(refused),
    };
    let costed = match costed(&state, text.clone()).await? {
        Ok(costed) => costed,
        Err(refused) => return Ok(refused),
    };
    let jobs = offers(&state, &costed.table).await?;
    CapabilitiesPage {
        table: Some(view(&costed.table)),
        jobs,
        ..CapabilitiesPage::new(text)
    }
    .respond(StatusCode::OK)
}

/// The table as a planning instance (docs/capabilities.md), for `tandem plan FILE
/// --objective total`; a bad file gets the page with its problems.
#[tracing::instrument(skip_all)]
async fn download_instance(
    State(state): State<AppState>,
    request: Request,
) -> Result<Response, WebError> {
    let text = match posted(request).await? {
        Ok(text) => text,
        Err(refused) => return Ok(refused),
    };
    match costed(&state, text).await? {
        Ok(Costed { table, .. }) => Ok(download(
            "application/json",
            "capability-instance.json".into(),
            format!("{}\n", capability::instance::instance(&table).to_json()),
        )),
        Err(refused) => Ok(refused),
    }
}

/// The posted text, or the page that refuses the request.
async fn posted(request: Request) -> Result<Result<String, Response>, WebError> {
    match posted_text(request).await {
        Ok(text) => Ok(Ok(text)),
        // A body over axum's limit never reaches the form; it is too long all the same.
        Err((StatusCode::PAYLOAD_TOO_LARGE, _)) => {
            CapabilitiesPage::refused(String::new(), too_long())
                .respond(StatusCode::PAYLOAD_TOO_LARGE)
                .map(Err)
        }
        Err((status, problem)) => CapabilitiesPage::refused(String::new(), vec![problem])
            .respond(status)
            .map(Err),
    }
}

/// The file `text` read and its table worked out, or this page refusing it (its problems,
/// too long, or busy), the text kept in the form.
pub(crate) async fn costed(
    state: &AppState,
    text: String,
) -> Result<Result<Costed, Response>, WebError> {
    if text.len() > MAX_TEXT {
        return CapabilitiesPage::refused(text, too_long())
            .respond(StatusCode::PAYLOAD_TOO_LARGE)
            .map(Err);
    }
    // Reachability is inverse kinematics at hundreds of poses: seconds of CPU that must
    // not stall the runtime's threads, which also serve the stations.
    match state.cost_tables.work_out(text.clone()).await? {
        Outcome::Table(costed) => Ok(Ok(costed)),
        Outcome::Refused(problems) => CapabilitiesPage::refused(text, problem_lines(&problems))
            .respond(StatusCode::UNPROCESSABLE_ENTITY)
            .map(Err),
        Outcome::Busy => {
            let page = CapabilitiesPage {
                busy: true,
                ..CapabilitiesPage::new(text)
            };
            let retry = [(header::RETRY_AFTER, "5")];
            Ok(Err((
                StatusCode::SERVICE_UNAVAILABLE,
                retry,
                Html(page.render()?),
            )
                .into_response()))
        }
    }
}

/// The page's answer for a model that is not built in. The cache is keyed by model name,
/// which is sound only because every name means the same built-in model.
fn not_built_in(name: &str) -> Result<String, String> {
    Err(format!(
        "{name} is not a built-in model; this page reads no model files, use one of {}",
        file::built_in_names()
    ))
}

fn view(table: &Table) -> TableView {
    TableView {
        agents: table.agents.clone(),
        rows: table
            .rows
            .iter()
            .map(|row| RowView {
                action: row.action.clone(),
                entries: row
                    .entries
                    .iter()
                    .enumerate()
                    .map(|(i, entry)| {
                        let shown = entry.shown();
                        EntryView {
                            complexity: shown.complexity,
                            dexterity: shown.dexterity,
                            effort: shown.effort.unwrap_or_else(|| "–".into()),
                            cost: shown.cost,
                            cheapest: row.agent == Some(i),
                        }
                    })
                    .collect(),
                agent: row.agent.and_then(|i| table.agents.get(i).cloned()),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE_ACTION: &str = "[[agent]]\nid = \"panda\"\nkind = \"robot\"\nmodel = \"panda\"\nbase = [0.0, 0.0, 0.9]\nskills = [\"place\"]\n\n[[action]]\nid = \"place\"\nskill = \"place\"\nposition = [0.5, 0.0, 1.0]\ntime = 10\n";

    #[tokio::test]
    async fn a_table_beyond_those_being_worked_out_is_told_to_wait_and_then_is_worked_out() {
        let tables = Arc::new(CostTables::default());
        let held = tables
            .permits
            .clone()
            .try_acquire_many_owned(TABLES_AT_ONCE as u32)
            .expect("every permit");
        let busy = tables.work_out(ONE_ACTION.into()).await.expect("an answer");
        assert!(matches!(busy, Outcome::Busy));
        drop(held);
        match tables.work_out(ONE_ACTION.into()).await.expect("an answer") {
            Outcome::Table(costed) => assert_eq!(costed.table.rows[0].agent, Some(0)),
            _ => panic!("a table once a permit is free"),
        }
        assert_eq!(
            tables.permits.available_permits(),
            TABLES_AT_ONCE,
            "the permit goes back"
        );
    }
}
