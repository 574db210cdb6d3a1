//! `/account`: a signed-in person's own account: who they are and their roles, a new
//! password (their other sessions end), and their API tokens for a MES or a script
//! (read-only, for `/api/`; a new one is shown once, on the page that made it).

use askama::Template;
use axum::Form;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Redirect, Response};
use serde::Deserialize;

use super::AppState;
use super::error::WebError;
use super::identity::access::{ClientAddress, Person, SessionToken};
use super::identity::rules::{Routes, Rule};
use super::paths::TokenId;
use crate::auth::credentials::{Password, hash_password};
use crate::auth::secret::{new_token, presented_hash, token_hash};

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/account", Rule::Person, show)
        .post("/account/password", Rule::Person, change_password)
        .post("/account/tokens", Rule::Person, create_token)
        .post("/account/tokens/{token}/revoke", Rule::Person, revoke_token)
}

pub(crate) struct TokenLine {
    pub id: i64,
    pub label: String,
    pub created: String,
    pub used: String,
}

#[derive(Template)]
#[template(path = "account.html")]
struct AccountPage {
    name: String,
    roles: String,
    tokens: Vec<TokenLine>,
    /// A token just made, shown this once.
    new_token: Option<String>,
    message: String,
    error: String,
}

async fn page(
    state: &AppState,
    person: &Person,
    status: StatusCode,
    new_token: Option<String>,
    message: String,
    error: String,
) -> Result<Response, WebError> {
    let tokens = state
        .db
        .api_tokens(person.0.account)
        .await?
        .into_iter()
        .map(|t| TokenLine {
            id: t.id,
            label: t.label,
            created: state.clock.moment(t.created_at),
            used: t
                .last_used_at
                .map_or_else(|| "never".to_string(), |at| state.clock.moment(at)),
        })
        .collect();
    let page = AccountPage {
        name: person.0.name.clone(),
        roles: person.0.roles.names(),
        tokens,
        new_token,
        message,
        error,
    };
    Ok((status, Html(page.render()?)).into_response())
}

async fn show(State(state): State<AppState>, person: Person) -> Result<Response, WebError> {
    page(
        &state,
        &person,
        StatusCode::OK,
        None,
        String::new(),
        String::new(),
    )
    .await
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct PasswordForm {
    current: String,
    new: String,
    repeat: String,
}

async fn change_password(
    State(state): State<AppState>,
    person: Person,
    ClientAddress(from): ClientAddress,
    SessionToken(session): SessionToken,
    Form(form): Form<PasswordForm>,
) -> Result<Response, WebError> {
    let refuse = |error: String| {
        page(
            &state,
            &person,
            StatusCode::UNPROCESSABLE_ENTITY,
            None,
            String::new(),
            error,
        )
    };
    if let Err(refusal) = state
        .gate
        .check_password(&person.0.name, &form.current, from)
        .await
    {
        return refuse(format!("current: {refusal}")).await;
    }
    if form.new != form.repeat {
        return refuse("repeat: the two new passwords differ".into()).await;
    }
    let password = match Password::parse(&form.new) {
        Ok(password) => password,
        Err(error) => return refuse(error).await,
    };
    let hash = hash_password(&password).await?;
    let keep = session.as_deref().and_then(presented_hash);
    state
        .db
        .set_password(person.0.account, &hash, keep.as_deref(), &person.author())
        .await?;
    let message = "Your password is changed; your other sessions have ended.".to_string();
    page(
        &state,
        &person,
        StatusCode::OK,
        None,
        message,
        String::new(),
    )
    .await
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct TokenForm {
    label: String,
}

async fn create_token(
    State(state): State<AppState>,
    person: Person,
    Form(form): Form<TokenForm>,
) -> Result<Response, WebError> {
    let label = form.label.trim();
    if label.is_empty() || label.chars().count() > 100 {
        let error = "label: say what the token is for (e.g. MES export), in at most 100 characters";
        return page(
            &state,
            &person,
            StatusCode::UNPROCESSABLE_ENTITY,
            None,
            String::new(),
            error.into(),
        )
        .await;
    }
    let token = new_token();
    let account = &person.0;
    state
        .db
        .create_api_token(
            account.account,
            &account.name,
            label,
            &token_hash(&token),
            &person.author(),
        )
        .await?;
    let message = format!("API token '{label}' made. Copy it now: it is not shown again.");
    page(
        &state,
        &person,
        StatusCode::OK,
        Some(token),
        message,
        String::new(),
    )
    .await
}

async fn revoke_token(
    State(state): State<AppState>,
    person: Person,
    TokenId(token): TokenId,
) -> Result<Response, WebError> {
    let account = &person.0;
    let revoked = state
        .db
        .revoke_api_token(account.account, &account.name, token, &person.author())
        .await?;
    if !revoked {
        return Err(WebError::NotFound(format!(
            "You have no API token {token}."
        )));
    }
    Ok(Redirect::to("/account").into_response())
}
