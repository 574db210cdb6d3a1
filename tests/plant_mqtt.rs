//! Run events on the plant's MQTT broker (docs/plant.md), against a real mosquitto started
//! on a loopback port: a run of the reference job publishes the documented messages in
//! order; with the broker stopped mid-run every message arrives once it is back, none
//! lost, repeats told by their ids; messages still in the outbox when Tandem stops are
//! sent when it starts again; the server's status says online and offline.

use std::collections::BTreeSet;
use std::time::Duration;

use serde_json::json;
use tandem::protocol::FromHmi;
use tandem::settings::{self, Settings};

use crate::common::broker::{Broker, Received, Subscriber};
use crate::common::{Hmi, TestApp, WAIT, do_t1_and_t2, start};

const FAST: f64 = 0.005;
const PREFIX: &str = "acme/plant1/assembly/line2";

fn with_broker(dir: &tempfile::TempDir, broker: &Broker) -> Settings {
    let mut s = crate::common::settings(dir, "127.0.0.1:0");
    for (key, value) in [
        ("mqtt.url", broker.url()),
        ("mqtt.prefix", PREFIX.to_string()),
        ("mqtt.retry_max_s", "0.3".to_string()),
    ] {
        settings::key(key).unwrap().set(&mut s, &value).unwrap();
    }
    s
}

async fn app_on(broker: &Broker) -> TestApp {
    let dir = tempfile::tempdir().unwrap();
    let s = with_broker(&dir, broker);
    start(dir, &s).await
}

async fn start_product(hmi: &mut Hmi, app: &TestApp, serial: &str) {
    hmi.sign_in("Nora Novice").await;
    let job = app.job_id("Connector box").await;
    hmi.send(&FromHmi::StartProduct {
        job,
        order: None,
        serial: Some(serial.into()),
    })
    .await;
    hmi.wait_for("the run to start", |s| s.run.is_some()).await;
}

fn on(messages: &[Received], suffix: &str) -> Vec<Received> {
    messages
        .iter()
        .filter(|m| m.topic.ends_with(suffix))
        .cloned()
        .collect()
}

fn instruction_ids(events: &[Received], kind: &str) -> Vec<String> {
    events
        .iter()
        .filter(|e| e.kind() == kind)
        .map(|e| e.payload["instruction_id"].as_str().unwrap().to_string())
        .collect()
}

/// The fields docs/schemas/ says a payload on `topic` always has.
fn required(topic: &str) -> Vec<String> {
    let schema = if topic.ends_with("/run/event") {
        include_str!("../docs/schemas/run-event.schema.json")
    } else if topic.ends_with("/run/response") {
        include_str!("../docs/schemas/job-response.schema.json")
    } else {
        include_str!("../docs/schemas/cell-state.schema.json")
    };
    let schema: serde_json::Value = serde_json::from_str(schema).unwrap();
    let fields = schema["required"].as_array().unwrap();
    fields
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect()
}

/// Drops repeats by id, keeping the first of each.
fn once_each(messages: Vec<Received>) -> Vec<Received> {
    let mut seen = BTreeSet::new();
    messages
        .into_iter()
        .filter(|m| seen.insert(m.id()))
        .collect()
}

/// What a whole run published, checked against the run's log: `started` first with its
/// serial, a `dispatched` for every execution in the order they started, a `done` after
/// each, `finished` last; the state running then idle (retained); the job response with
/// every step; ids rising one by one.
async fn check_whole_run(app: &TestApp, messages: &[Received], serial: &str) {
    let events = on(messages, "/cell-1/tandem/run/event");
    let first = &events[0];
    assert_eq!(first.kind(), "started", "{first:?}");
    assert_eq!(first.payload["serial"], serial);
    assert_eq!(first.payload["job"], "Connector box");
    assert_eq!(first.payload["operator"], "Nora Novice");
    assert_eq!(events.last().unwrap().kind(), "finished");
    let run = first.payload["run"].as_i64().unwrap();
    assert!(
        events
            .iter()
            .all(|e| e.payload["run"] == run && e.payload["serial"] == serial)
    );
    let executions = app.db.executions(run).await.unwrap();
    let started: Vec<String> = executions
        .iter()
        .map(|e| e.instruction_id.clone())
        .collect();
    assert_eq!(instruction_ids(&events, "dispatched"), started);
    let done = instruction_ids(&events, "done");
    assert_eq!(
        done.iter().collect::<BTreeSet<_>>(),
        started.iter().collect()
    );
    for id in &done {
        let at = |kind: &str| {
            events
                .iter()
                .position(|e| e.kind() == kind && e.payload["instruction_id"] == id.as_str())
        };
        assert!(
            at("dispatched") < at("done"),
            "{id} is done after it is dispatched"
        );
    }
    let kinds: BTreeSet<&str> = events.iter().map(Received::kind).collect();
    assert_eq!(
        kinds,
        BTreeSet::from(["started", "dispatched", "done", "finished"])
    );
    assert_eq!(events.len(), 2 + 2 * executions.len());

    let states = on(messages, "/cell-1/tandem/state");
    assert!(states.iter().all(|s| s.payload["run"] == run));
    assert_eq!(states.first().unwrap().payload["state"], "running");
    assert_eq!(states.last().unwrap().payload["state"], "idle");

    let response = on(messages, "/cell-1/tandem/run/response");
    let response = &response.last().unwrap().payload;
    assert_eq!(response["outcome"], "finished");
    assert_eq!(response["serial"], serial);
    assert_eq!(response["robots"], json!(["panda"]));
    let steps = response["steps"].as_array().unwrap();
    assert_eq!(steps.len(), executions.len());
    assert!(
        steps
            .iter()
            .all(|s| s["outcome"] == "done" && s["ended_at"].is_i64())
    );

    for m in messages.iter().filter(|m| m.topic.contains("/cell-1/")) {
        for field in required(&m.topic) {
            assert!(m.payload.get(&field).is_some(), "{field} in {m:?}");
        }
    }
    let ids: Vec<i64> = messages
        .iter()
        .filter(|m| m.topic.contains("/cell-1/"))
        .map(Received::id)
        .collect();
    let rising: Vec<i64> = (ids[0]..ids[0] + ids.len() as i64).collect();
    assert_eq!(ids, rising, "every message once, in order");
}

async fn outbox_empties(app: &TestApp) {
    let deadline = tokio::time::Instant::now() + WAIT;
    while app.db.outbox_waiting().await.unwrap() > 0 {
        assert!(tokio::time::Instant::now() < deadline, "the outbox empties");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test]
async fn a_run_of_the_reference_job_publishes_the_documented_messages_in_order() {
    let broker = Broker::start().await;
    let mut sub = Subscriber::connect(&broker, &format!("{PREFIX}/#")).await;
    let app = app_on(&broker).await;
    let _panda = app.panda(FAST, &[]);
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.wait_for_robot().await;
    start_product(&mut hmi, &app, "SN-0042").await;
    hmi.done_to_the_end().await;
    let messages = sub.until("/run/response").await;
    let status = on(&messages, "/tandem/status");
    assert_eq!(status[0].payload, json!("online"));
    let messages: Vec<Received> = messages
        .into_iter()
        .filter(|m| !m.topic.ends_with("/tandem/status"))
        .collect();
    check_whole_run(&app, &messages, "SN-0042").await;
    outbox_empties(&app).await;
    // The broker keeps the cell's state and the server's status for who subscribes later.
    let mut late = Subscriber::connect_as(&broker, &format!("{PREFIX}/#"), "late").await;
    let mut kept = vec![
        late.next_within(WAIT).await.unwrap(),
        late.next_within(WAIT).await.unwrap(),
    ];
    kept.sort_by_key(|m| m.topic.clone());
    assert!(kept.iter().all(|m| m.retain), "{kept:?}");
    assert_eq!(kept[0].topic, format!("{PREFIX}/cell-1/tandem/state"));
    assert_eq!(kept[0].payload["state"], "idle");
    assert_eq!(kept[1].payload, json!("online"));
}

#[tokio::test]
async fn with_the_broker_stopped_mid_run_every_message_arrives_once_it_is_back() {
    let mut broker = Broker::start().await;
    let mut sub = Subscriber::connect(&broker, &format!("{PREFIX}/cell-1/#")).await;
    let app = app_on(&broker).await;
    let _panda = app.panda(FAST, &[]);
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.wait_for_robot().await;
    start_product(&mut hmi, &app, "SN-0043").await;
    do_t1_and_t2(&mut hmi).await;
    broker.stop().await;
    // The cell goes on without the broker: the run finishes, its messages wait.
    hmi.done_to_the_end().await;
    assert!(app.db.outbox_waiting().await.unwrap() > 0);
    broker.resume().await;
    let messages = once_each(sub.until("/run/response").await);
    check_whole_run(&app, &messages, "SN-0043").await;
    outbox_empties(&app).await;
}

#[tokio::test]
async fn messages_left_in_the_outbox_when_tandem_stops_are_sent_when_it_starts_again() {
    let mut broker = Broker::start().await;
    let mut sub = Subscriber::connect(&broker, &format!("{PREFIX}/#")).await;
    let mut app = app_on(&broker).await;
    let panda = app.panda(FAST, &[]);
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.wait_for_robot().await;
    let online = sub.until("/tandem/status").await;
    assert_eq!(online.last().unwrap().payload, json!("online"));
    broker.stop().await;
    start_product(&mut hmi, &app, "SN-0044").await;
    hmi.done_to_the_end().await;
    let waiting = app.db.outbox_waiting().await.unwrap();
    assert!(waiting > 0);
    drop(hmi);
    panda.abort();
    let dir = app.stop().await;
    broker.resume().await;
    let s = with_broker(&dir, &broker);
    let again = start(dir, &s).await;
    let messages = once_each(sub.until("/run/response").await);
    let messages: Vec<Received> = messages
        .into_iter()
        .filter(|m| !m.topic.ends_with("/tandem/status"))
        .collect();
    check_whole_run(&again, &messages, "SN-0044").await;
    outbox_empties(&again).await;
    drop(again);
    let said = sub.until("/tandem/status").await;
    assert_eq!(said.last().unwrap().payload, json!("offline"));
}
