//! The HTTP side: one router per feature merged here, the state they share, and the
//! [`app::Application`] that binds a listener and serves them.
//!
//! - [`pages`]: the cell list and the station screen (askama templates).
//! - [`hmi`]: the station's WebSocket. [`robot`]: the robots' WebSocket.
//! - [`workbench`]: the engineer's pages: jobs, versions, cells, operators, cost tables.
//! - [`error`]: the one error type, a 404 page or a 500 that hides its details.
//! - [`review`]: the supervisor's review: runs, their exports, operators' history, shifts.

pub mod app;
pub mod error;
pub mod hmi;
pub mod pages;
pub mod review;
pub mod robot;
pub mod workbench;

use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use tokio::sync::watch;

use crate::cell::Cells;
use crate::db::Db;

/// What every handler can reach.
#[derive(Clone)]
pub struct AppState {
    pub db: Db,
    pub cells: Cells,
    /// How often heartbeats go out; a robot silent for three of them has left.
    pub heartbeat: Duration,
    /// Turns true when the server shuts down, so open WebSockets close.
    pub closing: watch::Receiver<bool>,
    /// The cost tables' reachability, kept for the server's life, and their bound.
    pub cost_tables: Arc<workbench::capabilities::CostTables>,
}

/// Every route of the server.
pub fn router(state: AppState) -> Router {
    Router::new()
        .merge(pages::router())
        .merge(hmi::router())
        .merge(robot::router())
        .merge(review::router())
        .merge(workbench::router())
        .fallback(pages::not_found)
        .with_state(state)
}
