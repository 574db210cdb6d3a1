//! Work orders and serial numbers (docs/plant.md): orders made on `/orders`, from a CSV file
//! (all or none, problems by line) and over the API with a MES's token; a station builds an
//! order's products by serial, refusing a wrong, unlisted or repeated serial; the order
//! fills up; the product's trace has every step, as a page, JSON and CSV.

use serde_json::json;
use tandem::auth::role::Role;
use tandem::auth::secret::{new_token, token_hash};
use tandem::db::audit::Author;
use tandem::protocol::FromHmi;

use crate::common::http::{Http, Reply};
use crate::common::people::{self, name_of};
use crate::common::{Hmi, TestApp, spawn_app};

const FAST: f64 = 0.005;

/// A MES's bearer token, of a supervisor's account.
async fn mes_token(app: &TestApp) -> String {
    let name = name_of(Role::Supervisor);
    let account = people::account(&app.db, &name, &[Role::Supervisor]).await;
    let token = new_token();
    app.db
        .create_api_token(
            account,
            &name,
            "MES",
            &token_hash(&token),
            &Author::command_line(),
        )
        .await
        .unwrap();
    format!("Bearer {token}")
}

async fn post_orders(app: &TestApp, bearer: &str, body: serde_json::Value) -> Reply {
    let headers = [
        ("authorization", bearer),
        ("content-type", "application/json"),
    ];
    Http::new(app.address)
        .post_body("/api/orders", &body.to_string(), &headers)
        .await
}

async fn start(hmi: &mut Hmi, app: &TestApp, order: &str, serial: &str) {
    let job = app.job_id("Connector box").await;
    hmi.send(&FromHmi::StartProduct {
        job,
        order: Some(order.into()),
        serial: Some(serial.into()),
    })
    .await;
}

#[tokio::test]
async fn an_order_created_over_the_api_is_built_at_a_station_by_serial_and_traced() {
    let app = spawn_app().await;
    let bearer = mes_token(&app).await;
    let order = json!({
        "number": "4711", "job": "Connector box", "due": "2026-12-31",
        "serials": ["SN-0001", "SN-0002"],
    });
    let made = post_orders(&app, &bearer, order).await;
    assert_eq!(made.status, 201, "{}", made.body);
    assert_eq!(made.json()["orders"][0]["quantity"], 2);
    assert_eq!(made.json()["orders"][0]["state"], "open");

    let _panda = app.panda(FAST, &[]);
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.wait_for_robot().await;
    hmi.sign_in("Nora Novice").await;
    for (serial, refusal) in [
        ("SN-42", "does not have this job's form"),
        ("SN-9999", "is not one of work order 4711's"),
    ] {
        start(&mut hmi, &app, "4711", serial).await;
        let said = hmi.error().await;
        assert!(said.contains(refusal), "{serial}: {said}");
    }
    start(&mut hmi, &app, "4711", "SN-0001").await;
    hmi.wait_for("the run to start", |s| s.run.is_some()).await;
    hmi.done_to_the_end().await;
    start(&mut hmi, &app, "4711", "SN-0001").await;
    let said = hmi.error().await;
    assert!(said.contains("SN-0001 was built already"), "{said}");
    start(&mut hmi, &app, "4711", "SN-0002").await;
    hmi.wait_for("the second run", |s| {
        s.run.as_ref().is_some_and(|r| r.done.is_empty())
    })
    .await;
    hmi.done_to_the_end().await;
    start(&mut hmi, &app, "4711", "SN-0003").await;
    let said = hmi.error().await;
    assert!(said.contains("work order 4711 is done"), "{said}");
    let headers = [("authorization", bearer.as_str())];
    let one = Http::new(app.address)
        .get_with("/api/orders/4711", &headers)
        .await;
    assert_eq!(one.json()["state"], "done");
    assert_eq!(one.json()["built"], 2);
    let api = Http::new(app.address);
    let of_order = api.get_with("/api/runs?order=4711", &headers).await;
    assert_eq!(of_order.json()["total"], 2, "{}", of_order.body);
    let of_serial = api.get_with("/api/runs?serial=SN-0002", &headers).await;
    assert_eq!(of_serial.json()["total"], 1);
    let none = api.get_with("/api/runs?order=9999", &headers).await;
    assert_eq!(none.json()["total"], 0);
    let listed = app.supervisor.get("/runs?serial=SN-0002").await;
    assert!(
        listed.body.contains("value=\"SN-0002\""),
        "the filter is shown as typed"
    );

    let trace = Http::new(app.address)
        .get_with("/api/trace/SN-0001", &headers)
        .await;
    assert_eq!(trace.status, 200, "{}", trace.body);
    let runs = trace.json()["runs"].as_array().unwrap().clone();
    assert_eq!(runs.len(), 1);
    let run = &runs[0];
    assert_eq!(run["order"], "4711");
    assert_eq!(run["operator"], "Nora Novice");
    assert_eq!(run["robots"], json!(["panda"]));
    assert_eq!(run["outcome"], "finished");
    let executions = app
        .db
        .executions(run["run"].as_i64().unwrap())
        .await
        .unwrap();
    let steps: Vec<&str> = run["steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["task"].as_str().unwrap())
        .collect();
    let logged: Vec<&str> = executions.iter().map(|e| e.task.as_str()).collect();
    assert_eq!(steps, logged);

    let page = app.supervisor.get("/trace/SN-0001").await;
    assert_eq!(page.status, 200);
    assert!(
        page.body
            .contains("Order <span class=\"order\">4711</span>"),
        "{}",
        page.body
    );
    for task in &logged {
        assert!(
            page.body.contains(&format!("<td>{task}")),
            "{task} on the page"
        );
    }
    let csv = app.supervisor.get("/trace/SN-0001/steps.csv").await;
    assert_eq!(csv.header("content-type"), "text/csv; charset=utf-8");
    let lines: Vec<&str> = csv.body.lines().collect();
    assert!(
        lines[0].starts_with("serial,run,order,task,actor"),
        "{}",
        lines[0]
    );
    assert_eq!(lines.len(), 1 + executions.len());
    let missing = app.supervisor.get("/trace/SN-7777").await;
    assert_eq!(missing.status, 404);
    assert!(missing.body.contains("SN-7777"));
}

#[tokio::test]
async fn an_order_the_api_cannot_take_is_refused_by_field_and_nothing_is_stored() {
    let app = spawn_app().await;
    let bearer = mes_token(&app).await;
    let orders = json!({"orders": [
        {"number": "1", "job": "Connector box", "quantity": 1},
        {"number": "2", "job": "Connector box", "quantity": 0},
        {"number": "3", "job": "No such job", "quantity": 1},
    ]});
    let refused = post_orders(&app, &bearer, orders).await;
    assert_eq!(refused.status, 422, "{}", refused.body);
    let problems = refused.json()["problems"].to_string();
    assert!(problems.contains("order 2, quantity"), "{problems}");
    let orders = json!({"orders": [
        {"number": "1", "job": "Connector box", "quantity": 1},
        {"number": "3", "job": "No such job", "quantity": 1},
    ]});
    let refused = post_orders(&app, &bearer, orders).await;
    assert_eq!(refused.status, 422, "{}", refused.body);
    let problems = refused.json()["problems"].to_string();
    assert!(
        problems.contains("order 3: job 'No such job' has no released version"),
        "{problems}"
    );
    let unknown = post_orders(&app, &bearer, json!({"number": "1", "job": "x", "qty": 1})).await;
    assert_eq!(unknown.status, 422);
    assert!(unknown.body.contains("qty"), "{}", unknown.body);
    assert!(app.db.orders().await.unwrap().is_empty());
}

#[tokio::test]
async fn an_engineer_makes_orders_on_the_page_and_a_csv_with_a_bad_line_stores_none() {
    let app = spawn_app().await;
    let bad = app
        .engineer
        .post_form(
            "/orders",
            &[
                ("number", "4711"),
                ("job", "Connector box"),
                ("quantity", "lots"),
            ],
        )
        .await;
    assert_eq!(bad.status, 422);
    assert!(
        bad.body
            .contains("quantity: quantity &#39;lots&#39; is not a whole number"),
        "{}",
        bad.body
    );
    let made = app
        .engineer
        .post_form(
            "/orders",
            &[
                ("number", "4711"),
                ("job", "Connector box"),
                ("quantity", "3"),
            ],
        )
        .await;
    assert_eq!(made.status, 303, "{}", made.body);
    let text = "number,job,quantity,serials\n4712,Connector box,1,SN-0100\n4711,Connector box,1,\n4713,Connector box,x,\n";
    let upload = app
        .engineer
        .post_multipart("/orders/upload", &[("file", "orders.csv", text)])
        .await;
    assert_eq!(upload.status, 422);
    assert!(upload.body.contains("line 4, quantity"), "{}", upload.body);
    let text = "number,job,quantity,serials\n4712,Connector box,1,SN-0100\n4711,Connector box,1,\n";
    let upload = app
        .engineer
        .post_multipart("/orders/upload", &[("file", "orders.csv", text)])
        .await;
    assert_eq!(upload.status, 422);
    assert!(
        upload.body.contains("line 3: order 4711 exists already"),
        "{}",
        upload.body
    );
    assert_eq!(
        app.db.orders().await.unwrap().len(),
        1,
        "nothing of the file is stored"
    );
    let text = "number,job,quantity,serials\n4712,Connector box,1,SN-0100\n4714,Connector box,2,\n";
    let upload = app
        .engineer
        .post_multipart("/orders/upload", &[("file", "orders.csv", text)])
        .await;
    assert_eq!(upload.status, 303, "{}", upload.body);
    let page = app.supervisor.get("/orders").await;
    for number in ["4711", "4712", "4714"] {
        assert!(
            page.body
                .contains(&format!("<td class=\"number\">{number}")),
            "{number}"
        );
    }
    let cancelled = app.supervisor.post_form("/orders/4714/cancel", &[]).await;
    assert_eq!(cancelled.status, 303);
    let order = app.db.order_by_number("4714").await.unwrap().unwrap();
    assert_eq!(order.state().name(), "cancelled");
}

/// The revision the job page was opened at, as its forms send it back.
async fn opened(app: &TestApp, job: i64) -> String {
    let page = app.engineer.get(&format!("/jobs/{job}")).await.body;
    let at = page.find("name=\"opened\" value=\"").expect("a form") + 21;
    page[at..].split('"').next().unwrap_or_default().to_string()
}

#[tokio::test]
async fn a_serial_rule_set_in_the_workbench_makes_the_station_ask_for_the_serial() {
    let app = spawn_app().await;
    let job = app.job_id("Connector box").await;
    let bearer = mes_token(&app).await;
    let on_v1 = json!({"number": "4720", "job": "Connector box", "quantity": 1});
    assert_eq!(post_orders(&app, &bearer, on_v1).await.status, 201);
    let path = format!("/jobs/{job}/job");
    let form = |opened: String, pattern: &'static str| {
        vec![
            ("opened", opened),
            (
                "description",
                "Casing, three connectors, four wires".to_string(),
            ),
            ("actors", "operator human\npanda robot".to_string()),
            ("serial", "required".to_string()),
            ("serial_pattern", pattern.to_string()),
        ]
    };
    let fields = form(opened(&app, job).await, "^SN-[0-9");
    let fields: Vec<(&str, &str)> = fields.iter().map(|(k, v)| (*k, v.as_str())).collect();
    let bad = app.engineer.post_form(&path, &fields).await;
    assert_eq!(bad.status, 422);
    assert!(
        bad.body.contains("id=\"error-job-serial-pattern\""),
        "{}",
        bad.body
    );
    let fields = form(opened(&app, job).await, "^BOX-[0-9]+$");
    let fields: Vec<(&str, &str)> = fields.iter().map(|(k, v)| (*k, v.as_str())).collect();
    assert_eq!(app.engineer.post_form(&path, &fields).await.status, 303);
    let opened = opened(&app, job).await;
    let released = app
        .engineer
        .post_form(&format!("/jobs/{job}/release"), &[("opened", &opened)])
        .await;
    assert_eq!(released.status, 303, "{}", released.body);
    let retired = app
        .engineer
        .post_form(&format!("/jobs/{job}/versions/1/retire"), &[])
        .await;
    assert_eq!(retired.status, 303);

    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.sign_in("Nora Novice").await;
    start(&mut hmi, &app, "4720", "BOX-1").await;
    let said = hmi.error().await;
    assert!(
        said.contains("builds version 1 of its job, which is retired"),
        "{said}"
    );
    hmi.send(&FromHmi::StartRun { job }).await;
    let said = hmi.error().await;
    assert!(said.contains("needs the product's serial number"), "{said}");
    let product = |serial: &str| FromHmi::StartProduct {
        job,
        order: None,
        serial: Some(serial.into()),
    };
    hmi.send(&product("SN-0001")).await;
    let said = hmi.error().await;
    assert!(said.contains("^BOX-[0-9]+$"), "{said}");
    hmi.send(&product("BOX-17")).await;
    hmi.wait_for("the run", |s| {
        s.run
            .as_ref()
            .is_some_and(|r| r.serial.as_deref() == Some("BOX-17"))
    })
    .await;
}
