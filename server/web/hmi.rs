//! `/ws/hmi/{cell}`: the station screen's connection, for an enrolled station of the cell
//! only (the route's rule refuses any other browser before the upgrade). A full snapshot
//! goes down on connect and after every change; the actions of the operator signed in at
//! the station come up, one at a time, and a run they start is theirs. A bad message gets
//! an `error` back and the connection stays open. While the cell answers an action (a slow
//! disk may keep it seconds) heartbeats and snapshots still go down, or the screen would
//! take the quiet connection for a dead one and lose the answer with it.
//!
//! One station connection of a cell confirms its steps (`cell::confirmer`); it asks on
//! connect and whenever nobody holds it. Any other connection is told it only shows the
//! cell (`confirms`), and its operator's actions are refused with a message.
//!
//! The operator's inactivity clock runs here (`auth::idle`): anything they do, and each
//! new instruction given to them, starts it again; before it runs out the screen is warned,
//! then the operator is signed out (`signed_out`) and the screen shows the sign-in again.

use std::sync::atomic::{AtomicU64, Ordering};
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
use super::socket::close_for;
use super::station_actions::{Operator, Refused, act};
use crate::auth::idle::{Idle, IdleClock};
use crate::cell::{CellHandle, Command};
use crate::db::audit::Author;
use crate::protocol::{self, MAX_MESSAGE_BYTES, READ_BUFFER_BYTES, Snapshot, ToHmi};
use crate::web::identity::rules::{Routes, Rule};

pub(crate) fn routes() -> Routes {
    Routes::new().get("/ws/hmi/{cell}", Rule::Station, upgrade)
}

#[tracing::instrument(skip_all)]
async fn upgrade(
    State(state): State<AppState>,
    KnownCell(cell): KnownCell,
    station: Station,
    ws: WebSocketUpgrade,
) -> Response {
    let station_id = station.station.id;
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
        .on_upgrade(move |socket| {
            serve(
                socket,
                cell,
                state,
                Screen {
                    station: station_id,
                    operator,
                },
            )
        })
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

/// Station connections, numbered for `cell::confirmer`.
static CONNECTIONS: AtomicU64 = AtomicU64::new(1);

/// Who is at the other end: the station, and the operator signed in at it.
struct Screen {
    station: i64,
    operator: Option<Operator>,
}

/// Asks the cell whether connection `conn` may confirm steps; only with an operator
/// signed in, who could confirm any.
async fn claim(cell: &CellHandle, screen: &Screen, conn: u64) -> bool {
    if screen.operator.is_none() {
        return false;
    }
    let (reply, answer) = tokio::sync::oneshot::channel();
    cell.tell(Command::Claim {
        station: screen.station,
        conn,
        reply,
    })
    .await;
    answer.await.unwrap_or(false)
}

async fn serve(socket: WebSocket, cell: CellHandle, state: AppState, screen: Screen) {
    let conn = CONNECTIONS.fetch_add(1, Ordering::Relaxed);
    serve_screen(socket, &cell, state, &screen, conn).await;
    cell.tell(Command::Release { conn }).await;
}

async fn serve_screen(
    socket: WebSocket,
    cell: &CellHandle,
    state: AppState,
    screen: &Screen,
    conn: u64,
) {
    let operator = screen.operator.clone();
    let (mut sink, mut stream) = socket.split();
    let mut confirms = claim(cell, screen, conn).await;
    let mut snapshots = cell.watch();
    let first = snapshots.borrow_and_update().clone();
    let mut shown = instruction(&first);
    let told = ToHmi::Confirms { confirms };
    if send(&mut sink, &told).await.is_err()
        || send(&mut sink, &ToHmi::Snapshot(Box::new(first)))
            .await
            .is_err()
    {
        return;
    }
    let idle = state.gate.settings().station_idle;
    let mut clock = operator
        .as_ref()
        .map(|_| IdleClock::new(idle, Instant::now()));
    // When the session was last marked used in the database: at most once a minute.
    let mut touched = Instant::now();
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
                    let action = act(state.clone(), cell.clone(), operator.clone(), text.to_string(), confirms);
                    answering = Some(Box::pin(action));
                }
                Some(Ok(Message::Binary(_))) => {
                    reply = Some("send JSON text frames, not binary ones".to_string());
                }
                Some(Ok(Message::Close(_))) | None => break,
                Some(Ok(_)) => {}
                Some(Err(err)) => {
                    tracing::debug!(%err, "station connection failed");
                    if let Some(frame) = close_for(err) {
                        let _ = sink.send(Message::Close(Some(frame))).await;
                    }
                    break;
                }
            },
            answer = answer(&mut answering) => {
                answering = None;
                match answer {
                    Ok(true) => active(&state, &operator, &mut clock, &mut touched),
                    Ok(false) => {}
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
                let holds = match now.confirmer {
                    Some(c) => c == conn,
                    None => claim(cell, screen, conn).await,
                };
                if holds != confirms {
                    confirms = holds;
                    if send(&mut sink, &ToHmi::Confirms { confirms }).await.is_err() { break; }
                }
                let given = instruction(&now);
                if given.is_some() && given != shown {
                    // New work for the operator: waiting for the robot was not idling.
                    active(&state, &operator, &mut clock, &mut touched);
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

/// The operator did something, or was given work: their clock starts again, and their
/// session is marked used (now and then) so that it outlives the wait. The mark goes with
/// the writer's next commit: the snapshot that gave the work is not held up by it.
fn active(
    state: &AppState,
    operator: &Option<Operator>,
    clock: &mut Option<IdleClock>,
    touched: &mut Instant,
) {
    let (Some(clock), Some(operator)) = (clock.as_mut(), operator) else {
        return;
    };
    let now = Instant::now();
    clock.activity(now);
    if now.duration_since(*touched) > std::time::Duration::from_secs(60) {
        *touched = now;
        state.gate.touch(&operator.token);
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

async fn send<S>(sink: &mut S, message: &ToHmi) -> Result<(), S::Error>
where
    S: SinkExt<Message> + Unpin,
{
    sink.send(Message::Text(protocol::encode(message).into()))
        .await
}
