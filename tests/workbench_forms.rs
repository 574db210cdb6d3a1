//! The workbench's forms over plain HTTP: a form's URL opened with GET goes to the page of
//! the form.

use crate::common::spawn_app;
use crate::workbench::new_job;

#[tokio::test]
async fn a_forms_url_opened_with_get_sends_to_the_page_the_form_is_on() {
    let app = spawn_app().await;
    let job = new_job(&app, "Bracket").await;
    for (path, page) in [
        (
            format!("/jobs/{job}/tasks"),
            format!("/jobs/{job}#task-form"),
        ),
        (
            format!("/jobs/{job}/tasks/T1/delete"),
            format!("/jobs/{job}#tasks"),
        ),
        (format!("/jobs/{job}/job"), format!("/jobs/{job}#job-form")),
        (format!("/jobs/{job}/release"), format!("/jobs/{job}")),
        (
            format!("/jobs/{job}/versions/1/retire"),
            format!("/jobs/{job}/versions/1"),
        ),
        ("/jobs/import".to_string(), "/jobs".to_string()),
        ("/cells/1/actors".to_string(), "/cells#cell-1".to_string()),
        (
            "/capabilities/instance".to_string(),
            "/capabilities".to_string(),
        ),
    ] {
        let reply = app.engineer.get(&path).await;
        assert_eq!(reply.status, 303, "GET {path}: {}", reply.body);
        assert_eq!(reply.location(), page, "GET {path}");
    }
    let reply = app.engineer.get(&format!("/jobs/{job}#task-form")).await;
    assert_eq!(reply.status, 200, "the page it sends to opens");
}
