//! Durability: the real `tandem serve` binary as a child process, killed with SIGKILL in
//! the middle of a run and started again on the same database. The run goes on where it
//! was, the HMI and the Panda reconnect, and each task execution is logged exactly once.

use std::collections::HashMap;
use std::time::Duration;

use crate::common::people::{enrol, sign_in_at};
use crate::common::server::Server;
use crate::common::{Hmi, free_port, tasks};
use tandem::core::status::RunStatus;
use tandem::db::Db;
use tandem::db::states::ExecutionOutcome;
use tandem::panda::{self, PandaSettings};
use tandem::protocol::FromHmi;

fn serve(port: u16, database: &str) -> Server {
    Server::start(port, database, &["--robot-grace", "10"])
}

#[tokio::test]
async fn a_run_killed_with_sigkill_continues_after_a_restart_and_logs_each_task_once() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let database = format!("sqlite://{}", dir.path().join("tandem.db").display());
    let port = free_port();
    let mut server = serve(port, &database);
    let _panda = tokio::spawn(panda::run(PandaSettings {
        url: format!("ws://127.0.0.1:{port}"),
        speed: 0.05,
        heartbeat: Duration::from_secs(1),
        ..PandaSettings::default()
    }));
    let hmi_url = format!("ws://127.0.0.1:{port}/ws/hmi/1");
    let db = server.ready_db().await;
    let mut key = enrol(&db, 1).await;
    sign_in_at(&db, &mut key, "Nora Novice").await;
    let mut hmi = Hmi::connect_retrying(&hmi_url, &db, key.clone()).await;
    hmi.wait_for_robot().await;
    // The seed's first job: Connector box.
    hmi.send(&FromHmi::StartRun { job: 1 }).await;
    let mut shown = Vec::new();
    for n in 1..=2 {
        let s = hmi
            .wait_for("an instruction", |s| {
                s.run
                    .as_ref()
                    .is_some_and(|r| r.instruction.is_some() && r.done.len() == n - 1)
            })
            .await;
        let instruction = s.run.and_then(|r| r.instruction).expect("an instruction");
        shown.push(instruction.task.clone());
        hmi.send(&FromHmi::Done {
            instruction_id: instruction.id,
        })
        .await;
    }
    hmi.wait_for("the panda to work on T4", |s| {
        s.robots
            .iter()
            .any(|r| r.doing.as_ref().is_some_and(|d| d.task == "T4"))
    })
    .await;
    server.kill();

    let mut server = serve(port, &database);
    let mut hmi = Hmi::connect_retrying(&hmi_url, &db, key).await;
    let s = hmi
        .wait_for("the run to be back", |s| s.run.is_some())
        .await;
    let run = s.run.expect("the run");
    assert_eq!(run.status, RunStatus::Running);
    assert_eq!(run.done[..2], ["T1", "T2"]);
    let rest = hmi.done_to_the_end().await;
    shown.extend(tasks(&rest).iter().map(|t| t.to_string()));
    assert_eq!(shown, ["T1", "T2", "T10", "T11", "T12", "T13", "T15"]);
    let run = hmi.last.run.clone().expect("the run");
    assert_eq!(run.status, RunStatus::Finished);

    let db = Db::open(&database).await.expect("the database opens");
    let executions = db.executions(run.id).await.expect("executions");
    let mut count: HashMap<&str, usize> = HashMap::new();
    for e in &executions {
        *count.entry(e.task.as_str()).or_default() += 1;
        assert_eq!(
            e.outcome,
            ExecutionOutcome::Done,
            "{} ended {}",
            e.task,
            e.outcome
        );
    }
    let mut logged: Vec<&str> = count.keys().copied().collect();
    logged.sort_by_key(|t| t[1..].parse::<u32>().unwrap_or(0));
    assert_eq!(
        logged,
        [
            "T1", "T2", "T3", "T4", "T5", "T6", "T10", "T11", "T12", "T13", "T15"
        ]
    );
    assert!(count.values().all(|&n| n == 1), "{count:?}");
    let events = db.run_events(run.id).await.expect("events");
    assert!(
        events.iter().all(|e| !e.event.contains("actor_")),
        "the panda was back within its grace: the restart is no leaving of the robot"
    );
    server.kill();
}

/// `tandem serve --with-panda` on `database`, its robot connecting as cell 1's panda.
pub fn serve_with_panda(port: u16, database: &str) -> Server {
    Server::start(port, database, &["--with-panda"])
}

#[tokio::test]
async fn the_in_process_panda_connects_in_the_demo_and_after_its_robot_was_given_a_token() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let database = format!("sqlite://{}", dir.path().join("tandem.db").display());
    let port = free_port();
    let hmi_url = format!("ws://127.0.0.1:{port}/ws/hmi/1");
    let mut server = serve_with_panda(port, &database);
    let db = server.ready_db().await;
    let key = enrol(&db, 1).await;
    let mut hmi = Hmi::connect_retrying(&hmi_url, &db, key.clone()).await;
    hmi.wait_for_robot().await;
    let demo = db.robot_credential(1, "panda").await.unwrap().unwrap();
    assert_eq!(demo.token_hash, None, "the demo's panda needs no token");
    server.kill();

    // Someone gave the robot a token: the in-process Panda gets a new one of its own.
    crate::common::people::robot_token(&db, 1, "panda").await;
    let _server = serve_with_panda(port, &database);
    let mut hmi = Hmi::connect_retrying(&hmi_url, &db, key).await;
    hmi.wait_for_robot().await;
}
