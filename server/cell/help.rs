//! The station's call for help (docs/floor.md): the operator raises it with a reason, a
//! supervisor acknowledges it (the station shows who is coming) and resolves it. The cell
//! keeps its one open call so that every screen of the cell shows it; each step is stored,
//! with its message for the plant's broker and its row in the audit trail, before the
//! screens are told.

use super::CellError;
use super::runtime::Cell;
use crate::core::scheduler::Status;
use crate::db::audit::{Action, Author, Record};
use crate::db::help_calls::{HelpCallRow, HelpStep, NewHelpCall};
use crate::db::now_ms;
use crate::floor::help::{self, HelpReason};
use crate::plant::messages;

impl Cell {
    pub(super) async fn call_help(
        &mut self,
        author: Author,
        reason: HelpReason,
        note: Option<String>,
    ) -> Result<(), CellError> {
        if self.help.is_some() {
            return Err(CellError::HelpOpen);
        }
        let note = help::note(note.as_deref()).map_err(CellError::BadHelp)?;
        let by = author.name.clone();
        let at = now_ms();
        let run = self
            .live
            .as_ref()
            .filter(|l| !matches!(l.run.status(), Status::Finished | Status::Aborted(_)))
            .map(|l| l.id);
        let call = NewHelpCall {
            cell: self.id,
            run,
            reason,
            note: note.as_deref(),
            at,
            by: &by,
        };
        let topics = self.settings.topics.clone();
        let audit = |id| self.audit(&author, Action::HelpCalled, id, reason);
        let row = |id| HelpCallRow {
            id,
            cell_id: self.id,
            run_id: run,
            reason,
            note: note.clone(),
            raised_at: at,
            raised_by: by.clone(),
            acknowledged_at: None,
            acknowledged_by: None,
            resolved_at: None,
            resolved_by: None,
        };
        let id = self
            .db
            .raise_help(
                &call,
                |id| {
                    topics
                        .iter()
                        .map(|t| messages::help_call(t, "raised", &row(id), at))
                        .collect()
                },
                audit,
            )
            .await
            .map_err(|err| {
                tracing::error!(cell = self.id, %err, "a call for help was not stored");
                CellError::NotSaved
            })?;
        tracing::warn!(cell = self.id, call = id, %reason, by = %by, "help called");
        self.help = Some(row(id));
        Ok(())
    }

    pub(super) async fn answer_help(
        &mut self,
        call: i64,
        step: HelpStep,
        author: Author,
    ) -> Result<(), CellError> {
        let mut row = self
            .help
            .clone()
            .filter(|h| h.id == call)
            .ok_or(CellError::NoSuchCall(call))?;
        if let (HelpStep::Acknowledge, Some(coming)) = (step, &row.acknowledged_by) {
            return Err(CellError::BadHelp(format!("{coming} is coming already")));
        }
        let at = now_ms();
        let by = author.name.clone();
        let (kind, action) = match step {
            HelpStep::Acknowledge => ("acknowledged", Action::HelpAcknowledged),
            HelpStep::Resolve => ("resolved", Action::HelpResolved),
        };
        let audit = self.audit(&author, action, call, row.reason);
        if row.acknowledged_at.is_none() {
            row.acknowledged_at = Some(at);
            row.acknowledged_by = Some(by.clone());
        }
        if step == HelpStep::Resolve {
            row.resolved_at = Some(at);
            row.resolved_by = Some(by.clone());
        }
        let messages: Vec<_> = self
            .settings
            .topics
            .iter()
            .map(|t| messages::help_call(t, kind, &row, at))
            .collect();
        let changed = self
            .db
            .help_step(call, step, at, &messages, &audit)
            .await
            .map_err(|err| {
                tracing::error!(cell = self.id, call, %err, "a call for help's answer was not stored");
                CellError::NotSaved
            })?;
        if !changed {
            return Err(CellError::NoSuchCall(call));
        }
        tracing::info!(cell = self.id, call, by = %by, "help call {kind}");
        self.help = (step == HelpStep::Acknowledge).then_some(row);
        Ok(())
    }

    /// The audit trail's row of a step of call `call` of this cell.
    fn audit(&self, by: &Author, action: Action, call: i64, reason: HelpReason) -> Record {
        Record::new(by, action, format!("cell {}", self.id)).with(serde_json::json!({
            "cell": self.id,
            "call": call,
            "reason": reason.name(),
        }))
    }
}
