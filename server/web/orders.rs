//! Work orders (docs/plant.md), for engineers and supervisors: `/orders` lists them with how
//! far each is, creates one from the form or many from an uploaded CSV file (all or none,
//! each problem named by its field or line), and cancels one; `/api/orders` does the same
//! for the plant's MES with a bearer token. Every order created or cancelled is in the
//! audit trail.

use askama::Template;
use axum::extract::{Multipart, State};
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Redirect, Response};
use axum::{Form, Json};
use serde::Deserialize;
use serde_json::json;

use super::AppState;
use super::error::WebError;
use super::identity::access::Person;
use super::identity::rules::{PLANNING, Routes, Rule};
use super::paths::OrderNumber;
use crate::db::jobs::JobRow;
use crate::db::orders::OrderRow;
use crate::plant::csv;
use crate::plant::orders::{NewOrder, OrderInput};

pub(crate) fn routes() -> Routes {
    let planning = Rule::AnyRole(&PLANNING);
    let api = Rule::AnyApi(&PLANNING);
    Routes::new()
        .get("/orders", planning, list)
        .post("/orders", planning, create)
        .post("/orders/upload", planning, upload)
        .post("/orders/{order}/cancel", planning, cancel)
        .get("/api/orders", api, api_list)
        .post("/api/orders", api, api_create)
        .get("/api/orders/{order}", api, api_one)
}

#[derive(Template)]
#[template(path = "orders.html")]
struct OrdersPage {
    orders: Vec<OrderRow>,
    jobs: Vec<JobRow>,
    problems: Vec<String>,
    /// What the form had, to type it again less.
    typed: OrderInput,
}

async fn page(
    state: &AppState,
    problems: Vec<String>,
    typed: OrderInput,
) -> Result<Response, WebError> {
    let status = if problems.is_empty() {
        StatusCode::OK
    } else {
        StatusCode::UNPROCESSABLE_ENTITY
    };
    let page = OrdersPage {
        orders: state.db.orders().await?,
        jobs: state.db.jobs().await?,
        problems,
        typed,
    };
    Ok((status, Html(page.render()?)).into_response())
}

async fn list(State(state): State<AppState>) -> Result<Response, WebError> {
    page(&state, Vec::new(), OrderInput::default()).await
}

/// Stores the orders all or none: `Err` has each refusal as `name(index): message`.
async fn store(
    state: &AppState,
    person: &Person,
    orders: &[NewOrder],
    name: impl Fn(usize) -> String,
) -> Result<Result<Vec<i64>, Vec<String>>, WebError> {
    Ok(state
        .db
        .create_orders(orders, &person.author())
        .await?
        .map_err(|refused| {
            refused
                .into_iter()
                .map(|(i, message)| format!("{}: {message}", name(i)))
                .collect()
        }))
}

async fn create(
    State(state): State<AppState>,
    person: Person,
    Form(input): Form<OrderInput>,
) -> Result<Response, WebError> {
    let order = match input.check() {
        Ok(order) => order,
        Err(problems) => {
            let problems = problems
                .into_iter()
                .map(|p| format!("{}: {}", p.field, p.message))
                .collect();
            return page(&state, problems, input).await;
        }
    };
    match store(&state, &person, &[order], |_| "order".into()).await? {
        Ok(_) => Ok(Redirect::to("/orders").into_response()),
        Err(problems) => page(&state, problems, input).await,
    }
}

async fn upload(
    State(state): State<AppState>,
    person: Person,
    mut multipart: Multipart,
) -> Result<Response, WebError> {
    let mut text = String::new();
    loop {
        match multipart.next_field().await {
            Ok(Some(field)) if field.name() == Some("file") => match field.text().await {
                Ok(t) => text = t,
                Err(err) => {
                    let problem = format!("the file is not text (UTF-8): {err}");
                    return page(&state, vec![problem], OrderInput::default()).await;
                }
            },
            Ok(Some(_)) => {}
            Ok(None) => break,
            Err(err) => {
                let problem = format!("the upload could not be read: {err}");
                return page(&state, vec![problem], OrderInput::default()).await;
            }
        }
    }
    let lines = match csv::read(&text) {
        Ok(lines) => lines,
        Err(problems) => return page(&state, problems, OrderInput::default()).await,
    };
    let orders: Vec<NewOrder> = lines.iter().map(|(_, o)| o.clone()).collect();
    match store(&state, &person, &orders, |i| format!("line {}", lines[i].0)).await? {
        Ok(_) => Ok(Redirect::to("/orders").into_response()),
        Err(problems) => page(&state, problems, OrderInput::default()).await,
    }
}

async fn cancel(
    State(state): State<AppState>,
    person: Person,
    number: OrderNumber,
) -> Result<Response, WebError> {
    let order = number.find(&state).await?;
    if !state
        .db
        .cancel_order(order.id, &order.number, &person.author())
        .await?
    {
        let problem = format!("order {} is cancelled already", order.number);
        return page(&state, vec![problem], OrderInput::default()).await;
    }
    Ok(Redirect::to("/orders").into_response())
}

/// An order as the API takes it: numbers as JSON numbers, serials as a list.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ApiOrder {
    number: String,
    job: String,
    #[serde(default)]
    version: Option<i64>,
    #[serde(default)]
    quantity: Option<i64>,
    #[serde(default)]
    due: Option<String>,
    #[serde(default)]
    serials: Vec<String>,
    #[serde(default)]
    rework: bool,
}

impl From<ApiOrder> for OrderInput {
    fn from(o: ApiOrder) -> OrderInput {
        OrderInput {
            number: o.number,
            job: o.job,
            version: o.version.map(|v| v.to_string()),
            quantity: o.quantity.map(|q| q.to_string()),
            due: o.due,
            serials: Some(o.serials.join(" ")),
            rework: Some(o.rework.to_string()),
        }
    }
}

/// One order, or `{"orders": [...]}` for several (stored all or none).
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum ApiOrders {
    Many { orders: Vec<ApiOrder> },
    One(ApiOrder),
}

fn refused(problems: Vec<String>) -> Response {
    let body = json!({
        "error": "no order was stored",
        "status": 422,
        "problems": problems,
    });
    (StatusCode::UNPROCESSABLE_ENTITY, Json(body)).into_response()
}

fn order_json(order: &OrderRow) -> serde_json::Value {
    json!({
        "number": order.number, "job": order.job, "version": order.version,
        "quantity": order.quantity, "built": order.built, "runs": order.runs,
        "state": order.state(), "due": order.due, "rework": order.rework,
        "created_at": order.created_at, "created_by": order.created_by,
        "cancelled_at": order.cancelled_at,
    })
}

async fn api_create(
    State(state): State<AppState>,
    person: Person,
    body: axum::body::Bytes,
) -> Result<Response, WebError> {
    let orders = match serde_json::from_slice::<ApiOrders>(&body) {
        Ok(ApiOrders::Many { orders }) => orders,
        Ok(ApiOrders::One(order)) => vec![order],
        Err(_) => {
            // The untagged enum's own message says nothing; one order read alone names
            // the field.
            let why = serde_json::from_slice::<ApiOrder>(&body).err();
            let why = why.map_or_else(|| "the body is not an order".into(), |e| e.to_string());
            return Ok(refused(vec![format!("the body is not an order: {why}")]));
        }
    };
    let name = |i: usize, orders: &[OrderInput]| {
        let number = orders[i].number.trim();
        if number.is_empty() {
            format!("order {}", i + 1)
        } else {
            format!("order {number}")
        }
    };
    let inputs: Vec<OrderInput> = orders.into_iter().map(OrderInput::from).collect();
    let mut checked = Vec::new();
    let mut problems = Vec::new();
    for (i, input) in inputs.iter().enumerate() {
        match input.check() {
            Ok(order) => checked.push(order),
            Err(wrong) => problems.extend(
                wrong
                    .into_iter()
                    .map(|p| format!("{}, {}: {}", name(i, &inputs), p.field, p.message)),
            ),
        }
    }
    if !problems.is_empty() {
        return Ok(refused(problems));
    }
    match store(&state, &person, &checked, |i| name(i, &inputs)).await? {
        Err(problems) => Ok(refused(problems)),
        Ok(ids) => {
            let mut created = Vec::new();
            for id in ids {
                if let Some(order) = state.db.order(id).await? {
                    created.push(order_json(&order));
                }
            }
            Ok((StatusCode::CREATED, Json(json!({ "orders": created }))).into_response())
        }
    }
}

async fn api_list(State(state): State<AppState>) -> Result<Response, WebError> {
    let listed: Vec<_> = state.db.orders().await?.iter().map(order_json).collect();
    Ok(Json(json!({ "total": listed.len(), "orders": listed })).into_response())
}

async fn api_one(State(state): State<AppState>, number: OrderNumber) -> Result<Response, WebError> {
    let order = number.find(&state).await?;
    let mut answer = order_json(&order);
    answer["serials"] = json!(state.db.order_serials(order.id).await?);
    Ok(Json(answer).into_response())
}
