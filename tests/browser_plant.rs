//! A work order built at the station in a real headless Chromium (docs/plant.md): the
//! operator picks the order, scans a serial (typed, then Enter, as a scanner does); a wrong
//! and then a repeated serial are refused with the reason on the screen, and the run shows
//! its order and serial.

use fantoccini::Locator;
use tandem::db::audit::Author;
use tandem::plant::orders::OrderInput;

use crate::common::browser::{done_to_the_end, station_with, text, type_into, wait_text};
use crate::common::spawn_app;

#[tokio::test]
async fn the_station_builds_an_order_by_serial_and_refuses_a_wrong_or_repeated_serial() {
    let app = spawn_app().await;
    let order = OrderInput {
        number: "4711".into(),
        job: "Connector box".into(),
        serials: Some("SN-0001 SN-0002".into()),
        ..OrderInput::default()
    };
    let order = order.check().expect("a well-formed order");
    app.db
        .create_orders(&[order], &Author::command_line())
        .await
        .unwrap()
        .expect("the order is stored");
    let _panda = app.panda(0.005, &[]);
    let b = station_with(&app, 1, Some("Nora Novice")).await;
    let choose_order = || async {
        b.client
            .find(Locator::Id("order"))
            .await
            .expect("the order choice")
            .select_by_value("4711")
            .await
            .expect("order 4711 is offered");
    };
    choose_order().await;
    type_into(&b.client, "serial", "SN-12\u{E007}").await;
    wait_text(&b.client, "message", "the refusal", |t| {
        t.contains("'SN-12' does not have this job's form")
    })
    .await;
    let serial = b.client.find(Locator::Id("serial")).await.unwrap();
    serial.clear().await.expect("the field is cleared");
    type_into(&b.client, "serial", "SN-0001\u{E007}").await;
    wait_text(&b.client, "progress", "the run", |t| {
        t.starts_with("Step 1 of")
    })
    .await;
    let line = text(&b.client, "run-line").await;
    assert!(line.contains("order 4711 · SN-0001"), "{line}");
    done_to_the_end(&b.client).await;
    choose_order().await;
    type_into(&b.client, "serial", "SN-0001\u{E007}").await;
    wait_text(&b.client, "message", "the refusal", |t| {
        t.contains("SN-0001 was built already")
    })
    .await;
    let run = app.db.last_run(1).await.unwrap().unwrap();
    assert_eq!(run.serial.as_deref(), Some("SN-0001"));
    let _ = b.client.clone().close().await;
}
