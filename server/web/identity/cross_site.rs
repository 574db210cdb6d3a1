//! The cross-site check in front of every route: a state-changing request (anything but
//! GET, HEAD, OPTIONS) or a WebSocket upgrade that another site's page made is refused
//! with 403 before anything runs (`auth::origin` decides). SameSite cookies already stop
//! most; this stops the rest, and a foreign page opening a station's or robot's socket.

use axum::extract::{Request, State};
use axum::http::{Method, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::auth::origin::same_origin;
use crate::web::AppState;
use crate::web::error::WebError;

pub(crate) async fn refuse_foreign(
    State(state): State<AppState>,
    request: Request,
    next: Next,
) -> Response {
    let safe = matches!(
        *request.method(),
        Method::GET | Method::HEAD | Method::OPTIONS
    );
    let upgrade = request.headers().contains_key(header::UPGRADE);
    if safe && !upgrade {
        return next.run(request).await;
    }
    let verdict = {
        let headers = request.headers();
        let text = |name: &str| headers.get(name).and_then(|v| v.to_str().ok());
        same_origin(
            text("origin"),
            text("sec-fetch-site"),
            text("host"),
            state.gate.settings().public_url.as_ref(),
        )
    };
    match verdict {
        Ok(()) => next.run(request).await,
        Err(why) => {
            tracing::warn!(path = %request.uri().path(), %why, "a cross-site request was refused");
            WebError::CrossSite(why).into_response()
        }
    }
}
