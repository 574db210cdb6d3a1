//! Capability-aware costs (docs/capabilities.md): how suitable each agent of a cell is for each
//! action of a job, from its skills, its reach and its fatigue, as the table an engineer
//! reviews before the planner allocates. Pure: models come in as text, positions as numbers.
//!
//! - [`file`]: the capability file (agents and actions) with every problem found;
//!   [`urdf`]: kinematic models, two of them built in (a Panda, a human's arms).
//! - [`kinematics`]: forward and inverse kinematics of a chain; [`reach`]: the dexterity
//!   index, cached; [`effort`]: the fatigue-recovery model.
//! - [`cost`]: the indices, the cost, and the table with its allocation; [`instance`]: the
//!   table as a planning instance, for the planner to allocate from; [`assignment`]: the
//!   table's cheapest agents proposed as a job's actors.
//! - [`generate`]: the costliest capability file within the limits, for benchmarks and tests.

pub(crate) mod assignment;
pub(crate) mod cost;
pub(crate) mod effort;
pub mod file;
pub mod generate;
pub(crate) mod instance;
pub(crate) mod kinematics;
pub(crate) mod math;
pub mod reach;
pub(crate) mod urdf;

pub use cost::{Capabilities, Table, table, table_on};
pub use reach::ReachCache;
