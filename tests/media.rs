//! The station's pictures and videos over HTTP and in Chromium: an engineer uploads one
//! (its kind read from the bytes, sizes limited, each refusal naming the field), it is
//! served with its ETag and a 304 while unchanged, a version whose task names a picture not
//! uploaded is not released, and the station shows the picture large with the instruction.

use crate::common::browser::{click, station_with, wait_text};
use crate::common::http::Reply;
use crate::common::{TestApp, spawn_app};
use fantoccini::Locator;

/// An 8 x 6 PNG.
pub const PNG: &[u8] = b"\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x08\x00\x00\x00\x06\x08\x02\x00\x00\x00\x71\x67\x48\xac\x00\x00\x00\x10\x49\x44\x41\x54\x78\x9c\x63\x60\x68\xf8\x8f\x1d\x0d\xa4\x04\x00\xdb\xe2\x47\xd1\xe6\x6b\x7a\x91\x00\x00\x00\x00\x49\x45\x4e\x44\xae\x42\x60\x82";

/// A one-step job whose step shows `bracket-on-pins.png`.
const BRACKET: &str = r#"name = "Bracket"
[[actors]]
id = "operator"
kind = "human"
[[tasks]]
id = "B1"
description = "Fit the bracket"
instruction = "Press the bracket onto both pins."
actor = "operator"
duration = 2.0
image = "bracket-on-pins.png"
final = true
"#;

/// Imports the bracket job and tries to release its draft.
async fn import_and_release(app: &TestApp) -> (i64, Reply) {
    let imported = app
        .engineer
        .post_multipart("/jobs/import", &[("file", "job.toml", BRACKET)])
        .await;
    assert_eq!(imported.status, 303, "{}", imported.body);
    let jobs = app.db.job_names().await.expect("jobs");
    let job = jobs
        .iter()
        .find(|j| j.name == "Bracket")
        .expect("the job")
        .id;
    (job, release(app, job).await)
}

async fn release(app: &TestApp, job: i64) -> Reply {
    let page = app.engineer.get(&format!("/jobs/{job}")).await.body;
    let at = page.find("name=\"opened\" value=\"").expect("a form") + 21;
    let opened = page[at..].split('"').next().unwrap_or_default().to_string();
    app.engineer
        .post_form(&format!("/jobs/{job}/release"), &[("opened", &opened)])
        .await
}

#[tokio::test]
async fn an_uploaded_picture_is_served_with_its_etag_and_a_304_while_unchanged() {
    let app = spawn_app().await;
    let reply = app
        .engineer
        .post_named_file("/media", "bracket-on-pins.png", PNG)
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    let list = app.engineer.get("/media").await.body;
    assert!(
        list.contains("<img src=\"/media/bracket-on-pins.png\""),
        "{list}"
    );

    let (status, headers, body) = app.http.get_bytes("/media/bracket-on-pins.png", &[]).await;
    assert_eq!(status, 200);
    assert_eq!(body, PNG);
    assert_eq!(headers["content-type"], "image/png");
    let etag = headers["etag"].to_str().expect("an ETag").to_string();
    let (again, _, body) = app
        .http
        .get_bytes("/media/bracket-on-pins.png", &[("if-none-match", &etag)])
        .await;
    assert_eq!((again, body.len()), (304, 0));
    let trail = app
        .supervisor
        .get("/audit?action=picture+or+video+uploaded")
        .await
        .body;
    assert!(trail.contains("bracket-on-pins.png"), "{trail}");
    assert_eq!(app.http.get_bytes("/media/none.png", &[]).await.0, 404);
}

#[tokio::test]
async fn an_upload_that_is_no_picture_or_too_large_is_refused_by_name_and_nothing_is_stored() {
    let app = spawn_app().await;
    let gif = app
        .engineer
        .post_named_file("/media", "x.gif", b"GIF89a....")
        .await;
    assert_eq!(gif.status, 400);
    assert!(
        gif.body.contains(
            "file: &#39;x.gif&#39; is not a PNG, JPEG or WebP picture nor an MP4 or WebM video"
        ),
        "{}",
        gif.body
    );
    let mut big = PNG.to_vec();
    big.resize(6 * 1024 * 1024, 0);
    let too_big = app
        .engineer
        .post_named_file("/media", "big.png", &big)
        .await;
    assert_eq!(too_big.status, 400);
    assert!(
        too_big
            .body
            .contains("file: &#39;big.png&#39; has 6.0 MB; a picture may have up to 5 MB"),
        "{}",
        too_big.body
    );
    let odd = app.engineer.post_named_file("/media", "a b.png", PNG).await;
    assert_eq!(odd.status, 400);
    assert!(
        odd.body.contains("name: &#39;a b.png&#39; must be"),
        "{}",
        odd.body
    );
    assert!(app.db.media_list().await.expect("media").is_empty());
}

#[tokio::test]
async fn a_version_whose_task_names_a_picture_not_uploaded_is_not_released() {
    let app = spawn_app().await;
    let (job, refused) = import_and_release(&app).await;
    assert_eq!(refused.status, 422);
    assert!(
        refused
            .body
            .contains("task B1: image &#39;bracket-on-pins.png&#39; is not uploaded"),
        "{}",
        refused.body
    );
    app.engineer
        .post_named_file("/media", "bracket-on-pins.png", PNG)
        .await;
    assert_eq!(release(&app, job).await.status, 303);
}

#[tokio::test]
async fn an_uploaded_picture_shows_large_on_the_station_with_its_instruction() {
    let app = spawn_app().await;
    app.engineer
        .post_named_file("/media", "bracket-on-pins.png", PNG)
        .await;
    let (job, released) = import_and_release(&app).await;
    assert_eq!(released.status, 303, "{}", released.body);
    let mut offered = app.db.offered_job_ids(1).await.expect("offers");
    offered.push(job);
    app.db.set_offered_jobs(1, &offered).await.expect("offered");

    let b = station_with(&app, 1, Some("Nora Novice")).await;
    let select = b.client.find(Locator::Id("job")).await.expect("which job");
    select.select_by_label("Bracket").await.expect("the job");
    click(&b.client, "start-run").await;
    wait_text(&b.client, "title", "the step", |t| t == "Fit the bracket").await;
    let shown = b
        .client
        .execute(
            "const i = document.getElementById('image');
             return new Promise(function (done) {
               const look = function () {
                 if (i.complete && i.naturalWidth > 0) {
                   const r = i.getBoundingClientRect();
                   done({ w: i.naturalWidth, width: r.width, src: i.getAttribute('src') });
                 } else { setTimeout(look, 30); }
               };
               look();
             });",
            vec![],
        )
        .await
        .expect("the picture loads");
    assert_eq!(shown["w"], 8, "{shown}");
    assert_eq!(shown["src"], "/media/bracket-on-pins.png");
    assert!(
        shown["width"].as_f64().unwrap_or(0.0) > 200.0,
        "shown large: {shown}"
    );
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn a_jobs_archive_carries_its_pictures_to_another_server_and_a_bad_one_stores_nothing() {
    let app = spawn_app().await;
    app.engineer
        .post_named_file("/media", "bracket-on-pins.png", PNG)
        .await;
    let (job, released) = import_and_release(&app).await;
    assert_eq!(released.status, 303, "{}", released.body);
    let (status, headers, archive) = app
        .engineer
        .get_bytes(&format!("/jobs/{job}/versions/1/job.tar"), &[])
        .await;
    assert_eq!(status, 200);
    assert_eq!(headers["content-type"], "application/x-tar");

    let other = spawn_app().await;
    let imported = other
        .engineer
        .post_named_file("/jobs/import", "bracket-v1.tar", &archive)
        .await;
    assert_eq!(imported.status, 303, "{}", imported.body);
    let (status, _, picture) = other
        .http
        .get_bytes("/media/bracket-on-pins.png", &[])
        .await;
    assert_eq!((status, picture.as_slice()), (200, PNG));
    let jobs = other.db.job_names().await.expect("jobs");
    let there = jobs
        .iter()
        .find(|j| j.name == "Bracket")
        .expect("imported")
        .id;
    assert_eq!(
        release(&other, there).await.status,
        303,
        "it releases there"
    );

    // An archive with a file that is no picture: refused by name, nothing stored.
    let mut bad = tar::Builder::new(Vec::new());
    for (path, data) in [
        ("job.toml", BRACKET.as_bytes()),
        ("media/bracket-on-pins.png", b"GIF89a".as_slice()),
    ] {
        let mut header = tar::Header::new_ustar();
        header.set_size(data.len() as u64);
        header.set_cksum();
        bad.append_data(&mut header, path, data).expect("written");
    }
    let bad = bad.into_inner().expect("an archive");
    let third = spawn_app().await;
    let refused = third
        .engineer
        .post_named_file("/jobs/import", "bad.tar", &bad)
        .await;
    assert_eq!(refused.status, 422);
    assert!(
        refused.body.contains(
            "media/bracket-on-pins.png: file: &#39;bracket-on-pins.png&#39; is not a PNG"
        ),
        "{}",
        refused.body
    );
    assert!(third.db.media_list().await.expect("media").is_empty());
    let names = third.db.job_names().await.expect("jobs");
    assert!(!names.iter().any(|j| j.name == "Bracket"));
}
