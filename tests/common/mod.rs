//! What the live tests share: an app on port 0 with a fresh database in a temp dir, an HMI
//! client that waits for the snapshot a test expects, a hand-driven robot, and the
//! simulated Panda. Every wait has a timeout so a broken server fails a test, not hangs it.
//! [`http`]: the one HTTP client; [`browser`]: headless Chromium over WebDriver; [`cli`]:
//! the binary run as a user runs it; [`logged`]: runs logged straight into a database, for
//! the review pages. [`broker`]: a real MQTT broker and a subscriber, for the plant tests.

pub mod broker;
pub mod browser;
pub mod cli;
pub mod durability;
pub mod enrolment;
pub mod hmi;
pub mod http;
pub mod logged;
pub mod people;
pub mod server;
pub mod station;

use std::net::SocketAddr;
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use sqlx::{Connection, SqliteConnection};
use tandem::auth::role::Role;
use tandem::db::Db;
use tandem::panda::{self, PandaSettings};
use tandem::protocol::{self, FromRobot, RobotError, ToRobot};
use tandem::settings::Settings;
use tandem::web::app::Application;
use tempfile::TempDir;
use tokio::net::TcpStream;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::handshake::client::Request;
use tokio_tungstenite::{MaybeTlsStream, WebSocketStream};

pub use self::hmi::{Hmi, do_t1_and_t2, tasks};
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
    /// A client of the app signed in as nobody.
    pub http: Http,
    /// Clients signed in as an engineer, a supervisor, an admin (`people`), for the pages
    /// and forms each role uses.
    pub engineer: Http,
    pub supervisor: Http,
    pub admin: Http,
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
    // The tests' days and shifts are UTC's, whatever the machine's zone.
    settings.clock.set_zone("UTC").expect("UTC");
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
    let signed_in = |role| people::signed_in(&db, address, role);
    let (engineer, supervisor, admin) = (
        signed_in(Role::Engineer).await,
        signed_in(Role::Supervisor).await,
        signed_in(Role::Admin).await,
    );
    TestApp {
        address,
        http: Http::new(address),
        engineer,
        supervisor,
        admin,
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

    /// The simulated Panda connecting with `token` (a cell that is not the demo's).
    pub fn panda_with_token(&self, speed: f64, token: &str) -> JoinHandle<()> {
        tokio::spawn(panda::run(PandaSettings {
            url: format!("ws://{}", self.address),
            speed,
            token: Some(token.to_string()),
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

pub type Socket = WebSocketStream<MaybeTlsStream<TcpStream>>;

/// The upgrade request to the socket at `url`, with the browser's `cookie` if it has one
/// (an enrolled station's, its operator's session).
pub fn ws_request(url: &str, cookie: Option<&str>) -> Request {
    let mut request = url.into_client_request().expect("a WebSocket address");
    if let Some(cookie) = cookie {
        let cookie = cookie.parse().expect("a cookie header");
        request.headers_mut().insert("cookie", cookie);
    }
    request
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
            match self.next_message().await? {
                ToRobot::Heartbeat => {}
                other => return Some(other),
            }
        }
    }

    /// The next message, heartbeats too; `None` when the connection closed.
    pub async fn next_message(&mut self) -> Option<ToRobot> {
        loop {
            let message = tokio::time::timeout(WAIT, self.socket.next())
                .await
                .expect("a message in time");
            match message {
                Some(Ok(Message::Text(text))) => {
                    return Some(protocol::parse(text.as_str()).expect("a server message"));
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
            skills: None,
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
