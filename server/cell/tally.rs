//! The operator's executions in a live run, weighed as they end, so that the expertise
//! rule's figures are at hand when the run ends and are stored with its last event, instead
//! of being replayed from the log each time the rule looks. It weighs what the review of the
//! logged run weighs (`review::history::RunReview::record`), on the same clock: seconds from the
//! run's start, each execution from the event that dispatched it to the one that ended it.
//! A recovery task's failure is not counted against the operator: the path was the
//! scheduler's answer to a failure, and failing it holds the run for a supervisor.

use std::collections::HashMap;

use crate::core::expertise::{Attempt, Figures};
use crate::db::states::ExecutionOutcome;

#[derive(Debug, Clone, Default)]
pub(crate) struct Tally {
    /// The operator's running instructions: id -> (started, nominal, a recovery task).
    running: HashMap<String, (f64, f64, bool)>,
    ended: Vec<Attempt>,
}

impl Tally {
    /// An operator's task dispatched at `at` (s), with its nominal time; `recovery` for a
    /// task of a recovery path.
    pub(crate) fn started(&mut self, instruction_id: &str, at: f64, nominal: f64, recovery: bool) {
        self.running
            .insert(instruction_id.to_string(), (at, nominal, recovery));
    }

    /// An execution ended at `at` (s): done, failed or cancelled. Not the operator's: ignored.
    pub(crate) fn ended(&mut self, instruction_id: &str, outcome: ExecutionOutcome, at: f64) {
        let Some((start, nominal, recovery)) = self.running.remove(instruction_id) else {
            return;
        };
        match outcome {
            ExecutionOutcome::Done => self.ended.push(Attempt::Done {
                actual: at - start,
                nominal,
            }),
            ExecutionOutcome::Failed if !recovery => self.ended.push(Attempt::Failed),
            ExecutionOutcome::Failed | ExecutionOutcome::Running | ExecutionOutcome::Cancelled => {}
        }
    }

    pub(crate) fn figures(&self) -> Figures {
        Figures::of(self.ended.iter().copied())
    }
}
