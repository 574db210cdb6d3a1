//! Tandem: operator guidance for human-robot collaborative assembly cells.
//!
//! A guided tour:
//! - [`core`] is the pure heart: the job model, precedence formulas, validation, the
//!   AND/OR analysis, the online scheduler and its recovery, and the run simulator. It never
//!   touches a socket, a clock or a database.
//! - [`planner`] is the team-level planner: optimal allocation of agents to the actions of
//!   an AND/OR graph for `step-max`, `makespan` or `total`, with the paper's A* as baseline.
//! - [`cli`] is the command line around it (`tandem check`, `tandem simulate`, ...).
//! - [`export`] draws a job's AND/OR graph and a run's timeline as SVG, and writes DOT.

pub mod cli;
pub mod core;
pub mod export;
pub mod planner;
