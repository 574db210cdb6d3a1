//! The headers every response carries, whatever route made it: the browser is told not to
//! guess content types (`nosniff`), what the pages may load and run (a content security
//! policy the pages meet: scripts and styles only from `/static/`, no inline script, no
//! plugin), that no other origin may frame them (the station's Done must not be clickable
//! through someone else's page), and to send no referrer to other origins. docs/server.md
//! lists them.

use axum::Router;
use axum::http::{HeaderName, HeaderValue, header};
use tower_http::set_header::SetResponseHeaderLayer;

/// What the pages may load and run. `'self'` covers the station's own WebSocket.
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'self'; script-src 'self'; \
    style-src 'self'; img-src 'self' data:; connect-src 'self'; object-src 'none'; \
    base-uri 'none'; form-action 'self'; frame-ancestors 'self'";

const HEADERS: [(HeaderName, &str); 4] = [
    (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
    (header::CONTENT_SECURITY_POLICY, CONTENT_SECURITY_POLICY),
    // For browsers that predate frame-ancestors.
    (header::X_FRAME_OPTIONS, "SAMEORIGIN"),
    (header::REFERRER_POLICY, "same-origin"),
];

/// `router` with the headers set on every response (a route that sets one keeps its own).
pub fn secured<S: Clone + Send + Sync + 'static>(mut router: Router<S>) -> Router<S> {
    for (name, value) in HEADERS {
        router = router.layer(SetResponseHeaderLayer::if_not_present(
            name,
            HeaderValue::from_static(value),
        ));
    }
    router
}
