//! Which station confirms the cell's steps: one connection at a time. A second station of
//! the same cell only shows the cell (read-only), so two screens never confirm one step
//! each; the same device connecting again (a reload, a reconnect) takes over from its old
//! connection at once. When the confirming connection goes, the next station to ask gets
//! it; the snapshot says which connection holds it, so the others know to ask.

use super::runtime::Cell;

/// The connection confirming the cell's steps, and the station it belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Confirmer {
    pub station: i64,
    pub conn: u64,
}

impl Cell {
    /// Connection `conn` of station `station` asks to confirm steps: yes when nobody does,
    /// or when its own station did (an older connection of the same device).
    pub(super) fn claim(&mut self, station: i64, conn: u64) -> bool {
        match self.confirmer {
            Some(c) if c.station != station && c.conn != conn => false,
            _ => {
                self.confirmer = Some(Confirmer { station, conn });
                true
            }
        }
    }

    /// Connection `conn` closed (or its operator signed out): it confirms no more.
    pub(super) fn release(&mut self, conn: u64) {
        if self.confirmer.is_some_and(|c| c.conn == conn) {
            self.confirmer = None;
        }
    }
}
