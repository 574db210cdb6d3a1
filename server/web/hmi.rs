//! `/ws/hmi/{cell}`: the station screen's connection. A full snapshot goes down on connect
//! and after every change; the operator's actions come up, one at a time. A bad message
//! gets an `error` back and the connection stays open. While the cell answers an action
//! (a slow disk may keep it seconds) heartbeats and snapshots still go down, or the screen
//! would take the quiet connection for a dead one and lose the answer with it.

use axum::extract::State;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::response::Response;
use futures_util::future::BoxFuture;
use futures_util::{SinkExt, StreamExt};
use tokio::time::interval;

use super::AppState;
use super::paths::KnownCell;
use crate::cell::{CellHandle, Command};
use crate::protocol::{self, FromHmi, MAX_MESSAGE_BYTES, READ_BUFFER_BYTES, ToHmi};
use crate::web::identity::rules::{Routes, Rule};

pub fn routes() -> Routes {
    Routes::new().get("/ws/hmi/{cell}", Rule::Station, upgrade)
}

#[tracing::instrument(skip_all)]
async fn upgrade(
    State(state): State<AppState>,
    KnownCell(cell): KnownCell,
    ws: WebSocketUpgrade,
) -> Response {
    ws.max_message_size(MAX_MESSAGE_BYTES)
        .max_frame_size(MAX_MESSAGE_BYTES)
        // tungstenite zeroes its whole read buffer on reads: keep it small.
        .read_buffer_size(READ_BUFFER_BYTES)
        .on_upgrade(move |socket| serve(socket, cell, state))
}

async fn serve(socket: WebSocket, cell: CellHandle, state: AppState) {
    let (mut sink, mut stream) = socket.split();
    let mut snapshots = cell.watch();
    let first = snapshots.borrow_and_update().clone();
    if send(&mut sink, &ToHmi::Snapshot(Box::new(first)))
        .await
        .is_err()
    {
        return;
    }
    let mut beat = interval(state.heartbeat);
    let mut closing = state.closing.clone();
    // The action the cell is answering; the next is read once it has.
    let mut answering: Option<BoxFuture<'static, Option<String>>> = None;
    loop {
        let mut reply = None;
        tokio::select! {
            incoming = stream.next(), if answering.is_none() => match incoming {
                Some(Ok(Message::Text(text))) => {
                    answering = Some(Box::pin(handle(cell.clone(), text.to_string())));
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
                reply = answer;
            }
            changed = snapshots.changed() => {
                if changed.is_err() { break; }
                let now = snapshots.borrow_and_update().clone();
                if send(&mut sink, &ToHmi::Snapshot(Box::new(now))).await.is_err() { break; }
            }
            _ = beat.tick() => {
                if send(&mut sink, &ToHmi::Heartbeat).await.is_err() { break; }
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

/// The answer to the action being answered; never, when there is none.
async fn answer(answering: &mut Option<BoxFuture<'static, Option<String>>>) -> Option<String> {
    match answering {
        Some(answer) => answer.await,
        None => std::future::pending().await,
    }
}

/// Handles one text frame; returns the error to send back, if any.
async fn handle(cell: CellHandle, text: String) -> Option<String> {
    let message = match protocol::parse::<FromHmi>(&text) {
        Ok(message) => message,
        Err(err) => return Some(err),
    };
    let answer = match message {
        FromHmi::Heartbeat => return None,
        FromHmi::StartRun { operator, job } => {
            cell.ask(|reply| Command::StartRun {
                operator,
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
        FromHmi::Abort { reason } => cell.ask(|reply| Command::Abort { reason, reply }).await,
    };
    answer.err()
}

async fn send<S>(sink: &mut S, message: &ToHmi) -> Result<(), S::Error>
where
    S: SinkExt<Message> + Unpin,
{
    sink.send(Message::Text(protocol::encode(message).into()))
        .await
}
