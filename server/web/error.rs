//! The one error type of the web side. A missing page is a friendly 404 page; anything
//! else is a 500 whose details go to the log, never to the browser.

use axum::http::StatusCode;
use axum::response::{Html, IntoResponse, Response};

#[derive(Debug, thiserror::Error)]
pub enum WebError {
    #[error("{0}")]
    NotFound(String),
    /// 401: nobody is signed in.
    #[error("sign in to see this")]
    SignInFirst,
    /// 403: signed in, but without the role this needs.
    #[error("this needs the {role} role")]
    Forbidden { role: &'static str },
    #[error("database: {0}")]
    Database(#[from] sqlx::Error),
    #[error("template: {0}")]
    Template(#[from] askama::Error),
    /// Work handed to a blocking thread that panicked or was cancelled.
    #[error("blocking task: {0}")]
    Blocking(#[from] tokio::task::JoinError),
}

impl IntoResponse for WebError {
    fn into_response(self) -> Response {
        match self {
            WebError::NotFound(what) => {
                let page = super::pages::not_found_page(&what);
                (StatusCode::NOT_FOUND, Html(page)).into_response()
            }
            WebError::SignInFirst => (StatusCode::UNAUTHORIZED, "Sign in first.").into_response(),
            WebError::Forbidden { role } => (
                StatusCode::FORBIDDEN,
                format!("This needs the {role} role."),
            )
                .into_response(),
            other => {
                tracing::error!(error = %other, "request failed");
                (
                    StatusCode::INTERNAL_SERVER_ERROR,
                    Html("<!doctype html><title>Tandem: error</title><h1>Something went wrong</h1><p>The error was logged. Try again, or ask the supervisor.</p>".to_string()),
                )
                    .into_response()
            }
        }
    }
}
