//! The job page's drawing in a real headless Chromium, as an engineer reads it: its text
//! readable at the default zoom, zoomed and panned with the mouse and the keyboard, fitted
//! to the screen on demand, a task's whole description on hover or focus, and a task
//! highlighted between the drawing and the table.

use fantoccini::actions::{InputSource, MOUSE_BUTTON_LEFT, MouseActions, PointerAction};
use fantoccini::{Client, Locator};
use serde_json::json;

use crate::common::browser::{Browser, click, signed_in, text, wait_text};
use crate::common::spawn_app;
use tandem::auth::role::Role;

/// A JavaScript expression's value on the page.
async fn eval(client: &Client, script: &str) -> serde_json::Value {
    client
        .execute(&format!("return {script}"), vec![])
        .await
        .unwrap_or_else(|err| panic!("{script}: {err}"))
}

async fn number(client: &Client, script: &str) -> f64 {
    eval(client, script).await.as_f64().unwrap_or(f64::NAN)
}

const SVG: &str = "document.querySelector('#drawing-view svg')";

/// The rendered height in CSS pixels of the text of a task's label: its font size times
/// the drawing's scale on screen.
const LABEL_PX: &str = "(() => { const t = document.querySelector('#drawing g.task text');
    const svg = t.ownerSVGElement;
    return parseFloat(getComputedStyle(t).fontSize)
      * svg.getBoundingClientRect().width / svg.viewBox.baseVal.width; })()";

async fn on_the_reference_job() -> (crate::common::TestApp, Browser) {
    let app = spawn_app().await;
    let job = app.job_id("Connector box x2").await;
    let b = signed_in(&app, Role::Engineer).await;
    b.client
        .goto(&app.url(&format!("/jobs/{job}")))
        .await
        .expect("the job page opens");
    wait_text(&b.client, "zoom-level", "the drawing's tools", |t| {
        t == "100%"
    })
    .await;
    (app, b)
}

#[tokio::test]
async fn the_drawing_is_readable_at_its_default_zoom_and_zooms_pans_and_fits_on_demand() {
    let (_app, b) = on_the_reference_job().await;
    let client = &b.client;
    let label = number(client, LABEL_PX).await;
    assert!(label >= 11.0, "a task's label is {label} px high");
    // The legend fits in the drawing: nothing cut off on the right.
    let overflow = number(
        client,
        &format!(
            "Math.max(...[...{SVG}.querySelectorAll('text')].map(t => {{ const b = t.getBBox(); return b.x + b.width; }})) - {SVG}.viewBox.baseVal.width"
        ),
    )
    .await;
    assert!(overflow <= 0.0, "text reaches {overflow} past the edge");

    let width = |c: &Client| {
        let c = c.clone();
        async move { number(&c, &format!("{SVG}.getBoundingClientRect().width")).await }
    };
    let actual = width(client).await;
    click(client, "zoom-in").await;
    assert!(width(client).await > actual * 1.2, "zoomed in");
    assert_eq!(text(client, "zoom-level").await, "125%");
    click(client, "zoom-fit").await;
    let view = number(
        client,
        "document.getElementById('drawing-view').clientWidth",
    )
    .await;
    assert!(width(client).await <= view + 1.0, "fitted to the screen");
    assert!(
        number(client, LABEL_PX).await < 11.0,
        "a choice: the text is small then"
    );
    // The keyboard: 0 is the actual size, + zooms in, the arrows move.
    let drawing = client
        .find(Locator::Id("drawing-view"))
        .await
        .expect("the drawing's box");
    drawing.send_keys("0").await.expect("a key");
    assert_eq!(text(client, "zoom-level").await, "100%");
    drawing.send_keys("+").await.expect("a key");
    assert_eq!(text(client, "zoom-level").await, "125%");
    drawing
        .send_keys("\u{E014}")
        .await
        .expect("the right arrow");
    let scrolled = "document.getElementById('drawing-view').scrollLeft";
    wait_until(client, &format!("{scrolled} > 0")).await;

    // The mouse: a drag to the left moves the drawing to the right.
    let before = number(client, scrolled).await;
    let drag = MouseActions::new("mouse".to_string())
        .then(PointerAction::MoveToElement {
            element: drawing.clone(),
            duration: None,
            x: 0.0,
            y: 0.0,
        })
        .then(PointerAction::Down {
            button: MOUSE_BUTTON_LEFT,
        })
        .then(PointerAction::MoveBy {
            duration: None,
            x: -200.0,
            y: 0.0,
        })
        .then(PointerAction::Up {
            button: MOUSE_BUTTON_LEFT,
        });
    client.perform_actions(drag).await.expect("the drag");
    let after = number(client, scrolled).await;
    assert!(after >= before + 150.0, "panned from {before} to {after}");
    let _ = b.client.clone().close().await;
}

/// Waits until a JavaScript condition holds on the page.
async fn wait_until(client: &Client, condition: &str) {
    let deadline = tokio::time::Instant::now() + crate::common::WAIT;
    while eval(client, condition).await != json!(true) {
        assert!(tokio::time::Instant::now() < deadline, "never: {condition}");
        tokio::time::sleep(std::time::Duration::from_millis(30)).await;
    }
}

#[tokio::test]
async fn a_tasks_whole_description_shows_on_focus_and_a_click_highlights_it_in_the_table_and_back()
{
    let (_app, b) = on_the_reference_job().await;
    let client = &b.client;
    let first = eval(
        client,
        "document.querySelector('#drawing g.task').dataset.id",
    )
    .await;
    let id = first.as_str().expect("a task id").to_string();
    let node = format!("document.querySelector('#drawing g.task[data-id=\"{id}\"]')");
    eval(client, &format!("{node}.focus() || true")).await;
    let title = eval(
        client,
        &format!("{node}.querySelector('title').textContent"),
    )
    .await;
    let detail = text(client, "drawing-detail").await;
    assert_eq!(
        Some(detail.as_str()),
        title.as_str(),
        "the whole description"
    );

    client
        .find(Locator::Css(&format!(
            "#drawing g.task[data-id=\"{id}\"] rect"
        )))
        .await
        .expect("the task's box")
        .click()
        .await
        .expect("clicked");
    wait_until(
        client,
        &format!("document.getElementById('task-{id}').classList.contains('highlight')"),
    )
    .await;

    let other = eval(
        client,
        "[...document.querySelectorAll('#drawing g.task')].at(-1).dataset.id",
    )
    .await;
    let other = other.as_str().expect("a task id").to_string();
    client
        .find(Locator::Css(&format!("#task-{other} a.find-in-drawing")))
        .await
        .expect("the task's id in the table")
        .click()
        .await
        .expect("clicked");
    wait_until(
        client,
        &format!(
            "document.querySelector('#drawing g.task[data-id=\"{other}\"]').classList.contains('highlight')"
        ),
    )
    .await;
    assert_eq!(
        eval(
            client,
            &format!("document.getElementById('task-{id}').classList.contains('highlight')")
        )
        .await,
        json!(false),
        "one task highlighted at a time"
    );
    let _ = b.client.clone().close().await;
}
