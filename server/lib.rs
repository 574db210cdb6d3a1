//! Tandem: operator guidance for human-robot collaborative assembly cells.
//!
//! A guided tour:
//! - [`core`] is the pure heart: the job model, precedence formulas, validation, the
//!   AND/OR analysis, the online scheduler and its recovery, and the run simulator. It never
//!   touches a socket, a clock or a database.
//! - [`planner`] is the team-level planner: optimal allocation of agents to the actions of
//!   an AND/OR graph for `step-max`, `makespan` or `total`, with the paper's A* as baseline.
//! - [`capability`] works out each agent's cost for each action from its skills, reach and
//!   fatigue (docs/capabilities.md), the table an engineer reviews before the planner allocates.
//! - [`export`] draws a job's AND/OR graph and a run's timeline as SVG, and writes DOT.
//! - [`cli`] is the command line around it (`tandem check`, `tandem simulate`, `tandem
//!   serve`, `tandem panda`, ...).
//! - [`protocol`] is the wire format of the robot and HMI WebSockets, shared by the server
//!   and the simulated Panda.
//! - [`auth`] is who may do what, the parts without the web: roles, credentials and how
//!   they are stored, limits on guessing, a station's inactivity clock (docs/security.md).
//! - [`db`] is the task database (SQLite): the only place with SQL.
//! - [`cell`] is the cell runtime: one task per cell owns its run, logs each event, then
//!   tells the screen and the robots.
//! - [`review`] is what the log tells afterwards: a logged run made reviewable, and the
//!   operator's level re-estimated from their runs.
//! - [`web`] is the HTTP side: pages, WebSockets, the `Application` that serves them.
//! - [`settings`] is what the server runs with: every setting's default, read over by
//!   `tandem.toml`, the environment and the flags.
//! - [`plant`] is Tandem in the plant: work orders, serial numbers, a product's trace, and
//!   the run events published to the plant's MQTT broker.
//! - [`floor`] is the supervisor's floor: the plant's time zone and shift hours, and the
//!   calls for help from the stations.
//! - [`panda`] is the simulated Franka Panda, a WebSocket client like a real robot driver.
//!
//! The public surface is what the binary, the integration tests and the benches use; the
//! rest is `pub(crate)`, and `unreachable_pub` (Cargo.toml) warns of a `pub` that no one
//! outside can reach.

pub mod auth;
pub mod capability;
pub mod cell;
pub mod cli;
pub mod core;
pub mod db;
pub mod export;
pub mod floor;
pub mod panda;
pub mod planner;
pub mod plant;
pub mod protocol;
pub mod review;
pub mod settings;
pub mod web;
