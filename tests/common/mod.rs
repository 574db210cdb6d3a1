//! What the live tests share: an app on port 0 with a fresh database in a temp dir, an HMI
//! client that waits for the snapshot a test expects, a hand-driven robot, and the
//! simulated Panda. Every wait has a timeout so a broken server fails a test, not hangs it.
//! [`http`]: the one HTTP client; [`browser`]: headless Chromium over WebDriver; [`cli`]:
//! the binary run as a user runs it; [`logged`]: runs logged straight into a database, for
//! the review pages.

pub mod browser;
pub mod cli;
pub mod http;
pub mod logged;

use std::net::SocketAddr;
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use sqlx::{Connection, SqliteConnection};
use tandem::db::Db;
use tandem::panda::{self, PandaSettings};
use tandem::protocol::{self, FromHmi, FromRobot, RobotError, Snapshot, ToHmi, ToRobot};
use tandem::settings::Settings;
use tandem::web::app::Application;
use tempfile::TempDir;
use tokio::net::TcpStream;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::{MaybeTlsStream, WebSocketStream};

use self::http::Http;

pub const WAIT: Duration = Duration::from_secs(30);

/// A port free now on 127.0.0.1, for a server that must come back on the same address.
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

pub struct TestApp {
    pub address: SocketAddr,
    /// A client of the app, for the pages and forms.
    pub http: Http,
    pub db: Db,
    pub dir: TempDir,
    stop: Option<oneshot::Sender<()>>,
    server: Option<JoinHandle<()>>,
}

pub fn settings(dir: &TempDir, bind: &str) -> Settings {
    let mut settings = Settings {
        bind: bind.to_string(),
        database: format!("sqlite://{}", dir.path().join("tandem.db").display()),
        heartbeat: Duration::from_secs(1),
        ..Settings::default()
    };
    settings.cell.robot_grace = Duration::from_millis(300);
    settings
}

pub async fn spawn_app() -> TestApp {
    spawn_app_with_grace(Duration::from_millis(300)).await
}

/// An app whose robots may be away for `grace` before their running goal fails.
pub async fn spawn_app_with_grace(grace: Duration) -> TestApp {
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut s = settings(&dir, "127.0.0.1:0");
    s.cell.robot_grace = grace;
    start(dir, &s).await
}

/// Starts the app with `settings` on the database in `dir`.
pub async fn start(dir: TempDir, settings: &Settings) -> TestApp {
    let app = Application::build(settings).await.expect("the app builds");
    let address = app.address();
    let db = app.db().clone();
    let (stop, stopped) = oneshot::channel::<()>();
    let server = tokio::spawn(async move {
        let _ = app
            .run_until(async {
                let _ = stopped.await;
            })
            .await;
    });
    TestApp {
        address,
        http: Http::new(address),
        db,
        dir,
        stop: Some(stop),
        server: Some(server),
    }
}

impl TestApp {
    pub fn ws(&self, path: &str) -> String {
        format!("ws://{}{path}", self.address)
    }

    pub fn url(&self, path: &str) -> String {
        format!("http://{}{path}", self.address)
    }

    /// Shuts the server down and waits for it; the database dir stays for a restart.
    pub async fn stop(&mut self) -> TempDir {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(server) = self.server.take() {
            let _ = tokio::time::timeout(WAIT, server).await;
        }
        std::mem::replace(&mut self.dir, tempfile::tempdir().expect("a temp dir"))
    }

    pub fn panda(&self, speed: f64, fail: &[(&str, RobotError)]) -> JoinHandle<()> {
        tokio::spawn(panda::run(PandaSettings {
            url: format!("ws://{}", self.address),
            speed,
            fail: fail.iter().map(|(t, k)| (t.to_string(), *k)).collect(),
            heartbeat: Duration::from_secs(1),
            ..PandaSettings::default()
        }))
    }

    pub async fn job_id(&self, name: &str) -> i64 {
        let jobs = self.db.jobs().await.expect("jobs");
        jobs.iter().find(|j| j.name == name).expect("the job").id
    }

    pub async fn operator_id(&self, name: &str) -> i64 {
        let operators = self.db.operators().await.expect("operators");
        operators
            .iter()
            .find(|o| o.name == name)
            .expect("the operator")
            .id
    }
}

/// Another program holding the database's write lock (a backup, someone in the sqlite3
/// shell): the server's writes wait SQLite's busy timeout (5 s), then fail.
pub struct WriteLock(SqliteConnection);

impl TestApp {
    pub async fn lock_writes(&self) -> WriteLock {
        let url = format!("sqlite://{}", self.dir.path().join("tandem.db").display());
        let mut other = SqliteConnection::connect(&url)
            .await
            .expect("a second connection");
        sqlx::query("BEGIN IMMEDIATE")
            .execute(&mut other)
            .await
            .expect("the write lock");
        WriteLock(other)
    }
}

impl WriteLock {
    pub async fn release(mut self) {
        sqlx::query("ROLLBACK")
            .execute(&mut self.0)
            .await
            .expect("the lock released");
    }
}

type Socket = WebSocketStream<MaybeTlsStream<TcpStream>>;

/// A station screen written as a test client.
pub struct Hmi {
    socket: Socket,
    pub last: Snapshot,
    pub errors: Vec<String>,
}

impl Hmi {
    pub async fn connect(url: &str) -> Hmi {
        let (socket, _) = tokio::time::timeout(WAIT, tokio_tungstenite::connect_async(url))
            .await
            .expect("connect in time")
            .expect("the HMI connects");
        let mut hmi = Hmi {
            socket,
            last: Snapshot::default(),
            errors: Vec::new(),
        };
        hmi.wait_for("the first snapshot", |_| true).await;
        hmi
    }

    /// Connects, retrying while the server is not up yet.
    pub async fn connect_retrying(url: &str) -> Hmi {
        let deadline = tokio::time::Instant::now() + WAIT;
        loop {
            if let Ok(Ok((socket, _))) = tokio::time::timeout(
                Duration::from_secs(2),
                tokio_tungstenite::connect_async(url),
            )
            .await
            {
                let mut hmi = Hmi {
                    socket,
                    last: Snapshot::default(),
                    errors: Vec::new(),
                };
                hmi.wait_for("the first snapshot", |_| true).await;
                return hmi;
            }
            assert!(
                tokio::time::Instant::now() < deadline,
                "the server did not come back"
            );
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    pub async fn send(&mut self, message: &FromHmi) {
        self.send_text(&protocol::encode(message)).await;
    }

    pub async fn send_text(&mut self, text: &str) {
        self.socket
            .send(Message::Text(text.to_string().into()))
            .await
            .expect("the HMI sends");
    }

    /// The next message from the server, or `None` when the connection closed.
    pub async fn next(&mut self) -> Option<ToHmi> {
        loop {
            let message = tokio::time::timeout(WAIT, self.socket.next())
                .await
                .expect("a message in time");
            match message {
                Some(Ok(Message::Text(text))) => {
                    let message: ToHmi = protocol::parse(text.as_str()).expect("a server message");
                    match &message {
                        ToHmi::Snapshot(s) => self.last = (**s).clone(),
                        ToHmi::Error { message } => self.errors.push(message.clone()),
                        ToHmi::Heartbeat => {}
                    }
                    return Some(message);
                }
                Some(Ok(Message::Close(_))) | None | Some(Err(_)) => return None,
                Some(Ok(_)) => {}
            }
        }
    }

    /// Waits until a robot of the station's cell is connected.
    pub async fn wait_for_robot(&mut self) -> Snapshot {
        self.wait_for("the panda to connect", |s| {
            s.robots.iter().any(|r| r.connected)
        })
        .await
    }

    /// Waits for a snapshot that satisfies `pred` (the current one counts).
    pub async fn wait_for(&mut self, what: &str, pred: impl Fn(&Snapshot) -> bool) -> Snapshot {
        if pred(&self.last) {
            return self.last.clone();
        }
        let deadline = tokio::time::Instant::now() + WAIT;
        loop {
            match tokio::time::timeout_at(deadline, self.next()).await {
                Ok(Some(ToHmi::Snapshot(s))) if pred(&s) => return *s,
                Ok(Some(_)) => {}
                Ok(None) => panic!("the connection closed while waiting for {what}"),
                Err(_) => panic!(
                    "timed out waiting for {what}; errors: {:?}; last: {:#?}",
                    self.errors, self.last
                ),
            }
        }
    }

    /// Waits for the next error message.
    pub async fn error(&mut self) -> String {
        let deadline = tokio::time::Instant::now() + WAIT;
        loop {
            match tokio::time::timeout_at(deadline, self.next()).await {
                Ok(Some(ToHmi::Error { message })) => return message,
                Ok(Some(_)) => {}
                Ok(None) => panic!("the connection closed while waiting for an error"),
                Err(_) => panic!("timed out waiting for an error"),
            }
        }
    }

    pub async fn start_run(&mut self, app: &TestApp, operator: &str, job: &str) {
        let (operator, job) = (app.operator_id(operator).await, app.job_id(job).await);
        self.send(&FromHmi::StartRun { operator, job }).await;
        self.wait_for("the run to start", |s| {
            s.run
                .as_ref()
                .is_some_and(|r| r.status == "running" || r.status == "blocked")
        })
        .await;
    }

    /// Presses Done on every instruction until the run ends; returns the tasks shown, with
    /// the instruction kind ("step" or "merged").
    pub async fn done_to_the_end(&mut self) -> Vec<(String, String)> {
        let mut shown: Vec<(String, String)> = Vec::new();
        let mut last_id = String::new();
        loop {
            let s = self
                .wait_for("a new instruction or the end", |s| {
                    s.run.as_ref().is_some_and(|r| {
                        r.status == "finished"
                            || r.status == "aborted"
                            || r.instruction.as_ref().is_some_and(|i| i.id != last_id)
                    })
                })
                .await;
            let run = s.run.expect("a run");
            let Some(instruction) = run.instruction.filter(|_| run.status != "finished") else {
                return shown;
            };
            shown.push((instruction.task.clone(), instruction.kind.clone()));
            last_id = instruction.id.clone();
            self.send(&FromHmi::Done {
                instruction_id: instruction.id,
            })
            .await;
        }
    }
}

/// Presses Done on the operator's first two tasks (T1, T2).
pub async fn do_t1_and_t2(hmi: &mut Hmi) {
    for n in 1..=2 {
        let s = hmi
            .wait_for("an instruction", |s| {
                s.run
                    .as_ref()
                    .is_some_and(|r| r.instruction.is_some() && r.done.len() == n - 1)
            })
            .await;
        let id = s
            .run
            .and_then(|r| r.instruction)
            .map(|i| i.id)
            .unwrap_or_default();
        hmi.send(&FromHmi::Done { instruction_id: id }).await;
    }
}

/// The tasks of a list, without the kinds.
pub fn tasks(shown: &[(String, String)]) -> Vec<&str> {
    shown.iter().map(|(t, _)| t.as_str()).collect()
}

/// A robot driven by hand.
pub struct Robot {
    socket: Socket,
}

impl Robot {
    pub async fn connect(app: &TestApp) -> Robot {
        Robot::connect_to(app, 1).await
    }

    pub async fn connect_to(app: &TestApp, cell: i64) -> Robot {
        let (socket, _) = tokio_tungstenite::connect_async(app.ws(&format!("/ws/robot/{cell}")))
            .await
            .expect("the robot connects");
        Robot { socket }
    }

    pub async fn send(&mut self, message: &FromRobot) {
        self.send_text(&protocol::encode(message)).await;
    }

    pub async fn send_text(&mut self, text: &str) {
        self.socket
            .send(Message::Text(text.to_string().into()))
            .await
            .expect("the robot sends");
    }

    /// The next message that is not a heartbeat; `None` when the connection closed.
    pub async fn next(&mut self) -> Option<ToRobot> {
        loop {
            let message = tokio::time::timeout(WAIT, self.socket.next())
                .await
                .expect("a message in time");
            match message {
                Some(Ok(Message::Text(text))) => {
                    match protocol::parse::<ToRobot>(text.as_str()).expect("a server message") {
                        ToRobot::Heartbeat => {}
                        other => return Some(other),
                    }
                }
                Some(Ok(Message::Close(_))) | None | Some(Err(_)) => return None,
                Some(Ok(_)) => {}
            }
        }
    }

    /// Says hello as the panda and expects the welcome.
    pub async fn hello(&mut self) {
        self.send(&FromRobot::Hello {
            actor: "panda".into(),
            token: None,
        })
        .await;
        assert!(matches!(self.next().await, Some(ToRobot::Welcome { .. })));
    }

    /// The next goal: (goal id, task).
    pub async fn goal(&mut self) -> (String, String) {
        loop {
            match self.next().await {
                Some(ToRobot::Goal { goal_id, task, .. }) => return (goal_id, task),
                Some(_) => {}
                None => panic!("the connection closed while waiting for a goal"),
            }
        }
    }

    pub async fn close(mut self) {
        let _ = self.socket.close(None).await;
    }
}
