//! What the log tells after the fact, read from the database and worked out by the core:
//! a logged run made reviewable ([`history`]: its executions joined with the replay of its
//! events, the fluency metrics, the recovery paths) and the operator's level re-estimated
//! from their logged runs ([`levels`], the expertise rule of docs/expertise.md applied).
//!
//! It sits between `db` and the two that use it: the supervisor's pages (`web::review`)
//! and the cell runtime, which re-estimates a level when a run ends or starts. It is
//! neither SQL (that is `db`'s) nor a decision (that is the core's: `core::replay`,
//! `core::fluency`, `core::expertise`), and it holds no state, so it is not the cell's
//! either; it never writes a run, only the level changes the rule makes.

pub mod history;
pub mod levels;
