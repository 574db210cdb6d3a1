//! The web side against careless and hostile clients: every response carries the security
//! headers; an upload too large, not UTF-8 or with a NUL in a name is refused by name and
//! stores nothing; ids outside the documented character set are refused where they are
//! typed, with the line and column of the file or next to the form's field.

use tandem::web::headers::CONTENT_SECURITY_POLICY;

use crate::common::{people, spawn_app};

#[tokio::test]
async fn every_response_carries_the_security_headers_the_station_included() {
    let app = spawn_app().await;
    let station = people::station(&app.db, app.address, 1).await;
    let callers = [
        ("nobody", &app.http),
        ("an admin", &app.admin),
        ("a station", &station),
    ];
    for (who, http) in callers {
        for path in [
            "/",
            "/sign-in",
            "/account",
            "/users",
            "/audit",
            "/audit.csv",
            "/cells/1/hmi",
            "/jobs",
            "/static/hmi.js",
            "/runs.csv",
            "/api/runs",
            "/jobs/1/versions/1/drawing.svg",
            "/no/such/page",
        ] {
            let reply = http.get(path).await;
            let what = format!("{path} as {who} ({})", reply.status);
            assert_eq!(reply.header("x-content-type-options"), "nosniff", "{what}");
            assert_eq!(reply.header("x-frame-options"), "SAMEORIGIN", "{what}");
            assert_eq!(reply.header("referrer-policy"), "same-origin", "{what}");
            let policy = reply.header("content-security-policy");
            assert_eq!(policy, CONTENT_SECURITY_POLICY, "{what}");
            assert!(policy.contains("frame-ancestors 'self'"), "{what}");
            assert!(policy.contains("script-src 'self'"), "{what}");
        }
    }
}

#[tokio::test]
async fn an_upload_over_the_limit_is_refused_as_too_large_naming_the_limit() {
    let app = spawn_app().await;
    let before = app.db.job_names().await.expect("jobs").len();
    let big = format!("name = \"Big\"\n# {}\n", "x".repeat(2 * 1024 * 1024));
    let reply = app
        .engineer
        .post_file("/jobs/import", "file", big.into_bytes())
        .await;
    assert_eq!(reply.status, 413, "{}", reply.body);
    assert!(
        reply
            .body
            .contains("the upload is too large: a job file may have at most 1048576 bytes"),
        "{}",
        reply.body
    );
    assert!(!reply.body.contains("UTF-8"), "{}", reply.body);
    // Just over the file's limit (the route takes more, for a job's archive): the same.
    let over = format!("name = \"Big\"\n# {}\n", "x".repeat(1024 * 1024));
    let reply = app
        .engineer
        .post_file("/jobs/import", "file", over.into_bytes())
        .await;
    assert_eq!(reply.status, 413, "{}", reply.body);
    assert!(
        reply
            .body
            .contains("a job file may have at most 1048576 bytes (1 MiB)"),
        "{}",
        reply.body
    );
    assert_eq!(app.db.job_names().await.expect("jobs").len(), before);
}

#[tokio::test]
async fn a_request_answered_before_its_body_is_read_says_the_connection_closes_and_the_next_is_answered()
 {
    // Found by the fuzzer: the refusal left the rest of the body unread, the server closed
    // the connection without saying so, and the client's next request on it failed.
    let app = spawn_app().await;
    let body = b"--a\r\nContent-Disposition: form-data; name=\"file\"\r\n\r\nname = ".repeat(4_000);
    // (who, where, what it says it is, the answer, whether the body is left unread)
    let cases = [
        (
            &app.engineer,
            "/jobs/import",
            "multipart/form-data; boundary=?(bad)",
            400,
            true,
        ),
        // The cost page takes a form or an upload (multipart), not plain text.
        (&app.engineer, "/capabilities", "text/plain", 415, true),
        (
            &app.http,
            "/jobs/import",
            "multipart/form-data; boundary=a",
            303,
            true,
        ),
        // Read to its end in search of the boundary: the connection can go on.
        (
            &app.engineer,
            "/jobs/import",
            "multipart/form-data; boundary=other",
            400,
            false,
        ),
    ];
    for (http, path, kind, status, unread) in cases {
        let reply = http.post_raw(path, kind, body.clone()).await;
        let what = format!("{path} ({kind})");
        assert_eq!(reply.status, status, "{what}: {}", reply.body);
        if path == "/jobs/import" && status == 400 {
            assert!(
                reply.body.contains("the upload could not be read"),
                "{}",
                reply.body
            );
        }
        let closes = if unread { "close" } else { "" };
        assert_eq!(reply.header("connection"), closes, "{what}");
        assert_eq!(http.get("/sign-in").await.status, 200, "{what}");
    }
    let reply = app
        .engineer
        .post_form("/jobs", &[("name", "Read whole")])
        .await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    assert_eq!(reply.header("connection"), "", "a form read whole");
}

#[tokio::test]
async fn an_upload_that_is_not_utf8_or_names_a_job_with_a_nul_is_refused_and_stores_nothing() {
    let app = spawn_app().await;
    let before = app.db.job_names().await.expect("jobs").len();
    let mut latin1 = b"name = \"Geh\xe4use\"\n".to_vec();
    latin1.extend_from_slice(
        include_bytes!("../examples/connector-box.toml")
            .split_at(22)
            .1,
    );
    let reply = app.engineer.post_file("/jobs/import", "file", latin1).await;
    assert_eq!(reply.status, 422, "{}", reply.body);
    assert!(
        reply
            .body
            .contains("file: the file is not text (UTF-8): byte 11 is not"),
        "{}",
        reply.body
    );
    let nul = include_str!("../examples/connector-box.toml").replacen(
        "name = \"Connector box\"",
        "name = \"Connector\\u0000box\"",
        1,
    );
    let line = nul
        .lines()
        .position(|l| l.starts_with("name = "))
        .expect("the name")
        + 1;
    let reply = app
        .engineer
        .post_file("/jobs/import", "file", nul.into_bytes())
        .await;
    assert_eq!(reply.status, 422, "{}", reply.body);
    assert!(
        reply.body.contains(&format!(
            "line {line}, column 8: name: a name may not hold control characters"
        )),
        "{}",
        reply.body
    );
    assert_eq!(app.db.job_names().await.expect("jobs").len(), before);

    for (path, field) in [
        ("/users", "name"),
        ("/operators", "name"),
        ("/cells", "name"),
        ("/jobs", "name"),
    ] {
        let reply = app.admin.post_form(path, &[(field, "Nora\0Novice")]).await;
        assert_eq!(reply.status, 422, "{path}: {}", reply.body);
        assert!(
            reply
                .body
                .contains("name: a name may not hold control characters"),
            "{path}: {}",
            reply.body
        );
    }
    let operators = app.db.operators().await.expect("operators");
    assert!(operators.iter().all(|o| !o.name.contains('\0')));
}

#[tokio::test]
async fn an_actor_id_outside_the_id_set_is_refused_in_the_file_with_its_place_and_in_the_form() {
    let app = spawn_app().await;
    let text =
        include_str!("../examples/connector-box.toml").replace("\"panda\"", "\"<b>panda</b>\"");
    let line = text
        .lines()
        .position(|l| l.contains("id = \"<b>panda</b>\""))
        .expect("the actor")
        + 1;
    let reply = app
        .engineer
        .post_file("/jobs/import", "file", text.into_bytes())
        .await;
    assert_eq!(reply.status, 422, "{}", reply.body);
    assert!(
        reply.body.contains(&format!(
            "line {line}, column 6: &#60;b&#62;panda&#60;/b&#62;: id: actor id &#39;&#60;b&#62;panda&#60;/b&#62;&#39; may only use letters, digits and _ - . :"
        )),
        "{}",
        reply.body
    );

    let job = app.job_id("Connector box").await;
    let page = app.engineer.get(&format!("/jobs/{job}")).await.body;
    let opened = page
        .split("name=\"opened\" value=\"")
        .nth(1)
        .and_then(|rest| rest.split('"').next())
        .expect("the page's revision")
        .to_string();
    let reply = app
        .engineer
        .post_form(
            &format!("/jobs/{job}/job"),
            &[
                ("opened", &opened),
                ("description", ""),
                ("actors", "operator human\npanda\"><i> robot"),
            ],
        )
        .await;
    assert_eq!(reply.status, 422, "{}", reply.body);
    assert!(
        reply
            .body
            .contains("actor id &#39;panda&#34;&#62;&#60;i&#62;&#39; may only use"),
        "{}",
        reply.body
    );
}
