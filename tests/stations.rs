//! Stations over plain HTTP: the one-time link `tandem stations enrol` prints (asked
//! first, used once), and revoking a station on `/cells`.

use crate::common::http::Http;
use crate::common::spawn_app;

#[tokio::test]
async fn a_stations_link_asks_first_enrols_one_browser_once_and_is_spent() {
    let app = spawn_app().await;
    let code = tandem::auth::secret::new_token();
    let expires = tandem::db::now_ms() + 60_000;
    app.db
        .create_enrolment(
            1,
            &tandem::auth::secret::token_hash(&code),
            expires,
            &tandem::db::audit::Author::command_line(),
        )
        .await
        .unwrap();
    let path = format!("/stations/enrol/{code}");
    let ask = app.http.get(&path).await;
    assert_eq!(ask.status, 200);
    assert!(ask.body.contains("Make this device Cell 1"), "{}", ask.body);
    assert!(
        app.db.stations().await.unwrap().is_empty(),
        "opening the link enrols nothing yet"
    );
    let enrolled = app.http.post_form(&path, &[]).await;
    assert_eq!(
        (enrolled.status, enrolled.location()),
        (303, "/cells/1/hmi")
    );
    let cookie = enrolled
        .header("set-cookie")
        .split(';')
        .next()
        .unwrap()
        .to_string();
    assert!(cookie.starts_with("tandem_station="), "{cookie}");
    let station = Http::with_cookie(app.address, &cookie);
    let screen = station.get("/cells/1/hmi").await;
    assert_eq!(screen.status, 200);
    assert!(
        screen.body.contains("Scan your badge or type your PIN"),
        "{}",
        screen.body
    );
    let again = app.http.post_form(&path, &[]).await;
    assert_eq!(again.status, 404);
    assert!(again.body.contains("used or expired"), "{}", again.body);
    assert_eq!(app.db.stations().await.unwrap().len(), 1);
    // Revoked on /cells, the device is no station any more.
    let id = app.db.stations().await.unwrap()[0].id;
    let page = app.engineer.get("/cells").await.body;
    assert!(page.contains(&format!("station {id}")), "{page}");
    assert_eq!(
        app.engineer
            .post_form(&format!("/cells/1/stations/{id}/revoke"), &[])
            .await
            .status,
        303
    );
    assert_eq!(station.get("/cells/1/hmi").await.status, 403);
}

#[tokio::test]
async fn a_second_station_of_a_cell_only_shows_it_until_the_first_goes() {
    use crate::common::hmi::Hmi;
    use tandem::protocol::FromHmi;

    let app = spawn_app().await;
    let mut first = Hmi::connect_as(&app, 1, "Nora Novice").await;
    assert!(first.confirming().await);
    let mut second = Hmi::connect_as(&app, 1, "Erik Expert").await;
    assert!(!second.confirming().await, "one confirmer per cell");

    let job = app.job_id("Connector box").await;
    second.send(&FromHmi::StartRun { job }).await;
    assert_eq!(
        second.error().await,
        "another station confirms this cell's steps; this screen only shows them"
    );
    first.start_run(&app, "Nora Novice", "Connector box").await;
    let id = first
        .wait_for("the first instruction", |s| {
            s.run.as_ref().is_some_and(|r| r.instruction.is_some())
        })
        .await
        .run
        .and_then(|r| r.instruction)
        .map(|i| i.id)
        .unwrap_or_default();
    second
        .send(&FromHmi::Done {
            instruction_id: id.clone(),
        })
        .await;
    assert!(second.error().await.starts_with("another station confirms"));

    drop(first);
    let deadline = tokio::time::Instant::now() + crate::common::WAIT;
    while second.confirms != Some(true) {
        assert!(
            tokio::time::Instant::now() < deadline,
            "the second station never took over"
        );
        second.next().await;
    }
    second.send(&FromHmi::Done { instruction_id: id }).await;
    second
        .wait_for("T1 done from the second station", |s| {
            s.run.as_ref().is_some_and(|r| r.done == ["T1"])
        })
        .await;
}
