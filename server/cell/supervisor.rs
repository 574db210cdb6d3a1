//! A run waiting for a supervisor (core::hold): who is told when it starts waiting (every
//! supervisor, named on the station, and the run shows as waiting on their pages), and the
//! supervisor resuming it: retry the held task, or mark it done by hand with a note. An
//! abort is the operator's and the supervisor's abort as before.

use super::CellError;
use super::runtime::Cell;
use crate::auth::role::Role;
use crate::core::hold::Resume;
use crate::core::scheduler::{Event, Status};

impl Cell {
    /// Resumes run `run`, which must be this cell's live run and waiting for a supervisor.
    pub(super) async fn resume(&mut self, run: i64, how: Resume) -> Result<(), CellError> {
        let task = self
            .live
            .as_ref()
            .filter(|l| l.id == run)
            .and_then(|l| match l.run.status() {
                Status::Held { task, .. } => Some(task.clone()),
                _ => None,
            })
            .ok_or(CellError::NotWaiting(run))?;
        let note = match &how {
            Resume::DoneByHand { note } => Some(note.clone()),
            Resume::Retry => None,
        };
        self.apply(Event::Resume { task, how }, note).await
    }

    /// Names the supervisors told once the live run starts waiting for one, and forgets them
    /// when it no longer waits. Reads the accounts once per wait.
    pub(super) async fn tell_supervisors(&mut self) {
        let held = self.live.as_ref().and_then(|l| match l.run.status() {
            Status::Held { task, reason } => Some((l.id, task.clone(), reason.clone())),
            _ => None,
        });
        let Some((run, task, reason)) = held else {
            self.told.clear();
            return;
        };
        if !self.told.is_empty() {
            return;
        }
        match self.db.accounts().await {
            Ok(accounts) => {
                self.told = accounts
                    .into_iter()
                    .filter(|a| !a.disabled && a.roles.holds(Role::Supervisor))
                    .map(|a| a.name)
                    .collect();
            }
            Err(err) => tracing::error!(cell = self.id, %err, "the supervisors cannot be read"),
        }
        tracing::warn!(cell = self.id, run, %task, %reason, told = ?self.told, "the run waits for a supervisor");
    }
}
