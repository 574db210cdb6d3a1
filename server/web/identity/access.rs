//! The access layer and the identities handlers take. `enforce` runs before every handler
//! with the route's rule: it finds who is asking (a session cookie, a station's cookie, an
//! API token), refuses what the rule does not allow (the sign-in page, a 401, a 403 naming
//! the role, the page saying a device is not a station), and leaves a [`Caller`] in the
//! request for the extractors: [`Person`] (who to name in the audit), [`Station`] (the
//! station and the operator signed in at it), [`ClientAddress`].

use std::net::{IpAddr, Ipv4Addr, SocketAddr};

use axum::extract::{ConnectInfo, FromRequestParts, RawPathParams, Request, State};
use axum::http::request::Parts;
use axum::http::{HeaderMap, Method, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Redirect, Response};

use super::cookies::{self, SESSION, STATION};
use super::rules::{Needs, Rule};
use crate::auth::next::local_path;
use crate::auth::role::Role;
use crate::auth::secret::presented_hash;
use crate::auth::settings::client_address;
use crate::db::audit::Author;
use crate::db::now_ms;
use crate::db::sessions::Signed;
use crate::db::stations::StationRow;
use crate::web::AppState;
use crate::web::error::WebError;

/// Who a request comes from, as the access layer found it.
#[derive(Debug, Clone, Default)]
pub(crate) struct Caller {
    /// A person signed in with a password session (or, under `/api/`, an API token).
    pub person: Option<Signed>,
    /// The enrolled station this device is (read for station routes only).
    pub station: Option<StationRow>,
    /// The operator signed in at that station.
    pub operator: Option<Signed>,
    /// The session cookie's token, for signing out.
    pub session: Option<String>,
}

fn cookie<'a>(headers: &'a HeaderMap, name: &str) -> Option<&'a str> {
    let values = headers
        .get_all(header::COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok());
    cookies::find(values, name)
}

fn bearer(headers: &HeaderMap) -> Option<&str> {
    headers
        .get(header::AUTHORIZATION)?
        .to_str()
        .ok()?
        .strip_prefix("Bearer ")
}

/// The cell a station route's path names.
async fn path_cell(parts: &mut Parts) -> Option<i64> {
    let params = RawPathParams::from_request_parts(parts, &()).await.ok()?;
    params
        .iter()
        .find(|(name, _)| *name == "cell")
        .and_then(|(_, value)| value.parse().ok())
}

async fn find_caller(state: &AppState, parts: &mut Parts, rule: Rule) -> Result<Caller, WebError> {
    let mut caller = Caller::default();
    if rule == Rule::Robot {
        return Ok(caller);
    }
    if let Some(token) = cookie(&parts.headers, SESSION) {
        caller.session = Some(token.to_string());
        if let Some(signed) = state.gate.session(token).await? {
            match signed.station {
                None => caller.person = Some(signed),
                Some(_) => caller.operator = Some(signed),
            }
        }
    }
    if let (Rule::Api(_) | Rule::AnyApi(_), None) = (rule, &caller.person) {
        if let Some(hash) = bearer(&parts.headers).and_then(presented_hash) {
            caller.person = state.db.api_token_account(&hash).await?;
        }
    }
    if rule == Rule::Station {
        if let Some(hash) = cookie(&parts.headers, STATION).and_then(presented_hash) {
            caller.station = state.db.station_by_token(&hash).await?;
        }
        // An operator's session counts only at the station it was made at.
        let here = caller.station.as_ref().map(|s| s.id);
        if caller.operator.as_ref().and_then(|o| o.station) != here {
            caller.operator = None;
        }
    }
    Ok(caller)
}

/// Where an anonymous person is sent: the sign-in page, back here afterwards.
fn to_sign_in(parts: &Parts) -> Response {
    let back = if parts.method == Method::GET || parts.method == Method::HEAD {
        parts
            .uri
            .path_and_query()
            .map_or("/", |p| p.as_str())
            .to_string()
    } else {
        // A form posted after the session ended: back to the page it was on.
        parts
            .headers
            .get(header::REFERER)
            .and_then(|r| r.to_str().ok())
            .and_then(|r| r.find("://").map(|i| &r[i + 3..]))
            .and_then(|r| r.find('/').map(|i| r[i..].to_string()))
            .unwrap_or_else(|| "/".to_string())
    };
    let query = serde_urlencoded::to_string([("next", local_path(&back))]).unwrap_or_default();
    Redirect::to(&format!("/sign-in?{query}")).into_response()
}

/// Refuses what `rule` does not allow this caller, or says nothing.
fn refusal(
    state: &AppState,
    rule: Rule,
    caller: &Caller,
    parts: &Parts,
    cell: Option<i64>,
) -> Option<Response> {
    let has = |role: Role| caller.person.as_ref().is_some_and(|p| p.roles.allow(role));
    let has_any = |needs: &Needs| needs.roles.iter().any(|r| has(*r));
    match rule {
        Rule::AnyRole(needs) | Rule::AnyApi(needs) if has_any(needs) => None,
        Rule::AnyRole(_) if caller.person.is_none() => Some(to_sign_in(parts)),
        Rule::AnyApi(_) if caller.person.is_none() => Some(WebError::SignInFirst.into_response()),
        Rule::AnyRole(needs) | Rule::AnyApi(needs) => {
            Some(WebError::Forbidden { role: needs.name }.into_response())
        }
        Rule::Public | Rule::Robot => None,
        Rule::Person if caller.person.is_some() => None,
        Rule::Person => Some(to_sign_in(parts)),
        Rule::Role(role) if has(role) => None,
        Rule::Role(_) if caller.person.is_none() => Some(to_sign_in(parts)),
        Rule::Export(role) | Rule::Api(role) if has(role) => None,
        Rule::Export(_) | Rule::Api(_) if caller.person.is_none() => {
            Some(WebError::SignInFirst.into_response())
        }
        Rule::Role(role) | Rule::Export(role) | Rule::Api(role) => {
            Some(WebError::Forbidden { role: role.name() }.into_response())
        }
        Rule::Station => match (&caller.station, cell) {
            (Some(station), Some(cell)) if station.cell_id == cell => None,
            // A cell the server does not run: the handler's 404 says so.
            (_, None) => None,
            (_, Some(cell)) if state.cells.get(cell).is_none() => None,
            (station, cell) => Some(super::refused::not_a_station(
                state,
                caller,
                station.as_ref(),
                cell,
            )),
        },
    }
}

/// The layer in front of every route: applies its rule, then leaves the [`Caller`].
pub(crate) async fn enforce(
    State((state, rule)): State<(AppState, Rule)>,
    request: Request,
    next: Next,
) -> Response {
    let (mut parts, body) = request.into_parts();
    let caller = match find_caller(&state, &mut parts, rule).await {
        Ok(caller) => caller,
        Err(err) => return err.into_response(),
    };
    let cell = match rule {
        Rule::Station => path_cell(&mut parts).await,
        _ => None,
    };
    if let Some(refused) = refusal(&state, rule, &caller, &parts, cell) {
        return refused;
    }
    if let Some(station) = &caller.station {
        // Marked seen now and then, for /cells: one write a minute at most.
        if station.last_seen_at.is_none_or(|at| now_ms() - at > 60_000) {
            if let Err(err) = state.db.touch_station(station.id).await {
                tracing::warn!(%err, station = station.id, "the station's last use was not noted");
            }
        }
    }
    let roles = caller.person.as_ref().map(|p| p.roles);
    let path = parts.uri.path().to_string();
    parts.extensions.insert(caller);
    let response = next.run(Request::from_parts(parts, body)).await;
    match roles {
        Some(roles) => super::nav::fill(response, roles, &path).await,
        None => response,
    }
}

fn caller(parts: &Parts) -> Result<&Caller, WebError> {
    parts
        .extensions
        .get::<Caller>()
        .ok_or(WebError::SignInFirst)
}

/// The signed-in person a handler acts for.
#[derive(Debug, Clone)]
pub(crate) struct Person(pub(crate) Signed);

impl Person {
    /// How the audit trail names them.
    pub(crate) fn author(&self) -> Author {
        Author::account(self.0.account, &self.0.name)
    }
}

impl<S: Send + Sync> FromRequestParts<S> for Person {
    type Rejection = WebError;

    async fn from_request_parts(parts: &mut Parts, _: &S) -> Result<Self, Self::Rejection> {
        caller(parts)?
            .person
            .clone()
            .map(Person)
            .ok_or(WebError::SignInFirst)
    }
}

/// The enrolled station a request comes from, and the operator signed in at it.
#[derive(Debug, Clone)]
pub(crate) struct Station {
    pub station: StationRow,
    pub operator: Option<Signed>,
    /// The operator's session token, for signing out and marking activity.
    pub session: Option<String>,
}

impl<S: Send + Sync> FromRequestParts<S> for Station {
    type Rejection = WebError;

    async fn from_request_parts(parts: &mut Parts, _: &S) -> Result<Self, Self::Rejection> {
        let caller = caller(parts)?;
        let station = caller
            .station
            .clone()
            .ok_or(WebError::Forbidden { role: "station" })?;
        Ok(Station {
            station,
            operator: caller.operator.clone(),
            session: caller.operator.as_ref().and(caller.session.clone()),
        })
    }
}

/// The session cookie's token, if the request has one (for signing out).
#[derive(Debug, Clone)]
pub(crate) struct SessionToken(pub(crate) Option<String>);

impl<S: Send + Sync> FromRequestParts<S> for SessionToken {
    type Rejection = WebError;

    async fn from_request_parts(parts: &mut Parts, _: &S) -> Result<Self, Self::Rejection> {
        Ok(SessionToken(
            cookie(&parts.headers, SESSION).map(str::to_string),
        ))
    }
}

/// The client's address, for the sign-in limits: the connection's peer, or what the
/// trusted proxy says it forwarded for.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ClientAddress(pub(crate) IpAddr);

impl FromRequestParts<AppState> for ClientAddress {
    type Rejection = WebError;

    async fn from_request_parts(
        parts: &mut Parts,
        state: &AppState,
    ) -> Result<Self, Self::Rejection> {
        let peer = parts
            .extensions
            .get::<ConnectInfo<SocketAddr>>()
            .map_or(IpAddr::V4(Ipv4Addr::UNSPECIFIED), |c| c.0.ip());
        let forwarded = parts
            .headers
            .get("x-forwarded-for")
            .and_then(|v| v.to_str().ok());
        let trusted = state.gate.settings().trusted_proxy;
        Ok(ClientAddress(client_address(peer, forwarded, trusted)))
    }
}
