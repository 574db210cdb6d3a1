//! The page a browser that is not the cell's station gets for the station screen (and the
//! 403 its socket gets): what it is, and how to make it a station. An engineer or admin
//! signed in on the device gets the button that enrols it.

use askama::Template;
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Response};

use super::access::Caller;
use crate::auth::role::Role;
use crate::db::stations::StationRow;
use crate::web::AppState;

#[derive(Template)]
#[template(path = "not_a_station.html")]
struct NotAStation {
    cell: i64,
    name: String,
    /// The cell this device is a station of, when it is another's.
    elsewhere: Option<(i64, String)>,
    can_enrol: bool,
}

fn cell_name(state: &AppState, cell: i64) -> String {
    state
        .cells
        .get(cell)
        .map_or_else(|| format!("cell {cell}"), |c| c.name())
}

pub(crate) fn not_a_station(
    state: &AppState,
    caller: &Caller,
    station: Option<&StationRow>,
    cell: Option<i64>,
) -> Response {
    let cell = cell.unwrap_or_default();
    let page = NotAStation {
        cell,
        name: cell_name(state, cell),
        elsewhere: station.map(|s| (s.cell_id, cell_name(state, s.cell_id))),
        can_enrol: caller
            .person
            .as_ref()
            .is_some_and(|p| p.roles.allow(Role::Engineer)),
    };
    match page.render() {
        Ok(html) => (StatusCode::FORBIDDEN, Html(html)).into_response(),
        Err(err) => {
            tracing::error!(%err, "the not-a-station page cannot be made");
            (
                StatusCode::FORBIDDEN,
                "This device is not this cell's station.",
            )
                .into_response()
        }
    }
}
