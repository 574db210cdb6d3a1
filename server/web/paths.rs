//! What a path names, as extractors: a handler takes a [`JobId`], [`RunId`],
//! [`OperatorId`], [`VersionNo`], a task's or actor's id, or the [`KnownCell`] itself,
//! never a string it parses. An id that is not a number is a 404 page from here, in one
//! wording ("There is no job 'x'."), and so is a cell the server does not run, on a GET
//! and a POST alike. Each route names its parameter after what it is: `/jobs/{job}`,
//! `/runs/{run}`, `/operators/{operator}`, `/cells/{cell}`, `.../versions/{version}`,
//! `.../tasks/{task}`, `.../templates/{template}`, `.../actors/{actor}`.

use std::str::FromStr;

use axum::extract::{FromRequestParts, RawPathParams};
use axum::http::request::Parts;

use super::AppState;
use super::error::WebError;
use crate::cell::CellHandle;

/// The parameter `name` of the path, read as a `T`; a 404 naming `what` when it is not one.
async fn segment<S: Send + Sync, T: FromStr>(
    parts: &mut Parts,
    state: &S,
    name: &str,
    what: &str,
) -> Result<T, WebError> {
    let no_page = || WebError::NotFound("There is no such page.".to_string());
    let params = RawPathParams::from_request_parts(parts, state)
        .await
        .map_err(|_| no_page())?;
    let Some((_, text)) = params.iter().find(|(key, _)| *key == name) else {
        // A route without the parameter its handler asks for: a bug the tests catch.
        tracing::error!(path = %parts.uri.path(), param = name, "no such path parameter");
        return Err(no_page());
    };
    text.parse().map_err(|_| no_such(what, &text))
}

/// The 404 for a path id: one that does not read, or one that reads well but names nothing.
fn no_such(what: &str, id: &dyn std::fmt::Display) -> WebError {
    WebError::NotFound(format!("There is no {what} '{id}'."))
}

macro_rules! path_id {
    ($(#[$doc:meta])* $name:ident($type:ty), $param:literal, $what:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, PartialEq, Eq)]
        pub(crate) struct $name(pub(crate) $type);

        impl<S: Send + Sync> FromRequestParts<S> for $name {
            type Rejection = WebError;

            async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, WebError> {
                segment(parts, state, $param, $what).await.map($name)
            }
        }
    };
}

path_id!(
    /// `{job}`: a job's id.
    JobId(i64), "job", "job"
);
path_id!(
    /// `{version}`: a version's number within its job (1, 2, ...).
    VersionNo(i64), "version", "version"
);
path_id!(
    /// `{run}`: a run's id.
    RunId(i64), "run", "run"
);
path_id!(
    /// `{operator}`: an operator's id.
    OperatorId(i64), "operator", "operator"
);
path_id!(
    /// `{call}`: a call for help's id.
    CallId(i64), "call", "call for help"
);
path_id!(
    /// `{task}`: a task's id within its job.
    TaskId(String), "task", "task"
);
path_id!(
    /// `{template}`: a recovery template's id within its job.
    TemplateId(String), "template", "recovery template"
);
path_id!(
    /// `{actor}`: an actor's id within its cell.
    ActorId(String), "actor", "actor"
);

path_id!(
    /// `{account}`: an account's id.
    AccountId(i64), "account", "account"
);
path_id!(
    /// `{station}`: an enrolled station's id.
    StationId(i64), "station", "station"
);
path_id!(
    /// `{token}`: one of an account's API tokens, by id.
    TokenId(i64), "token", "API token"
);

path_id!(
    /// `{order}`: a work order, by the plant's number for it.
    OrderNumber(String), "order", "work order"
);
path_id!(
    /// `{serial}`: a product's serial number.
    Serial(String), "serial", "serial number"
);

impl OrderNumber {
    /// The order, or the 404 naming its number.
    pub(crate) async fn find(
        &self,
        state: &AppState,
    ) -> Result<crate::db::orders::OrderRow, WebError> {
        state
            .db
            .order_by_number(&self.0)
            .await?
            .ok_or_else(|| no_such("work order", &self.0))
    }
}

impl Serial {
    /// The 404 for a serial no run has built.
    pub(crate) fn missing(&self) -> WebError {
        no_such("product with serial number", &self.0)
    }
}

impl RunId {
    /// The 404 for a run id that names no run.
    pub(crate) fn missing(&self) -> WebError {
        no_such("run", &self.0)
    }
}

impl OperatorId {
    /// The 404 for an operator id that names no operator.
    pub(crate) fn missing(&self) -> WebError {
        no_such("operator", &self.0)
    }
}

/// `{cell}`: a cell the server runs, as the handle of its task.
#[derive(Debug, Clone)]
pub(crate) struct KnownCell(pub CellHandle);

impl FromRequestParts<AppState> for KnownCell {
    type Rejection = WebError;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, WebError> {
        let id: i64 = segment(parts, state, "cell", "cell").await?;
        state
            .cells
            .get(id)
            .map(KnownCell)
            .ok_or_else(|| WebError::NotFound(format!("There is no cell '{id}'.")))
    }
}
