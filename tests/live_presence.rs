//! Robots whose connection the server itself dropped: by restarting, or by making the robot
//! a new token. Neither is the robot leaving: it has the grace period to connect again
//! before its run learns it left, and the in-process Panda comes back with the new token.

use std::time::Duration;

use crate::common::people::{robot_token, session};
use crate::common::server::Server;
use crate::common::{Hmi, Robot, do_t1_and_t2, free_port, settings, spawn_app, start, tasks};
use crate::live_restart::serve_with_panda;
use crate::live_robot::the_operator_gets_the_connectors_as_t3_is_lost;
use tandem::auth::role::Role;
use tandem::panda::{self, PandaSettings};
use tandem::protocol::{FromRobot, GoalStatus};
use tokio::sync::watch;

use crate::common::http::Http;

/// The reference run of Nora at cell 1 with the hand-driven robot on T3; the server then
/// stops and starts again on the same database, with robots' grace `grace`.
async fn restarted_with_the_robot_on_t3(grace: Duration) -> (crate::common::TestApp, String) {
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut s = settings(&dir, "127.0.0.1:0");
    s.cell.robot_grace = grace;
    let mut app = start(dir, &s).await;
    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    do_t1_and_t2(&mut hmi).await;
    let (goal, task) = robot.goal().await;
    assert_eq!(task, "T3");
    let dir = app.stop().await;
    (start(dir, &s).await, goal)
}

#[tokio::test]
async fn a_robot_back_within_its_grace_after_a_restart_never_left_its_run() {
    let (app, goal) = restarted_with_the_robot_on_t3(Duration::from_secs(20)).await;
    let mut robot = Robot::connect(&app).await;
    robot.hello().await;
    let (again, task) = robot.goal().await;
    assert_eq!((again.as_str(), task.as_str()), (goal.as_str(), "T3"));
    robot
        .send(&FromRobot::Result {
            goal_id: goal,
            status: GoalStatus::Succeeded,
            error: None,
            message: None,
        })
        .await;
    assert_eq!(robot.goal().await.1, "T4");
    let run = app.db.last_run(1).await.expect("read").expect("a run");
    let events = app.db.run_events(run.id).await.expect("events");
    assert!(
        events.iter().all(|e| !e.event.contains("actor_")),
        "no leaving logged: {:?}",
        events.iter().map(|e| &e.event).collect::<Vec<_>>()
    );
}

#[tokio::test]
async fn a_robot_not_back_within_its_grace_after_a_restart_leaves_and_its_goal_fails() {
    let (app, _) = restarted_with_the_robot_on_t3(Duration::from_millis(300)).await;
    let mut hmi = Hmi::connect_as(&app, 1, "Nora Novice").await;
    let run = the_operator_gets_the_connectors_as_t3_is_lost(&app, &mut hmi).await;
    let events = app.db.run_events(run).await.expect("events");
    let left: Vec<&str> = events
        .iter()
        .filter(|e| e.event.contains("actor_"))
        .map(|e| e.event.as_str())
        .collect();
    assert_eq!(left, [r#"{"type":"actor_left","actor":"panda"}"#]);
    let shown = hmi.done_to_the_end().await;
    assert_eq!(
        tasks(&shown),
        ["T7", "T8", "T9", "T10", "T11", "T12", "T13", "T15"]
    );
}

#[tokio::test]
async fn the_in_process_panda_connects_again_with_the_token_an_admin_makes_on_cells() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let database = format!("sqlite://{}", dir.path().join("tandem.db").display());
    let port = free_port();
    let server: Server = serve_with_panda(port, &database);
    let db = server.ready_db().await;
    let hmi_url = format!("ws://127.0.0.1:{port}/ws/hmi/1");
    let key = crate::common::people::enrol(&db, 1).await;
    let mut hmi = Hmi::connect_retrying(&hmi_url, &db, key).await;
    hmi.wait_for_robot().await;

    let address = ([127, 0, 0, 1], port).into();
    let cookie = session(&db, "Test Admin", &[Role::Admin]).await;
    let admin = Http::with_cookie(address, &format!("tandem_session={cookie}"));
    let made = admin.post_form("/cells/1/actors/panda/token", &[]).await;
    assert_eq!(made.status, 200, "{}", made.body);
    let credential = db.robot_credential(1, "panda").await.unwrap().unwrap();
    assert!(credential.token_hash.is_some(), "the robot has a token now");
    hmi.wait_for("the old token's connection to close", |s| {
        s.robots.iter().all(|r| !r.connected)
    })
    .await;
    hmi.wait_for("the panda back with the new token", |s| {
        s.robots.iter().any(|r| r.connected)
    })
    .await;
    drop(server);
}

#[tokio::test]
async fn a_panda_refused_at_hello_tries_again_with_the_token_it_has_then() {
    let app = spawn_app().await;
    let token = robot_token(&app.db, 1, "panda").await;
    let (feed, tokens) = watch::channel(Some("an old token".to_string()));
    let _panda = tokio::spawn(panda::run(PandaSettings {
        url: format!("ws://{}", app.address),
        tokens: Some(tokens),
        heartbeat: Duration::from_secs(1),
        ..PandaSettings::default()
    }));
    let mut hmi = Hmi::connect(&app, 1).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert!(
        hmi.last.robots.iter().all(|r| !r.connected),
        "a wrong token is refused"
    );
    feed.send_replace(Some(token));
    hmi.wait_for_robot().await;
}
