//! The clients that drive a server's cells (the server is a binary in its own process, see
//! `server`): per cell a station pressing Done and a robot reporting success, each after
//! its own think time, for a number of runs of the reference job; the latency of every
//! report to the station showing it done.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use tandem::auth::secret::{new_token, token_hash};
use tandem::core::job::ActorKind;
use tandem::core::status::RunStatus;
use tandem::db::Db;
use tandem::db::audit::Author;
use tandem::panda::client_config;
use tandem::protocol::{self, FromHmi, FromRobot, GoalStatus, ToHmi, ToRobot};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

use crate::board::{self, BoardFigures, Sightings};
use crate::server::Server;

/// Think time before each answer: from .0 to .1 ms, spread evenly (the same for every run).
#[derive(Clone, Copy)]
pub(crate) struct Think(pub u64, pub u64);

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
            Think(from, to) if from == to => write!(f, "{from} ms"),
            Think(from, to) => write!(f, "{from}-{to} ms"),
        }
    }
}

/// The operator's and the robot's think times.
#[derive(Clone, Copy)]
pub(crate) struct Pace {
    pub operator: Think,
    pub robot: Think,
}

impl Pace {
    pub(crate) const fn both(think: Think) -> Pace {
        Pace {
            operator: think,
            robot: think,
        }
    }
}

impl std::fmt::Display for Pace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.operator.0 == self.robot.0 && self.operator.1 == self.robot.1 {
            write!(f, "{}", self.operator)
        } else {
            write!(f, "operator {}, robot {}", self.operator, self.robot)
        }
    }
}

pub(crate) struct Figures {
    /// Sorted, ms.
    pub latencies: Vec<f64>,
    pub events: usize,
    pub seconds: f64,
    /// The server's CPU time (user and system) while the cells ran, ms.
    pub server_cpu_ms: f64,
    pub board: Option<BoardFigures>,
}

/// Runs `runs` runs in each of `cells` cells against the server `binary`, on a new database
/// in `dir` made here (the cells, their stations enrolled with the operator signed in,
/// their robots' tokens) before the server starts; with `board`, the supervisor's board is
/// open meanwhile.
pub(crate) async fn measure(
    dir: &std::path::Path,
    binary: &str,
    (cells, runs): (usize, usize),
    pace: Pace,
    board: bool,
) -> Figures {
    let path = dir.join("bench.db");
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{suffix}", path.display()));
    }
    let database = format!("sqlite://{}", path.display());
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
    let nora = account(&db, "Nora Novice").await;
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
    let supervisor = new_token();
    let sara = account(&db, "Sara Supervisor").await;
    db.create_session(&token_hash(&supervisor), sara, None)
        .await
        .expect("the supervisor signed in");
    let server = Server::start(binary, &database);
    let (at_stations, on_board) = (Sightings::default(), Sightings::default());
    let watcher = board.then(|| {
        let (stop, stopped) = tokio::sync::oneshot::channel();
        let cookie = format!("tandem_session={supervisor}");
        let seen = on_board.clone();
        let watch = tokio::spawn(board::watch(server.address.clone(), cookie, seen, stopped));
        (stop, watch)
    });
    let started = Instant::now();
    let cpu_before = server.cpu_ms();
    let drivers: Vec<_> = credentials
        .into_iter()
        .zip(1..)
        .map(|(keys, cell)| {
            let (address, seen) = (server.address.clone(), at_stations.clone());
            tokio::spawn(drive(address, cell, keys, (runs, pace), seen))
        })
        .collect();
    let mut latencies = Vec::new();
    for driver in drivers {
        latencies.extend(driver.await.expect("a driver"));
    }
    let seconds = started.elapsed().as_secs_f64();
    let server_cpu_ms = server.cpu_ms() - cpu_before;
    let board = match watcher {
        Some((stop, watch)) => {
            // The last changes on their way to the board.
            tokio::time::sleep(Duration::from_millis(500)).await;
            let _ = stop.send(());
            let _ = watch.await;
            Some(board::figures(&at_stations, &on_board))
        }
        None => None,
    };
    let mut events = 0;
    for run in 1..=(cells * runs) as i64 {
        events += db.run_events(run).await.expect("events").len();
    }
    drop(server);
    latencies.sort_by(f64::total_cmp);
    Figures {
        latencies,
        events,
        seconds,
        server_cpu_ms,
        board,
    }
}

async fn account(db: &Db, name: &str) -> i64 {
    db.account_named(name)
        .await
        .expect("accounts")
        .expect("an account of the demo")
        .0
        .id
}

/// What a cell's clients will send when their think time is over.
enum Answer {
    Done { instruction_id: String },
    Result { goal_id: String },
}

/// One cell: an operator pressing Done and a robot reporting success, each after its own
/// think time and independently of the other (they work in parallel where the job lets
/// them), for `runs` runs of the reference job. A report's latency ends when the station
/// shows its task done: the snapshot of the commit that holds it, which carries the next
/// instruction (a robot's next goal is sent just before it). The robot answers each of the
/// server's heartbeats, as a driver does. Returns the latencies in ms.
async fn drive(
    address: String,
    cell: i64,
    (cookie, token): (String, String),
    (runs, pace): (usize, Pace),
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
    let hello = FromRobot::Hello {
        actor: "panda".into(),
        token: Some(token),
        skills: None,
    };
    send(&mut robot_tx, &hello).await;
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
    let (mut finished_runs, mut finished_run) = (0, 0);
    let mut last_instruction = String::new();
    // The run the station shows and how many of its tasks it has shown done.
    let (mut run_id, mut shown_done) = (0, 0);
    // Task -> when its report was sent.
    let mut reported: HashMap<String, Instant> = HashMap::new();
    // Answers waiting for their think time, with when each is due and its task.
    let mut thinking: Vec<(tokio::time::Instant, String, Answer)> = Vec::new();
    let mut answers = 0;
    let deadline = tokio::time::Instant::now() + Duration::from_secs(600);
    while finished_runs < runs {
        let due = thinking.iter().map(|(at, ..)| *at).min();
        tokio::select! {
            message = robot_rx.next() => {
                let Some(Ok(Message::Text(text))) = message else { continue };
                match protocol::parse::<ToRobot>(text.as_str()) {
                    Ok(ToRobot::Welcome { .. }) => {
                        send(&mut hmi_tx, &FromHmi::StartRun { job: 1 }).await;
                    }
                    Ok(ToRobot::Goal { goal_id, task, .. }) => {
                        answers += 1;
                        let at = tokio::time::Instant::now() + pace.robot.pause(cell, answers);
                        thinking.push((at, task, Answer::Result { goal_id }));
                    }
                    Ok(ToRobot::Heartbeat) => send(&mut robot_tx, &FromRobot::Heartbeat).await,
                    _ => {}
                }
            }
            message = hmi_rx.next() => {
                let Some(Ok(Message::Text(text))) = message else { continue };
                let Ok(ToHmi::Snapshot(snapshot)) = protocol::parse::<ToHmi>(text.as_str()) else {
                    continue;
                };
                let Some(run) = snapshot.run else { continue };
                if run.id != run_id {
                    (run_id, shown_done) = (run.id, 0);
                }
                for task in run.done.iter().skip(shown_done) {
                    if let Some(at) = reported.remove(task) {
                        latencies.push(at.elapsed().as_secs_f64() * 1000.0);
                    }
                }
                shown_done = run.done.len();
                if run.status == RunStatus::Finished {
                    if run.id != finished_run {
                        finished_run = run.id;
                        finished_runs += 1;
                        if finished_runs < runs {
                            send(&mut hmi_tx, &FromHmi::StartRun { job: 1 }).await;
                        }
                    }
                    continue;
                }
                if run.status == RunStatus::Running {
                    board::sighted(&seen, (cell, run.id, run.step));
                }
                let Some(instruction) = run.instruction else { continue };
                if instruction.id == last_instruction {
                    continue;
                }
                last_instruction = instruction.id.clone();
                answers += 1;
                let at = tokio::time::Instant::now() + pace.operator.pause(cell, answers);
                thinking.push((at, instruction.task, Answer::Done { instruction_id: instruction.id }));
            }
            () = sleep_until(due) => {
                let now = tokio::time::Instant::now();
                let (ready, waiting) = thinking.into_iter().partition(|(at, ..)| *at <= now);
                thinking = waiting;
                for (_, task, answer) in ready {
                    reported.insert(task, Instant::now());
                    match answer {
                        Answer::Done { instruction_id } => {
                            send(&mut hmi_tx, &FromHmi::Done { instruction_id }).await;
                        }
                        Answer::Result { goal_id } => {
                            let result = FromRobot::Result {
                                goal_id, status: GoalStatus::Succeeded, error: None, message: None,
                            };
                            send(&mut robot_tx, &result).await;
                        }
                    }
                }
            }
            _ = tokio::time::sleep_until(deadline) => panic!("cell {cell} did not finish its runs"),
        }
    }
    latencies
}

/// Waits until `due`; forever without one.
async fn sleep_until(due: Option<tokio::time::Instant>) {
    match due {
        Some(due) => tokio::time::sleep_until(due).await,
        None => std::future::pending().await,
    }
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
