//! What a station's operator does, one message at a time: read it, check that the
//! operator is still signed in here (a session that ended elsewhere ends here too), and ask
//! the cell; a run is started for the operator signed in, and an abort is written to the
//! audit trail with their account. The connection itself is `hmi`'s.

use super::AppState;
use crate::cell::{CellHandle, Command};
use crate::db::audit::{Action, Author, Record};
use crate::protocol::{self, FromHmi};

/// The operator signed in at the station: their profile (runs hang off it) and session.
#[derive(Debug, Clone)]
pub(crate) struct Operator {
    pub profile: i64,
    pub token: String,
    /// How the audit trail names them.
    pub author: Author,
}

/// Why an action was not taken.
pub(crate) enum Refused {
    /// Say this to the station.
    Message(String),
    /// The operator's session has ended (another signed in here, an admin disabled them).
    SignedOut,
}

/// Handles one text frame of the station; `confirms`: whether this screen confirms the
/// cell's steps (else another station does, and this one's actions are refused).
pub(crate) async fn act(
    state: AppState,
    cell: CellHandle,
    operator: Option<Operator>,
    text: String,
    confirms: bool,
) -> Result<bool, Refused> {
    let message = protocol::parse::<FromHmi>(&text).map_err(Refused::Message)?;
    if message == FromHmi::Heartbeat {
        return Ok(false);
    }
    if !confirms && operator.is_some() && message != FromHmi::StillHere {
        return Err(Refused::Message(
            "another station confirms this cell's steps; this screen only shows them".to_string(),
        ));
    }
    let Some(operator) = operator else {
        return Err(Refused::Message(
            "sign in with your badge or PIN first".to_string(),
        ));
    };
    // The session is read again at each action: one that ended elsewhere ends here.
    match state.gate.session(&operator.token).await {
        Ok(Some(_)) => {}
        Ok(None) => return Err(Refused::SignedOut),
        Err(err) => {
            tracing::error!(%err, "the station's session could not be read");
            return Err(Refused::Message(
                "the sign-in could not be checked; try again".into(),
            ));
        }
    }
    let asked = match message {
        FromHmi::Heartbeat | FromHmi::StillHere => Ok(()),
        FromHmi::StartRun { job } => {
            cell.ask(|reply| Command::StartRun {
                operator: operator.profile,
                job,
                order: None,
                serial: None,
                reply,
            })
            .await
        }
        FromHmi::StartProduct { job, order, serial } => {
            cell.ask(|reply| Command::StartRun {
                operator: operator.profile,
                job,
                order,
                serial,
                reply,
            })
            .await
        }
        FromHmi::Done { instruction_id } => {
            cell.ask(|reply| Command::Done {
                instruction_id,
                reply,
            })
            .await
        }
        FromHmi::Problem {
            instruction_id,
            retry,
            note,
        } => {
            let note = note.map(|n| n.trim().to_string()).filter(|n| !n.is_empty());
            cell.ask(|reply| Command::Problem {
                instruction_id,
                retry,
                note,
                reply,
            })
            .await
        }
        FromHmi::CallHelp { reason, note } => {
            let by = operator.author.clone();
            cell.ask(|reply| Command::CallHelp {
                by,
                reason,
                note,
                reply,
            })
            .await
        }
        FromHmi::Abort { reason } => {
            let said = reason.clone();
            let asked = cell.ask(|reply| Command::Abort { reason, reply }).await;
            if asked.is_ok() {
                // The abort is in the run's log; the trail's row follows it.
                let audit = Record::new(
                    &operator.author,
                    Action::RunAborted,
                    format!("cell {}", cell.id),
                )
                .with(serde_json::json!({ "cell": cell.id, "reason": said, "at": "station" }));
                if let Err(err) = state.db.record(&audit).await {
                    tracing::error!(%err, "a station's abort was not written to the audit trail");
                }
            }
            asked
        }
    };
    asked
        .map(|()| true)
        .map_err(|err| Refused::Message(err.to_string()))
}
