//! A cost table linked to its job over plain HTTP (docs/workbench.md, "A cost table for a
//! job"): the reference cell's table (examples/aluminium-structure.capabilities.toml, the
//! paper's experiment) offered for the job whose tasks are its actions, its cheapest agents
//! proposed as a diff and saved as a draft once confirmed; a stale proposal, the refusals
//! and the roles, each with nothing written.

use std::time::Duration;

use crate::common::http::{Http, Reply};
use crate::common::{TestApp, spawn_app};
use crate::workbench::{add_task, job_named, opened, task, upload, working_job};
use tandem::db::audit::{Action, AuditQuery};
use tandem::db::states::VersionStatus;

const CELL: &str = include_str!("../examples/aluminium-structure.capabilities.toml");
const JOB: &str = include_str!("../examples/aluminium-structure.toml");

/// The reference job imported as a first draft, its id.
async fn aluminium_structure(app: &TestApp) -> i64 {
    let reply = upload(app, JOB).await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    job_named(app, "Aluminium structure").await
}

/// The value of the hidden `opened` field of the proposal's form.
fn proposal_opened(page: &str) -> String {
    let at = page
        .find("name=\"opened\" value=\"")
        .unwrap_or_else(|| panic!("a proposal form: {page}"))
        + 21;
    page[at..].split('"').next().unwrap_or_default().to_string()
}

/// A form whose answer works out a cost table: a server's first one works out every reach,
/// seconds in a debug build and more on a loaded machine.
async fn post(client: &Http, path: &str, fields: &[(&str, &str)]) -> Reply {
    client
        .post_form_within(path, fields, Duration::from_secs(180))
        .await
}

async fn propose(app: &TestApp, job: i64, text: &str) -> Reply {
    let path = format!("/jobs/{job}/costs/proposal");
    post(&app.engineer, &path, &[("text", text)]).await
}

async fn confirm(app: &TestApp, job: i64, opened: &str, text: &str) -> Reply {
    let path = format!("/jobs/{job}/costs/confirm");
    post(&app.engineer, &path, &[("opened", opened), ("text", text)]).await
}

/// Each task's actor, in the job's order.
async fn actors(app: &TestApp, job: i64) -> Vec<(String, String)> {
    working_job(app, job)
        .await
        .tasks
        .into_iter()
        .map(|t| (t.id, t.actor))
        .collect()
}

async fn edits(app: &TestApp) -> i64 {
    let query = AuditQuery {
        action: Some(Action::JobEdited),
        ..AuditQuery::default()
    };
    app.db.count_audit(&query).await.expect("the audit trail")
}

#[tokio::test]
async fn the_reference_table_gives_the_panda_the_places_and_the_hold_as_a_new_draft_once_confirmed()
{
    let app = spawn_app().await;
    let job = aluminium_structure(&app).await;
    let opened_v1 = opened(&app, job).await;
    let released = app
        .engineer
        .post_form(&format!("/jobs/{job}/release"), &[("opened", &opened_v1)])
        .await;
    assert_eq!(released.status, 303, "{}", released.body);

    let table = post(&app.engineer, "/capabilities", &[("text", CELL)]).await;
    assert_eq!(table.status, 200, "{}", table.body);
    let offer = &table.body[table
        .body
        .find(&format!("id=\"offer-{job}\""))
        .unwrap_or_else(|| panic!("the job is offered: {}", table.body))..];
    let offer = &offer[..offer.find("</tr>").unwrap_or(0)];
    for said in [
        "Aluminium structure",
        "v1 released",
        "8 of 8 actions",
        "start, check",
    ] {
        assert!(offer.contains(said), "{said}: {offer}");
    }
    let connector_box = job_named(&app, "Connector box").await;
    assert!(
        !table
            .body
            .contains(&format!("id=\"offer-{connector_box}\"")),
        "a job with none of the actions is not offered"
    );

    let before = actors(&app, job).await;
    let proposal = propose(&app, job, CELL).await;
    assert_eq!(proposal.status, 200, "{}", proposal.body);
    let page = &proposal.body;
    for row in [
        "<td>place-sp actor</td><td>operator</td><td>panda</td>",
        "<td>place-cj actor</td><td>operator</td><td>panda</td>",
        "<td>place-lp actor</td><td>operator</td><td>panda</td>",
        "<td>hold-cj actor</td><td>operator</td><td>panda</td>",
        "<td>align-cj actor</td><td>panda</td><td>operator</td>",
    ] {
        assert!(page.contains(row), "{row}: {page}");
    }
    assert!(page.contains("align-cj robot"), "its robot command goes");
    assert!(!page.contains("screw-cj actor"), "already the operator's");
    assert!(page.contains("start keeps operator: no row in the table"));
    assert!(page.contains("check keeps operator: no row in the table"));
    assert!(page.contains("Save as draft version 2"), "{page}");
    assert_eq!(actors(&app, job).await, before, "a proposal writes nothing");
    assert_eq!(app.db.versions(job).await.expect("versions").len(), 1);

    let edited = edits(&app).await;
    let saved = confirm(&app, job, &proposal_opened(page), CELL).await;
    assert_eq!(saved.status, 303, "{}", saved.body);
    assert_eq!(saved.location(), format!("/jobs/{job}#tasks"));
    let versions = app.db.versions(job).await.expect("versions");
    let statuses: Vec<_> = versions.iter().map(|v| (v.version, v.status)).collect();
    assert_eq!(
        statuses,
        [(2, VersionStatus::Draft), (1, VersionStatus::Released)]
    );
    let draft = working_job(&app, job).await;
    let actor = |id: &str| draft.task(id).map(|t| t.actor.as_str()).unwrap_or_default();
    for id in ["place-sp", "place-cj", "place-lp", "hold-cj"] {
        assert_eq!(actor(id), "panda", "{id}");
    }
    for id in [
        "start", "align-cj", "screw-cj", "align-lp", "screw-lp", "check",
    ] {
        assert_eq!(actor(id), "operator", "{id}");
    }
    assert_eq!(draft.task("align-cj").and_then(|t| t.robot.clone()), None);
    assert_eq!(edits(&app).await, edited + 1, "one edit in the audit trail");
    let trail = app
        .db
        .audit(&AuditQuery::default(), Some((1, 0)))
        .await
        .expect("the audit trail");
    assert!(
        trail[0]
            .details
            .contains("actors from a cost table: place-sp to panda"),
        "{}",
        trail[0].details
    );
    let shown = app.engineer.get(&format!("/jobs/{job}")).await.body;
    assert!(shown.contains("version 2 (draft)"), "the draft's page");
}

#[tokio::test]
async fn on_a_draft_the_proposal_is_its_next_revision_and_undo_takes_it_back() {
    let app = spawn_app().await;
    let job = aluminium_structure(&app).await;
    let before = actors(&app, job).await;
    let page = propose(&app, job, CELL).await.body;
    assert!(
        page.contains("Save as revision 2 of draft version 1"),
        "{page}"
    );
    let saved = confirm(&app, job, &proposal_opened(&page), CELL).await;
    assert_eq!(saved.status, 303, "{}", saved.body);
    assert_ne!(actors(&app, job).await, before);
    let undone = app
        .engineer
        .post_form(
            &format!("/jobs/{job}/undo"),
            &[("opened", &opened(&app, job).await)],
        )
        .await;
    assert_eq!(undone.status, 303, "{}", undone.body);
    assert_eq!(actors(&app, job).await, before);
    assert!(
        working_job(&app, job)
            .await
            .task("align-cj")
            .and_then(|t| t.robot.clone())
            .is_some(),
        "the robot command is back"
    );

    let page = propose(&app, job, CELL).await.body;
    let again = confirm(&app, job, &proposal_opened(&page), CELL).await;
    assert_eq!(again.status, 303);
    let page = propose(&app, job, CELL).await;
    assert_eq!(page.status, 200);
    assert!(page.body.contains("id=\"no-change\""), "{}", page.body);
    assert!(!page.body.contains("id=\"confirm-proposal\""));
}

#[tokio::test]
async fn a_proposal_confirmed_after_the_job_changed_is_refused_and_writes_nothing() {
    let app = spawn_app().await;
    let job = aluminium_structure(&app).await;
    let page = propose(&app, job, CELL).await.body;
    let stale = proposal_opened(&page);
    let added = add_task(&app, job, &task("rework", "operator", "check")).await;
    assert_eq!(added.status, 303, "{}", added.body);
    let before = app
        .db
        .working_version(job)
        .await
        .expect("db")
        .expect("a draft");
    let edited = edits(&app).await;

    let refused = confirm(&app, job, &stale, CELL).await;
    assert_eq!(refused.status, 409, "{}", refused.body);
    assert!(
        refused
            .body
            .contains("Not saved: the job changed since the proposal"),
        "{}",
        refused.body
    );
    assert!(
        refused
            .body
            .contains("rework keeps operator: no row in the table"),
        "the proposal for the job as it is now: {}",
        refused.body
    );
    let after = app
        .db
        .working_version(job)
        .await
        .expect("db")
        .expect("a draft");
    assert_eq!(
        (after.revision, after.source),
        (before.revision, before.source)
    );
    assert_eq!(edits(&app).await, edited);

    let fresh = proposal_opened(&refused.body);
    assert_ne!(fresh, stale);
    let saved = confirm(&app, job, &fresh, CELL).await;
    assert_eq!(
        saved.status, 303,
        "the fresh proposal saves: {}",
        saved.body
    );
}

#[tokio::test]
async fn an_unknown_job_a_broken_file_a_job_without_its_actions_and_a_stranger_agent_are_refused() {
    let app = spawn_app().await;
    let job = aluminium_structure(&app).await;
    let opened = opened(&app, job).await;
    let edited = edits(&app).await;

    let unknown = confirm(&app, 999, &opened, CELL).await;
    assert_eq!(unknown.status, 404, "{}", unknown.body);
    assert!(
        unknown.body.contains("There is no job 999."),
        "{}",
        unknown.body
    );
    let word = post(&app.engineer, "/jobs/x/costs/proposal", &[("text", CELL)]).await;
    assert_eq!(word.status, 404, "{}", word.body);

    let broken = CELL.replacen("skill = \"tool-action\"", "skill = \"weld\"", 1);
    let reply = confirm(&app, job, &opened, &broken).await;
    assert_eq!(reply.status, 422, "{}", reply.body);
    assert!(
        reply
            .body
            .contains("No table: the capability file has problems"),
        "{}",
        reply.body
    );
    assert!(reply.body.contains("weld"), "{}", reply.body);

    let connector_box = job_named(&app, "Connector box").await;
    let reply = propose(&app, connector_box, CELL).await;
    assert_eq!(reply.status, 422, "{}", reply.body);
    assert!(
        reply
            .body
            .contains("none of the table&#39;s 8 actions is a task of this job"),
        "{}",
        reply.body
    );
    assert!(!reply.body.contains("id=\"confirm-proposal\""));

    let stranger = CELL.replacen("id = \"panda\"", "id = \"ur5\"", 1);
    for reply in [
        propose(&app, job, &stranger).await,
        confirm(&app, job, &opened, &stranger).await,
    ] {
        assert_eq!(reply.status, 422, "{}", reply.body);
        assert!(
            reply.body.contains(
                "agent &#39;ur5&#39; of the table is not an actor of this job (its actors: \
                 operator, panda), and it is the cheapest for place-sp, place-cj, place-lp, \
                 hold-cj"
            ),
            "{}",
            reply.body
        );
    }
    let kind = CELL.replacen("kind = \"human\"", "kind = \"robot\"", 1);
    let reply = propose(&app, job, &kind).await;
    assert_eq!(reply.status, 422, "{}", reply.body);
    assert!(
        reply
            .body
            .contains("agent &#39;operator&#39; is a robot in the table but a human actor"),
        "{}",
        reply.body
    );

    let empty = confirm(&app, job, "", "").await;
    assert_eq!(empty.status, 422, "{}", empty.body);
    assert_eq!(edits(&app).await, edited, "nothing written");
    assert_eq!(
        app.db
            .working_version(job)
            .await
            .expect("db")
            .expect("v1")
            .revision,
        1
    );
}

#[tokio::test]
async fn only_an_engineer_or_an_admin_proposes_and_confirms() {
    let app = spawn_app().await;
    let job = aluminium_structure(&app).await;
    let page = propose(&app, job, CELL).await.body;
    let opened = proposal_opened(&page);
    for path in ["proposal", "confirm"] {
        let path = format!("/jobs/{job}/costs/{path}");
        let fields = [("opened", opened.as_str()), ("text", CELL)];
        let refused = post(&app.supervisor, &path, &fields).await;
        assert_eq!(refused.status, 403, "{path}");
        assert!(refused.body.contains("needs the engineer role"), "{path}");
        let nobody = post(&app.http, &path, &fields).await;
        assert_eq!(nobody.status, 303, "{path}");
        assert!(nobody.location().starts_with("/sign-in?next="), "{path}");
    }
    assert_eq!(
        app.db
            .working_version(job)
            .await
            .expect("db")
            .expect("v1")
            .revision,
        1
    );
    let path = format!("/jobs/{job}/costs/confirm");
    let by_admin = post(&app.admin, &path, &[("opened", &opened), ("text", CELL)]).await;
    assert_eq!(by_admin.status, 303, "{}", by_admin.body);
    assert_eq!(
        app.db
            .working_version(job)
            .await
            .expect("db")
            .expect("v1")
            .revision,
        2
    );
}
