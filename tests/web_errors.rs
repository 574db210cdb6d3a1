//! The web side's errors as a person or a script meets them: a page in the site's frame with
//! the status and a message naming what is wrong, JSON under `/api/`, a path id that is not
//! a number, and forms posted to a cell, job or operator that is not there.

use crate::common::http::Reply;
use crate::common::spawn_app;

#[tokio::test]
async fn a_path_id_that_is_not_a_number_is_a_404_page_naming_it() {
    let app = spawn_app().await;
    let pages = [
        ("/jobs/abc", "There is no job 'abc'."),
        ("/jobs/1/versions/first", "There is no version 'first'."),
        ("/jobs/x/versions/1/job.toml", "There is no job 'x'."),
        ("/runs/abc", "There is no run 'abc'."),
        ("/runs/abc/tasks.csv", "There is no run 'abc'."),
        ("/operators/nora", "There is no operator 'nora'."),
        ("/cells/one/hmi", "There is no cell 'one'."),
    ];
    for (path, message) in pages {
        let Reply { status, body, .. } = app.admin.get(path).await;
        assert_eq!(status, 404, "{path}");
        assert!(body.contains("<h1>Not found</h1>"), "{path}: {body}");
        assert!(
            body.contains(&message.replace('\'', "&#39;")),
            "{path}: {body}"
        );
    }
}

#[tokio::test]
async fn a_form_posted_to_a_cell_job_or_operator_that_is_not_there_is_a_404_and_stores_nothing() {
    let app = spawn_app().await;
    let cells = async || {
        let cells = app.db.cells().await.expect("cells");
        cells
            .into_iter()
            .map(|c| (c.id, c.name))
            .collect::<Vec<_>>()
    };
    let before = cells().await;
    let posts: [(&str, &[(&str, &str)]); 7] = [
        ("/cells/99", &[("name", "Ghost cell"), ("job", "1")]),
        ("/cells/99/actors", &[("actor", "arm"), ("kind", "robot")]),
        ("/cells/abc/actors/panda/delete", &[]),
        ("/jobs/99/tasks", &[("id", "T1"), ("description", "x")]),
        ("/jobs/abc/release", &[("opened", "1:1")]),
        ("/operators/99/levels", &[("job", "1"), ("level", "2")]),
        ("/runs/99/abort", &[("reason", "test")]),
    ];
    for (path, fields) in posts {
        let reply = app.admin.post_form(path, fields).await;
        assert_eq!(reply.status, 404, "{path}: {}", reply.body);
        assert!(reply.body.contains("There is no"), "{path}: {}", reply.body);
    }
    assert_eq!(cells().await, before);
    let actors = app.db.actors(1).await.expect("actors");
    assert!(actors.iter().any(|a| a.actor == "panda"), "nothing removed");
}

#[tokio::test]
async fn an_api_error_is_json_with_the_message_and_a_page_is_not() {
    let app = spawn_app().await;
    let reply = app.supervisor.get("/api/runs/999/tasks").await;
    assert_eq!(reply.status, 404);
    assert!(
        reply.header("content-type").starts_with("application/json"),
        "{:?}",
        reply.headers
    );
    let json = reply.json();
    assert_eq!(json["error"], "There is no run '999'.");
    assert_eq!(json["status"], 404);

    let reply = app.supervisor.get("/api/runs?outcome=lost").await;
    assert_eq!(reply.status, 400);
    let json = reply.json();
    assert!(
        json["error"]
            .as_str()
            .is_some_and(|e| e.contains("not 'lost'")),
        "{json}"
    );

    let reply = app.supervisor.get("/api/no-such-export").await;
    assert_eq!(reply.status, 404);
    let json = reply.json();
    assert_eq!(json["error"], "There is no such page.");

    let reply = app.http.get("/no-such-page").await;
    assert_eq!(reply.status, 404);
    assert!(
        reply.header("content-type").starts_with("text/html"),
        "{:?}",
        reply.headers
    );
    assert!(
        reply.body.contains("There is no such page."),
        "{}",
        reply.body
    );
}
