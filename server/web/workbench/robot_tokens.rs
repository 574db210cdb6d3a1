//! A robot's credential on `/cells`: what the page says of it (only whether a token is set
//! and when), and an admin's new token, shown once on the page that made it; the robot's
//! connection made with the previous token is closed at once. `tandem robots token` does the
//! same from another process, where the old token stops working at the robot's next hello.

use axum::extract::State;
use axum::http::StatusCode;
use axum::response::Response;

use super::cells::render;
use crate::auth::role::Role;
use crate::auth::secret::{new_token, token_hash};
use crate::core::job::ActorKind;
use crate::db::workbench_cells::ActorRow;
use crate::floor::clock::PlantClock;
use crate::web::AppState;
use crate::web::error::WebError;
use crate::web::identity::access::Person;
use crate::web::identity::rules::{Routes, Rule};
use crate::web::paths::{ActorId, KnownCell};

pub(crate) fn routes() -> Routes {
    Routes::new()
        .post(
            "/cells/{cell}/actors/{actor}/token",
            Rule::Role(Role::Admin),
            new_robot_token,
        )
        .form_page(
            "/cells/{cell}/actors/{actor}/token",
            Rule::Role(Role::Admin),
            "/cells#cell-{cell}",
        )
}

/// What the page shows of a robot's credential.
pub(super) fn credential(actor: &ActorRow, demo: bool, clock: &PlantClock) -> String {
    match (actor.kind, actor.token_set_at) {
        (ActorKind::Robot, Some(at)) => format!("token made {}", clock.moment(at)),
        (ActorKind::Robot, None) if demo => {
            "no token: connects without one (demo cell)".to_string()
        }
        (ActorKind::Robot, None) => "no token: cannot connect yet".to_string(),
        (ActorKind::Human, _) => String::new(),
    }
}

/// A robot's new token (the connection made with the old one closes), shown this once.
async fn new_robot_token(
    State(state): State<AppState>,
    person: Person,
    KnownCell(cell): KnownCell,
    ActorId(actor): ActorId,
) -> Result<Response, WebError> {
    let token = new_token();
    let made = state
        .db
        .set_robot_token(cell.id, &actor, &token_hash(&token), &person.author())
        .await?;
    if !made {
        return Err(WebError::NotFound(format!(
            "{} has no robot '{actor}'.",
            cell.name()
        )));
    }
    state.cells.new_token(cell.id, &actor, &token).await;
    let shown = Some((cell.id, actor, token));
    render(&state, Some(&person), String::new(), shown, StatusCode::OK).await
}
