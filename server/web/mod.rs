//! The HTTP side: one router per feature merged here, the state they share, and the
//! [`app::Application`] that binds a listener and serves them.
//!
//! - [`pages`]: the cell list and the station screen (askama templates); [`assets`]: the
//!   static files, built in.
//! - [`hmi`]: the station's WebSocket. [`robot`]: the robots' WebSocket. [`socket`]: the
//!   close codes both send a peer that breaks the socket's rules. [`media`]: the station's
//!   pictures and videos, uploaded and served.
//! - [`workbench`]: the engineer's pages: jobs, versions, cells, operators, cost tables.
//! - [`review`]: the supervisor's review: runs, their exports, operators' history, shifts.
//! - [`board`]: the supervisor's live board of every cell, and the calls for help.
//! - [`orders`]: work orders; [`trace`]: a product's record by its serial (docs/plant.md).
//! - [`error`]: the one error type, a page or JSON for each status, 5xx details logged.
//!   [`headers`]: the security headers on every response. [`heavy`]: the pages' heavy work,
//!   off the sockets' threads and bounded. [`unread_body`]: `Connection: close` on an
//!   answer that left the request's body unread.
//! - [`paths`]: what a path names (a job, a run, a cell, ...), as extractors.

pub(crate) mod account;
pub mod app;
pub(crate) mod assets;
pub(crate) mod audit;
pub(crate) mod board;
pub(crate) mod error;
pub mod headers;
pub(crate) mod heavy;
pub(crate) mod hmi;
pub mod identity;
pub(crate) mod media;
pub(crate) mod orders;
pub(crate) mod pages;
pub(crate) mod paths;
pub(crate) mod review;
pub(crate) mod robot;
pub(crate) mod sign_in;
pub(crate) mod socket;
pub(crate) mod station_actions;
pub(crate) mod stations;
pub(crate) mod trace;
pub(crate) mod unread_body;
pub(crate) mod users;
pub(crate) mod workbench;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use axum::middleware;
use tokio::sync::watch;

use self::identity::rules::Routes;
use crate::cell::Cells;
use crate::db::Db;
use crate::floor::clock::PlantClock;
use heavy::Heavy;

/// What every handler can reach.
#[derive(Clone)]
pub(crate) struct AppState {
    pub db: Db,
    pub cells: Cells,
    /// How often heartbeats go out to stations and robots.
    pub heartbeat: Duration,
    /// How long a robot or station may be silent before its connection counts as gone.
    pub silence: Duration,
    /// How long a new instruction shows on the station before its Done counts.
    pub confirm_after: Duration,
    /// Where `/static/` is served from; `None`: the files built into the binary.
    pub static_dir: Option<PathBuf>,
    /// Turns true when the server shuts down, so open WebSockets close.
    pub closing: watch::Receiver<bool>,
    /// The cost tables' reachability, kept for the server's life, and their bound.
    pub cost_tables: Arc<workbench::capabilities::CostTables>,
    /// The bound on the pages' heavy work, shared by every page.
    pub heavy: Heavy,
    /// Sign-ins and the sessions they leave (identity::gate).
    pub gate: identity::gate::Gate,
    /// The plant's time zone and shift hours: every page's times are in its zone.
    pub clock: PlantClock,
    /// The board's nominal cycle times of runs, worked out once each.
    pub nominals: Arc<board::nominal::Nominals>,
}

/// Every route of the server with its rule: the table docs/security.md lists.
pub fn routes(static_dir: Option<&Path>) -> Routes {
    Routes::new()
        .merge(pages::routes())
        .merge(assets::routes(static_dir))
        .merge(sign_in::routes())
        .merge(account::routes())
        .merge(users::routes())
        .merge(audit::routes())
        .merge(board::routes())
        .merge(stations::routes())
        .merge(hmi::routes())
        .merge(media::routes())
        .merge(robot::routes())
        .merge(review::routes().heavy())
        .merge(workbench::routes())
        .merge(orders::routes())
        .merge(trace::routes())
}

/// The server: every route behind its rule, the cross-site check in front of them all.
pub(crate) fn router(state: AppState) -> Router {
    let router = routes(state.static_dir.as_deref())
        .into_router(&state)
        .fallback(pages::not_found)
        .layer(middleware::from_fn_with_state(
            state.clone(),
            identity::cross_site::refuse_foreign,
        ))
        .layer(middleware::from_fn(error::faces))
        .layer(middleware::from_fn(unread_body::close_when_unread));
    headers::secured(router).with_state(state)
}
