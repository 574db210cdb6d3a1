//! `/audit` (supervisors and admins): who changed what, when, newest first, 50 a page,
//! filtered by account, action and days; `/audit.csv` holds every row the filters select,
//! each field escaped, and text a spreadsheet would run as a formula kept as text.

use askama::Template;
use axum::extract::{Query, State};
use axum::response::{Html, IntoResponse, Response};
use serde::{Deserialize, Serialize};

use super::AppState;
use super::error::WebError;
use super::identity::rules::{Routes, Rule};
use super::review::api::csv_response;
use super::review::listing::day_range;
use crate::auth::role::Role;
use crate::db::audit::{Action, AuditQuery, AuditRow};
use crate::export::csv;
use crate::floor::clock::PlantClock;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/audit", Rule::Role(Role::Supervisor), page)
        .get("/audit.csv", Rule::Export(Role::Supervisor), export)
}

const PAGE: i64 = 50;

/// The filters as the query string gives them, all optional.
#[derive(Debug, Default, Deserialize)]
#[serde(default)]
pub(crate) struct AuditParams {
    pub account: String,
    pub action: String,
    pub from: String,
    pub to: String,
    pub page: String,
}

impl AuditParams {
    fn query(&self, clock: &PlantClock) -> Result<AuditQuery, WebError> {
        let action = match self.action.trim() {
            "" => None,
            name => Some(Action::named(name).ok_or_else(|| {
                WebError::BadRequest(format!("There is no action '{name}' in the audit trail."))
            })?),
        };
        let (from, until) = day_range(clock, Some(&self.from), Some(&self.to))?;
        let account = Some(self.account.trim().to_string()).filter(|a| !a.is_empty());
        Ok(AuditQuery {
            account,
            action,
            from,
            until,
        })
    }

    fn page(&self) -> Result<i64, WebError> {
        match self.page.trim() {
            "" => Ok(1),
            n => n.parse::<i64>().ok().filter(|n| *n >= 1).ok_or_else(|| {
                WebError::BadRequest(format!("The page must be a number from 1, not '{n}'."))
            }),
        }
    }

    /// The same filters, for the export link and the pages' links.
    fn query_string(&self) -> String {
        let pairs = [
            ("account", self.account.trim()),
            ("action", self.action.trim()),
            ("from", self.from.trim()),
            ("to", self.to.trim()),
        ];
        let given: Vec<_> = pairs.into_iter().filter(|(_, v)| !v.is_empty()).collect();
        serde_urlencoded::to_string(given).unwrap_or_default()
    }
}

/// One row as the page and the export write it.
#[derive(Debug, Serialize)]
pub(crate) struct Line {
    pub at: String,
    pub account: String,
    pub action: String,
    pub subject: String,
    pub details: String,
}

impl Line {
    fn of(row: AuditRow, clock: &PlantClock) -> Line {
        Line {
            at: clock.moment(row.at),
            account: row.account_name,
            action: row.action,
            subject: row.subject,
            details: row.details,
        }
    }
}

const COLUMNS: [&str; 5] = ["at", "account", "action", "subject", "details"];

#[derive(Template)]
#[template(path = "audit.html")]
struct AuditPage {
    lines: Vec<Line>,
    names: Vec<String>,
    actions: Vec<&'static str>,
    params: AuditParams,
    total: i64,
    page: i64,
    pages: i64,
    filters: String,
}

async fn page(
    State(state): State<AppState>,
    Query(params): Query<AuditParams>,
) -> Result<Html<String>, WebError> {
    let query = params.query(&state.clock)?;
    let page = params.page()?;
    let total = state.db.count_audit(&query).await?;
    let rows = state
        .db
        .audit(&query, Some((PAGE, (page - 1) * PAGE)))
        .await?;
    let page = AuditPage {
        lines: rows
            .into_iter()
            .map(|row| Line::of(row, &state.clock))
            .collect(),
        names: state.db.audit_names().await?,
        actions: Action::ALL.iter().map(|a| a.name()).collect(),
        filters: params.query_string(),
        params,
        total,
        page,
        pages: (total + PAGE - 1) / PAGE,
    };
    Ok(Html(page.render()?))
}

async fn export(
    State(state): State<AppState>,
    Query(params): Query<AuditParams>,
) -> Result<Response, WebError> {
    let rows = state.db.audit(&params.query(&state.clock)?, None).await?;
    let lines: Vec<Line> = rows
        .into_iter()
        .map(|row| Line::of(row, &state.clock))
        .collect();
    Ok(csv_response("audit.csv", csv(&COLUMNS, &lines)).into_response())
}
