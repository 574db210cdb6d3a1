//! Tandem: operator guidance for human-robot collaborative assembly cells.
//!
//! A guided tour:
//! - [`core`] is the pure heart: the job model, precedence formulas, validation, the
//!   AND/OR analysis, the online scheduler and its recovery, and the run simulator. It never
//!   touches a socket, a clock or a database.
//! - [`cli`] is the command line around it (`tandem check`, `tandem simulate`, ...).
//! - [`export`] draws a job's AND/OR graph as SVG and writes it as Graphviz DOT.

pub mod cli;
pub mod core;
pub mod export;
