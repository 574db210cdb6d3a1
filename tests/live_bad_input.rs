//! Bad input from peers: malformed and unknown messages, oversized frames, frames that are
//! not UTF-8 or break the WebSocket protocol (each closed with its code), results for goals
//! never given, a job the cell does not offer, unknown cells.

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::protocol::CloseFrame;
use tokio_tungstenite::tungstenite::protocol::frame::Frame;
use tokio_tungstenite::tungstenite::protocol::frame::coding::{CloseCode, Data, OpCode};

use crate::common::http::Reply;
use crate::common::{Hmi, Robot, TestApp, WAIT, people, spawn_app, ws_request};
use tandem::protocol::{FromHmi, FromRobot, GoalStatus, ToRobot};

#[tokio::test]
async fn a_malformed_message_gets_an_error_and_the_connection_stays_open() {
    let app = spawn_app().await;
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.send_text("this is not json").await;
    assert!(hmi.error().await.contains("cannot read the message"));
    hmi.send_text(r#"{"type":"dance"}"#).await;
    assert!(hmi.error().await.contains("dance"));
    // Nobody is signed in at the station yet.
    hmi.send(&FromHmi::StartRun { job: 1 }).await;
    assert_eq!(hmi.error().await, "sign in with your badge or PIN first");
    hmi.start_run(&app, "Nora Novice", "Connector box").await;

    let mut robot = Robot::connect(&app).await;
    robot.send_text("{").await;
    assert!(matches!(robot.next().await, Some(ToRobot::Error { .. })));
    robot
        .send(&FromRobot::Hello {
            actor: "kuka".into(),
            token: None,
            skills: None,
        })
        .await;
    let Some(ToRobot::Error { message }) = robot.next().await else {
        panic!("an unknown actor should be refused");
    };
    assert!(message.contains("'kuka' is not a robot"), "{message}");
    robot
        .send(&FromRobot::Hello {
            actor: "panda".into(),
            token: None,
            skills: None,
        })
        .await;
    assert!(matches!(robot.next().await, Some(ToRobot::Welcome { .. })));
}

#[tokio::test]
async fn a_job_the_cell_does_not_offer_is_refused_and_nothing_starts() {
    let app = spawn_app().await;
    let gearbox = app.job_id("Gearbox cover").await;
    let others: Vec<i64> = app
        .db
        .offered_job_ids(1)
        .await
        .expect("offers")
        .into_iter()
        .filter(|&j| j != gearbox)
        .collect();
    app.db.set_offered_jobs(1, &others).await.expect("set");
    let mut hmi = Hmi::connect_as(&app, 1, "Nora Novice").await;
    hmi.send(&FromHmi::StartRun { job: gearbox }).await;
    let message = hmi.error().await;
    assert_eq!(message, "Gearbox cover is not offered in this cell");
    assert!(app.db.last_run(1).await.expect("read").is_none());
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
}

#[tokio::test]
async fn a_result_for_a_goal_never_given_is_refused() {
    let app = spawn_app().await;
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let mut robot = Robot::connect(&app).await;
    robot
        .send(&FromRobot::Hello {
            actor: "panda".into(),
            token: None,
            skills: None,
        })
        .await;
    assert!(matches!(robot.next().await, Some(ToRobot::Welcome { .. })));
    robot
        .send(&FromRobot::Result {
            goal_id: "r1-T3-1".into(),
            status: GoalStatus::Succeeded,
            error: None,
            message: None,
        })
        .await;
    let Some(ToRobot::Error { message }) = robot.next().await else {
        panic!("the result should be refused");
    };
    assert!(message.contains("was not given"), "{message}");
    let run = hmi.last.run.clone().expect("a run");
    assert!(run.done.is_empty());
}

#[tokio::test]
async fn a_message_over_64_kib_is_refused() {
    let app = spawn_app().await;
    let mut robot = Robot::connect(&app).await;
    let huge = format!(r#"{{"type":"hello","actor":"{}"}}"#, "x".repeat(70 * 1024));
    robot.send_text(&huge).await;
    assert!(robot.next().await.is_none(), "the connection should close");
    let mut again = Robot::connect(&app).await;
    again
        .send(&FromRobot::Hello {
            actor: "panda".into(),
            token: None,
            skills: None,
        })
        .await;
    assert!(matches!(again.next().await, Some(ToRobot::Welcome { .. })));
}

#[tokio::test]
async fn a_message_many_times_the_read_buffer_is_read_whole() {
    let app = spawn_app().await;
    let mut robot = Robot::connect(&app).await;
    // 60 KiB: under the limit, sixty times the server's read buffer.
    let long = format!(r#"{{"type":"hello","actor":"{}"}}"#, "k".repeat(60 * 1024));
    robot.send_text(&long).await;
    let Some(ToRobot::Error { message }) = robot.next().await else {
        panic!("the long hello should be read and answered");
    };
    assert!(
        message.contains("is not a robot"),
        "{} bytes",
        message.len()
    );
}

#[tokio::test]
async fn an_unknown_cell_is_a_404_page() {
    let app = spawn_app().await;
    let Reply { status, body, .. } = app.http.get("/cells/42/hmi").await;
    assert_eq!(status, 404);
    assert!(body.contains("There is no cell"), "{body}");
    let status = app.http.get("/cells/abc/hmi").await.status;
    assert_eq!(status, 404);
    let Reply { status, body, .. } = app.engineer.get("/").await;
    assert_eq!(status, 200);
    assert!(body.contains("Cell 1"));
}

/// The close frame the server answers `message` with on a new connection to `path`, made
/// with `cookie`.
async fn closed_with(
    app: &TestApp,
    path: &str,
    cookie: Option<&str>,
    message: Message,
) -> CloseFrame {
    let request = ws_request(&app.ws(path), cookie);
    let (mut socket, _) = tokio_tungstenite::connect_async(request)
        .await
        .expect("the client connects");
    socket.send(message).await.expect("the frame is sent");
    loop {
        match tokio::time::timeout(WAIT, socket.next()).await {
            Ok(Some(Ok(Message::Close(Some(frame))))) => return frame,
            Ok(Some(Ok(Message::Close(None)))) | Ok(None) => {
                panic!("{path}: closed without a close code")
            }
            Ok(Some(Ok(_))) => {}
            Ok(Some(Err(err))) => panic!("{path}: the connection failed: {err}"),
            Err(_) => panic!("{path}: no close in time"),
        }
    }
}

#[tokio::test]
async fn a_frame_too_big_not_utf8_or_against_the_protocol_is_closed_with_its_code_and_a_reason() {
    let app = spawn_app().await;
    // An enrolled station with its operator signed in; the demo cell's robot.
    let mut key = people::enrol(&app.db, 1).await;
    people::sign_in_at(&app.db, &mut key, "Nora Novice").await;
    let station = key.cookie();
    for (path, cookie) in [("/ws/hmi/1", Some(station.as_str())), ("/ws/robot/1", None)] {
        let huge = Message::Text("x".repeat(70 * 1024).into());
        let frame = closed_with(&app, path, cookie, huge).await;
        assert_eq!(frame.code, CloseCode::Size, "{path}");
        assert!(
            frame.reason.contains("65536 bytes"),
            "{path}: {}",
            frame.reason
        );

        let not_utf8 = Frame::message(vec![b'{', 0xff, 0xfe], OpCode::Data(Data::Text), true);
        let frame = closed_with(&app, path, cookie, Message::Frame(not_utf8)).await;
        assert_eq!(frame.code, CloseCode::Invalid, "{path}");
        assert!(frame.reason.contains("UTF-8"), "{path}: {}", frame.reason);

        // A continuation with nothing to continue.
        let stray = Frame::message(b"x".to_vec(), OpCode::Data(Data::Continue), true);
        let frame = closed_with(&app, path, cookie, Message::Frame(stray)).await;
        assert_eq!(frame.code, CloseCode::Protocol, "{path}");
        assert!(
            frame.reason.contains("protocol"),
            "{path}: {}",
            frame.reason
        );
    }
    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
}

#[tokio::test]
async fn an_idle_operator_is_warned_then_signed_out_and_their_session_ends() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = crate::common::settings(&dir, "127.0.0.1:0");
    s.access.station_idle.sign_out_after = std::time::Duration::from_millis(1500);
    s.access.station_idle.warn_before = std::time::Duration::from_millis(1000);
    let app = crate::common::start(dir, &s).await;
    let mut hmi = Hmi::connect_as(&app, 1, "Nora Novice").await;
    let mut seen = Vec::new();
    while let Some(message) = hmi.next().await {
        match message {
            tandem::protocol::ToHmi::IdleWarning { seconds } => {
                seen.push(format!("warned {seconds}"))
            }
            tandem::protocol::ToHmi::SignedOut { reason } => {
                seen.push(reason);
                break;
            }
            _ => {}
        }
    }
    assert_eq!(
        seen,
        ["warned 1", "Signed out after 1 second without activity."]
    );
    // The session has ended: an action now is refused, and the station shows the sign-in.
    let mut again =
        crate::common::Hmi::connect_with(&app.ws("/ws/hmi/1"), &app.db, hmi.key.clone()).await;
    again.send(&FromHmi::StartRun { job: 1 }).await;
    assert_eq!(again.error().await, "sign in with your badge or PIN first");
}
