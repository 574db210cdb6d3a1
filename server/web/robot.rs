//! `/ws/robot/{cell}`: a robot driver's connection. It must first say `hello` with its
//! actor id; then goals go down and goal reports come up (see docs/protocol.md). A bad
//! message gets an `error` back and the connection stays open; a robot silent for three
//! heartbeats is taken as gone. While the cell answers a message (a slow disk may keep it
//! seconds) heartbeats and goals still go down, and the robot's silence is not counted:
//! what it sent meanwhile is read once the answer is in.

use std::sync::atomic::{AtomicU64, Ordering};

use axum::extract::State;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::response::Response;
use futures_util::future::BoxFuture;
use futures_util::{SinkExt, StreamExt};
use tokio::sync::mpsc;
use tokio::time::{Instant, interval};

use super::AppState;
use super::paths::KnownCell;
use super::socket::close_for;
use crate::cell::{CellHandle, Command};
use crate::protocol::{self, FromRobot, MAX_MESSAGE_BYTES, READ_BUFFER_BYTES, ToRobot};
use crate::web::identity::rules::{Routes, Rule};

pub(crate) fn routes() -> Routes {
    Routes::new().get("/ws/robot/{cell}", Rule::Robot, upgrade)
}

static CONNECTIONS: AtomicU64 = AtomicU64::new(1);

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
    let conn = CONNECTIONS.fetch_add(1, Ordering::Relaxed);
    let (mut sink, mut stream) = socket.split();
    let mut actor: Option<String> = None;
    let mut outbox: Option<mpsc::UnboundedReceiver<ToRobot>> = None;
    let mut beat = interval(state.heartbeat);
    let mut heard = Instant::now();
    let mut closing = state.closing.clone();
    // The message the cell is answering; the next is read once it has.
    let mut answering: Option<BoxFuture<'static, Answer>> = None;
    loop {
        let mut reply = None;
        tokio::select! {
            incoming = stream.next(), if answering.is_none() => match incoming {
                Some(Ok(Message::Text(text))) => {
                    heard = Instant::now();
                    let message = handle(cell.clone(), conn, actor.clone(), text.to_string());
                    answering = Some(Box::pin(message));
                }
                Some(Ok(Message::Binary(_))) => {
                    reply = Some("send JSON text frames, not binary ones".to_string());
                }
                Some(Ok(Message::Close(_))) | None => break,
                Some(Ok(_)) => heard = Instant::now(),
                Some(Err(err)) => {
                    tracing::warn!(conn, %err, "robot connection failed");
                    if let Some(frame) = close_for(err) {
                        let _ = sink.send(Message::Close(Some(frame))).await;
                    }
                    break;
                }
            },
            answer = answer(&mut answering) => {
                answering = None;
                // What the robot sent meanwhile is still unread: its silence counts from now.
                heard = Instant::now();
                match answer {
                    Answer::Welcomed(name, rx) => {
                        actor = Some(name);
                        outbox = Some(rx);
                    }
                    Answer::Taken => {}
                    Answer::Refused(message) => reply = Some(message),
                }
            }
            out = next_out(&mut outbox) => match out {
                Some(message) => {
                    if send(&mut sink, &message).await.is_err() { break; }
                }
                None => break, // another connection took over this robot
            },
            _ = beat.tick() => {
                if answering.is_none() && heard.elapsed() > state.silence {
                    tracing::warn!(conn, ?actor, "robot missed its heartbeats");
                    break;
                }
                if send(&mut sink, &ToRobot::Heartbeat).await.is_err() { break; }
            }
            // A shutdown is no robot's leaving: the run is not told, and at the next start
            // the robot has its grace period to come back (cell::robots).
            _ = closing.changed() => return,
        }
        if let Some(message) = reply {
            if send(&mut sink, &ToRobot::Error { message }).await.is_err() {
                break;
            }
        }
    }
    if let Some(actor) = actor {
        cell.tell(Command::RobotGone { actor, conn }).await;
    }
}

/// What the cell made of one text frame.
enum Answer {
    /// The hello was taken: the connection is this actor's, its messages come on `rx`.
    Welcomed(String, mpsc::UnboundedReceiver<ToRobot>),
    Taken,
    /// The error to send back.
    Refused(String),
}

/// Hands one text frame from the connection of `actor` (`None` before its hello) to the
/// cell. While the cell answers (a slow disk may keep it seconds) the connection goes on
/// sending heartbeats and goals, or the robot would take it for a dead one.
async fn handle(cell: CellHandle, conn: u64, actor: Option<String>, text: String) -> Answer {
    let message = match protocol::parse::<FromRobot>(&text) {
        Ok(message) => message,
        Err(err) => return Answer::Refused(err),
    };
    match (message, actor) {
        (FromRobot::Heartbeat, _) => Answer::Taken,
        (
            FromRobot::Hello {
                actor: name,
                token,
                skills,
            },
            None,
        ) => {
            let (tx, rx) = mpsc::unbounded_channel();
            let answer = cell
                .ask(|reply| Command::RobotHello {
                    actor: name.clone(),
                    token,
                    skills,
                    conn,
                    tx,
                    reply,
                })
                .await;
            match answer {
                Ok(()) => Answer::Welcomed(name, rx),
                Err(err) => Answer::Refused(err.to_string()),
            }
        }
        (_, None) => Answer::Refused("say hello with your actor id first".to_string()),
        (message, Some(name)) => match cell
            .ask(|reply| Command::RobotMessage {
                actor: name,
                conn,
                message,
                reply,
            })
            .await
        {
            Ok(()) => Answer::Taken,
            Err(err) => Answer::Refused(err.to_string()),
        },
    }
}

/// The answer to the message being answered; never, when there is none.
async fn answer(answering: &mut Option<BoxFuture<'static, Answer>>) -> Answer {
    match answering {
        Some(answer) => answer.await,
        None => std::future::pending().await,
    }
}

async fn next_out(outbox: &mut Option<mpsc::UnboundedReceiver<ToRobot>>) -> Option<ToRobot> {
    match outbox {
        Some(rx) => rx.recv().await,
        None => std::future::pending().await,
    }
}

async fn send<S>(sink: &mut S, message: &ToRobot) -> Result<(), S::Error>
where
    S: SinkExt<Message> + Unpin,
{
    sink.send(Message::Text(protocol::encode(message).into()))
        .await
}
