//! `/ws/hmi/{cell}`: the station screen's connection, for an enrolled station of the cell
//! only (the route's rule refuses any other browser before the upgrade). A full snapshot
//! goes down on connect and after every change; the actions of the operator signed in at
//! the station come up, one at a time, and a run they start is theirs. A bad message gets
//! an `error` back and the connection stays open. While the cell answers an action (a slow
//! disk may keep it seconds) heartbeats and snapshots still go down, or the screen would
//! take the quiet connection for a dead one and lose the answer with it.
//!
//! The operator's inactivity clock runs here (`auth::idle`): anything they do, and each
//! new instruction given to them, starts it again; before it runs out the screen is warned,
//! then the operator is signed out (`signed_out`) and the screen shows the sign-in again.

use std::time::Instant;

use axum::extract::State;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::response::Response;
use futures_util::future::BoxFuture;
use futures_util::{SinkExt, StreamExt};
use tokio::time::interval;

use super::AppState;
use super::identity::access::Station;
use super::paths::KnownCell;
use crate::auth::idle::{Idle, IdleClock};
use crate::cell::{CellHandle, Command};
use crate::db::audit::{Action, Author, Record};
use crate::protocol::{self, FromHmi, MAX_MESSAGE_BYTES, READ_BUFFER_BYTES, Snapshot, ToHmi};
use crate::web::identity::rules::{Routes, Rule};

pub fn routes() -> Routes {
    Routes::new().get("/ws/hmi/{cell}", Rule::Station, upgrade)
}

#[tracing::instrument(skip_all)]
async fn upgrade(
    State(state): State<AppState>,
    KnownCell(cell): KnownCell,
    station: Station,
    ws: WebSocketUpgrade,
) -> Response {
    let operator = match (station.operator, station.session) {
        (Some(signed), Some(token)) => signed.operator.map(|profile| Operator {
            profile,
            token,
            author: Author::account(signed.account, &signed.name),
        }),
        _ => None,
    };
    ws.max_message_size(MAX_MESSAGE_BYTES)
        .max_frame_size(MAX_MESSAGE_BYTES)
        // tungstenite zeroes its whole read buffer on reads: keep it small.
        .read_buffer_size(READ_BUFFER_BYTES)
        .on_upgrade(move |socket| serve(socket, cell, state, operator))
}

/// The operator signed in at the station: their profile (runs hang off it) and session.
#[derive(Debug, Clone)]
struct Operator {
    profile: i64,
    token: String,
    /// How the audit trail names them.
    author: Author,
}

/// The instruction on screen, to tell new work from a repeated snapshot.
fn instruction(snapshot: &Snapshot) -> Option<String> {
    snapshot
        .run
        .as_ref()?
        .instruction
        .as_ref()
        .map(|i| i.id.clone())
}

async fn serve(socket: WebSocket, cell: CellHandle, state: AppState, operator: Option<Operator>) {
    let (mut sink, mut stream) = socket.split();
    let mut snapshots = cell.watch();
    let first = snapshots.borrow_and_update().clone();
    let mut shown = instruction(&first);
    if send(&mut sink, &ToHmi::Snapshot(Box::new(first)))
        .await
        .is_err()
    {
        return;
    }
    let idle = state.gate.settings().station_idle;
    let mut clock = operator
        .as_ref()
        .map(|_| IdleClock::new(idle, Instant::now()));
    let mut beat = interval(state.heartbeat);
    let mut closing = state.closing.clone();
    // The action the cell is answering; the next is read once it has.
    let mut answering: Option<BoxFuture<'static, Result<bool, Refused>>> = None;
    loop {
        let mut reply = None;
        let wake = clock.as_ref().and_then(IdleClock::poll_timeout);
        tokio::select! {
            incoming = stream.next(), if answering.is_none() => match incoming {
                Some(Ok(Message::Text(text))) => {
                    let action = act(state.clone(), cell.clone(), operator.clone(), text.to_string());
                    answering = Some(Box::pin(action));
                }
                Some(Ok(Message::Binary(_))) => {
                    reply = Some("send JSON text frames, not binary ones".to_string());
                }
                Some(Ok(Message::Close(_))) | None => break,
                Some(Ok(_)) => {}
                Some(Err(err)) => {
                    tracing::debug!(%err, "station connection failed");
                    break;
                }
            },
            answer = answer(&mut answering) => {
                answering = None;
                match answer {
                    Ok(active) => {
                        if active {
                            if let Some(clock) = clock.as_mut() { clock.activity(Instant::now()); }
                        }
                    }
                    Err(Refused::Message(message)) => reply = Some(message),
                    Err(Refused::SignedOut) => {
                        let reason = "You are no longer signed in here; sign in again.".to_string();
                        let _ = send(&mut sink, &ToHmi::SignedOut { reason }).await;
                        break;
                    }
                }
            }
            changed = snapshots.changed() => {
                if changed.is_err() { break; }
                let now = snapshots.borrow_and_update().clone();
                let given = instruction(&now);
                if given.is_some() && given != shown {
                    // New work for the operator: waiting for the robot was not idling.
                    if let Some(clock) = clock.as_mut() { clock.activity(Instant::now()); }
                }
                shown = given;
                if send(&mut sink, &ToHmi::Snapshot(Box::new(now))).await.is_err() { break; }
            }
            _ = beat.tick() => {
                if send(&mut sink, &ToHmi::Heartbeat).await.is_err() { break; }
            }
            _ = sleep_until(wake) => {
                let Some(clock) = clock.as_mut() else { continue };
                match clock.handle_timeout(Instant::now()) {
                    Some(Idle::Warn { left }) => {
                        let warning = ToHmi::IdleWarning { seconds: left.as_secs().max(1) };
                        if send(&mut sink, &warning).await.is_err() { break; }
                    }
                    Some(Idle::SignOut) => {
                        if let Some(operator) = &operator {
                            if let Err(err) = state.gate.sign_out(&operator.token).await {
                                tracing::error!(%err, "an idle operator's session did not end");
                            }
                        }
                        let reason = format!("Signed out after {} without activity.", span(idle.sign_out_after));
                        let _ = send(&mut sink, &ToHmi::SignedOut { reason }).await;
                        break;
                    }
                    None => {}
                }
            }
            _ = closing.changed() => break,
        }
        if let Some(message) = reply {
            if send(&mut sink, &ToHmi::Error { message }).await.is_err() {
                break;
            }
        }
    }
}

/// "10 minutes", "1 minute", "45 seconds".
fn span(time: std::time::Duration) -> String {
    let s = time.as_secs().max(1);
    match (s % 60, s / 60) {
        (0, 1) => "1 minute".to_string(),
        (0, m) => format!("{m} minutes"),
        (1, 0) => "1 second".to_string(),
        _ => format!("{s} seconds"),
    }
}

async fn sleep_until(at: Option<Instant>) {
    match at {
        Some(at) => tokio::time::sleep_until(at.into()).await,
        None => std::future::pending().await,
    }
}

/// Why an action was not taken.
enum Refused {
    /// Say this to the station.
    Message(String),
    /// The operator's session has ended (another signed in here, an admin disabled them).
    SignedOut,
}

/// The answer to the action being answered (`true`: it was the operator's doing, which
/// starts their inactivity clock again); never, when there is none.
async fn answer(
    answering: &mut Option<BoxFuture<'static, Result<bool, Refused>>>,
) -> Result<bool, Refused> {
    match answering {
        Some(answer) => answer.await,
        None => std::future::pending().await,
    }
}

/// Handles one text frame of the station.
async fn act(
    state: AppState,
    cell: CellHandle,
    operator: Option<Operator>,
    text: String,
) -> Result<bool, Refused> {
    let message = protocol::parse::<FromHmi>(&text).map_err(Refused::Message)?;
    if message == FromHmi::Heartbeat {
        return Ok(false);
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
    if let Err(err) = state.gate.touch(&operator.token).await {
        tracing::warn!(%err, "the station's session was not marked used");
    }
    let asked = match message {
        FromHmi::Heartbeat | FromHmi::StillHere => Ok(()),
        FromHmi::StartRun { job } => {
            cell.ask(|reply| Command::StartRun {
                operator: operator.profile,
                job,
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
    asked.map(|()| true).map_err(Refused::Message)
}

async fn send<S>(sink: &mut S, message: &ToHmi) -> Result<(), S::Error>
where
    S: SinkExt<Message> + Unpin,
{
    sink.send(Message::Text(protocol::encode(message).into()))
        .await
}
