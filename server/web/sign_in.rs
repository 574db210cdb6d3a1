//! `/sign-in` and `/sign-out`: engineers, supervisors and admins sign in with their name
//! and password and go back to where they were going (`next`, a local path only); a wrong
//! name or password, and too many attempts, are said without telling which names exist.
//! Operators sign in at their station instead (`stations`).

use askama::Template;
use axum::Form;
use axum::extract::{Query, State};
use axum::http::{StatusCode, header};
use axum::response::{Html, IntoResponse, Redirect, Response};
use serde::Deserialize;

use super::AppState;
use super::error::WebError;
use super::identity::access::{ClientAddress, SessionToken};
use super::identity::cookies::{self, SESSION};
use super::identity::gate::Refusal;
use super::identity::rules::{Routes, Rule};
use crate::auth::next::local_path;

pub(crate) fn routes() -> Routes {
    Routes::new()
        .get("/sign-in", Rule::Public, page)
        .post("/sign-in", Rule::Public, sign_in)
        .post("/sign-out", Rule::Public, sign_out)
}

#[derive(Template)]
#[template(path = "sign_in.html")]
struct SignInPage<'a> {
    name: &'a str,
    next: &'a str,
    error: String,
}

fn render(status: StatusCode, page: &SignInPage<'_>) -> Result<Response, WebError> {
    Ok((status, Html(page.render()?)).into_response())
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct Next {
    next: String,
}

async fn page(Query(query): Query<Next>) -> Result<Response, WebError> {
    let page = SignInPage {
        name: "",
        next: local_path(&query.next),
        error: String::new(),
    };
    render(StatusCode::OK, &page)
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct SignInForm {
    name: String,
    password: String,
    next: String,
}

async fn sign_in(
    State(state): State<AppState>,
    ClientAddress(from): ClientAddress,
    SessionToken(old): SessionToken,
    Form(form): Form<SignInForm>,
) -> Result<Response, WebError> {
    let next = local_path(&form.next);
    match state.gate.password(&form.name, &form.password, from).await {
        Ok(session) => {
            // A session the browser had before ends: a new sign-in never inherits one.
            if let Some(old) = old {
                state.gate.sign_out(&old).await?;
            }
            let cookie = cookies::set(
                SESSION,
                &session.token,
                state.gate.settings().secure_cookies,
            );
            Ok(([(header::SET_COOKIE, cookie)], Redirect::to(next)).into_response())
        }
        Err(refusal) => {
            let status = match refusal {
                Refusal::TooMany(_) => StatusCode::TOO_MANY_REQUESTS,
                Refusal::Broken => StatusCode::INTERNAL_SERVER_ERROR,
                Refusal::Password | Refusal::Code => StatusCode::UNAUTHORIZED,
            };
            let page = SignInPage {
                name: form.name.trim(),
                next,
                error: refusal.to_string(),
            };
            render(status, &page)
        }
    }
}

async fn sign_out(
    State(state): State<AppState>,
    SessionToken(token): SessionToken,
) -> Result<Response, WebError> {
    if let Some(token) = token {
        state.gate.sign_out(&token).await?;
    }
    let cookie = cookies::clear(SESSION, state.gate.settings().secure_cookies);
    Ok(([(header::SET_COOKIE, cookie)], Redirect::to("/sign-in")).into_response())
}
