//! The supervisor's pages in a real headless Chromium: filtering the runs list, the run's
//! Gantt timeline, and the CSV the list's export link downloads.

use std::time::Duration;

use crate::common::browser::{screenshot, signed_in, wait_text};
use crate::common::logged::{DAY, Goes, HOUR, run_and_assess};
use crate::common::{WAIT, spawn_app};
use fantoccini::{Client, Locator};
use tandem::auth::role::Role;

/// The runs the list shows now: (run id, outcome).
async fn listed(client: &Client) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for row in client
        .find_all(Locator::Css("tr.run"))
        .await
        .unwrap_or_default()
    {
        let run = row
            .attr("data-run")
            .await
            .ok()
            .flatten()
            .unwrap_or_default();
        let outcome = row
            .attr("data-outcome")
            .await
            .ok()
            .flatten()
            .unwrap_or_default();
        out.push((run, outcome));
    }
    out
}

/// Waits until the list satisfies `pred`; returns it.
async fn wait_listed(
    client: &Client,
    what: &str,
    pred: impl Fn(&[(String, String)]) -> bool,
) -> Vec<(String, String)> {
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let now = listed(client).await;
        if pred(&now) {
            return now;
        }
        assert!(
            tokio::time::Instant::now() < deadline,
            "timed out waiting for {what}; the list shows {now:?}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

async fn count(client: &Client, css: &str) -> usize {
    client
        .find_all(Locator::Css(css))
        .await
        .map_or(0, |all| all.len())
}

#[tokio::test]
async fn the_runs_list_filters_by_outcome_and_operator_and_its_csv_download_has_those_rows() {
    let app = spawn_app().await;
    let first = run_and_assess(&app, "Nora Novice", Goes::Clean, DAY).await;
    let second = run_and_assess(&app, "Nora Novice", Goes::RobotFails, DAY + HOUR).await;
    let aborted = run_and_assess(&app, "Erik Expert", Goes::Aborted, DAY + 2 * HOUR).await;
    let b = signed_in(&app, Role::Supervisor).await;
    b.client
        .goto(&app.url("/runs"))
        .await
        .expect("the page opens");
    let all = wait_listed(&b.client, "every run", |l| l.len() == 3).await;
    screenshot(&b.client, "runs").await;
    let ids: Vec<String> = [aborted, second, first]
        .iter()
        .map(i64::to_string)
        .collect();
    assert_eq!(
        all.iter().map(|(r, _)| r.clone()).collect::<Vec<_>>(),
        ids,
        "newest first"
    );

    let outcome = b
        .client
        .find(Locator::Id("filter-outcome"))
        .await
        .expect("the outcome filter");
    outcome
        .select_by_value("finished")
        .await
        .expect("finished is a choice");
    b.client
        .find(Locator::Id("apply"))
        .await
        .expect("Show")
        .click()
        .await
        .expect("click");
    let finished = wait_listed(&b.client, "the finished runs", |l| l.len() == 2).await;
    assert!(
        finished.iter().all(|(_, o)| o == "finished"),
        "{finished:?}"
    );

    let operator = b
        .client
        .find(Locator::Id("filter-operator"))
        .await
        .expect("the operator filter");
    let erik = app.operator_id("Erik Expert").await.to_string();
    operator
        .select_by_value(&erik)
        .await
        .expect("Erik is a choice");
    let outcome = b
        .client
        .find(Locator::Id("filter-outcome"))
        .await
        .expect("the outcome filter");
    outcome.select_by_value("").await.expect("any outcome");
    b.client
        .find(Locator::Id("apply"))
        .await
        .expect("Show")
        .click()
        .await
        .expect("click");
    let eriks = wait_listed(&b.client, "Erik's runs", |l| l.len() == 1).await;
    assert_eq!(eriks, [(aborted.to_string(), "aborted".to_string())]);

    // The export link carries the filters: what it downloads is the rows on screen.
    let csv = b
        .client
        .execute_async(
            "const done = arguments[0]; fetch(document.getElementById('csv').href).then(r => r.text()).then(done, e => done('failed: ' + e));",
            vec![],
        )
        .await
        .expect("the CSV downloads");
    let csv = csv.as_str().unwrap_or_default().to_string();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 2, "{csv}");
    assert!(lines[0].starts_with("run,cell,job,"), "{csv}");
    assert!(
        lines[1].starts_with(&format!("{aborted},Cell 1,Connector box,")),
        "{csv}"
    );
    assert!(lines[1].contains(",aborted,the fixture broke,"), "{csv}");
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn the_run_page_shows_the_gantt_with_a_lane_per_actor_and_a_bar_per_executed_task() {
    let app = spawn_app().await;
    let id = run_and_assess(&app, "Nora Novice", Goes::RobotFails, DAY).await;
    let executed = app.db.executions(id).await.expect("executions");
    let b = signed_in(&app, Role::Supervisor).await;
    b.client
        .goto(&app.url("/runs"))
        .await
        .expect("the page opens");
    b.client
        .find(Locator::Css(&format!("tr.run[data-run='{id}'] a")))
        .await
        .expect("the run's link")
        .click()
        .await
        .expect("click");
    let deadline = tokio::time::Instant::now() + WAIT;
    while count(&b.client, "#gantt svg").await == 0 {
        assert!(
            tokio::time::Instant::now() < deadline,
            "no timeline on the run page"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let mut lanes = Vec::new();
    for lane in b
        .client
        .find_all(Locator::Css("#gantt g.lane"))
        .await
        .expect("lanes")
    {
        lanes.push(
            lane.attr("data-actor")
                .await
                .ok()
                .flatten()
                .unwrap_or_default(),
        );
    }
    assert_eq!(lanes, ["operator", "panda"]);
    screenshot(&b.client, "run").await;
    assert_eq!(count(&b.client, "#gantt g.bar").await, executed.len());
    assert_eq!(count(&b.client, "#gantt g.bar.failed").await, 1);
    assert_eq!(count(&b.client, "#gantt g.bar.recovery").await, 2);
    let robot_bars = count(&b.client, "#gantt g.lane[data-actor='panda'] g.bar").await;
    assert_eq!(
        robot_bars,
        executed.iter().filter(|e| e.actor == "panda").count()
    );
    let metrics = b
        .client
        .find(Locator::Id("metrics"))
        .await
        .expect("the metrics")
        .text()
        .await
        .expect("text");
    for name in ["H-IDLE", "R-IDLE", "C-ACT", "F-DEL", "Recovery paths"] {
        assert!(metrics.contains(name), "{name} in {metrics}");
    }
    let _ = b.client.clone().close().await;
}

#[tokio::test]
async fn the_operator_page_plots_the_promotion_and_a_supervisor_overrides_it_through_the_form() {
    let app = spawn_app().await;
    for n in 0..5 {
        run_and_assess(&app, "Nora Novice", Goes::Clean, DAY + n * HOUR).await;
    }
    let (nora, job) = (
        app.operator_id("Nora Novice").await,
        app.job_id("Connector box").await,
    );
    let b = signed_in(&app, Role::Supervisor).await;
    b.client
        .goto(&app.url(&format!("/operators/{nora}")))
        .await
        .expect("the page opens");
    let section = format!("#job-{job}");
    let level = b
        .client
        .find(Locator::Css(&format!("{section} .level")))
        .await
        .expect("the level")
        .text()
        .await
        .expect("text");
    assert_eq!(level, "2");
    assert_eq!(
        count(
            &b.client,
            &format!("{section} svg.level-plot circle.change")
        )
        .await,
        1
    );
    let reason = b
        .client
        .find(Locator::Css(&format!("{section} tr.change .reason")))
        .await
        .expect("the reason")
        .text()
        .await
        .expect("text");
    assert!(
        reason.starts_with("the last 5 runs at level 1 finished"),
        "{reason}"
    );

    let form = b
        .client
        .find(Locator::Css(&format!("{section} form.override")))
        .await
        .expect("the override form");
    let level = form
        .find(Locator::Css("input[name=level]"))
        .await
        .expect("level");
    level.clear().await.expect("clear");
    level.send_keys("1").await.expect("type");
    let why = form
        .find(Locator::Css("input[name=reason]"))
        .await
        .expect("reason");
    why.send_keys("mixed up the blue and yellow wires")
        .await
        .expect("type");
    form.find(Locator::Css("button"))
        .await
        .expect("submit")
        .click()
        .await
        .expect("click");

    let deadline = tokio::time::Instant::now() + WAIT;
    while count(&b.client, &format!("{section} tr.change")).await < 2 {
        assert!(
            tokio::time::Instant::now() < deadline,
            "the override is not shown"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    screenshot(&b.client, "operator").await;
    let who = b
        .client
        .find(Locator::Css(&format!(
            "{section} tr.change:last-child .who"
        )))
        .await
        .expect("who")
        .text()
        .await
        .expect("text");
    assert_eq!(
        who, "Test Supervisor",
        "the account signed in, no name typed"
    );
    assert_eq!(app.db.level(nora, job).await.expect("a level"), 1);

    // The audit trail names the account, and its filter finds the change.
    b.client
        .goto(&app.url("/audit"))
        .await
        .expect("the audit trail opens");
    let first = b
        .client
        .find(Locator::Css("#audit tbody tr"))
        .await
        .expect("a row")
        .text()
        .await
        .expect("text");
    assert!(
        first.contains("Test Supervisor") && first.contains("level overridden"),
        "{first}"
    );
    assert!(
        first.contains("Nora Novice") && first.contains("mixed up the blue and yellow wires"),
        "{first}"
    );
    let account = b
        .client
        .find(Locator::Css("select[name=account]"))
        .await
        .expect("the filter");
    account
        .select_by_label("Test Supervisor")
        .await
        .expect("chosen");
    b.client
        .find(Locator::Css("form.filters button"))
        .await
        .expect("show")
        .click()
        .await
        .expect("click");
    wait_text(&b.client, "total", "the filtered count", |t| t == "1").await;
    let _ = b.client.clone().close().await;
}
