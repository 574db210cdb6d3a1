//! The workbench's forms over plain HTTP: a form's URL opened with GET goes to the page of
//! the form; the task form without script; a release that is not ready; an import of a name
//! that exists.

use crate::common::spawn_app;
use crate::workbench::{
    add_task, job_named, new_job, opened, task, upload, upload_as_next_version, working_job,
};
use tandem::core::jobfile;
use tandem::db::states::VersionStatus;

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
        (
            format!("/jobs/{job}/costs/proposal"),
            "/capabilities".to_string(),
        ),
        (format!("/jobs/{job}/costs/confirm"), format!("/jobs/{job}")),
    ] {
        let reply = app.engineer.get(&path).await;
        assert_eq!(reply.status, 303, "GET {path}: {}", reply.body);
        assert_eq!(reply.location(), page, "GET {path}");
    }
    let reply = app.engineer.get(&format!("/jobs/{job}#task-form")).await;
    assert_eq!(reply.status, 200, "the page it sends to opens");
}

#[tokio::test]
async fn without_script_the_task_form_shows_every_field_and_offers_the_task_ids() {
    let app = spawn_app().await;
    let job = new_job(&app, "Bracket").await;
    for id in ["T1", "T2"] {
        let reply = add_task(&app, job, &task(id, "operator", "")).await;
        assert_eq!(reply.status, 303, "{}", reply.body);
    }
    let page = app.engineer.get(&format!("/jobs/{job}")).await.body;
    assert!(
        page.contains(
            r#"<datalist id="task-ids"><option value="T1"><option value="T2"></datalist>"#
        ),
        "{page}"
    );
    for field in ["task-level", "task-skill", "task-params"] {
        assert!(page.contains(&format!(r#"id="{field}""#)), "{field}");
    }
    assert!(
        !page.contains("<fieldset hidden"),
        "nothing hidden by the server"
    );
    assert!(page.contains(r#"id="task-level" name="level" value="" type="number" min="1""#));
}

#[tokio::test]
async fn a_job_without_tasks_is_flagged_not_ready_and_its_release_is_refused() {
    let app = spawn_app().await;
    let job = new_job(&app, "Empty").await;
    let page = app.engineer.get(&format!("/jobs/{job}")).await.body;
    assert!(page.contains("Release version 1 (not ready)"), "{page}");
    assert!(page.contains("the job has no task yet"), "{page}");
    let opened = opened(&app, job).await;
    let reply = app
        .engineer
        .post_form(&format!("/jobs/{job}/release"), &[("opened", &opened)])
        .await;
    assert_eq!(reply.status, 422);
    assert!(reply.body.contains("Not released"), "{}", reply.body);
    assert!(
        reply.body.contains("the job has no task yet"),
        "{}",
        reply.body
    );
    assert_eq!(
        app.db.versions(job).await.expect("v")[0].status,
        VersionStatus::Draft
    );
}

#[tokio::test]
async fn importing_a_file_of_an_existing_jobs_name_asks_before_storing_anything() {
    let app = spawn_app().await;
    let job = job_named(&app, "Connector box").await;
    let text = app
        .engineer
        .get(&format!("/jobs/{job}/versions/1/job.toml"))
        .await
        .body;
    let reply = upload(&app, &text).await;
    assert_eq!(reply.status, 200, "a question, not a draft");
    assert!(
        reply
            .body
            .contains("There is a job named Connector box already")
    );
    assert!(
        reply.body.contains("Connector box (copy)"),
        "a name offered"
    );
    assert_eq!(
        app.db.versions(job).await.expect("v").len(),
        1,
        "nothing stored"
    );

    // A new job under a name that is taken is asked again, naming the field.
    let taken = app
        .engineer
        .post_multipart(
            "/jobs/import",
            &[
                ("source", "", &text),
                ("as", "", "new"),
                ("name", "", "Gearbox cover"),
            ],
        )
        .await;
    assert_eq!(taken.status, 422);
    assert!(
        taken
            .body
            .contains("name: there is already a job named &#39;Gearbox cover&#39;"),
        "{}",
        taken.body
    );
    let copy = app
        .engineer
        .post_multipart(
            "/jobs/import",
            &[
                ("source", "", &text),
                ("as", "", "new"),
                ("name", "", "Connector box B"),
            ],
        )
        .await;
    assert_eq!(copy.status, 303, "{}", copy.body);
    let copied = job_named(&app, "Connector box B").await;
    assert_eq!(copy.location(), format!("/jobs/{copied}"));
    let mut expected = jobfile::read(&text).expect("valid");
    expected.name = "Connector box B".into();
    assert_eq!(working_job(&app, copied).await, expected);
    assert_eq!(
        app.db.versions(job).await.expect("v").len(),
        1,
        "the original is untouched"
    );

    let next = upload_as_next_version(&app, &text).await;
    assert_eq!(next.status, 303, "{}", next.body);
    assert_eq!(
        app.db.versions(job).await.expect("v").len(),
        2,
        "its next version"
    );
}

#[tokio::test]
async fn a_copy_under_a_taken_name_and_an_undo_with_nothing_to_undo_are_refused_in_words() {
    let app = spawn_app().await;
    let job = job_named(&app, "Connector box").await;
    let reply = app
        .engineer
        .post_form(
            &format!("/jobs/{job}/versions/1/copy"),
            &[("name", "Gearbox cover")],
        )
        .await;
    assert_eq!(reply.status, 422);
    assert!(
        reply
            .body
            .contains("name: there is already a job named &#39;Gearbox cover&#39;"),
        "{}",
        reply.body
    );
    let opened = opened(&app, job).await;
    let reply = app
        .engineer
        .post_form(&format!("/jobs/{job}/undo"), &[("opened", &opened)])
        .await;
    assert_eq!(reply.status, 422, "a released version has no edit to undo");
    assert!(
        reply
            .body
            .contains("there is no edit of this draft to undo")
    );
    assert_eq!(
        app.db.versions(job).await.expect("v").len(),
        1,
        "nothing stored"
    );
}
