//! Big jobs: the documented size limits, refused by name in the file and in the forms; and
//! the pages of the largest job the intake takes, which never hold up a station's Done or a
//! robot while they are worked out.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use tandem::core::generate::dense;
use tandem::core::intake::{MAX_PRECEDENCE_IDS, MAX_TASKS};
use tandem::core::jobfile;
use tandem::protocol::{FromHmi, FromRobot, ToRobot};

use crate::common::{Hmi, Robot, spawn_app};

#[tokio::test]
async fn a_job_over_the_task_limit_is_refused_at_its_first_task_too_many() {
    let app = spawn_app().await;
    let text = jobfile::write(&dense(MAX_TASKS + 1, 2));
    let line = text
        .lines()
        .position(|l| l == format!("id = \"T{MAX_TASKS}\""))
        .expect("the task")
        + 1;
    let reply = app
        .engineer
        .post_file("/jobs/import", "file", text.into_bytes())
        .await;
    assert_eq!(reply.status, 422);
    assert!(
        reply.body.contains(&format!(
            "line {line}, column 6: T2000: id: the job has 2001 tasks, more than 2000: split it into smaller jobs"
        )),
        "{}",
        reply.body
    );
    assert!(
        app.db
            .job_names()
            .await
            .expect("jobs")
            .iter()
            .all(|j| !j.name.starts_with("Dense"))
    );
}

#[tokio::test]
async fn a_formula_naming_too_many_tasks_is_refused_next_to_the_precedence_field() {
    let app = spawn_app().await;
    let job = app.job_id("Connector box").await;
    let page = app.engineer.get(&format!("/jobs/{job}")).await.body;
    let opened = page
        .split("name=\"opened\" value=\"")
        .nth(1)
        .and_then(|rest| rest.split('"').next())
        .expect("the page's revision")
        .to_string();
    let formula = vec!["T1"; 65].join(" & ");
    let reply = app
        .engineer
        .post_form(
            &format!("/jobs/{job}/tasks"),
            &[
                ("opened", &opened),
                ("id", "T99"),
                ("description", "Wait for everything"),
                ("actor", "operator"),
                ("precedence", &formula),
            ],
        )
        .await;
    assert_eq!(reply.status, 422, "{}", reply.body);
    assert!(
        reply
            .body
            .contains("the formula names 65 tasks, more than 64"),
        "{}",
        reply.body
    );
    assert!(
        reply.body.contains("id=\"error-task-precedence\""),
        "next to its field"
    );
}

#[tokio::test]
async fn a_stations_done_and_a_robots_hello_are_answered_while_two_pages_of_the_largest_job_are_worked_out()
 {
    let app = spawn_app().await;
    let text = jobfile::write(&dense(MAX_TASKS, MAX_PRECEDENCE_IDS / MAX_TASKS));
    let reply = app
        .engineer
        .post_file("/jobs/import", "file", text.into_bytes())
        .await;
    assert_eq!(
        reply.status, 303,
        "the largest job is taken in: {}",
        reply.body
    );
    let big = reply.location().to_string();
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let first = hmi
        .wait_for("the first instruction", |s| {
            s.run
                .as_ref()
                .and_then(|r| r.instruction.as_ref())
                .is_some()
        })
        .await;
    let instruction = first.run.and_then(|r| r.instruction).expect("T1").id;

    // Two people open the big job's drawing and its version page at once.
    let finished = Arc::new(AtomicUsize::new(0));
    let pages: Vec<_> = [
        format!("{big}/versions/1/drawing.svg"),
        format!("{big}/versions/1"),
    ]
    .into_iter()
    .map(|path| {
        let (http, finished) = (app.engineer.clone(), finished.clone());
        tokio::spawn(async move {
            // Made in a debug build on a busy machine, each takes tens of seconds.
            let reply = http
                .get_within(&path, std::time::Duration::from_secs(240))
                .await;
            finished.fetch_add(1, Ordering::SeqCst);
            (path, reply.status)
        })
    })
    .collect();
    // Long enough for both requests to reach the server, far shorter than either page.
    tokio::time::sleep(std::time::Duration::from_millis(300)).await;

    hmi.send(&FromHmi::Done {
        instruction_id: instruction,
    })
    .await;
    hmi.wait_for("the Done to count", |s| {
        s.run.as_ref().is_some_and(|r| r.done.len() == 1)
    })
    .await;
    let mut robot = Robot::connect(&app).await;
    robot.send(&FromRobot::Heartbeat).await;
    robot
        .send(&FromRobot::Hello {
            actor: "panda".into(),
            token: None,
            skills: None,
        })
        .await;
    assert!(matches!(robot.next().await, Some(ToRobot::Welcome { .. })));
    assert_eq!(
        finished.load(Ordering::SeqCst),
        0,
        "the Done and the hello were answered while both pages were still being made"
    );
    for page in pages {
        let (path, status) = page.await.expect("the page's task");
        assert_eq!(status, 200, "{path}");
    }
}
