//! The live cell under load: 1 and 100 cells at once, each with an HMI client and a robot
//! client that answer every instruction and goal at once (a simulated Panda at infinite
//! speed). Measures the latency from a report being sent (an operator's Done or a robot's
//! result) to the next instruction arriving (the next HMI instruction, the next goal, or the
//! finished run), p50 and p99, and the run events committed per second. Every event is
//! committed to SQLite (WAL, synchronous FULL) before it is told.
//!
//! The last case keeps the supervisor's board open over its WebSocket (docs/floor.md) and
//! measures how far behind the station it shows each step: for each (cell, run, step) the
//! time from the station receiving it to the board receiving it, p50 and p99, and how many
//! of the steps the board showed at all (it may skip a state a cell left before the board
//! read it, never the last one).
//!
//! `cargo bench --bench cells` prints the figures; under `cargo test` it runs one short
//! cell as a smoke test.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use tandem::auth::secret::{new_token, token_hash};
use tandem::core::job::ActorKind;
use tandem::core::status::RunStatus;
use tandem::db::Db;
use tandem::db::audit::Author;
use tandem::panda::client_config;
use tandem::protocol::{self, FromHmi, FromRobot, GoalStatus, ToHmi, ToRobot};
use tandem::settings::Settings;
use tandem::web::app::Application;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

fn main() {
    let benching = std::env::args().any(|a| a == "--bench");
    let runtime = tokio::runtime::Runtime::new().expect("a runtime");
    // (cells, runs each, think time before each answer, ms: from, to). Think time 0 is a
    // closed loop at saturation: every cell answers at once, so latency there is mostly
    // queueing behind the other 99 cells. With think time the load is paced, like people
    // and robots; a fixed one keeps the 100 cells in step (their reports come in bursts of
    // 100), a spread one lets them drift apart as cells in a shop do.
    // (cells, runs, think, board open).
    let scenarios: &[(usize, usize, Think, bool)] = if benching {
        &[
            (1, 30, Think(0, 0), false),
            (100, 3, Think(0, 0), false),
            (100, 3, Think(100, 100), false),
            (100, 3, Think(50, 150), false),
            (100, 3, Think(50, 150), true),
        ]
    } else {
        &[(1, 1, Think(0, 0), true)]
    };
    for &(cells, runs, think, board) in scenarios {
        let figures = runtime.block_on(measure(cells, runs, think, board));
        println!(
            "{cells:>3} cell(s) x {runs} runs, think {think}: {} reports, p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms, {:.0} events/s",
            figures.latencies.len(),
            percentile(&figures.latencies, 0.50),
            percentile(&figures.latencies, 0.99),
            percentile(&figures.latencies, 1.0),
            figures.events as f64 / figures.seconds,
        );
        if let Some(board) = figures.board {
            println!(
                "    the board: {} of {} steps shown, {:.0}% of the cells' last states; behind the station p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms",
                board.lags.len(),
                board.steps,
                board.last_shown * 100.0,
                percentile(&board.lags, 0.50),
                percentile(&board.lags, 0.99),
                percentile(&board.lags, 1.0),
            );
        }
    }
}

/// When each (cell, run, step) was first seen.
type Sightings = Arc<Mutex<HashMap<(i64, i64, usize), Instant>>>;

fn sighted(sightings: &Sightings, key: (i64, i64, usize)) {
    let mut seen = sightings.lock().expect("the sightings");
    seen.entry(key).or_insert_with(Instant::now);
}

struct BoardFigures {
    /// ms from the station's sighting of a step to the board's, sorted.
    lags: Vec<f64>,
    /// The steps the stations saw.
    steps: usize,
    /// The share of cells whose last step the board showed.
    last_shown: f64,
}

/// Keeps the board open as Sara Supervisor until `stop`, noting each cell's steps.
async fn watch_board(
    address: std::net::SocketAddr,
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

fn board_figures(stations: &Sightings, board: &Sightings) -> BoardFigures {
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

/// Think time before each answer: from .0 to .1 ms, spread evenly (the same for every run).
#[derive(Clone, Copy)]
struct Think(u64, u64);

impl Think {
    /// The pause before the `n`-th answer of `cell`: a fixed pseudo-random spread.
    fn pause(self, cell: i64, n: u64) -> Duration {
        let spread = self.1 - self.0;
        let hash = (cell as u64 ^ n.wrapping_mul(0x9E37_79B9_7F4A_7C15))
            .wrapping_mul(0xBF58_476D_1CE4_E5B9);
        Duration::from_millis(
            self.0
                + if spread == 0 {
                    0
                } else {
                    (hash >> 33) % (spread + 1)
                },
        )
    }
}

impl std::fmt::Display for Think {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Think(from, to) if from == to => write!(f, "{from:>3} ms"),
            Think(from, to) => write!(f, "{from}-{to} ms"),
        }
    }
}

struct Figures {
    latencies: Vec<f64>,
    events: usize,
    seconds: f64,
    board: Option<BoardFigures>,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[rank.min(sorted.len() - 1)]
}

async fn measure(cells: usize, runs: usize, think: Think, board: bool) -> Figures {
    let dir = tempfile::tempdir().expect("a temp dir");
    let database = format!("sqlite://{}", dir.path().join("bench.db").display());
    let db = Db::open(&database).await.expect("the database");
    db.seed_demo_if_empty().await.expect("the demo");
    for n in 2..=cells {
        let cell = db.add_cell(&format!("Cell {n}")).await.expect("a cell");
        db.add_cell_actor(cell, "operator", ActorKind::Human, "Operator station")
            .await
            .expect("an operator slot");
        db.add_cell_actor(cell, "panda", ActorKind::Robot, "Franka Panda")
            .await
            .expect("a panda");
        db.set_offered_jobs(cell, &[1])
            .await
            .expect("the reference job offered");
    }
    // Each cell's station, with the operator signed in at it, and each robot's token.
    let nora = db
        .account_named("Nora Novice")
        .await
        .expect("accounts")
        .expect("the demo's novice")
        .0
        .id;
    let mut credentials = Vec::new();
    for cell in 1..=cells as i64 {
        let (device, session, robot) = (new_token(), new_token(), new_token());
        let by = Author::command_line();
        let station = db
            .enrol_station(cell, &token_hash(&device), &by)
            .await
            .expect("a station");
        db.create_session(&token_hash(&session), nora, Some(station))
            .await
            .expect("the operator signed in");
        db.set_robot_token(cell, "panda", &token_hash(&robot), &by)
            .await
            .expect("the robot's token");
        let cookie = format!("tandem_station={device}; tandem_session={session}");
        credentials.push((cookie, robot));
    }
    let settings = Settings {
        bind: "127.0.0.1:0".to_string(),
        database: database.clone(),
        ..Settings::default()
    };
    let app = Application::build(&settings).await.expect("the app");
    let address = app.address();
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(app.run_until(async {
        let _ = stopped.await;
    }));
    let (at_stations, on_board) = (Sightings::default(), Sightings::default());
    let watcher = if board {
        let sara = db
            .account_named("Sara Supervisor")
            .await
            .expect("accounts")
            .expect("the demo's supervisor")
            .0
            .id;
        let session = new_token();
        db.create_session(&token_hash(&session), sara, None)
            .await
            .expect("the supervisor signed in");
        let (stop, stopped) = tokio::sync::oneshot::channel();
        let cookie = format!("tandem_session={session}");
        let watch = tokio::spawn(watch_board(address, cookie, on_board.clone(), stopped));
        Some((stop, watch))
    } else {
        None
    };
    let started = Instant::now();
    let drivers: Vec<_> = credentials
        .into_iter()
        .zip(1..)
        .map(|(keys, cell)| {
            let seen = at_stations.clone();
            tokio::spawn(drive(address, cell, keys, runs, think, seen))
        })
        .collect();
    let mut latencies = Vec::new();
    for driver in drivers {
        latencies.extend(driver.await.expect("a driver"));
    }
    let seconds = started.elapsed().as_secs_f64();
    let board = match watcher {
        Some((stop, watch)) => {
            // The last changes on their way to the board.
            tokio::time::sleep(Duration::from_millis(500)).await;
            let _ = stop.send(());
            let _ = watch.await;
            Some(board_figures(&at_stations, &on_board))
        }
        None => None,
    };
    let mut events = 0;
    for run in 1..=(cells * runs) as i64 {
        events += db.run_events(run).await.expect("events").len();
    }
    let _ = stop.send(());
    let _ = server.await;
    latencies.sort_by(f64::total_cmp);
    Figures {
        latencies,
        events,
        seconds,
        board,
    }
}

/// One cell: an operator pressing Done at once and a robot reporting success at once,
/// after a think time, for `runs` runs of the reference job; returns the latencies in ms.
async fn drive(
    address: std::net::SocketAddr,
    cell: i64,
    (cookie, token): (String, String),
    runs: usize,
    think: Think,
    seen: Sightings,
) -> Vec<f64> {
    let (robot, _) = tokio_tungstenite::connect_async_with_config(
        format!("ws://{address}/ws/robot/{cell}"),
        Some(client_config()),
        true,
    )
    .await
    .expect("the robot connects");
    let (mut robot_tx, mut robot_rx) = robot.split();
    send(
        &mut robot_tx,
        &FromRobot::Hello {
            actor: "panda".into(),
            token: Some(token),
            skills: None,
        },
    )
    .await;
    let mut station = format!("ws://{address}/ws/hmi/{cell}")
        .into_client_request()
        .expect("a request");
    station
        .headers_mut()
        .insert("cookie", cookie.parse().expect("a cookie"));
    let (hmi, _) =
        tokio_tungstenite::connect_async_with_config(station, Some(client_config()), true)
            .await
            .expect("the HMI connects");
    let (mut hmi_tx, mut hmi_rx) = hmi.split();
    let mut latencies = Vec::new();
    let mut welcomed = false;
    let mut finished_runs = 0;
    let mut last_instruction = String::new();
    let mut last_run = 0;
    let mut sent: Option<Instant> = None;
    let mut answers = 0;
    let deadline = tokio::time::Instant::now() + Duration::from_secs(300);
    while finished_runs < runs {
        tokio::select! {
            message = robot_rx.next() => {
                let Some(Ok(Message::Text(text))) = message else { continue };
                match protocol::parse::<ToRobot>(text.as_str()) {
                    Ok(ToRobot::Welcome { .. }) => {
                        welcomed = true;
                        send(&mut hmi_tx, &FromHmi::StartRun { job: 1 }).await;
                    }
                    Ok(ToRobot::Goal { goal_id, .. }) => {
                        if let Some(at) = sent.take() {
                            latencies.push(at.elapsed().as_secs_f64() * 1000.0);
                        }
                        answers += 1;
                        tokio::time::sleep(think.pause(cell, answers)).await;
                        sent = Some(Instant::now());
                        let result = FromRobot::Result {
                            goal_id, status: GoalStatus::Succeeded, error: None, message: None,
                        };
                        send(&mut robot_tx, &result).await;
                    }
                    _ => {}
                }
            }
            message = hmi_rx.next() => {
                let Some(Ok(Message::Text(text))) = message else { continue };
                let Ok(ToHmi::Snapshot(snapshot)) = protocol::parse::<ToHmi>(text.as_str()) else {
                    continue;
                };
                let Some(run) = snapshot.run else { continue };
                if run.status == RunStatus::Running {
                    sighted(&seen, (cell, run.id, run.step));
                }
                if run.status == RunStatus::Finished && run.id != last_run {
                    last_run = run.id;
                    if let Some(at) = sent.take() {
                        latencies.push(at.elapsed().as_secs_f64() * 1000.0);
                    }
                    finished_runs += 1;
                    if finished_runs < runs && welcomed {
                        send(&mut hmi_tx, &FromHmi::StartRun { job: 1 }).await;
                    }
                    continue;
                }
                let Some(instruction) = run.instruction else { continue };
                if instruction.id == last_instruction {
                    continue;
                }
                last_instruction = instruction.id.clone();
                if let Some(at) = sent.take() {
                    latencies.push(at.elapsed().as_secs_f64() * 1000.0);
                }
                answers += 1;
                        tokio::time::sleep(think.pause(cell, answers)).await;
                sent = Some(Instant::now());
                send(&mut hmi_tx, &FromHmi::Done { instruction_id: instruction.id }).await;
            }
            _ = tokio::time::sleep_until(deadline) => panic!("cell {cell} did not finish its runs"),
        }
    }
    latencies
}

async fn send<S, T>(sink: &mut S, message: &T)
where
    S: SinkExt<Message> + Unpin,
    T: serde::Serialize,
{
    let _ = sink
        .send(Message::Text(protocol::encode(message).into()))
        .await;
}
