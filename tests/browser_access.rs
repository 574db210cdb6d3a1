//! Who may do what, in a real headless Chromium: an operator signing in at an enrolled
//! station with a badge and running the reference job with the simulated Panda, signed out
//! after doing nothing (warned first), an unenrolled browser that cannot start a run, and a
//! wrong password then the limit on guessing.

use std::time::{Duration, Instant};

use fantoccini::Locator;
use tandem::auth::credentials::CodeKind;
use tandem::db::audit::Author;

use crate::common::browser::{
    PASSWORD, badge_in, browser, click, done_to_the_end, signed_in, station_with, text, type_into,
    wait_text,
};
use crate::common::{people, settings, spawn_app, start};

const BADGE: &str = "0004521337";

#[tokio::test]
async fn an_operator_badges_in_at_the_station_and_runs_the_reference_job_as_themselves() {
    let app = spawn_app().await;
    let key = app.db.sign_in_key().await.unwrap();
    let nora = people::account(&app.db, "Nora Novice", &[]).await;
    app.db
        .set_code(
            nora,
            CodeKind::Badge,
            Some(&key.hash(BADGE)),
            &Author::command_line(),
        )
        .await
        .unwrap();
    let _panda = app.panda(0.005, &[]);
    let b = station_with(&app, 1, None).await;
    let client = &b.client;
    assert_eq!(
        text(client, "start-run").await,
        "",
        "nobody signed in: no run to start"
    );
    wait_text(client, "robot-status", "the panda", |t| {
        t.contains("panda: idle")
    })
    .await;

    let badged = Instant::now();
    badge_in(client, BADGE).await;
    wait_text(client, "signed-in", "Nora at the station", |t| {
        t == "Nora Novice"
    })
    .await;
    wait_text(client, "connection", "online", |t| t == "Online").await;
    click(client, "start-run").await;
    wait_text(client, "title", "the first instruction", |t| {
        t == "Start the job"
    })
    .await;
    eprintln!("badge to first instruction: {:?}", badged.elapsed());
    assert!(
        client.find(Locator::Id("operator")).await.is_err(),
        "no operator choice at a station"
    );
    let titles = done_to_the_end(client).await;
    assert_eq!(titles.len(), 7, "{titles:?}");
    let run = app.db.last_run(1).await.unwrap().expect("the run");
    assert_eq!(run.operator_id, app.operator_id("Nora Novice").await);
    assert_eq!(run.outcome, tandem::db::states::RunOutcome::Finished);

    click(client, "sign-out").await;
    wait_text(client, "sign-in", "the sign-in again", |t| {
        t.contains("badge")
    })
    .await;
    assert_eq!(text(client, "signed-in").await, "");
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn an_operator_who_does_nothing_is_warned_then_signed_out() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = settings(&dir, "127.0.0.1:0");
    // The warning comes 4 s after the last touch and shows for 6: on a loaded machine a
    // round trip to the browser took over a second, and a shorter warning was missed.
    s.access.station_idle.sign_out_after = Duration::from_secs(10);
    s.access.station_idle.warn_before = Duration::from_secs(6);
    let app = start(dir, &s).await;
    let b = station_with(&app, 1, Some("Erik Expert")).await;
    let client = &b.client;
    let warning = wait_text(client, "idle-warning", "the warning", |t| !t.is_empty()).await;
    assert!(warning.contains("You will be signed out in"), "{warning}");
    // Touching the screen keeps the operator signed in; doing nothing after does not.
    click(client, "still-here").await;
    assert_eq!(text(client, "idle-warning").await, "");
    wait_text(client, "idle-warning", "the warning again", |t| {
        !t.is_empty()
    })
    .await;
    wait_text(client, "sign-in", "the sign-in after the sign-out", |t| {
        t.contains("badge")
    })
    .await;
    assert_eq!(text(client, "signed-in").await, "");
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn a_browser_that_is_not_a_station_cannot_start_a_run() {
    let app = spawn_app().await;
    let b = signed_in(&app, tandem::auth::role::Role::Supervisor).await;
    let client = &b.client;
    client.goto(&app.url("/cells/1/hmi")).await.unwrap();
    let page = text(client, "not-a-station").await;
    assert!(page.contains("This device is not a station"), "{page}");
    assert!(page.contains("tandem stations enrol --cell 1"), "{page}");
    assert!(
        client.find(Locator::Id("start-run")).await.is_err(),
        "no start button"
    );
    assert!(
        client.find(Locator::Id("enrol")).await.is_err(),
        "a supervisor enrols nothing"
    );
    // Its page cannot open the station's socket either.
    let opened = client
        .execute_async(
            "const done = arguments[arguments.length - 1];
             const ws = new WebSocket('ws://' + location.host + '/ws/hmi/1');
             ws.onopen = () => done(true); ws.onerror = () => done(false);",
            vec![],
        )
        .await
        .expect("the script runs");
    assert_eq!(opened.as_bool(), Some(false), "the socket is refused");
    assert!(
        app.db.last_run(1).await.unwrap().is_none(),
        "no run started"
    );
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn a_wrong_password_is_said_and_five_of_them_stop_even_the_right_one() {
    let app = spawn_app().await;
    // An account with a password (signing in makes it).
    let _engineer = signed_in(&app, tandem::auth::role::Role::Engineer).await;
    let b = browser().await;
    let client = &b.client;
    let name = people::name_of(tandem::auth::role::Role::Engineer);
    let mut said = Vec::new();
    for _ in 0..5 {
        client.goto(&app.url("/sign-in?next=/jobs")).await.unwrap();
        type_into(client, "name", &name).await;
        type_into(client, "password", "not my password").await;
        click(client, "sign-in").await;
        said.push(wait_text(client, "sign-in-error", "the refusal", |t| !t.is_empty()).await);
    }
    assert!(
        said.iter().all(|s| s == "The name or password is wrong."),
        "{said:?}"
    );
    client.goto(&app.url("/sign-in?next=/jobs")).await.unwrap();
    type_into(client, "name", "Nobody At All").await;
    type_into(client, "password", "not my password").await;
    click(client, "sign-in").await;
    let unknown = wait_text(client, "sign-in-error", "the refusal", |t| !t.is_empty()).await;
    assert_eq!(
        unknown, "The name or password is wrong.",
        "no hint which names exist"
    );

    client.goto(&app.url("/sign-in?next=/jobs")).await.unwrap();
    type_into(client, "name", &name).await;
    type_into(client, "password", PASSWORD).await;
    click(client, "sign-in").await;
    let locked = wait_text(client, "sign-in-error", "the limit", |t| !t.is_empty()).await;
    assert_eq!(locked, "Too many attempts; try again in 15 minutes.");
    let _ = b.client.clone().close().await;
}
