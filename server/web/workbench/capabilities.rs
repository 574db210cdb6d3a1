//! `/capabilities`: the capability-aware cost table (docs/capabilities.md) for a capability file
//! pasted into a form, prefilled with the reference cell. Each action's T, D, V and cost per
//! agent, its cheapest agent, or every problem of the file with its line. Models must be
//! built in: the page reads no files from the server's disk.

use std::sync::Mutex;

use askama::Template;
use axum::Form;
use axum::extract::State;
use axum::extract::rejection::FormRejection;
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Response};
use serde::Deserialize;

use super::problem_lines;
use super::versions::download;
use crate::auth::role::Role;
use crate::capability::{self, ReachCache, Table, file};
use crate::core::validate::Problem;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::rules::{Routes, Rule};

/// The reference cell, what the form holds when it opens.
const EXAMPLE: &str = include_str!("../../../examples/aluminium-structure.capabilities.toml");

/// The longest text worked out; the reference file is under 3 KiB.
const MAX_TEXT: usize = 256 * 1024;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/capabilities", Rule::Role(Role::Engineer), show)
        .post("/capabilities", Rule::Role(Role::Engineer), work_out)
        .post(
            "/capabilities/instance",
            Rule::Role(Role::Engineer),
            download_instance,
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
}

impl CapabilitiesPage {
    /// The form holding `text`, nothing worked out yet.
    fn new(text: String) -> CapabilitiesPage {
        CapabilitiesPage {
            text,
            problems: Vec::new(),
            table: None,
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

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct CapabilitiesInput {
    text: String,
}

fn too_long() -> Vec<String> {
    vec![format!(
        "the text is longer than {} KiB; a capability file describes one cell and one job",
        MAX_TEXT / 1024
    )]
}

#[tracing::instrument(skip_all)]
async fn work_out(
    State(state): State<AppState>,
    form: Result<Form<CapabilitiesInput>, FormRejection>,
) -> Result<Response, WebError> {
    match table_of(&state, form).await? {
        Ok((text, table)) => CapabilitiesPage {
            table: Some(view(&table)),
            ..CapabilitiesPage::new(text)
        }
        .respond(StatusCode::OK),
        Err(refused) => Ok(refused),
    }
}

/// The table as a planning instance (docs/capabilities.md), for `tandem plan FILE
/// --objective total`; a bad file gets the page with its problems.
#[tracing::instrument(skip_all)]
async fn download_instance(
    State(state): State<AppState>,
    form: Result<Form<CapabilitiesInput>, FormRejection>,
) -> Result<Response, WebError> {
    match table_of(&state, form).await? {
        Ok((_, table)) => Ok(download(
            "application/json",
            "capability-instance.json".into(),
            format!("{}\n", capability::instance::instance(&table).to_json()),
        )),
        Err(refused) => Ok(refused),
    }
}

/// The posted text and its table, or the page that refuses it.
async fn table_of(
    state: &AppState,
    form: Result<Form<CapabilitiesInput>, FormRejection>,
) -> Result<Result<(String, Table), Response>, WebError> {
    let text = match form {
        Ok(Form(input)) => input.text,
        // A body over axum's limit never reaches the form; it is too long all the same.
        Err(rejection) if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE => {
            return CapabilitiesPage::refused(String::new(), too_long())
                .respond(StatusCode::PAYLOAD_TOO_LARGE)
                .map(Err);
        }
        Err(rejection) => {
            let problem = format!("the form could not be read: {}", rejection.body_text());
            return CapabilitiesPage::refused(String::new(), vec![problem])
                .respond(rejection.status())
                .map(Err);
        }
    };
    if text.len() > MAX_TEXT {
        return CapabilitiesPage::refused(text, too_long())
            .respond(StatusCode::PAYLOAD_TOO_LARGE)
            .map(Err);
    }
    let reach = state.reach.clone();
    let input = text.clone();
    // Reachability is inverse kinematics at hundreds of poses: seconds of CPU that must
    // not stall the runtime's threads, which also serve the stations.
    match tokio::task::spawn_blocking(move || costs(&input, &reach)).await? {
        Ok(table) => Ok(Ok((text, table))),
        Err(problems) => CapabilitiesPage::refused(text, problem_lines(&problems))
            .respond(StatusCode::UNPROCESSABLE_ENTITY)
            .map(Err),
    }
}

/// Reads the file and works out its table with the server's reach cache (one table at a
/// time: they share it).
fn costs(text: &str, reach: &Mutex<ReachCache>) -> Result<Table, Vec<Problem>> {
    let capabilities = file::read(text, not_built_in)?;
    let mut cache = match reach.lock() {
        Ok(cache) => cache,
        // A table that panicked half way may have left the cache half filled. It is only a
        // cache: start it again rather than refuse every table until a restart.
        Err(poisoned) => {
            tracing::warn!("a cost table panicked earlier; the reach cache starts again");
            reach.clear_poison();
            let mut cache = poisoned.into_inner();
            *cache = ReachCache::default();
            cache
        }
    };
    Ok(capability::table(&capabilities, &mut cache))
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

    #[test]
    fn a_table_after_one_that_panicked_is_worked_out_with_a_fresh_cache() {
        let reach = Mutex::new(ReachCache::default());
        let panicked = std::thread::scope(|s| {
            s.spawn(|| {
                let _cache = reach.lock();
                panic!("a table panics while holding the cache");
            })
            .join()
        });
        assert!(panicked.is_err() && reach.is_poisoned());
        let table = costs(ONE_ACTION, &reach).expect("a table");
        assert_eq!(table.rows[0].agent, Some(0));
        assert!(!reach.is_poisoned());
    }
}
