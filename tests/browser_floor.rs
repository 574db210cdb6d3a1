//! The supervisor's floor in a real headless Chromium: the board shows a blocked cell and a
//! station's call for help as they happen, without a reload (how soon is the cells bench's
//! board case, not a clock in a test), the supervisor's "I'm coming"
//! shows on the station with their name, and resolving it logs the call's three times,
//! which `/shifts` counts.

use std::time::{Duration, Instant};

use fantoccini::{Client, Locator};

use crate::common::WAIT;
use crate::common::browser::{
    Browser, click, done_pressable, screenshot, signed_in, station_with, text, type_into, wait_text,
};
use crate::common::people::{self, name_of};
use crate::common::{settings, spawn_app, start};
use tandem::auth::role::Role;

/// The text of the first element `css` finds ("" when there is none).
async fn css_text(client: &Client, css: &str) -> String {
    match client.find(Locator::Css(css)).await {
        Ok(element) => element.text().await.unwrap_or_default(),
        Err(_) => String::new(),
    }
}

/// Waits until the board's card of cell 1 satisfies `pred` (its state and its text);
/// fails after the tests' wait.
async fn board_shows(board: &Client, what: &str, pred: impl Fn(&str, &str) -> bool) {
    let start = Instant::now();
    loop {
        let card = board.find(Locator::Id("board-cell-1")).await;
        if let Ok(card) = card {
            let state = card
                .attr("data-state")
                .await
                .ok()
                .flatten()
                .unwrap_or_default();
            let words = card.text().await.unwrap_or_default();
            if pred(&state, &words) {
                return;
            }
        }
        assert!(start.elapsed() < WAIT, "the board never showed {what}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// The supervisor's board, open and live.
async fn open_board(app: &crate::common::TestApp) -> Browser {
    let b = signed_in(app, Role::Supervisor).await;
    b.client
        .goto(&app.url("/board"))
        .await
        .expect("the board opens");
    wait_text(&b.client, "board-connection", "the board live", |t| {
        t == "live"
    })
    .await;
    b
}

#[tokio::test]
async fn the_board_shows_a_blocked_cell_and_a_call_for_help_at_once_and_the_station_hears_who_comes()
 {
    // The plant is in Tokyo: the board and the shift write Tokyo's times.
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut settings = settings(&dir, "127.0.0.1:0");
    settings.clock.set_zone("Asia/Tokyo").expect("the zone");
    let app = start(dir, &settings).await;
    let board = open_board(&app).await;
    assert!(
        css_text(&board.client, ".board-head")
            .await
            .contains("Times in Asia/Tokyo"),
        "the board names the plant's zone"
    );
    board_shows(
        &board.client,
        "the cell without its robot",
        |state, words| state == "robot-offline" && words.contains("Robot offline: panda"),
    )
    .await;

    // The gearbox cover needs the robot, which is not there: the run blocks at the cover.
    let station = station_with(&app, 1, Some("Erik Expert")).await;
    let job = station
        .client
        .find(Locator::Id("job"))
        .await
        .expect("which job");
    job.select_by_label("Gearbox cover").await.expect("the job");
    click(&station.client, "start-run").await;
    let deadline = Instant::now() + WAIT;
    while text(&station.client, "blocked-reason").await.is_empty() {
        if done_pressable(&station.client).await {
            click(&station.client, "done").await;
        }
        assert!(Instant::now() < deadline, "the run never blocked");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    board_shows(&board.client, "the blocked cell", |state, words| {
        state == "blocked"
            && words.contains("Blocked: “Screw the cover down” needs the robot panda")
    })
    .await;
    let operator = css_text(&board.client, "#board-cell-1 .board-operator").await;
    assert_eq!(operator, "Erik Expert");

    // The operator calls for help from the station.
    click(&station.client, "call-help").await;
    wait_text(&station.client, "help-title", "the reasons", |t| {
        t == "Call a supervisor. Why?"
    })
    .await;
    click(&station.client, "help-send").await;
    wait_text(&station.client, "help-needs", "a reason asked for", |t| {
        t == "Choose a reason first."
    })
    .await;
    station
        .client
        .find(Locator::Css("#help-reasons [data-reason='material']"))
        .await
        .expect("the reason")
        .click()
        .await
        .expect("chosen");
    type_into(&station.client, "help-note", "bin 4 is empty").await;
    click(&station.client, "help-send").await;
    board_shows(&board.client, "the call for help", |_, words| {
        words.contains("Help called: Material missing") && words.contains("bin 4 is empty")
    })
    .await;
    // Raised at the plant's time of day.
    let said = css_text(&board.client, "#board-cell-1 .board-help .muted").await;
    let now = tandem::db::now_ms();
    let in_tokyo = |ms: i64| {
        let t = jiff::Timestamp::from_millisecond(ms).expect("a time");
        t.in_tz("Asia/Tokyo")
            .expect("Tokyo")
            .strftime(" at %H:%M")
            .to_string()
    };
    assert!(
        said.ends_with(&in_tokyo(now)) || said.ends_with(&in_tokyo(now - 60_000)),
        "{said}"
    );
    screenshot(&board.client, "board-help-called").await;
    let said = wait_text(&station.client, "help-status", "the call said", |t| {
        !t.is_empty()
    })
    .await;
    assert_eq!(
        said,
        "Help called (Material missing). A supervisor has been told."
    );

    // The supervisor is coming: the station names them.
    board
        .client
        .find(Locator::Css("#board-cell-1 form.acknowledge button"))
        .await
        .expect("I'm coming")
        .click()
        .await
        .expect("clicked");
    let supervisor = name_of(Role::Supervisor);
    wait_text(&station.client, "help-status", "who is coming", |t| {
        t == format!("Help is coming: {supervisor}.")
    })
    .await;
    screenshot(&station.client, "station-help-coming").await;
    wait_text(
        &board.client,
        "board-connection",
        "the board live again",
        |t| t == "live",
    )
    .await;
    board_shows(&board.client, "who is coming", |_, words| {
        words.contains(&format!("{supervisor} is coming"))
    })
    .await;
    board
        .client
        .find(Locator::Css("#board-cell-1 form.resolve button"))
        .await
        .expect("Resolved")
        .click()
        .await
        .expect("clicked");
    wait_text(&station.client, "call-help", "the call closed", |t| {
        t == "Call for help"
    })
    .await;
    assert_eq!(text(&station.client, "help-status").await, "");

    let calls = app
        .db
        .help_calls_between(0, i64::MAX)
        .await
        .expect("the calls");
    let [call] = &calls[..] else {
        panic!("one call: {calls:?}");
    };
    let acknowledged = call.acknowledged_at.expect("acknowledged");
    let resolved = call.resolved_at.expect("resolved");
    assert!(call.raised_at <= acknowledged && acknowledged <= resolved);
    assert_eq!(call.acknowledged_by.as_deref(), Some(supervisor.as_str()));
    assert_eq!(call.note.as_deref(), Some("bin 4 is empty"));
    let tokyo = jiff::Timestamp::from_millisecond(call.raised_at)
        .expect("a time")
        .in_tz("Asia/Tokyo")
        .expect("Tokyo");

    // The shift now counts the call and the time the run stood still.
    // A new session: the browser's sign-in set the account's password, which ended the
    // sessions it had.
    let supervisor = people::signed_in(&app.db, app.address, Role::Supervisor).await;
    let page = supervisor.get("/shifts").await.body;
    let start = page
        .find(r#"id="cell-1""#)
        .unwrap_or_else(|| panic!("cell 1's part: {page}"));
    let shift = &page[start..start + page[start..].find("</section>").expect("its end")];
    assert!(shift.contains(r#"<td class="calls">1</td>"#), "{shift}");
    assert!(shift.contains("Material missing") && shift.contains("bin 4 is empty"));
    let raised = tokyo.strftime("%Y-%m-%d %H:%M:%S JST").to_string();
    assert!(shift.contains(&raised), "the call at {raised}: {shift}");
    assert!(
        !shift.contains(r#"<td class="stood-still">0.0 s</td>"#),
        "{shift}"
    );
    let _ = station.client.clone().close().await;
    let _ = board.client.clone().close().await;
}

#[tokio::test]
async fn a_run_waiting_for_a_supervisor_is_marked_done_by_hand_from_the_board() {
    let app = spawn_app().await;
    let board = open_board(&app).await;
    let station = station_with(&app, 1, Some("Nora Novice")).await;
    click(&station.client, "start-run").await;
    wait_text(&station.client, "title", "the first task", |t| {
        t == "Start the job"
    })
    .await;
    // Cannot complete on the operator's own task: the run waits for a supervisor.
    click(&station.client, "problem").await;
    click(&station.client, "cannot").await;
    wait_text(&station.client, "held-reason", "the wait", |t| {
        !t.is_empty()
    })
    .await;
    board_shows(&board.client, "the waiting run", |state, words| {
        state == "waiting" && words.contains("Held: Start the job")
    })
    .await;

    // A by-hand decision needs its note; with one, the run goes on at the next step.
    let by_hand = "#board-cell-1 form.by-hand";
    board
        .client
        .find(Locator::Css(&format!("{by_hand} input[name=note]")))
        .await
        .expect("the note")
        .send_keys("Sara fitted the casing herself")
        .await
        .expect("typed");
    board
        .client
        .find(Locator::Css(&format!("{by_hand} button")))
        .await
        .expect("Mark done by hand")
        .click()
        .await
        .expect("clicked");
    wait_text(&station.client, "title", "the next step", |t| {
        t == "Pick and place casing"
    })
    .await;
    wait_text(&board.client, "board-connection", "the board again", |t| {
        t == "live"
    })
    .await;
    board_shows(&board.client, "the run going on", |state, _| {
        state != "waiting"
    })
    .await;
    // The decision is in the audit trail with the supervisor's account and the note.
    let supervisor = people::signed_in(&app.db, app.address, Role::Supervisor).await;
    let trail = supervisor.get("/audit?action=run+resumed").await.body;
    assert!(trail.contains("Sara fitted the casing herself"), "{trail}");
    let _ = station.client.clone().close().await;
    let _ = board.client.clone().close().await;
}
