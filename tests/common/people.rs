//! Who the tests act as. A person of each role (`Test Engineer`, `Test Supervisor`, `Test
//! Admin`) signed in over a session made in the database: the sign-in form has tests of its
//! own, and a test signed in through it would spend an Argon2 hash before every request.
//! A station of a cell (its device credential), an operator signed in at it, and a robot
//! given its token are made the same way, as an admin's tools make them.

use std::net::SocketAddr;

use tandem::auth::credentials::{AccountName, CodeKind};
use tandem::auth::new_account::NewAccount;
use tandem::auth::role::{Role, Roles};
use tandem::auth::secret::{new_token, token_hash};
use tandem::db::Db;
use tandem::db::audit::Author;

use super::http::Http;

/// The test account of a role.
pub fn name_of(role: Role) -> String {
    let name = role.name();
    format!("Test {}{}", name[..1].to_uppercase(), &name[1..])
}

/// The account named `name` (made with `roles` if there is none); its id.
pub async fn account(db: &Db, name: &str, roles: &[Role]) -> i64 {
    if let Some((account, _)) = db.account_named(name).await.expect("accounts") {
        return account.id;
    }
    let new = NewAccount {
        name: AccountName::parse(name).expect("a name"),
        roles: Roles::of(roles.iter().copied()),
        password_hash: None,
        badge: None,
        pin: None,
    };
    db.add_account(&new, &Author::command_line())
        .await
        .expect("the account is made")
}

/// A new session of the account `name`; its cookie's token.
pub async fn session(db: &Db, name: &str, roles: &[Role]) -> String {
    let id = account(db, name, roles).await;
    let token = new_token();
    db.create_session(&token_hash(&token), id, None)
        .await
        .expect("a session");
    token
}

/// A client signed in as the test account of `role`.
pub async fn signed_in(db: &Db, address: SocketAddr, role: Role) -> Http {
    signed_in_as(db, address, &name_of(role), &[role]).await
}

/// A client signed in as the account `name` (made with `roles` if there is none).
pub async fn signed_in_as(db: &Db, address: SocketAddr, name: &str, roles: &[Role]) -> Http {
    let token = session(db, name, roles).await;
    Http::with_cookie(address, &format!("tandem_session={token}"))
}

/// What a station's browser holds: the device's credential, and the session of the
/// operator signed in at it.
#[derive(Debug, Clone)]
pub struct StationKey {
    pub station: i64,
    pub device: String,
    pub operator: Option<String>,
    pub operator_name: Option<String>,
}

impl StationKey {
    /// The `Cookie` header the station's browser sends.
    pub fn cookie(&self) -> String {
        let mut cookie = format!("tandem_station={}", self.device);
        if let Some(token) = &self.operator {
            cookie += &format!("; tandem_session={token}");
        }
        cookie
    }
}

/// A new enrolled station of `cell`.
pub async fn enrol(db: &Db, cell: i64) -> StationKey {
    let device = new_token();
    let station = db
        .enrol_station(cell, &token_hash(&device), &Author::command_line())
        .await
        .expect("the station is enrolled");
    StationKey {
        station,
        device,
        operator: None,
        operator_name: None,
    }
}

/// Signs the operator `name` in at the station, as their badge would.
pub async fn sign_in_at(db: &Db, key: &mut StationKey, name: &str) {
    let id = account(db, name, &[Role::Operator]).await;
    let token = new_token();
    db.create_session(&token_hash(&token), id, Some(key.station))
        .await
        .expect("a station session");
    key.operator = Some(token);
    key.operator_name = Some(name.to_string());
}

/// Gives the operator `name` a PIN of their own (made from their account's id); the PIN.
pub async fn give_pin(db: &Db, name: &str) -> String {
    give_code(db, name, CodeKind::Pin, |id| format!("{:06}", 424_200 + id)).await
}

/// Gives the operator `name` (made if there is none) a badge of their own, as a badge
/// scanner types it; the badge.
pub async fn give_badge(db: &Db, name: &str) -> String {
    give_code(db, name, CodeKind::Badge, |id| format!("BADGE-{id:06}")).await
}

async fn give_code(db: &Db, name: &str, kind: CodeKind, code: impl Fn(i64) -> String) -> String {
    let id = account(db, name, &[Role::Operator]).await;
    let code = code(id);
    let key = db.sign_in_key().await.expect("the key");
    db.set_code(id, kind, Some(&key.hash(&code)), &Author::command_line())
        .await
        .expect("the code is set");
    code
}

/// A client that is a new enrolled station of `cell`, nobody signed in at it.
pub async fn station(db: &Db, address: SocketAddr, cell: i64) -> Http {
    let key = enrol(db, cell).await;
    Http::with_cookie(address, &key.cookie())
}

/// Gives a robot of a cell a new token; the token.
pub async fn robot_token(db: &Db, cell: i64, actor: &str) -> String {
    let token = new_token();
    let set = db
        .set_robot_token(cell, actor, &token_hash(&token), &Author::command_line())
        .await
        .expect("the token is stored");
    assert!(set, "cell {cell} has a robot '{actor}'");
    token
}
