//! `/ws/board`: the board's connection, for supervisors. On connect every cell goes down
//! (`floor`), then each cell again whenever it changes (`cell`), with heartbeats between.
//! Each cell's changes are watched by a small task of this connection that only says which
//! cell changed; the connection sends the cell as it is when it gets to it, so a cell that
//! changes faster than the board reads sends its newest state once, and a slow board never
//! holds up a cell (a watch channel keeps only the last value). A cell added on `/cells`
//! while the board is open is watched from then on and sent as a `cell` of its own. Nothing
//! comes up but heartbeats; anything else is ignored.

use std::collections::BTreeSet;
use std::sync::Arc;

use axum::extract::State;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::response::Response;
use futures_util::{SinkExt, StreamExt};
use serde::Serialize;
use tokio::sync::mpsc;
use tokio::task::JoinSet;
use tokio::time::interval;

use super::nominal::Nominals;
use super::row::{BoardCell, board_cell};
use crate::cell::CellHandle;
use crate::db::now_ms;
use crate::protocol::{MAX_MESSAGE_BYTES, READ_BUFFER_BYTES};
use crate::web::AppState;
use crate::web::socket::close_for;

/// Server -> board.
#[derive(Debug, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
enum ToBoard<'a> {
    /// Every cell; `now`: the server's clock, ms, for the elapsed times.
    Floor {
        now: i64,
        cells: &'a [BoardCell],
    },
    Cell {
        now: i64,
        cell: &'a BoardCell,
    },
    Heartbeat,
}

pub(super) async fn upgrade(State(state): State<AppState>, ws: WebSocketUpgrade) -> Response {
    ws.max_message_size(MAX_MESSAGE_BYTES)
        .max_frame_size(MAX_MESSAGE_BYTES)
        .read_buffer_size(READ_BUFFER_BYTES)
        .on_upgrade(move |socket| serve(socket, state))
}

/// The board's line of a cell as it is now; asks for the run's nominal time the first time
/// a run is seen (`changed` hears of the cell again once it is known).
fn line(state: &AppState, cell: &CellHandle, changed: &mpsc::UnboundedSender<i64>) -> BoardCell {
    let snapshot = cell.watch().borrow().clone();
    // Only a run going on shows its nominal time: an ended one costs no simulation.
    let run = snapshot
        .run
        .as_ref()
        .filter(|r| r.status.is_open())
        .map(|r| r.id);
    let nominal = run.and_then(|run| {
        let (seconds, asked) = state.nominals.get(run);
        if !asked {
            let (nominals, db, heavy) = (
                Arc::clone(&state.nominals),
                state.db.clone(),
                state.heavy.clone(),
            );
            let (changed, id) = (changed.clone(), cell.id);
            tokio::spawn(async move {
                Nominals::work_out(nominals, db, heavy, run).await;
                let _ = changed.send(id);
            });
        }
        seconds
    });
    board_cell(&snapshot, nominal)
}

async fn serve(socket: WebSocket, state: AppState) {
    let (mut sink, mut stream) = socket.split();
    let mut joined = state.cells.joined();
    joined.borrow_and_update();
    let mut cells = state.cells.all();
    let (changed, mut changes) = mpsc::unbounded_channel::<i64>();
    // Dropped with the connection: the watchers end with it.
    let mut watchers = JoinSet::new();
    for cell in &cells {
        watch_cell(&mut watchers, cell, &changed);
    }
    let lines: Vec<BoardCell> = cells.iter().map(|c| line(&state, c, &changed)).collect();
    let first = ToBoard::Floor {
        now: now_ms(),
        cells: &lines,
    };
    if send(&mut sink, &first).await.is_err() {
        return;
    }
    let mut beat = interval(state.heartbeat);
    let mut closing = state.closing.clone();
    loop {
        tokio::select! {
            Some(id) = changes.recv() => {
                // Every cell that changed meanwhile, each once, as it is now.
                let mut due = BTreeSet::from([id]);
                while let Ok(id) = changes.try_recv() {
                    due.insert(id);
                }
                for cell in cells.iter().filter(|c| due.contains(&c.id)) {
                    let line = line(&state, cell, &changed);
                    let message = ToBoard::Cell { now: now_ms(), cell: &line };
                    if send(&mut sink, &message).await.is_err() {
                        return;
                    }
                }
            }
            Ok(()) = joined.changed() => {
                for cell in state.cells.all() {
                    if cells.iter().any(|c| c.id == cell.id) {
                        continue;
                    }
                    watch_cell(&mut watchers, &cell, &changed);
                    let line = line(&state, &cell, &changed);
                    cells.push(cell);
                    if send(&mut sink, &ToBoard::Cell { now: now_ms(), cell: &line }).await.is_err() {
                        return;
                    }
                }
            }
            incoming = stream.next() => match incoming {
                Some(Ok(Message::Close(_))) | None => return,
                Some(Ok(_)) => {}
                Some(Err(err)) => {
                    if let Some(frame) = close_for(err) {
                        let _ = sink.send(Message::Close(Some(frame))).await;
                    }
                    return;
                }
            },
            _ = beat.tick() => {
                if send(&mut sink, &ToBoard::Heartbeat).await.is_err() {
                    return;
                }
            }
            _ = closing.changed() => return,
        }
    }
}

/// Says which cell changed, each time it does, until the connection ends.
fn watch_cell(watchers: &mut JoinSet<()>, cell: &CellHandle, changed: &mpsc::UnboundedSender<i64>) {
    let (mut watch, changed, id) = (cell.watch(), changed.clone(), cell.id);
    watch.borrow_and_update();
    watchers.spawn(async move {
        while watch.changed().await.is_ok() {
            if changed.send(id).is_err() {
                break;
            }
        }
    });
}

async fn send<S>(sink: &mut S, message: &ToBoard<'_>) -> Result<(), S::Error>
where
    S: SinkExt<Message> + Unpin,
{
    let text = serde_json::to_string(message).unwrap_or_default();
    sink.send(Message::Text(text.into())).await
}
