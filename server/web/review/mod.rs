//! The supervisor's review: completion logs (`/runs`, `/runs/{id}`), their CSV and JSON
//! exports, an operator's history (`/operators/{id}`) and the shift view (`/shifts`).
//! This module owns how the pages write figures; the filters the lists share are
//! [`listing`]'s, the figures come from `cell::history`, the SQL from `db::review` and
//! `db::levels`.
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

use crate::web::identity::rules::Routes;

pub fn routes() -> Routes {
    Routes::new()
        .merge(runs::routes())
        .merge(api::routes())
        .merge(operators::routes())
        .merge(shifts::routes())
}

/// A share as a percentage with one decimal.
pub fn percent(share: f64) -> String {
    format!("{:.1}%", share * 100.0)
}

/// Seconds with one decimal.
pub fn seconds(s: f64) -> String {
    format!("{s:.1} s")
}
