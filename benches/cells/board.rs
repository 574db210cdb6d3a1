//! The supervisor's board (docs/floor.md) kept open while the cells run: for each (cell,
//! run, step) the time from the station receiving it to the board receiving it, and how
//! many of the steps the board showed at all (it may skip a state a cell left before the
//! board read it, never the last one).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use futures_util::StreamExt;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

/// When each (cell, run, step) was first seen.
pub(crate) type Sightings = Arc<Mutex<HashMap<(i64, i64, usize), Instant>>>;

pub(crate) fn sighted(sightings: &Sightings, key: (i64, i64, usize)) {
    let mut seen = sightings.lock().expect("the sightings");
    seen.entry(key).or_insert_with(Instant::now);
}

pub(crate) struct BoardFigures {
    /// ms from the station's sighting of a step to the board's, sorted.
    pub lags: Vec<f64>,
    /// The steps the stations saw.
    pub steps: usize,
    /// The share of cells whose last step the board showed.
    pub last_shown: f64,
}

/// Keeps the board open with the session cookie `cookie` until `stop`, noting each cell's
/// steps.
pub(crate) async fn watch(
    address: String,
    cookie: String,
    seen: Sightings,
    mut stop: tokio::sync::oneshot::Receiver<()>,
) {
    let mut request = format!("ws://{address}/ws/board")
        .into_client_request()
        .expect("a request");
    request
        .headers_mut()
        .insert("cookie", cookie.parse().expect("a cookie"));
    let (mut board, _) = tokio_tungstenite::connect_async(request)
        .await
        .expect("the board connects");
    loop {
        tokio::select! {
            message = board.next() => {
                let Some(Ok(Message::Text(text))) = message else { return };
                let Ok(message) = serde_json::from_str::<serde_json::Value>(text.as_str()) else {
                    continue;
                };
                let cells = match message["type"].as_str() {
                    Some("cell") => vec![message["cell"].clone()],
                    Some("floor") => message["cells"].as_array().cloned().unwrap_or_default(),
                    _ => continue,
                };
                for cell in cells {
                    let run = &cell["run"];
                    if let (Some(id), Some(run_id), Some(step)) =
                        (cell["id"].as_i64(), run["id"].as_i64(), run["step"].as_u64())
                    {
                        sighted(&seen, (id, run_id, step as usize));
                    }
                }
            }
            _ = &mut stop => return,
        }
    }
}

pub(crate) fn figures(stations: &Sightings, board: &Sightings) -> BoardFigures {
    let stations = stations.lock().expect("the sightings");
    let board = board.lock().expect("the sightings");
    let mut lags: Vec<f64> = stations
        .iter()
        .filter_map(|(key, at)| {
            let shown = board.get(key)?;
            Some(shown.saturating_duration_since(*at).as_secs_f64() * 1000.0)
        })
        .collect();
    lags.sort_by(f64::total_cmp);
    // Each cell's last step before its run finished, as the stations saw it.
    let mut last: HashMap<(i64, i64), usize> = HashMap::new();
    for &(cell, run, step) in stations.keys() {
        let top = last.entry((cell, run)).or_default();
        *top = (*top).max(step);
    }
    let shown = last
        .iter()
        .filter(|&(&(cell, run), &step)| board.contains_key(&(cell, run, step)))
        .count();
    BoardFigures {
        lags,
        steps: stations.len(),
        last_shown: shown as f64 / last.len().max(1) as f64,
    }
}
