//! The supervisor's review: completion logs (`/runs`, `/runs/{id}`), their CSV and JSON
//! exports, an operator's history (`/operators/{id}`) and the shift view (`/shifts`).
//! This module owns the filters the lists share and the error a bad filter gets; the
//! figures come from `review::history`, the SQL from `db::review` and `db::levels`.
//!
//! - [`listing`]: the filters and a page of run summaries. [`runs`]: the pages of runs.
//! - [`api`]: the same data as CSV and JSON. [`operators`]: history, level plot, override.
//! - [`shifts`]: a day per cell. [`dates`]: UTC days and moments.

pub mod api;
pub mod dates;
pub mod listing;
pub mod operators;
pub mod runs;
pub mod shifts;

use axum::Router;
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Response};

use super::AppState;
use super::error::WebError;

pub fn router() -> Router<AppState> {
    Router::new()
        .merge(runs::router())
        .merge(api::router())
        .merge(operators::router())
        .merge(shifts::router())
}

/// What a review request can fail with: bad input named to the person who typed it (400),
/// or the web side's error (404 page, hidden 500).
#[derive(Debug, thiserror::Error)]
pub enum ReviewError {
    #[error("{0}")]
    BadInput(String),
    #[error(transparent)]
    Web(#[from] WebError),
}

impl From<sqlx::Error> for ReviewError {
    fn from(err: sqlx::Error) -> Self {
        ReviewError::Web(WebError::Database(err))
    }
}

impl From<askama::Error> for ReviewError {
    fn from(err: askama::Error) -> Self {
        ReviewError::Web(WebError::Template(err))
    }
}

impl ReviewError {
    pub fn not_found(what: String) -> ReviewError {
        ReviewError::Web(WebError::NotFound(what))
    }
}

impl IntoResponse for ReviewError {
    fn into_response(self) -> Response {
        match self {
            ReviewError::BadInput(message) => {
                let page = format!(
                    "<!doctype html><title>Tandem: bad request</title><link rel=\"stylesheet\" href=\"/static/hmi.css\"><main class=\"page\"><h1>That request cannot be answered</h1><p id=\"problem\">{}</p><p><a href=\"/runs\">See all runs</a></p></main>",
                    escape(&message)
                );
                (StatusCode::BAD_REQUEST, Html(page)).into_response()
            }
            ReviewError::Web(err) => err.into_response(),
        }
    }
}

/// Text made safe to put in HTML.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A share as a percentage with one decimal.
pub fn percent(share: f64) -> String {
    format!("{:.1}%", share * 100.0)
}

/// Seconds with one decimal.
pub fn seconds(s: f64) -> String {
    format!("{s:.1} s")
}
