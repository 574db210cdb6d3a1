//! The one navigation of the whole application: the same links in the same order on every
//! page, only those the signed-in person's roles may open, the page they are on marked.
//! Pages render an empty `<nav class="site-nav"></nav>` (`templates/base.html`); the access
//! layer, which knows the caller, fills it in an HTML answer ([`fill`]). Doing it there
//! keeps the caller out of two dozen page structs. The links are constants: nothing typed
//! by anyone reaches the navigation.

use axum::body::{Body, to_bytes};
use axum::http::header;
use axum::response::Response;

use super::rules::{Needs, PLANNING, Rule};
use crate::auth::role::{Role, Roles};

/// Where the navigation goes in a page.
pub const MARKER: &str = r#"<nav class="site-nav"></nav>"#;

/// One link: its path, its words, and the rule of its route (a test holds each to the
/// route table's).
#[derive(Debug)]
pub struct Link {
    pub path: &'static str,
    pub label: &'static str,
    pub rule: Rule,
}

const fn link(path: &'static str, label: &'static str, rule: Rule) -> Link {
    Link { path, label, rule }
}

/// The application's pages, in the order the navigation shows them.
pub const LINKS: [Link; 14] = [
    link("/", "Cells", Rule::Person),
    link("/jobs", "Jobs", Rule::Role(Role::Engineer)),
    link("/media", "Pictures", Rule::Role(Role::Engineer)),
    link("/capabilities", "Costs", Rule::Role(Role::Engineer)),
    link("/cells", "Manage cells", Rule::Role(Role::Engineer)),
    link("/operators", "Operators", Rule::Role(Role::Engineer)),
    link("/orders", "Orders", Rule::AnyRole(&PLANNING)),
    link("/board", "Board", Rule::Role(Role::Supervisor)),
    link("/runs", "Runs", Rule::Role(Role::Supervisor)),
    link("/shifts", "Shift", Rule::Role(Role::Supervisor)),
    link("/trace", "Trace", Rule::Role(Role::Supervisor)),
    link("/audit", "Audit", Rule::Role(Role::Supervisor)),
    link("/users", "Users", Rule::Role(Role::Admin)),
    link("/account", "Account", Rule::Person),
];

/// Whether a person of `roles` may open a page of `rule`.
fn opens(rule: Rule, roles: Roles) -> bool {
    let any = |needs: &Needs| needs.roles.iter().any(|r| roles.allow(*r));
    match rule {
        Rule::Person => true,
        Rule::Role(role) => roles.allow(role),
        Rule::AnyRole(needs) => any(needs),
        _ => false,
    }
}

/// The link of the page at `path`: the longest link path it is, or is under.
fn current(path: &str) -> Option<&'static str> {
    LINKS
        .iter()
        .map(|l| l.path)
        .filter(|p| path == *p || (*p != "/" && path.starts_with(&format!("{p}/"))))
        .max_by_key(|p| p.len())
}

/// The navigation for a person of `roles` on the page at `path`.
pub fn links(roles: Roles, path: &str) -> String {
    let here = current(path);
    let mut nav = String::from(r#"<nav class="site-nav" aria-label="Tandem">"#);
    for l in LINKS.iter().filter(|l| opens(l.rule, roles)) {
        if Some(l.path) == here {
            nav.push_str(&format!(
                r#"<a href="{}" aria-current="page">{}</a> "#,
                l.path, l.label
            ));
        } else {
            nav.push_str(&format!(r#"<a href="{}">{}</a> "#, l.path, l.label));
        }
    }
    nav.push_str(
        r#"<form method="post" action="/sign-out" class="nav-sign-out"><button type="submit" id="nav-sign-out">Sign out</button></form></nav>"#,
    );
    nav
}

/// `response` with the navigation filled in, when it is an HTML page that has its place.
pub(crate) async fn fill(response: Response, roles: Roles, path: &str) -> Response {
    let html = response
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|t| t.starts_with("text/html"));
    if !html {
        return response;
    }
    let (mut parts, body) = response.into_parts();
    // A page is made whole before it is sent; none comes near this bound.
    let Ok(bytes) = to_bytes(body, 16 * 1024 * 1024).await else {
        return Response::from_parts(parts, Body::empty());
    };
    let page = String::from_utf8_lossy(&bytes);
    if !page.contains(MARKER) {
        return Response::from_parts(parts, Body::from(bytes));
    }
    let page = page.replacen(MARKER, &links(roles, path), 1);
    parts.headers.remove(header::CONTENT_LENGTH);
    Response::from_parts(parts, Body::from(page))
}
