//! The supervisor's review: completion logs (`/runs`, `/runs/{id}`), their CSV and JSON
//! exports, an operator's history (`/operators/{id}`) and the shift view (`/shifts`).
//! This module owns how the pages write figures; the filters the lists share are
//! [`listing`]'s, the figures come from `review::history`, the SQL from `db::review` and
//! `db::levels`.
//!
//! - [`listing`]: the filters and a page of run summaries. [`runs`]: the pages of runs;
//!   [`resume`]: a run waiting for a supervisor, resumed from its page.
//! - [`api`]: the same data as CSV and JSON. [`operators`]: history, level plot, override.
//! - [`shifts`]: a shift per cell, in the plant's shift hours (`floor::clock`).

pub(crate) mod api;
pub(crate) mod listing;
pub(crate) mod operators;
pub(crate) mod resume;
pub(crate) mod runs;
pub(crate) mod shifts;

use crate::web::identity::rules::Routes;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .merge(runs::routes())
        .merge(resume::routes())
        .merge(api::routes())
        .merge(operators::routes())
        .merge(shifts::routes())
}

/// A share as a percentage with one decimal.
pub(crate) fn percent(share: f64) -> String {
    format!("{:.1}%", share * 100.0)
}

/// Seconds with one decimal.
pub(crate) fn seconds(s: f64) -> String {
    format!("{s:.1} s")
}
