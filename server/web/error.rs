//! The one error type of the web side and its faces. A handler returns
//! `Result<_, WebError>`; the variant picks the status and says what is wrong in the words
//! of the person who asked. It answers as a page (`templates/error.html`, the site's frame
//! around the message), or as JSON (`{"error": "...", "status": 404}`) for a request under
//! `/api/`: only the request knows its path, so the [`faces`] layer swaps the page for the
//! JSON. A 5xx is logged once, here; the browser only hears that something went wrong.

use askama::Template;
use axum::Json;
use axum::extract::Request;
use axum::http::StatusCode;
use axum::middleware::Next;
use axum::response::{Html, IntoResponse, Response};
use serde_json::json;

#[derive(Debug, thiserror::Error)]
#[cfg_attr(
    not(test),
    expect(
        dead_code,
        reason = "409 is answered as the workbench's own page so far"
    )
)]
pub(crate) enum WebError {
    /// 400: a request that cannot be answered as asked (a bad filter, a refused command).
    #[error("{0}")]
    BadRequest(String),
    /// 401: nobody is signed in.
    #[error("sign in to see this")]
    SignInFirst,
    /// 403: signed in, but without the role this needs.
    #[error("this needs the {role} role")]
    Forbidden { role: &'static str },
    /// 403: another site's page made this request; nothing was done.
    #[error(
        "This request came from another site's page and was refused: {0}. Nothing was changed."
    )]
    CrossSite(String),
    /// 404: what the path names is not there.
    #[error("{0}")]
    NotFound(String),
    /// 409: someone changed it first.
    #[error("{0}")]
    Conflict(String),
    /// 422: understood, but against the rules.
    #[error("{0}")]
    Unprocessable(String),
    #[error("database: {0}")]
    Database(#[from] sqlx::Error),
    #[error("template: {0}")]
    Template(#[from] askama::Error),
    /// Work handed to a blocking thread that panicked or was cancelled.
    #[error("blocking task: {0}")]
    Blocking(#[from] tokio::task::JoinError),
}

impl From<crate::db::accounts::AccountError> for WebError {
    /// A refused change of an account: what is not there is a 404, a database failure a
    /// 500, anything else a 422 with the field named.
    fn from(err: crate::db::accounts::AccountError) -> Self {
        use crate::db::accounts::AccountError;
        match err {
            AccountError::Database(err) => WebError::Database(err),
            AccountError::NoSuchAccount(_) | AccountError::NoSuchName(_) => {
                WebError::NotFound(err.to_string())
            }
            other => WebError::Unprocessable(other.to_string()),
        }
    }
}

impl WebError {
    pub(crate) fn status(&self) -> StatusCode {
        match self {
            WebError::BadRequest(_) => StatusCode::BAD_REQUEST,
            WebError::SignInFirst => StatusCode::UNAUTHORIZED,
            WebError::Forbidden { .. } | WebError::CrossSite(_) => StatusCode::FORBIDDEN,
            WebError::NotFound(_) => StatusCode::NOT_FOUND,
            WebError::Conflict(_) => StatusCode::CONFLICT,
            WebError::Unprocessable(_) => StatusCode::UNPROCESSABLE_ENTITY,
            WebError::Database(_) | WebError::Template(_) | WebError::Blocking(_) => {
                StatusCode::INTERNAL_SERVER_ERROR
            }
        }
    }

    /// What the person who asked is told: the message itself, or for a 5xx only that it
    /// went wrong (its details are for the log).
    fn failure(&self) -> Failure {
        let status = self.status();
        let message = if status.is_server_error() {
            "The error was logged. Try again, or ask the supervisor.".to_string()
        } else {
            self.to_string()
        };
        let role = match self {
            WebError::Forbidden { role } => Some(*role),
            _ => None,
        };
        Failure {
            status,
            message,
            role,
        }
    }
}

impl IntoResponse for WebError {
    fn into_response(self) -> Response {
        if self.status().is_server_error() {
            tracing::error!(error = %self, "request failed");
        }
        let failure = self.failure();
        let mut response = failure.page();
        // For the faces layer: the same failure as JSON, should the request want that.
        response.extensions_mut().insert(failure);
        response
    }
}

/// An error as it is shown, kept on its response for [`faces`].
#[derive(Debug, Clone)]
struct Failure {
    status: StatusCode,
    message: String,
    role: Option<&'static str>,
}

#[derive(Template)]
#[template(path = "error.html")]
struct ErrorPage<'a> {
    title: &'a str,
    message: &'a str,
}

impl Failure {
    fn title(&self) -> &'static str {
        match self.status {
            StatusCode::BAD_REQUEST => "That request cannot be answered",
            StatusCode::UNAUTHORIZED => "Sign in",
            StatusCode::FORBIDDEN => "Not allowed",
            StatusCode::NOT_FOUND => "Not found",
            StatusCode::CONFLICT => "Changed meanwhile",
            StatusCode::UNPROCESSABLE_ENTITY => "Not accepted",
            _ => "Something went wrong",
        }
    }

    fn page(&self) -> Response {
        let title = self.title();
        let page = ErrorPage {
            title,
            message: &self.message,
        };
        // The error page has no data of its own to fail on; should it fail all the same,
        // the message goes out as plain text rather than not at all.
        match page.render() {
            Ok(html) => (self.status, Html(html)).into_response(),
            Err(err) => {
                tracing::error!(%err, "the error page cannot be made");
                (self.status, format!("{title}: {}", self.message)).into_response()
            }
        }
    }

    fn json(&self) -> Response {
        let mut body = json!({ "error": self.message, "status": self.status.as_u16() });
        if let Some(role) = self.role {
            body["role"] = json!(role);
        }
        (self.status, Json(body)).into_response()
    }
}

/// The layer that gives an error the face its request wants: JSON under `/api/`, the page
/// everywhere else. Knowing the request, it is also where a page's 401 can become a
/// redirect to a sign-in page that comes back to the same path.
pub(crate) async fn faces(request: Request, next: Next) -> Response {
    let api = request.uri().path().starts_with("/api/");
    let response = next.run(request).await;
    match response.extensions().get::<Failure>() {
        Some(failure) if api => failure.json(),
        _ => response,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    async fn body(response: Response) -> String {
        let bytes = axum::body::to_bytes(response.into_body(), 1 << 20)
            .await
            .expect("a body");
        String::from_utf8(bytes.to_vec()).expect("text")
    }

    #[tokio::test]
    async fn every_error_is_a_page_with_its_status_and_its_message_in_the_sites_frame() {
        let errors = [
            (
                WebError::BadRequest("The page must be a number.".into()),
                400,
            ),
            (WebError::SignInFirst, 401),
            (WebError::Forbidden { role: "engineer" }, 403),
            (WebError::NotFound("There is no run 9.".into()), 404),
            (WebError::Conflict("Someone saved first.".into()), 409),
            (WebError::Unprocessable("The job has no task.".into()), 422),
        ];
        for (error, status) in errors {
            let message = error.to_string();
            let response = error.into_response();
            assert_eq!(response.status().as_u16(), status);
            let page = body(response).await;
            assert!(page.contains("class=\"site-nav\""), "{page}");
            assert!(page.contains(&message), "{status}: {page}");
        }
    }

    #[tokio::test]
    async fn a_message_is_escaped_on_the_page() {
        let error = WebError::BadRequest("not '<script>'".into());
        let page = body(error.into_response()).await;
        assert!(!page.contains("<script>"), "{page}");
        assert!(page.contains("&#60;script&#62;"), "{page}");
    }

    #[tokio::test]
    async fn a_forbidden_page_names_the_role_it_needs() {
        let page = body(WebError::Forbidden { role: "supervisor" }.into_response()).await;
        assert!(page.contains("this needs the supervisor role"), "{page}");
    }

    #[tokio::test]
    async fn a_server_error_keeps_its_details_from_the_browser() {
        let error = WebError::Database(sqlx::Error::Protocol("secret table t_x".into()));
        let response = error.into_response();
        assert_eq!(response.status(), StatusCode::INTERNAL_SERVER_ERROR);
        let page = body(response).await;
        assert!(page.contains("Something went wrong"), "{page}");
        assert!(!page.contains("t_x"), "{page}");
    }
}
