//! The audit trail as a supervisor reads it: `/audit` filtered by account, action and day,
//! and `/audit.csv`, where text a spreadsheet would run as a formula stays text.

use crate::common::spawn_app;

#[tokio::test]
async fn the_audit_trail_filters_by_account_action_and_day_and_exports_formulas_as_text() {
    let app = spawn_app().await;
    let reply = app
        .engineer
        .post_form("/jobs", &[("name", "=HYPERLINK(\"http://evil\")")])
        .await;
    assert_eq!(reply.status, 303);
    assert_eq!(
        app.engineer
            .post_form("/cells", &[("name", "Cell 9")])
            .await
            .status,
        303
    );
    let page = app
        .supervisor
        .get("/audit?account=Test+Engineer&action=job+created")
        .await
        .body;
    assert!(page.contains(r#"<span id="total">1</span>"#), "{page}");
    let csv = app
        .supervisor
        .get("/audit.csv?account=Test+Engineer&from=2026-01-01&to=2999-12-31")
        .await;
    assert_eq!(csv.status, 200);
    assert!(csv.header("content-type").starts_with("text/csv"));
    let lines: Vec<&str> = csv.body.lines().collect();
    assert_eq!(lines[0], "at,account,action,subject,details");
    assert_eq!(lines.len(), 3, "{}", csv.body);
    assert!(
        csv.body
            .contains(",job created,\"'=HYPERLINK(\"\"http://evil\"\")\","),
        "{}",
        csv.body
    );
    let bad = app.supervisor.get("/audit?from=2026-02-30").await;
    assert_eq!(bad.status, 400);
    assert!(
        bad.body.contains("The &#39;from&#39; date must be a day")
            || bad.body.contains("The 'from' date must be a day"),
        "{}",
        bad.body
    );
    assert_eq!(app.engineer.get("/audit").await.status, 403);
    assert_eq!(app.http.get("/audit.csv").await.status, 401);
}
