//! Supervisor review and expertise learned from the logs: the rule through the database
//! with runs logged here (driven through the same `LiveRun` the cell uses, on the
//! simulator's nominal times), the review pages and exports over HTTP, and end to end five
//! runs of the reference job by the novice through the live server, then the merged wiring.

use crate::common::http::Reply;
use crate::common::logged;
use crate::common::logged::{DAY, Goes, HOUR, level_of, log_run, run_and_assess};
use crate::common::{Hmi, spawn_app, tasks};
use tandem::core::expertise::Rule;
use tandem::core::status::RunStatus;
use tandem::db::levels::NewLevelChange;
use tandem::review::history;
use tandem::review::levels;

#[tokio::test]
async fn the_novice_is_promoted_after_the_fifth_qualifying_run_and_the_change_is_audited() {
    let app = spawn_app().await;
    let mut runs = Vec::new();
    for n in 0..4 {
        runs.push(run_and_assess(&app, "Nora Novice", Goes::Clean, DAY + n * HOUR).await);
        assert_eq!(
            level_of(&app, "Nora Novice").await,
            1,
            "after {} runs",
            n + 1
        );
    }
    runs.push(run_and_assess(&app, "Nora Novice", Goes::Clean, DAY + 4 * HOUR).await);
    assert_eq!(level_of(&app, "Nora Novice").await, 2);

    let nora = app.operator_id("Nora Novice").await;
    let changes = app.db.level_changes(nora).await.expect("changes");
    assert_eq!(changes.len(), 1);
    let change = &changes[0];
    assert_eq!((change.old_level, change.new_level), (1, 2));
    assert_eq!(change.who, "rule");
    assert_eq!(change.job, "Connector box");
    assert!(
        change.reason.contains("the last 5 runs at level 1"),
        "{}",
        change.reason
    );
    let evidence: serde_json::Value = serde_json::from_str(&change.evidence).expect("JSON");
    assert_eq!(evidence["runs"], serde_json::json!(runs));
    assert_eq!(evidence["figures"][0]["time_ratio"], 1.0);
}

#[tokio::test]
async fn a_run_with_an_operator_failure_stops_the_promotion_but_a_robot_failure_does_not() {
    let app = spawn_app().await;
    for (n, goes) in [
        Goes::Clean,
        Goes::Clean,
        Goes::OperatorFails,
        Goes::Clean,
        Goes::Clean,
    ]
    .into_iter()
    .enumerate()
    {
        run_and_assess(&app, "Nora Novice", goes, DAY + n as i64 * HOUR).await;
    }
    assert_eq!(level_of(&app, "Nora Novice").await, 1);
    let nora = app.operator_id("Nora Novice").await;
    assert!(
        app.db
            .level_changes(nora)
            .await
            .expect("changes")
            .is_empty()
    );

    // Five more, one with the robot failing: the robot's failure is not the operator's.
    for n in 5..10 {
        let goes = if n == 7 {
            Goes::RobotFails
        } else {
            Goes::Clean
        };
        run_and_assess(&app, "Nora Novice", goes, DAY + n * HOUR).await;
    }
    assert_eq!(level_of(&app, "Nora Novice").await, 2);
}

#[tokio::test]
async fn an_aborted_run_does_not_count_towards_a_promotion() {
    let app = spawn_app().await;
    for (n, goes) in [
        Goes::Clean,
        Goes::Clean,
        Goes::Aborted,
        Goes::Clean,
        Goes::Clean,
    ]
    .into_iter()
    .enumerate()
    {
        run_and_assess(&app, "Nora Novice", goes, DAY + n as i64 * HOUR).await;
    }
    assert_eq!(level_of(&app, "Nora Novice").await, 1);
}

#[tokio::test]
async fn repeated_operator_failures_demote_the_expert_with_the_failing_runs_as_evidence() {
    let app = spawn_app().await;
    let a = run_and_assess(&app, "Erik Expert", Goes::OperatorFails, DAY).await;
    assert_eq!(
        level_of(&app, "Erik Expert").await,
        2,
        "one failure is not enough"
    );
    run_and_assess(&app, "Erik Expert", Goes::Clean, DAY + HOUR).await;
    let b = run_and_assess(&app, "Erik Expert", Goes::OperatorFails, DAY + 2 * HOUR).await;
    assert_eq!(level_of(&app, "Erik Expert").await, 1);

    let erik = app.operator_id("Erik Expert").await;
    let changes = app.db.level_changes(erik).await.expect("changes");
    assert_eq!(changes.len(), 1);
    assert_eq!((changes[0].old_level, changes[0].new_level), (2, 1));
    assert!(
        changes[0]
            .reason
            .starts_with("2 of the last 3 runs had failures"),
        "{}",
        changes[0].reason
    );
    let evidence: serde_json::Value = serde_json::from_str(&changes[0].evidence).expect("JSON");
    assert_eq!(evidence["runs"], serde_json::json!([a, b]));
}

#[tokio::test]
async fn a_long_pause_costs_the_expert_a_level_before_the_next_run() {
    let app = spawn_app().await;
    run_and_assess(&app, "Erik Expert", Goes::Clean, DAY).await;
    let (erik, job) = (
        app.operator_id("Erik Expert").await,
        app.job_id("Connector box").await,
    );
    let later = DAY + 91 * 24 * HOUR;
    let standing = levels::Standing::read(&app.db, erik, job)
        .await
        .expect("read");
    let change = levels::before_run(&app.db, &Rule::default(), standing, later)
        .await
        .expect("the rule runs")
        .expect("demoted");
    assert_eq!((change.from, change.to), (2, 1));
    assert_eq!(level_of(&app, "Erik Expert").await, 1);
}

#[tokio::test]
async fn the_figures_stored_when_a_run_ends_are_those_its_replay_gives() {
    let app = spawn_app().await;
    let ways = [
        Goes::Clean,
        Goes::SlowOperator,
        Goes::OperatorFails,
        Goes::RobotFails,
        Goes::Aborted,
    ];
    let mut records = Vec::new();
    for (n, goes) in ways.into_iter().enumerate() {
        let (id, _) = log_run(&app, "Nora Novice", goes, DAY + n as i64 * HOUR).await;
        let row = app.db.review_run(id).await.expect("read").expect("the run");
        assert!(
            row.operator_failures.is_some(),
            "run {n}: stored when it ended"
        );
        let stored = history::rule_record(&app.db, (&row).into())
            .await
            .expect("read");
        let replayed = history::review(&app.db, id)
            .await
            .expect("read")
            .expect("the run")
            .record();
        assert_eq!(stored, replayed, "run {n}");
        records.push(stored.expect("an ended run"));
    }
    let figures: Vec<(u32, f64)> = records
        .iter()
        .map(|r| {
            let ratio = r.time_ratio.expect("the operator did tasks");
            (r.operator_failures, (ratio * 100.0).round() / 100.0)
        })
        .collect();
    assert_eq!(
        figures,
        [(0, 1.0), (0, 1.3), (1, 1.0), (0, 1.0), (0, 1.0)],
        "clean, slow, failing, robot failing, aborted after the first task"
    );
}

#[tokio::test]
async fn runs_ended_before_their_figures_were_stored_still_count_towards_a_promotion() {
    let app = spawn_app().await;
    let mut runs = Vec::new();
    for n in 0..4 {
        runs.push(run_and_assess(&app, "Nora Novice", Goes::Clean, DAY + n * HOUR).await);
    }
    // A database from before the figures were stored: its ended runs have none.
    sqlx::query("UPDATE runs SET operator_failures = NULL, time_ratio = NULL")
        .execute(app.db.pool())
        .await
        .expect("the figures are forgotten");
    assert_eq!(level_of(&app, "Nora Novice").await, 1);
    runs.push(run_and_assess(&app, "Nora Novice", Goes::Clean, DAY + 4 * HOUR).await);
    assert_eq!(level_of(&app, "Nora Novice").await, 2);

    let nora = app.operator_id("Nora Novice").await;
    let changes = app.db.level_changes(nora).await.expect("changes");
    let evidence: serde_json::Value = serde_json::from_str(&changes[0].evidence).expect("JSON");
    assert_eq!(evidence["runs"], serde_json::json!(runs));
    let ratios: Vec<f64> = (0..5)
        .map(|i| evidence["figures"][i]["time_ratio"].as_f64().unwrap_or(0.0))
        .collect();
    assert_eq!(
        ratios, [1.0; 5],
        "the old runs replayed, the new one stored"
    );
}

#[tokio::test]
async fn a_supervisor_override_is_kept_against_the_runs_it_overrode() {
    let app = spawn_app().await;
    for n in 0..4 {
        run_and_assess(&app, "Nora Novice", Goes::Clean, DAY + n * HOUR).await;
    }
    let (nora, job) = (
        app.operator_id("Nora Novice").await,
        app.job_id("Connector box").await,
    );
    // The supervisor keeps Nora on the steps; her four runs plus one more would promote.
    app.db
        .change_level(
            &NewLevelChange {
                operator: nora,
                job,
                from: 1,
                to: 1,
                reason: "careless with the wires".into(),
                evidence: "{\"runs\": []}".into(),
                who: "Sam Supervisor".into(),
                at: DAY + 4 * HOUR,
            },
            None,
        )
        .await
        .expect("the override is written");
    for n in 5..9 {
        run_and_assess(&app, "Nora Novice", Goes::Clean, DAY + n * HOUR).await;
    }
    assert_eq!(
        level_of(&app, "Nora Novice").await,
        1,
        "four fresh runs are not five"
    );
    run_and_assess(&app, "Nora Novice", Goes::Clean, DAY + 9 * HOUR).await;
    assert_eq!(
        level_of(&app, "Nora Novice").await,
        2,
        "five fresh runs meet the rule again"
    );

    let who: Vec<String> = app
        .db
        .level_changes(nora)
        .await
        .expect("changes")
        .into_iter()
        .map(|c| c.who)
        .collect();
    assert_eq!(who, ["Sam Supervisor", "rule"]);
}

#[tokio::test]
async fn the_override_form_sets_the_level_and_writes_the_audit_row_with_the_supervisors_account() {
    let app = spawn_app().await;
    let (nora, job) = (
        app.operator_id("Nora Novice").await,
        app.job_id("Connector box").await,
    );
    let path = format!("/operators/{nora}/override");
    let job = job.to_string();
    let refused = [
        ("2", "", "a change needs a reason"),
        ("7", "x", "the job has no level 7"),
    ];
    for (level, reason, why) in refused {
        let fields = [("job", job.as_str()), ("level", level), ("reason", reason)];
        assert_eq!(
            app.supervisor.post_form(&path, &fields).await.status,
            400,
            "{why}"
        );
    }
    assert_eq!(level_of(&app, "Nora Novice").await, 1);

    let fields = [
        ("job", job.as_str()),
        ("level", "2"),
        ("reason", "trained on the wiring"),
    ];
    let reply = app.supervisor.post_form(&path, &fields).await;
    assert_eq!(reply.status, 303, "{}", reply.body);
    assert_eq!(level_of(&app, "Nora Novice").await, 2);
    let changes = app.db.level_changes(nora).await.expect("changes");
    assert_eq!(changes.len(), 1);
    assert_eq!(
        (changes[0].who.as_str(), changes[0].reason.as_str()),
        ("Test Supervisor", "trained on the wiring")
    );
    let Reply {
        status, body: page, ..
    } = app.supervisor.get(&format!("/operators/{nora}")).await;
    assert_eq!(status, 200);
    assert!(page.contains("trained on the wiring") && page.contains("Test Supervisor"));
    assert!(page.contains(r#"class="level-plot""#));
}

#[tokio::test]
async fn the_runs_list_filters_and_exports_the_runs_with_their_metrics() {
    let app = spawn_app().await;
    let clean = run_and_assess(&app, "Nora Novice", Goes::Clean, DAY).await;
    let failing = run_and_assess(&app, "Nora Novice", Goes::RobotFails, DAY + HOUR).await;
    let aborted = run_and_assess(&app, "Erik Expert", Goes::Aborted, DAY + 2 * HOUR).await;

    let Reply {
        status, body: page, ..
    } = app.supervisor.get("/runs").await;
    assert_eq!(status, 200);
    let newest = page
        .find(&format!("data-run=\"{aborted}\""))
        .expect("the aborted run");
    let oldest = page
        .find(&format!("data-run=\"{clean}\""))
        .expect("the clean run");
    assert!(newest < oldest, "newest first");

    let page = app.supervisor.get("/runs?outcome=aborted").await.body;
    assert_eq!(page.matches("<tr class=\"run\"").count(), 1);
    assert!(page.contains("the fixture broke"));

    let json = app.supervisor.get("/api/runs?outcome=finished").await.body;
    let json: serde_json::Value = serde_json::from_str(&json).expect("JSON");
    assert_eq!(json["total"], 2);
    let runs = json["runs"].as_array().expect("runs");
    assert_eq!(runs[0]["run"], failing);
    assert_eq!(runs[0]["failures"], 1);
    assert_eq!(runs[0]["recoveries"], 1);
    assert_eq!(runs[1]["run"], clean);
    assert_eq!(runs[1]["failures"], 0);
    // The novice's clean run on nominal times: 2 + 8 + 4 + 3 x 6 + 4 x 5 + 3 s.
    assert_eq!(runs[1]["makespan_s"], 55.0);
    assert_eq!(runs[1]["instructions"], "step");
    // Operator busy 0-10 and 32-55, robot 10-32; the operator waits 10-32 for the robot's
    // last connector, the robot 0-10 for the casing: F-DEL = (22 + 10) / 55.
    assert_eq!(runs[1]["h_idle"], 0.4);
    assert_eq!(runs[1]["r_idle"], 0.6);
    assert_eq!(runs[1]["c_act"], 0.0);
    assert_eq!(runs[1]["f_del"], 0.5818);

    let Reply {
        status, body: csv, ..
    } = app.supervisor.get("/runs.csv?operator=2").await;
    assert_eq!(status, 200);
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].starts_with("run,cell,job,job_version,operator,"),
        "{}",
        lines[0]
    );
    assert_eq!(lines.len(), 2, "Erik's one run: {csv}");
    assert!(lines[1].starts_with(&format!("{aborted},Cell 1,Connector box,1,Erik Expert,")));

    let none = app.supervisor.get("/runs?from=2026-12-14").await.body;
    assert!(none.contains("No run matches these filters."));
}

#[tokio::test]
async fn the_runs_list_is_paginated_twenty_five_a_page_with_or_without_a_filter() {
    let app = spawn_app().await;
    for n in 0..27 {
        logged::log_run(&app, "Nora Novice", Goes::Blocked, DAY + n * HOUR).await;
    }
    let first = app.supervisor.get("/runs").await.body;
    assert_eq!(first.matches("<tr class=\"run\"").count(), 25);
    assert!(first.contains("page 1 of 2") && first.contains("id=\"next\""));
    let second = app.supervisor.get("/runs?page=2").await.body;
    assert_eq!(second.matches("<tr class=\"run\"").count(), 2);
    assert!(second.contains("id=\"previous\"") && !second.contains("id=\"next\""));
    let blocked = app
        .supervisor
        .get("/runs?outcome=blocked&page=2")
        .await
        .body;
    assert_eq!(blocked.matches("<tr class=\"run\"").count(), 2);
    assert!(
        blocked.contains("href=\"/runs?outcome=blocked&amp;page=1\""),
        "{blocked}"
    );
    let csv = app.supervisor.get("/runs.csv?outcome=blocked").await.body;
    assert_eq!(csv.lines().count(), 28, "the export holds every page");
}

#[tokio::test]
async fn bad_filters_and_unknown_runs_get_a_clear_answer() {
    let app = spawn_app().await;
    let Reply {
        status, body: page, ..
    } = app.supervisor.get("/runs?outcome=lost").await;
    assert_eq!(status, 400);
    assert!(
        page.contains(
            "The outcome filter must be one of finished, blocked, waiting_for_supervisor, aborted or running, not &#39;lost&#39;."
        ),
        "{page}"
    );
    let Reply {
        status, body: page, ..
    } = app.supervisor.get("/runs?from=2026-02-30").await;
    assert_eq!(status, 400);
    assert!(page.contains("YYYY-MM-DD"));
    let Reply { status, body, .. } = app.supervisor.get("/api/runs?cell=one").await;
    assert_eq!(status, 400);
    assert!(body.contains("The cell filter must be a number"), "{body}");
    for path in [
        "/runs/999",
        "/runs/abc",
        "/runs/999/tasks.csv",
        "/operators/999",
    ] {
        let status = app.supervisor.get(path).await.status;
        assert_eq!(status, 404, "{path}");
    }
    let Reply { status, body, .. } = app.supervisor.get("/api/runs/999/tasks").await;
    assert_eq!(status, 404);
    assert!(body.contains("There is no run '999'."), "{body}");
    let status = app.supervisor.get("/shifts?date=tomorrow").await.status;
    assert_eq!(status, 400);
}

#[tokio::test]
async fn an_open_run_left_blocked_is_listed_as_blocked_with_its_reason() {
    let app = spawn_app().await;
    run_and_assess(&app, "Nora Novice", Goes::Clean, DAY).await;
    let (blocked, _) = logged::log_run(&app, "Nora Novice", Goes::Blocked, DAY + HOUR).await;
    let json = app.supervisor.get("/api/runs?outcome=blocked").await.body;
    let json: serde_json::Value = serde_json::from_str(&json).expect("JSON");
    assert_eq!(json["total"], 1);
    assert_eq!(json["runs"][0]["run"], blocked);
    let reason = json["runs"][0]["reason"].as_str().unwrap_or_default();
    assert!(reason.contains("operator"), "{reason}");
    let json = app.supervisor.get("/api/runs?outcome=running").await.body;
    assert!(json.contains("\"total\":0"), "{json}");
    // Runs after midnight belong to the night shift that started the evening before.
    let page = app
        .supervisor
        .get("/shifts?date=2026-12-12&shift=night")
        .await
        .body;
    assert!(page.contains(&format!("/runs/{blocked}")) && page.contains("outcome-blocked"));
}

#[tokio::test]
async fn the_run_page_shows_the_gantt_the_metrics_and_the_event_log() {
    let app = spawn_app().await;
    let id = run_and_assess(&app, "Nora Novice", Goes::RobotFails, DAY).await;
    let review = history::review(&app.db, id)
        .await
        .expect("read")
        .expect("the run");
    let Reply {
        status, body: page, ..
    } = app.supervisor.get(&format!("/runs/{id}")).await;
    assert_eq!(status, 200);
    assert_eq!(page.matches(r#"<g class="lane""#).count(), 2);
    assert_eq!(page.matches(r#"<g class="bar"#).count(), review.tasks.len());
    assert!(page.contains(r#"<g class="bar failed" data-task="T4""#));
    for metric in ["H-IDLE", "R-IDLE", "C-ACT", "F-DEL", "Makespan T"] {
        assert!(page.contains(metric), "{metric}");
    }
    assert_eq!(page.matches("<code>").count(), review.events.len());

    let Reply {
        status, body: csv, ..
    } = app.supervisor.get(&format!("/runs/{id}/tasks.csv")).await;
    assert_eq!(status, 200);
    assert_eq!(csv.lines().count(), review.tasks.len() + 1);
    assert!(
        csv.lines()
            .any(|l| l.contains(",T4,panda,robot,false,") && l.contains(",failed,restorable,")),
        "{csv}"
    );
    let json = app
        .supervisor
        .get(&format!("/api/runs/{id}/tasks"))
        .await
        .body;
    let json: serde_json::Value = serde_json::from_str(&json).expect("JSON");
    let t10 = json["tasks"]
        .as_array()
        .expect("tasks")
        .iter()
        .find(|t| t["task"] == "T10")
        .expect("T10");
    // The operator waits for the robot's last connector: T10 is ready when it starts.
    assert_eq!(t10["ready_s"], t10["start_s"]);
}

#[tokio::test]
async fn the_shift_view_counts_each_cells_runs_and_names_the_aborted_ones() {
    let app = spawn_app().await;
    run_and_assess(&app, "Nora Novice", Goes::Clean, DAY).await;
    run_and_assess(&app, "Nora Novice", Goes::Clean, DAY + HOUR).await;
    let aborted = run_and_assess(&app, "Erik Expert", Goes::Aborted, DAY + 2 * HOUR).await;
    let Reply {
        status, body: page, ..
    } = app
        .supervisor
        .get("/shifts?date=2026-12-12&shift=night")
        .await;
    assert_eq!(status, 200);
    assert!(page.contains(r#"<td class="finished">2</td>"#), "{page}");
    assert!(page.contains(r#"<td class="cycle">55.0 s</td>"#));
    assert!(page.contains(&format!("/runs/{aborted}")) && page.contains("the fixture broke"));
    let other = app
        .supervisor
        .get("/shifts?date=2026-12-13&shift=early")
        .await
        .body;
    assert!(other.contains(r#"<td class="finished">0</td>"#));
}

#[tokio::test]
async fn five_runs_by_the_novice_through_the_live_server_earn_the_merged_wiring_instruction() {
    let app = spawn_app().await;
    let _panda = app.panda(0.005, &[]);
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.wait_for_robot().await;
    for n in 1..=5 {
        hmi.start_run(&app, "Nora Novice", "Connector box").await;
        let shown = hmi.done_to_the_end().await;
        assert_eq!(
            tasks(&shown),
            ["T1", "T2", "T10", "T11", "T12", "T13", "T15"],
            "run {n} is step by step"
        );
        assert_eq!(
            hmi.last.run.as_ref().map(|r| r.status.as_str()),
            Some("finished")
        );
    }
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let shown = hmi.done_to_the_end().await;
    assert_eq!(tasks(&shown), ["T1", "T2", "T14", "T15"]);
    assert_eq!(shown[2].1, "merged");
    assert_eq!(hmi.last.run.as_ref().map(|r| r.level), Some(2));

    let nora = app.operator_id("Nora Novice").await;
    let changes = app.db.level_changes(nora).await.expect("changes");
    assert_eq!(changes.len(), 1);
    assert_eq!(
        (
            changes[0].old_level,
            changes[0].new_level,
            changes[0].who.as_str()
        ),
        (1, 2, "rule")
    );
    let page = app.supervisor.get(&format!("/operators/{nora}")).await.body;
    assert!(
        page.contains("the last 5 runs at level 1 finished"),
        "{page}"
    );
    let json = app
        .supervisor
        .get(&format!("/api/runs?operator={nora}"))
        .await
        .body;
    let json: serde_json::Value = serde_json::from_str(&json).expect("JSON");
    assert_eq!(json["total"], 6);
    let levels: Vec<(i64, &str)> = json["runs"]
        .as_array()
        .expect("runs")
        .iter()
        .map(|r| {
            (
                r["level"].as_i64().unwrap_or(0),
                r["instructions"].as_str().unwrap_or(""),
            )
        })
        .collect();
    assert_eq!(levels[0], (2, "merged"), "the sixth run, newest first");
    assert!(levels[1..].iter().all(|l| *l == (1, "step")), "{levels:?}");
}

#[tokio::test]
async fn a_supervisor_aborts_a_run_from_its_page_with_a_reason_and_their_account_named() {
    let app = spawn_app().await;
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let run = hmi.last.run.clone().expect("a run").id;
    let page = app.supervisor.get(&format!("/runs/{run}")).await.body;
    assert!(
        page.contains("id=\"abort-run\""),
        "an open run offers the abort: {page}"
    );

    let path = format!("/runs/{run}/abort");
    let (http, path) = (&app.supervisor, path.as_str());
    let abort =
        |reason: &'static str| async move { http.post_form(path, &[("reason", reason)]).await };
    assert_eq!(abort("").await.status, 400, "an abort needs a reason");
    let reply = abort("guard door broken").await;
    assert_eq!(reply.status, 303, "{}", reply.body);

    let aborted = hmi
        .wait_for("the station told of the abort", |s| {
            s.run
                .as_ref()
                .is_some_and(|r| r.status == RunStatus::Aborted)
        })
        .await;
    let reason = aborted.run.and_then(|r| r.reason).unwrap_or_default();
    assert_eq!(reason, "aborted by Test Supervisor: guard door broken");
    let page = app.supervisor.get(&format!("/runs/{run}")).await.body;
    assert!(
        page.contains("aborted: aborted by Test Supervisor: guard door broken"),
        "{page}"
    );
    let trail = app.supervisor.get("/audit?action=run+aborted").await.body;
    assert!(
        trail.contains("Test Supervisor") && trail.contains(&format!("run {run}")),
        "{trail}"
    );
    assert!(
        !page.contains("id=\"abort-run\""),
        "an ended run offers no abort"
    );
    let again = abort("again").await;
    assert_eq!(again.status, 400);
    assert!(
        again
            .body
            .contains("only a running or blocked run can be aborted"),
        "{}",
        again.body
    );
}
