//! The supervisor's floor (docs/floor.md): the plant's clock (its time zone and shift hours)
//! and the calls for help a station raises. The live board that shows them is `web::board`.
//!
//! - [`clock`]: times in the plant's zone, and which shift a moment belongs to.
//! - [`help`]: why a call for help is raised, and its note.

pub mod clock;
pub mod help;
