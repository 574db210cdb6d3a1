//! `/users` (admin): every account with its roles and how it signs in; add one (roles, a
//! password, an operator's badge and PIN); change its roles; disable or enable it (a
//! disabled account's sessions end at once); set a new password (its sessions end); set or
//! remove a badge or PIN. The same as `tandem users`; every change is in the audit trail.

use askama::Template;
use axum::Form;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Redirect, Response};

use super::AppState;
use super::error::WebError;
use super::identity::access::Person;
use super::identity::rules::{Routes, Rule};
use super::paths::AccountId;
use crate::auth::credentials::{CodeKind, Password, SignInCode, hash_password};
use crate::auth::new_account::AccountFields;
use crate::auth::role::{Role, Roles};
use crate::db::accounts::{Account, AccountError};

pub(crate) fn routes() -> Routes {
    let admin = Rule::Role(Role::Admin);
    Routes::new()
        .get("/users", admin, list)
        .post("/users", admin, add)
        .post("/users/{account}/roles", admin, set_roles)
        .post("/users/{account}/disable", admin, disable)
        .post("/users/{account}/enable", admin, enable)
        .post("/users/{account}/password", admin, set_password)
        .post("/users/{account}/badge", admin, set_badge)
        .post("/users/{account}/pin", admin, set_pin)
}

pub(crate) struct RoleBox {
    pub name: &'static str,
    pub held: bool,
}

pub(crate) struct AccountView {
    pub account: Account,
    pub roles: Vec<RoleBox>,
}

#[derive(Template)]
#[template(path = "users.html")]
struct UsersPage {
    accounts: Vec<AccountView>,
    all_roles: Vec<&'static str>,
    problems: Vec<String>,
}

async fn page(state: &AppState, problems: Vec<String>) -> Result<Response, WebError> {
    let status = if problems.is_empty() {
        StatusCode::OK
    } else {
        StatusCode::UNPROCESSABLE_ENTITY
    };
    let accounts = state
        .db
        .accounts()
        .await?
        .into_iter()
        .map(|account| AccountView {
            roles: Role::ALL
                .iter()
                .map(|r| RoleBox {
                    name: r.name(),
                    held: account.roles.holds(*r),
                })
                .collect(),
            account,
        })
        .collect();
    let page = UsersPage {
        accounts,
        all_roles: Role::ALL.iter().map(|r| r.name()).collect(),
        problems,
    };
    Ok((status, Html(page.render()?)).into_response())
}

fn back() -> Response {
    Redirect::to("/users").into_response()
}

/// A change's outcome: back to the list, or the list with the problem named.
async fn done(state: &AppState, outcome: Result<(), AccountError>) -> Result<Response, WebError> {
    match outcome {
        Ok(()) => Ok(back()),
        Err(AccountError::Database(err)) => Err(err.into()),
        Err(AccountError::NoSuchAccount(id)) => {
            Err(WebError::NotFound(format!("There is no account {id}.")))
        }
        Err(problem) => page(state, vec![problem.to_string()]).await,
    }
}

/// A form's fields, a name repeated for each ticked box.
type Fields = Vec<(String, String)>;

fn field(fields: &Fields, name: &str) -> Option<String> {
    fields
        .iter()
        .find(|(k, _)| k == name)
        .map(|(_, v)| v.clone())
}

fn roles_of(fields: &Fields) -> Vec<String> {
    fields
        .iter()
        .filter(|(k, _)| k == "role")
        .map(|(_, v)| v.clone())
        .collect()
}

async fn list(State(state): State<AppState>) -> Result<Response, WebError> {
    page(&state, Vec::new()).await
}

async fn add(
    State(state): State<AppState>,
    person: Person,
    Form(fields): Form<Fields>,
) -> Result<Response, WebError> {
    let form = AccountFields {
        name: field(&fields, "name").unwrap_or_default(),
        roles: roles_of(&fields),
        password: field(&fields, "password"),
        badge: field(&fields, "badge"),
        pin: field(&fields, "pin"),
    };
    let new = match form.read(state.gate.key()).await {
        Ok(new) => new,
        Err(problems) => return page(&state, problems).await,
    };
    let outcome = state
        .db
        .add_account(&new, &person.author())
        .await
        .map(|_| ());
    done(&state, outcome).await
}

async fn set_roles(
    State(state): State<AppState>,
    person: Person,
    AccountId(account): AccountId,
    Form(fields): Form<Fields>,
) -> Result<Response, WebError> {
    let mut roles = Vec::new();
    for text in roles_of(&fields) {
        match Role::parse(&text) {
            Ok(role) => roles.push(role),
            Err(problem) => return page(&state, vec![format!("roles: {problem}")]).await,
        }
    }
    let outcome = state
        .db
        .set_roles(account, Roles::of(roles), &person.author())
        .await;
    done(&state, outcome).await
}

async fn disable(
    State(state): State<AppState>,
    person: Person,
    AccountId(account): AccountId,
) -> Result<Response, WebError> {
    let outcome = state.db.set_disabled(account, true, &person.author()).await;
    done(&state, outcome).await
}

async fn enable(
    State(state): State<AppState>,
    person: Person,
    AccountId(account): AccountId,
) -> Result<Response, WebError> {
    let outcome = state
        .db
        .set_disabled(account, false, &person.author())
        .await;
    done(&state, outcome).await
}

async fn set_password(
    State(state): State<AppState>,
    person: Person,
    AccountId(account): AccountId,
    Form(fields): Form<Fields>,
) -> Result<Response, WebError> {
    let password = match Password::parse(&field(&fields, "password").unwrap_or_default()) {
        Ok(password) => password,
        Err(problem) => return page(&state, vec![problem]).await,
    };
    let hash = hash_password(&password).await?;
    let outcome = state
        .db
        .set_password(account, &hash, None, &person.author())
        .await;
    done(&state, outcome).await
}

async fn set_code(
    state: &AppState,
    person: &Person,
    account: i64,
    kind: CodeKind,
    fields: &Fields,
) -> Result<Response, WebError> {
    let text = field(fields, kind.name()).unwrap_or_default();
    let hash = if text.trim().is_empty() {
        None
    } else {
        let code = match kind {
            CodeKind::Badge => SignInCode::badge(&text),
            CodeKind::Pin => SignInCode::pin(&text),
        };
        match code {
            Ok(code) => Some(state.gate.key().hash(code.as_str())),
            Err(problem) => return page(state, vec![problem]).await,
        }
    };
    let outcome = state
        .db
        .set_code(account, kind, hash.as_deref(), &person.author())
        .await;
    done(state, outcome).await
}

async fn set_badge(
    State(state): State<AppState>,
    person: Person,
    AccountId(account): AccountId,
    Form(fields): Form<Fields>,
) -> Result<Response, WebError> {
    set_code(&state, &person, account, CodeKind::Badge, &fields).await
}

async fn set_pin(
    State(state): State<AppState>,
    person: Person,
    AccountId(account): AccountId,
    Form(fields): Form<Fields>,
) -> Result<Response, WebError> {
    set_code(&state, &person, account, CodeKind::Pin, &fields).await
}
