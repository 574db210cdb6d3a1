//! The station's layout for gloves at one to two metres, measured in a real headless
//! Chromium on a landscape tablet (1280x800), a portrait one (800x1280) and a phone
//! (390x844): the instruction large, Done full width at the bottom and a quarter of the
//! height at least, Report problem apart, Abort far from Done, nothing overlapping and
//! nothing below the fold; the problem dialog covers the screen with Done disabled behind.

use serde_json::Value;

use crate::common::browser::{
    Browser, browser_sized, click, screenshot, station_on, wait_done_enabled, wait_text,
};
use crate::common::spawn_app;

/// The parts of the screen that must all show at once, without overlapping.
const PARTS: [&str; 8] = [
    "connection",
    "robot",
    "phase",
    "progress",
    "title",
    "text",
    "problem",
    "done",
];

/// The page's measures: the window, and each part's box and font size.
async fn measure(b: &Browser) -> Value {
    b.client
        .execute(
            "const out = { w: innerWidth, h: innerHeight, parts: {} };
             for (const id of arguments[0]) {
               const e = document.getElementById(id);
               const r = e.getBoundingClientRect();
               out.parts[id] = { x: r.left, y: r.top, r: r.right, b: r.bottom,
                 font: parseFloat(getComputedStyle(e).fontSize), shown: r.width > 0 && r.height > 0 };
             }
             const a = document.getElementById('abort').getBoundingClientRect();
             out.parts.abort = { x: a.left, y: a.top, r: a.right, b: a.bottom, font: 0, shown: a.width > 0 };
             return out;",
            vec![serde_json::json!(PARTS)],
        )
        .await
        .expect("the measures")
}

fn f(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or(f64::NAN)
}

/// The station at `w` x `h` on the casing's instruction, checked.
async fn check_layout(w: u32, h: u32, name: &str, min_text_px: f64) {
    let app = spawn_app().await;
    let b = station_on(browser_sized(w, h).await, &app, 1, Some("Nora Novice")).await;
    click(&b.client, "start-run").await;
    wait_text(&b.client, "title", "the first task", |t| {
        t == "Start the job"
    })
    .await;
    wait_done_enabled(&b.client).await;
    click(&b.client, "done").await;
    wait_text(&b.client, "title", "the casing", |t| {
        t == "Pick and place casing"
    })
    .await;
    wait_done_enabled(&b.client).await;
    screenshot(&b.client, &format!("layout-{name}")).await;
    let m = measure(&b).await;
    let (vw, vh) = (f(&m, "w"), f(&m, "h"));
    assert!(
        vw <= f64::from(w) && vw > f64::from(w) * 0.9,
        "{name}: viewport width {vw}"
    );
    let parts = &m["parts"];
    let all: Vec<&str> = PARTS.iter().copied().chain(["abort"]).collect();
    for id in &all {
        let p = &parts[*id];
        assert_eq!(p["shown"], true, "{name}: #{id} shows");
        assert!(
            f(p, "x") >= -0.5
                && f(p, "r") <= vw + 0.5
                && f(p, "y") >= -0.5
                && f(p, "b") <= vh + 0.5,
            "{name}: #{id} lies within the screen, not below the fold: {p}"
        );
    }
    for (i, a) in all.iter().enumerate() {
        for b2 in &all[i + 1..] {
            let (p, q) = (&parts[*a], &parts[*b2]);
            let apart = f(p, "r") <= f(q, "x") + 0.5
                || f(q, "r") <= f(p, "x") + 0.5
                || f(p, "b") <= f(q, "y") + 0.5
                || f(q, "b") <= f(p, "y") + 0.5;
            assert!(apart, "{name}: #{a} and #{b2} overlap: {p} {q}");
        }
    }
    let done = &parts["done"];
    assert!(
        f(done, "b") - f(done, "y") >= vh / 4.0,
        "{name}: Done is a quarter of the height at least: {done}"
    );
    assert!(
        f(done, "r") - f(done, "x") >= vw * 0.9,
        "{name}: Done spans the width: {done}"
    );
    assert!(
        vh - f(done, "b") < vh * 0.05,
        "{name}: Done sits at the bottom: {done}"
    );
    let text = f(&parts["text"], "font");
    assert!(text >= min_text_px, "{name}: the text is {text} px");
    assert!(
        f(&parts["title"], "font") > text,
        "{name}: the title is larger"
    );
    let problem = &parts["problem"];
    assert!(
        f(done, "y") - f(problem, "b") >= 12.0,
        "{name}: Report problem stands apart from Done"
    );
    assert!(
        f(done, "y") - f(&parts["abort"], "b") >= vh * 0.4,
        "{name}: Abort is far from Done"
    );

    // The problem dialog covers the screen; Done behind it is disabled.
    click(&b.client, "problem").await;
    let dialog = b
        .client
        .execute(
            "const r = document.getElementById('problem-dialog').getBoundingClientRect();
             return { w: r.width, h: r.height, done: document.getElementById('done').disabled,
                      button: document.getElementById('cannot').getBoundingClientRect().height };",
            vec![],
        )
        .await
        .expect("the dialog's measures");
    assert!(
        f(&dialog, "w") >= vw - 1.0 && f(&dialog, "h") >= vh - 1.0,
        "{name}: {dialog}"
    );
    assert_eq!(
        dialog["done"], true,
        "{name}: Done is disabled behind the dialog"
    );
    assert!(
        f(&dialog, "button") >= 72.0,
        "{name}: big buttons: {dialog}"
    );
    screenshot(&b.client, &format!("layout-{name}-problem")).await;
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn on_a_landscape_tablet_the_text_is_36_px_and_done_fills_the_bottom() {
    check_layout(1280, 800, "landscape", 36.0).await;
}

#[tokio::test]
async fn on_a_portrait_tablet_the_screen_uses_the_height_without_overlap() {
    check_layout(800, 1280, "portrait", 36.0).await;
}

#[tokio::test]
async fn on_a_phone_everything_fits_above_the_fold() {
    check_layout(390, 844, "phone", 20.0).await;
}
