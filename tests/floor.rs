//! The supervisor's floor without a browser: the board's socket sends the floor and each
//! change, a station's call for help goes to the board and back with who is coming, a
//! second call while one is open is refused, each step reaches the plant broker's outbox,
//! and `/shifts` counts runs and calls by the plant's shift hours in its time zone, a
//! night shift across midnight included.

use futures_util::StreamExt;
use serde_json::Value;
use tokio_tungstenite::tungstenite::Message;

use crate::common::hmi::Hmi;
use crate::common::logged::{DAY, Goes, HOUR, log_run};
use crate::common::people::{name_of, session};
use crate::common::{Socket, TestApp, WAIT, settings, spawn_app, start, ws_request};
use tandem::auth::role::Role;
use tandem::db::audit::{Action, AuditQuery, Author, Record};
use tandem::db::help_calls::{HelpStep, NewHelpCall};
use tandem::floor::help::HelpReason;
use tandem::protocol::FromHmi;

/// The board's socket, opened as the test supervisor.
async fn board(app: &TestApp) -> Socket {
    let name = name_of(Role::Supervisor);
    let token = session(&app.db, &name, &[Role::Supervisor]).await;
    let request = ws_request(
        &app.ws("/ws/board"),
        Some(&format!("tandem_session={token}")),
    );
    let (socket, _) = tokio_tungstenite::connect_async(request)
        .await
        .expect("the board connects");
    socket
}

/// The next message of the board's socket that is not a heartbeat.
async fn next(board: &mut Socket) -> Value {
    loop {
        let message = tokio::time::timeout(WAIT, board.next())
            .await
            .expect("a message in time")
            .expect("the socket is open")
            .expect("a frame");
        if let Message::Text(text) = message {
            let value: Value = serde_json::from_str(text.as_str()).expect("JSON");
            if value["type"] != "heartbeat" {
                return value;
            }
        }
    }
}

/// Reads the board until cell 1 is sent as `pred` says.
async fn cell_1_until(board: &mut Socket, what: &str, pred: impl Fn(&Value) -> bool) -> Value {
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let message = tokio::time::timeout_at(deadline, next(board))
            .await
            .unwrap_or_else(|_| panic!("the board never showed {what}"));
        if message["type"] == "cell" && message["cell"]["id"] == 1 && pred(&message["cell"]) {
            return message["cell"].clone();
        }
    }
}

#[tokio::test]
async fn a_cell_added_while_the_board_is_open_joins_it_and_its_changes_follow() {
    let app = spawn_app().await;
    let mut board = board(&app).await;
    let floor = next(&mut board).await;
    let before = floor["cells"].as_array().expect("the cells").len();
    let added = app
        .engineer
        .post_form("/cells", &[("name", "Line 7 <b>")])
        .await;
    assert_eq!(added.status, 303);
    let cells = app.db.cells().await.expect("cells");
    assert_eq!(cells.len(), before + 1);
    let id = cells.iter().map(|c| c.id).max().expect("the new cell");
    let joined = next(&mut board).await;
    assert_eq!(joined["type"], "cell", "{joined}");
    assert_eq!(joined["cell"]["id"], id, "{joined}");
    assert_eq!(joined["cell"]["name"], "Line 7 <b>", "{joined}");
    // The new cell is watched like the others: renaming it reaches the board.
    let renamed = app
        .engineer
        .post_form(&format!("/cells/{id}"), &[("name", "Line 8")])
        .await;
    assert!(renamed.status < 400, "{}", renamed.status);
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let message = tokio::time::timeout_at(deadline, next(&mut board))
            .await
            .expect("the board shows the new name");
        if message["cell"]["id"] == id && message["cell"]["name"] == "Line 8" {
            break;
        }
    }
}

#[tokio::test]
async fn a_call_for_help_reaches_the_board_and_the_station_hears_who_is_coming() {
    let app = spawn_app().await;
    let mut board = board(&app).await;
    let floor = next(&mut board).await;
    assert_eq!(floor["type"], "floor");
    let cells = floor["cells"].as_array().expect("the cells");
    assert_eq!(cells.len(), app.db.cells().await.expect("cells").len());
    // No robot is connected in the demo: the cell says so before anything runs.
    assert_eq!(cells[0]["state"], "robot-offline", "{}", cells[0]);

    let mut hmi = Hmi::connect_as(&app, 1, "Nora Novice").await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let running = cell_1_until(&mut board, "the run", |c| !c["run"].is_null()).await;
    assert_eq!(running["run"]["operator"], "Nora Novice");
    assert_eq!(running["run"]["step"], 1);

    hmi.send(&FromHmi::CallHelp {
        reason: HelpReason::Material,
        note: Some("bin 4 is empty".into()),
    })
    .await;
    let called = cell_1_until(&mut board, "the call", |c| !c["help"].is_null()).await;
    assert_eq!(called["help"]["reason"], "material");
    assert_eq!(called["help"]["words"], "Material missing");
    assert_eq!(called["help"]["note"], "bin 4 is empty");
    assert_eq!(called["help"]["raised_by"], "Nora Novice");
    hmi.wait_for("the call on the station", |s| s.help.is_some())
        .await;

    hmi.send(&FromHmi::CallHelp {
        reason: HelpReason::Safety,
        note: None,
    })
    .await;
    assert_eq!(
        hmi.error().await,
        "help was called already; the board shows it"
    );

    let id = called["help"]["id"].as_i64().expect("the call's id");
    let answered = app
        .supervisor
        .post_form(&format!("/board/help/{id}/acknowledge"), &[])
        .await;
    assert_eq!(answered.status, 303);
    assert_eq!(answered.location(), "/board");
    let coming = hmi
        .wait_for("who is coming", |s| {
            s.help.as_ref().is_some_and(|h| h.coming.is_some())
        })
        .await;
    let supervisor = name_of(Role::Supervisor);
    assert_eq!(
        coming.help.expect("the call").coming,
        Some(supervisor.clone())
    );
    cell_1_until(&mut board, "the acknowledgement", |c| {
        c["help"]["coming"] == supervisor.as_str()
    })
    .await;
    let twice = app
        .supervisor
        .post_form(&format!("/board/help/{id}/acknowledge"), &[])
        .await;
    assert_eq!(twice.status, 400);
    assert!(twice.body.contains("is coming already"), "{}", twice.body);

    app.supervisor
        .post_form(&format!("/board/help/{id}/resolve"), &[])
        .await;
    hmi.wait_for("the call resolved", |s| s.help.is_none())
        .await;
    cell_1_until(&mut board, "the call resolved", |c| c["help"].is_null()).await;
    let row = app.db.help_call(id).await.expect("read").expect("the call");
    let (raised, acknowledged, resolved) = (
        row.raised_at,
        row.acknowledged_at.expect("acknowledged"),
        row.resolved_at.expect("resolved"),
    );
    assert!(raised <= acknowledged && acknowledged <= resolved);
    assert_eq!(row.resolved_by, Some(supervisor));
    assert!(
        row.run_id.is_some(),
        "the call names the run it was raised in"
    );
    let gone = app
        .supervisor
        .post_form(&format!("/board/help/{id}/resolve"), &[])
        .await;
    assert_eq!(gone.status, 400, "a resolved call is not resolved again");
    // Each step is in the audit trail once, by whom it was taken, refusals not at all.
    let trail = app
        .db
        .audit(&AuditQuery::default(), None)
        .await
        .expect("the audit trail");
    let steps: Vec<_> = trail
        .iter()
        .filter(|r| r.action.starts_with("help "))
        .map(|r| {
            (
                r.action.as_str(),
                r.account_name.as_str(),
                r.subject.as_str(),
            )
        })
        .collect();
    let supervisor = name_of(Role::Supervisor);
    assert_eq!(
        steps,
        [
            ("help resolved", supervisor.as_str(), "cell 1"),
            ("help acknowledged", supervisor.as_str(), "cell 1"),
            ("help called", "Nora Novice", "cell 1"),
        ],
        "newest first"
    );
    let details: Value = serde_json::from_str(&trail[0].details).expect("JSON");
    assert_eq!(details["call"], id);
    assert_eq!(details["reason"], "material");
}

#[tokio::test]
async fn each_step_of_a_call_waits_in_the_outbox_for_the_plant_broker() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut s = settings(&dir, "127.0.0.1:0");
    // A broker nobody listens at: the messages wait for it.
    tandem::settings::key("mqtt.url")
        .expect("the key")
        .set(&mut s, "mqtt://127.0.0.1:9")
        .expect("the broker's address");
    let app = start(dir, &s).await;
    let mut hmi = Hmi::connect_as(&app, 1, "Nora Novice").await;
    hmi.send(&FromHmi::CallHelp {
        reason: HelpReason::Quality,
        note: None,
    })
    .await;
    let call = hmi.wait_for("the call", |s| s.help.is_some()).await;
    let id = call.help.expect("the call").id;
    app.supervisor
        .post_form(&format!("/board/help/{id}/resolve"), &[])
        .await;
    hmi.wait_for("the call resolved", |s| s.help.is_none())
        .await;
    let schema: Value =
        serde_json::from_str(include_str!("../docs/schemas/help-call.schema.json")).unwrap();
    let required: Vec<&str> = schema["required"]
        .as_array()
        .expect("the required fields")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    let kinds: Vec<(String, String)> = app
        .db
        .outbox_after(0, 100)
        .await
        .expect("the outbox")
        .into_iter()
        .filter(|m| m.topic.ends_with("/cell-1/tandem/help"))
        .map(|m| {
            let payload: Value = serde_json::from_slice(&m.message()).expect("JSON");
            for field in &required {
                assert!(payload.get(field).is_some(), "{field} in {payload}");
            }
            (
                payload["kind"].as_str().unwrap_or_default().to_string(),
                payload["reason"].as_str().unwrap_or_default().to_string(),
            )
        })
        .collect();
    assert_eq!(
        kinds,
        [
            ("raised".to_string(), "quality".to_string()),
            ("resolved".to_string(), "quality".to_string())
        ]
    );
}

/// A call for help stored as the cell stores it, raised at `at` and answered `answer_s`
/// and resolved `resolve_s` seconds later.
async fn call_at(app: &TestApp, at: i64, answer_s: i64, resolve_s: i64) {
    let call = NewHelpCall {
        cell: 1,
        run: None,
        reason: HelpReason::Robot,
        note: None,
        at,
        by: "Nora Novice",
    };
    let id = app
        .db
        .raise_help(
            &call,
            |_| Vec::new(),
            |_| Record::new(&Author::command_line(), Action::HelpCalled, "cell 1"),
        )
        .await
        .expect("raised");
    let sara = Author {
        account: None,
        name: "Sara Supervisor".to_string(),
    };
    for (step, action, after) in [
        (HelpStep::Acknowledge, Action::HelpAcknowledged, answer_s),
        (HelpStep::Resolve, Action::HelpResolved, resolve_s),
    ] {
        let supervisor = Record::new(&sara, action, "cell 1");
        let done = app
            .db
            .help_step(id, step, at + after * 1000, &[], &supervisor)
            .await
            .expect("answered");
        assert!(done);
    }
}

#[tokio::test]
async fn shifts_follow_the_plants_hours_and_zone_and_a_night_shift_crosses_midnight() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut s = settings(&dir, "127.0.0.1:0");
    s.clock.set_zone("America/New_York").expect("the zone");
    let app = start(dir, &s).await;
    // DAY is 2026-12-13 00:00 UTC: 19:00 on the 12th in New York (the late shift), then
    // 23:00 and 03:00 the next morning (both the night shift of the 12th).
    let (late, _) = log_run(&app, "Nora Novice", Goes::Clean, DAY).await;
    log_run(&app, "Nora Novice", Goes::Clean, DAY + 4 * HOUR).await;
    let (early_hours, _) = log_run(&app, "Nora Novice", Goes::Aborted, DAY + 8 * HOUR).await;
    call_at(&app, DAY + 5 * HOUR, 30, 120).await;
    call_at(&app, DAY + 6 * HOUR, 90, 300).await;

    let night = app
        .supervisor
        .get("/shifts?date=2026-12-12&shift=night")
        .await;
    assert_eq!(night.status, 200, "{}", night.body);
    let page = night.body;
    assert!(
        page.contains(r#"<span id="shift-hours">22:00-06:00</span>"#),
        "{page}"
    );
    assert!(page.contains("America/New_York"));
    assert!(page.contains(r#"<td class="runs">2</td>"#), "{page}");
    assert!(page.contains(r#"<td class="calls">2</td>"#), "{page}");
    assert!(page.contains(r#"<td class="answer">60.0 s</td>"#), "{page}");
    assert!(
        page.contains(r#"<td class="resolve">210.0 s</td>"#),
        "{page}"
    );
    assert!(page.contains(&format!("/runs/{early_hours}")));
    // The call's times are the plant's: 00:00 and 01:00 in New York.
    assert!(page.contains("2026-12-13 00:00:00 EST"), "{page}");
    assert!(page.contains("Sara Supervisor, after 30.0 s"), "{page}");
    assert!(
        page.contains("/shifts?date=2026-12-12&#38;shift=late"),
        "{page}"
    );
    assert!(
        page.contains("/shifts?date=2026-12-13&#38;shift=early"),
        "{page}"
    );

    let evening = app
        .supervisor
        .get("/shifts?date=2026-12-12&shift=late")
        .await
        .body;
    assert!(evening.contains(r#"<td class="runs">1</td>"#), "{evening}");
    assert!(evening.contains(r#"<td class="calls">0</td>"#));
    assert!(
        evening.contains(r#"<tr class="job"><td>Connector box</td><td class="built">1</td>"#),
        "{evening}"
    );

    // Other pages write the same moments in the plant's zone, and read its days.
    let runs = app
        .supervisor
        .get("/runs?from=2026-12-12&to=2026-12-12")
        .await
        .body;
    assert!(runs.contains("2026-12-12 19:00:00 EST"), "{runs}");
    assert!(runs.contains(&format!("/runs/{late}")));
    assert!(
        !runs.contains(&format!("/runs/{early_hours}\"")),
        "03:00 on the 13th is not the 12th"
    );

    for (query, field) in [
        ("date=12/12/2026", "date:"),
        ("date=2026-12-12&shift=graveyard", "graveyard"),
    ] {
        let refused = app.supervisor.get(&format!("/shifts?{query}")).await;
        assert_eq!(refused.status, 400, "{query}");
        assert!(refused.body.contains(field), "{}", refused.body);
    }
}
