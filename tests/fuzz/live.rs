//! The handlers behind the readers, against a live server: generated station and robot
//! messages (well-formed commands with odd values, some naming the instruction or goal the
//! cell has open, so runs really move; and malformed text) sent over real WebSockets (as an
//! enrolled station with an operator signed in, and as the demo cell's robot), and
//! generated upload bodies posted to `/jobs/import` and `/capabilities`. After each input
//! the server must still answer: the socket a probe, the site its front page; no 5xx.

use std::sync::Mutex;

use futures_util::{SinkExt, StreamExt};
use proptest::prelude::*;
use tandem::protocol::{
    self, FromHmi, FromRobot, GoalStatus, MAX_MESSAGE_BYTES, RobotError, ToHmi, ToRobot,
};
use tokio::runtime::Runtime;
use tokio_tungstenite::tungstenite::Message;

use super::documents::{odd_text, raw_text, toml_file};
use super::fuzz;
use super::readers::{hmi_message, robot_message};
use crate::common::people::{enrol, sign_in_at};
use crate::common::{Socket, TestApp, WAIT, spawn_app, ws_request};

/// Stands for the id of what the cell has open now (the instruction, the goal).
const OPEN: &str = "<open>";

fn id() -> impl Strategy<Value = String> {
    prop_oneof![3 => Just(OPEN.to_string()), 1 => odd_text()]
}

fn station_command() -> impl Strategy<Value = String> {
    let command = prop_oneof![
        1 => prop_oneof![1i64..6, any::<i64>()].prop_map(|job| FromHmi::StartRun { job }),
        4 => id().prop_map(|instruction_id| FromHmi::Done { instruction_id }),
        1 => (id(), any::<bool>(), proptest::option::of(odd_text())).prop_map(
            |(instruction_id, retry, note)| FromHmi::Problem { instruction_id, retry, note }
        ),
        1 => odd_text().prop_map(|reason| FromHmi::Abort { reason }),
        1 => Just(FromHmi::Heartbeat),
    ];
    prop_oneof![3 => command.prop_map(|c| protocol::encode(&c)), 1 => hmi_message()]
}

fn robot_command() -> impl Strategy<Value = String> {
    let status = prop_oneof![Just(GoalStatus::Succeeded), Just(GoalStatus::Aborted)];
    let error = proptest::option::of(prop_oneof![
        Just(RobotError::Restorable),
        Just(RobotError::NonRestorable),
    ]);
    let command = prop_oneof![
        1 => (prop_oneof![Just("panda".to_string()), odd_text()], proptest::option::of(odd_text()))
            .prop_map(|(actor, token)| FromRobot::Hello { actor, token, skills: None }),
        2 => id().prop_map(|goal_id| FromRobot::Accepted { goal_id }),
        1 => (id(), odd_text()).prop_map(|(goal_id, reason)| FromRobot::Rejected { goal_id, reason }),
        1 => (id(), any::<f64>()).prop_map(|(goal_id, progress)| FromRobot::Feedback { goal_id, progress }),
        3 => (id(), status, error, proptest::option::of(odd_text())).prop_map(
            |(goal_id, status, error, message)| FromRobot::Result { goal_id, status, error, message }
        ),
        1 => Just(FromRobot::Heartbeat),
    ];
    prop_oneof![3 => command.prop_map(|c| protocol::encode(&c)), 1 => robot_message()]
}

/// One end of a socket the fuzzer drives, with what the cell last said is open.
struct Peer {
    path: String,
    /// The `Cookie` header it connects with: an enrolled station's, with its operator's.
    cookie: Option<String>,
    socket: Option<Socket>,
    open: String,
    /// The last input the server answered, to name when the connection is found gone.
    last: String,
}

/// The socket to `path`, connected first (with `cookie`) if it is not.
async fn connected<'s>(
    socket: &'s mut Option<Socket>,
    app: &TestApp,
    path: &str,
    cookie: Option<&str>,
) -> &'s mut Socket {
    if socket.is_none() {
        let (new, _) = tokio_tungstenite::connect_async(ws_request(&app.ws(path), cookie))
            .await
            .expect("the fuzzer connects");
        *socket = Some(new);
    }
    socket.as_mut().expect("a socket")
}

impl Peer {
    /// Sends `text` (with the open id put in), then a probe the server must answer with
    /// an error: the answer shows the input was handled and the connection lives.
    async fn exchange(&mut self, app: &TestApp, text: &str, probe: &str) {
        let text = text.replace(OPEN, &self.open);
        let cookie = self.cookie.as_deref();
        let socket = connected(&mut self.socket, app, &self.path, cookie).await;
        if let Err(err) = socket.send(Message::Text(text.clone().into())).await {
            panic!(
                "{}: the server closed the connection ({err}) after {:?}",
                self.path, self.last
            );
        }
        self.last = text.clone();
        if text.len() > MAX_MESSAGE_BYTES {
            // Too big: the server closes the connection (with 1009); a new one goes on.
            self.socket = None;
            return;
        }
        socket
            .send(Message::Text(probe.to_string().into()))
            .await
            .expect("the probe is sent");
        loop {
            let next = tokio::time::timeout(WAIT, socket.next())
                .await
                .unwrap_or_else(|_| panic!("{}: no answer in time to {text:?}", self.path));
            let Some(Ok(Message::Text(reply))) = next else {
                panic!(
                    "{}: the connection ended after {text:?}: {next:?}",
                    self.path
                );
            };
            if let Ok(message) = protocol::parse::<ToHmi>(reply.as_str()) {
                match message {
                    ToHmi::Snapshot(s) => {
                        if let Some(i) = s.run.and_then(|r| r.instruction) {
                            self.open = i.id;
                        }
                    }
                    ToHmi::Error { message } if message.contains("probe") => return,
                    _ => {}
                }
            } else if let Ok(message) = protocol::parse::<ToRobot>(reply.as_str()) {
                match message {
                    ToRobot::Goal { goal_id, .. } => self.open = goal_id,
                    ToRobot::Error { message } if message.contains("probe") => return,
                    _ => {}
                }
            }
        }
    }
}

#[test]
fn the_station_and_robot_sockets_handle_every_message_and_stay_up() {
    let runtime = Runtime::new().expect("a runtime");
    let app = runtime.block_on(spawn_app());
    // An enrolled station of cell 1, an operator signed in at it.
    let mut key = runtime.block_on(enrol(&app.db, 1));
    runtime.block_on(sign_in_at(&app.db, &mut key, "Nora Novice"));
    let station = Mutex::new(Peer {
        path: "/ws/hmi/1".into(),
        cookie: Some(key.cookie()),
        socket: None,
        open: String::new(),
        last: String::new(),
    });
    // Each input is a few messages: a run started, then what the fuzzer says.
    let start = protocol::encode(&FromHmi::StartRun { job: 1 });
    // A message of no known type: refused at once, naming its type, in any state.
    let probe = r#"{"type":"probe"}"#;
    fuzz(
        "station socket",
        proptest::collection::vec(station_command(), 1..6),
        |inputs| {
            // A panic while it was held (a failing input) leaves the peer usable.
            let mut station = station.lock().unwrap_or_else(|held| held.into_inner());
            runtime.block_on(async {
                station.exchange(&app, &start, probe).await;
                for text in inputs {
                    station.exchange(&app, text, probe).await;
                }
            });
        },
    );
    // Cell 1 is the demo's: its robot connects without a token.
    let robot = Mutex::new(Peer {
        path: "/ws/robot/1".into(),
        cookie: None,
        socket: None,
        open: String::new(),
        last: String::new(),
    });
    let hello = protocol::encode(&FromRobot::Hello {
        actor: "panda".into(),
        token: None,
        skills: None,
    });
    fuzz(
        "robot socket",
        proptest::collection::vec(robot_command(), 1..6),
        |inputs| {
            let mut robot = robot.lock().unwrap_or_else(|held| held.into_inner());
            runtime.block_on(async {
                robot.exchange(&app, &hello, probe).await;
                for text in inputs {
                    robot.exchange(&app, text, probe).await;
                }
            });
        },
    );
    runtime.block_on(async {
        assert_eq!(app.engineer.get("/").await.status, 200);
    });
}

/// A multipart body: parts with odd names, file names and headers, some cut short.
fn multipart_body() -> impl Strategy<Value = (String, Vec<u8>)> {
    let part = (
        prop_oneof![
            Just("file".to_string()),
            Just("source".to_string()),
            odd_text()
        ],
        odd_text(),
        prop_oneof![
            3 => toml_file(&["name"], &["tasks", "actors"], &["id", "actor", "precedence", "description"]),
            1 => raw_text(),
        ],
        any::<bool>(),
    );
    (
        prop_oneof![Just("XyZ".to_string()), "[a-z0-9'()+_,-./:=?]{0,70}"],
        proptest::collection::vec(part, 0..4),
        any::<bool>(),
    )
        .prop_map(|(boundary, parts, finished)| {
            let mut body = Vec::new();
            for (name, file, text, quoted) in parts {
                body.extend_from_slice(format!("--{boundary}\r\n").as_bytes());
                let name = if quoted { format!("\"{name}\"") } else { name };
                body.extend_from_slice(
                    format!(
                        "Content-Disposition: form-data; name={name}; filename=\"{file}\"\r\n\r\n"
                    )
                    .as_bytes(),
                );
                body.extend_from_slice(text.as_bytes());
                body.extend_from_slice(b"\r\n");
            }
            if finished {
                body.extend_from_slice(format!("--{boundary}--\r\n").as_bytes());
            }
            (format!("multipart/form-data; boundary={boundary}"), body)
        })
}

#[test]
fn the_uploads_answer_every_body_without_a_server_error() {
    let runtime = Runtime::new().expect("a runtime");
    let app = runtime.block_on(spawn_app());
    let post = |path: &str, (kind, body): &(String, Vec<u8>)| {
        runtime.block_on(async {
            match app.engineer.try_post_raw(path, kind, body.clone()).await {
                Ok(reply) => assert!(
                    reply.status < 500,
                    "{path}: {} {}",
                    reply.status,
                    reply.body
                ),
                // A body over the server's limit may be cut off by its 413 before it is sent.
                Err(err) => assert!(body.len() > 1 << 20, "{path}: {err}"),
            }
            assert_eq!(
                app.engineer.get("/").await.status,
                200,
                "the site still answers"
            );
        });
    };
    fuzz("job upload", multipart_body(), |body| {
        post("/jobs/import", body)
    });
    let forms = prop_oneof![
        toml_file(
            &["x"],
            &["agent", "action"],
            &["id", "kind", "model", "skill", "position"]
        )
        .prop_map(|text| {
            let body = format!(
                "text={}",
                url::form_urlencoded::byte_serialize(text.as_bytes()).collect::<String>()
            );
            (
                "application/x-www-form-urlencoded".to_string(),
                body.into_bytes(),
            )
        }),
        raw_text().prop_map(|text| (
            "application/x-www-form-urlencoded".to_string(),
            text.into_bytes()
        )),
        multipart_body(),
    ];
    fuzz("capability form", forms, |body| post("/capabilities", body));
}
