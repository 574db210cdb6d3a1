//! The pure core: everything Tandem decides, with no I/O, no clock and no async in it.
//! The shell (command line, later the server) stamps time, persists and sends.
//!
//! - [`job`], [`precedence`], [`jobfile`], [`validate`]: what a job is, how it is written,
//!   and the rules a valid one obeys; [`intake`]: what a job must also meet to be saved
//!   (the id character set, the size limits); [`warnings`]: what in it does nothing;
//!   [`diff`]: what changed between two versions.
//! - [`graph`], [`minimal`], [`analysis`], [`ways`]: the AND/OR graph without what no
//!   minimal way of finishing needs, its alternatives and equivalent tasks, and which tasks
//!   a way of finishing still needs.
//! - [`scheduler`], [`recovery`], [`policy`]: the online scheduler, event in, decisions
//!   out (`readiness`: which pending tasks may start); which ready task goes first; [`hold`]: a run waiting for a supervisor. [`status`]: a run's status and an instruction's
//!   kind as the screen and the review name them. [`presence`]: the grace period of an
//!   actor that leaves while its task runs, a timer the shell is asked to keep.
//! - [`sim`]: a discrete-event run on nominal durations; [`replay`]: a logged run replayed
//!   for review (when each task became ready); [`generate`]: jobs of any size.
//! - [`serial`]: the serial number a job asks of each product it builds.
//! - [`fluency`]: the fluency metrics of a run; [`expertise`]: the rule that moves an
//!   operator's level from their logged runs.

pub(crate) mod analysis;
pub(crate) mod diff;
pub mod expertise;
pub mod fluency;
pub mod generate;
pub(crate) mod graph;
pub mod hold;
pub mod intake;
pub mod job;
pub mod jobfile;
pub(crate) mod minimal;
pub(crate) mod planning;
pub mod policy;
pub mod precedence;
pub(crate) mod presence;
mod readiness;
pub mod recovery;
pub(crate) mod replay;
pub mod scheduler;
pub mod serial;
pub mod sim;
pub mod status;
pub mod timings;
pub mod validate;
pub(crate) mod warnings;
pub(crate) mod ways;
mod ways_exact;
