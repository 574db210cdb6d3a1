//! `/operators`: managing operators: add one, and set an operator's level for a job by hand
//! (`/operators/{operator}/levels`), each change recorded with who made it and why. The
//! operator's history page (`/operators/{operator}`) belongs to the supervisor pages.

use askama::Template;
use axum::Form;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Redirect, Response};
use serde::Deserialize;

use crate::auth::new_account::AccountFields;
use crate::auth::role::Role;
use crate::db::accounts::AccountError;
use crate::db::audit::{Action, Record};
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::OperatorId;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/operators", Rule::Role(Role::Engineer), list)
        .post("/operators", Rule::Role(Role::Admin), create)
        .post(
            "/operators/{operator}/levels",
            Rule::Role(Role::Engineer),
            set_level,
        )
        .form_page(
            "/operators/{operator}/levels",
            Rule::Role(Role::Engineer),
            "/operators",
        )
}

pub(crate) struct OperatorView {
    pub id: i64,
    pub name: String,
    /// (job, level) for every job.
    pub levels: Vec<(String, i64)>,
    pub changes: Vec<String>,
}

#[derive(Template)]
#[template(path = "operators.html")]
struct OperatorsPage {
    operators: Vec<OperatorView>,
    jobs: Vec<(i64, String)>,
    /// Only an admin adds operators (they are accounts).
    can_add: bool,
    error: String,
}

async fn page(
    state: &AppState,
    person: &Person,
    error: String,
    status: StatusCode,
) -> Result<Response, WebError> {
    let jobs: Vec<(i64, String)> = state
        .db
        .job_names()
        .await?
        .into_iter()
        .map(|j| (j.id, j.name))
        .collect();
    let job_name = |id: i64| {
        jobs.iter()
            .find(|(j, _)| *j == id)
            .map_or_else(|| format!("job {id}"), |(_, n)| n.clone())
    };
    let mut operators = Vec::new();
    for o in state.db.operators().await? {
        let levels = state.db.levels(o.id).await?;
        let changes = state
            .db
            .level_changes(o.id)
            .await?
            .into_iter()
            .rev()
            .map(|c| {
                format!(
                    "{}: {} → {} by {}: {}",
                    job_name(c.job_id),
                    c.old_level,
                    c.new_level,
                    c.who,
                    c.reason
                )
            })
            .collect();
        operators.push(OperatorView {
            id: o.id,
            name: o.name,
            levels: jobs
                .iter()
                .map(|(id, name)| {
                    let level = levels
                        .iter()
                        .find(|l| l.job_id == *id)
                        .map_or(1, |l| l.level);
                    (name.clone(), level)
                })
                .collect(),
            changes,
        });
    }
    let page = OperatorsPage {
        operators,
        jobs,
        can_add: person.0.roles.allow(Role::Admin),
        error,
    };
    Ok((status, Html(page.render()?)).into_response())
}

async fn list(State(state): State<AppState>, person: Person) -> Result<Response, WebError> {
    page(&state, &person, String::new(), StatusCode::OK).await
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct NewOperator {
    name: String,
}

/// A new operator: an account with the role operator and no badge or PIN yet (an admin
/// gives them on `/users`).
async fn create(
    State(state): State<AppState>,
    person: Person,
    Form(input): Form<NewOperator>,
) -> Result<Response, WebError> {
    let fields = AccountFields {
        name: input.name,
        roles: vec![Role::Operator.name().to_string()],
        ..AccountFields::default()
    };
    let refused = match fields.read(state.gate.key()).await {
        Ok(new) => match state.db.add_account(&new, &person.author()).await {
            Ok(_) => return Ok(Redirect::to("/operators").into_response()),
            Err(AccountError::Database(err)) => return Err(err.into()),
            Err(problem) => problem.to_string(),
        },
        Err(problems) => problems.join("; "),
    };
    page(&state, &person, refused, StatusCode::UNPROCESSABLE_ENTITY).await
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct LevelInput {
    job: String,
    level: String,
    why: String,
}

async fn set_level(
    State(state): State<AppState>,
    person: Person,
    id: OperatorId,
    Form(input): Form<LevelInput>,
) -> Result<Response, WebError> {
    let operator = id.0;
    if state.db.operator(operator).await?.is_none() {
        return Err(id.missing());
    }
    let job = input.job.parse::<i64>().ok();
    let known = match job {
        Some(job) => state.db.job_name(job).await?.is_some(),
        None => false,
    };
    let level = input.level.trim().parse::<u32>().ok().filter(|l| *l >= 1);
    let error = match (known, level) {
        (false, _) => "job: choose one of the jobs",
        (_, None) => "level: a level is a whole number, 1 or more",
        _ if input.why.trim().is_empty() => "why: say why the level changes",
        _ => "",
    };
    let (Some(job), Some(level), "") = (job, level, error) else {
        return page(
            &state,
            &person,
            error.into(),
            StatusCode::UNPROCESSABLE_ENTITY,
        )
        .await;
    };
    let name = state
        .db
        .operator(operator)
        .await?
        .map(|o| o.name)
        .unwrap_or_default();
    let audit = Record::new(&person.author(), Action::LevelSet, name).with(serde_json::json!({
        "operator": operator,
        "job": job,
        "level": level,
        "why": input.why.trim(),
    }));
    state
        .db
        .set_level_by_hand(operator, job, level, input.why.trim(), &audit)
        .await?;
    state.cells.level_set(operator, job, level).await;
    Ok(Redirect::to("/operators").into_response())
}
