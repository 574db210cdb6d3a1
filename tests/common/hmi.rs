//! A station screen written as a test client: an enrolled station of a cell (its device
//! credential made in the database, as `people` makes them), the operator signed in at it,
//! and the snapshots the server sends, waited for with a timeout.

use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use tandem::core::status::RunStatus;
use tandem::db::Db;
use tandem::protocol::{self, FromHmi, Snapshot, ToHmi};
use tokio_tungstenite::tungstenite::Message;

use super::people::{StationKey, enrol, sign_in_at};
use super::{Socket, TestApp, WAIT, ws_request};

/// A station screen written as a test client.
pub struct Hmi {
    socket: Socket,
    pub last: Snapshot,
    pub errors: Vec<String>,
    /// Whether this screen confirms the cell's steps, as the server last said.
    pub confirms: Option<bool>,
    url: String,
    db: Db,
    /// The station's credential and the operator signed in at it, as its browser holds them.
    pub key: StationKey,
}

/// Opens a station's socket with its browser's `cookie`; `None` while the server is not
/// there.
pub async fn open(url: &str, cookie: &str) -> Option<Socket> {
    let request = ws_request(url, Some(cookie));
    match tokio::time::timeout(
        Duration::from_secs(2),
        tokio_tungstenite::connect_async(request),
    )
    .await
    {
        Ok(Ok((socket, _))) => Some(socket),
        _ => None,
    }
}

impl Hmi {
    /// A new enrolled station of `cell`, nobody signed in yet.
    pub async fn connect(app: &TestApp, cell: i64) -> Hmi {
        let key = enrol(&app.db, cell).await;
        Hmi::connect_with(&app.ws(&format!("/ws/hmi/{cell}")), &app.db, key).await
    }

    /// A new enrolled station of `cell` with `operator` signed in at it.
    pub async fn connect_as(app: &TestApp, cell: i64, operator: &str) -> Hmi {
        let mut key = enrol(&app.db, cell).await;
        sign_in_at(&app.db, &mut key, operator).await;
        Hmi::connect_with(&app.ws(&format!("/ws/hmi/{cell}")), &app.db, key).await
    }

    /// The station of `key` connecting to `url`.
    pub async fn connect_with(url: &str, db: &Db, key: StationKey) -> Hmi {
        let socket = open(url, &key.cookie()).await.expect("the HMI connects");
        let mut hmi = Hmi {
            socket,
            last: Snapshot::default(),
            errors: Vec::new(),
            confirms: None,
            url: url.to_string(),
            db: db.clone(),
            key,
        };
        hmi.wait_for("the first snapshot", |_| true).await;
        hmi
    }

    /// Connects, retrying while the server is not up yet.
    pub async fn connect_retrying(url: &str, db: &Db, key: StationKey) -> Hmi {
        let deadline = tokio::time::Instant::now() + WAIT;
        loop {
            if open(url, &key.cookie()).await.is_some() {
                return Hmi::connect_with(url, db, key).await;
            }
            assert!(
                tokio::time::Instant::now() < deadline,
                "the server did not come back"
            );
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    /// Signs `operator` in at this station (the one before is signed out) and connects
    /// again, as the page does after a sign-in.
    pub async fn sign_in(&mut self, operator: &str) {
        sign_in_at(&self.db, &mut self.key, operator).await;
        self.socket = open(&self.url, &self.key.cookie())
            .await
            .expect("the HMI connects again");
        self.wait_for("the first snapshot", |_| true).await;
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
                        ToHmi::Confirms { confirms } => self.confirms = Some(*confirms),
                        ToHmi::Heartbeat | ToHmi::IdleWarning { .. } | ToHmi::SignedOut { .. } => {}
                    }
                    return Some(message);
                }
                Some(Ok(Message::Close(_))) | None | Some(Err(_)) => return None,
                Some(Ok(_)) => {}
            }
        }
    }

    /// Whether this screen confirms the cell's steps (read from the server if not yet).
    pub async fn confirming(&mut self) -> bool {
        while self.confirms.is_none() {
            self.next().await.expect("the connection stays open");
        }
        self.confirms == Some(true)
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

    /// Starts a run of `job` for `operator`, signing them in at this station first.
    pub async fn start_run(&mut self, app: &TestApp, operator: &str, job: &str) {
        if self.key.operator_name.as_deref() != Some(operator) {
            self.sign_in(operator).await;
        }
        let job = app.job_id(job).await;
        self.send(&FromHmi::StartRun { job }).await;
        self.wait_for("the run to start", |s| {
            s.run
                .as_ref()
                .is_some_and(|r| r.status == RunStatus::Running || r.status == RunStatus::Blocked)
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
                        r.status == RunStatus::Finished
                            || r.status == RunStatus::Aborted
                            || r.instruction.as_ref().is_some_and(|i| i.id != last_id)
                    })
                })
                .await;
            let run = s.run.expect("a run");
            let Some(instruction) = run
                .instruction
                .filter(|_| run.status != RunStatus::Finished)
            else {
                return shown;
            };
            shown.push((instruction.task.clone(), instruction.kind.to_string()));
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
