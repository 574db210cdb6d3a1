//! The stores of who may do what, against a real database in a temp dir: accounts and
//! their codes, sessions, stations and their links, robot credentials, API tokens, the
//! audit rows each change writes, and the migration of earlier operators and tokens.

use super::Db;
use super::accounts::AccountError;
use super::audit::{Action, AuditQuery, Author};
use crate::auth::credentials::{AccountName, CodeKind, SignInCode};
use crate::auth::new_account::NewAccount;
use crate::auth::role::{Role, Roles};
use crate::auth::secret::{new_token, token_hash};
use crate::core::job::ActorKind;

async fn temp_db() -> (tempfile::TempDir, Db) {
    let dir = tempfile::tempdir().expect("a temp dir");
    let url = format!("sqlite://{}", dir.path().join("t.db").display());
    let db = Db::open(&url).await.expect("the database opens");
    (dir, db)
}

/// An author without an account row, so that any test may use it first.
fn admin() -> Author {
    Author {
        account: None,
        name: "Ada Admin".to_string(),
    }
}

fn new_account(name: &str, roles: &[Role]) -> NewAccount {
    NewAccount {
        name: AccountName::parse(name).unwrap(),
        roles: Roles::of(roles.iter().copied()),
        password_hash: Some("$argon2id$stand-in".to_string()),
        badge: None,
        pin: None,
    }
}

#[tokio::test]
async fn an_operator_is_found_by_badge_or_pin_and_by_nothing_else() {
    let (_dir, db) = temp_db().await;
    let key = db.sign_in_key().await.unwrap();
    let mut nora = new_account("Nora Novice", &[Role::Operator]);
    nora.password_hash = None;
    nora.badge = Some(key.hash(SignInCode::badge("0004521337").unwrap().as_str()));
    nora.pin = Some(key.hash(SignInCode::pin("4711").unwrap().as_str()));
    let id = db.add_account(&nora, &admin()).await.unwrap();
    let by_badge = db
        .operator_by_code(&key.hash("0004521337"))
        .await
        .unwrap()
        .unwrap();
    assert_eq!((by_badge.id, by_badge.name.as_str()), (id, "Nora Novice"));
    assert!(
        by_badge.operator.is_some(),
        "an operator has a profile for runs"
    );
    assert_eq!(
        db.operator_by_code(&key.hash("4711"))
            .await
            .unwrap()
            .unwrap()
            .id,
        id
    );
    assert!(
        db.operator_by_code(&key.hash("4712"))
            .await
            .unwrap()
            .is_none()
    );
}

#[tokio::test]
async fn a_pin_already_someones_badge_or_pin_is_refused_naming_the_field() {
    let (_dir, db) = temp_db().await;
    let key = db.sign_in_key().await.unwrap();
    let mut nora = new_account("Nora", &[Role::Operator]);
    nora.pin = Some(key.hash("4711"));
    nora.badge = Some(key.hash("8888"));
    db.add_account(&nora, &admin()).await.unwrap();
    let erik = db
        .add_account(&new_account("Erik", &[Role::Operator]), &admin())
        .await
        .unwrap();
    for code in ["4711", "8888"] {
        let err = db
            .set_code(erik, CodeKind::Pin, Some(&key.hash(code)), &admin())
            .await
            .unwrap_err();
        assert!(
            matches!(err, AccountError::CodeTaken(CodeKind::Pin)),
            "{err}"
        );
        assert!(
            err.to_string()
                .starts_with("pin: this PIN is already in use"),
            "{err}"
        );
    }
    db.set_code(erik, CodeKind::Pin, Some(&key.hash("1234")), &admin())
        .await
        .unwrap();
    assert!(db.account(erik).await.unwrap().unwrap().has_pin);
}

#[tokio::test]
async fn two_accounts_cannot_share_a_name_in_any_case() {
    let (_dir, db) = temp_db().await;
    db.add_account(&new_account("Nora", &[Role::Engineer]), &admin())
        .await
        .unwrap();
    let err = db
        .add_account(&new_account("NORA", &[Role::Supervisor]), &admin())
        .await
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "name: there is already an account named 'NORA'"
    );
    assert_eq!(db.accounts().await.unwrap().len(), 1);
}

#[tokio::test]
async fn only_an_operator_gets_a_badge() {
    let (_dir, db) = temp_db().await;
    let key = db.sign_in_key().await.unwrap();
    let mut eve = new_account("Eve", &[Role::Engineer]);
    eve.badge = Some(key.hash("12345"));
    let err = db.add_account(&eve, &admin()).await.unwrap_err();
    assert!(
        err.to_string().starts_with("badge: only an operator"),
        "{err}"
    );
}

#[tokio::test]
async fn the_last_admin_can_be_neither_disabled_nor_lose_the_role() {
    let (_dir, db) = temp_db().await;
    let ada = db
        .add_account(&new_account("Ada", &[Role::Admin]), &admin())
        .await
        .unwrap();
    let err = db.set_disabled(ada, true, &admin()).await.unwrap_err();
    assert!(matches!(err, AccountError::LastAdmin(_)), "{err}");
    let err = db
        .set_roles(ada, Roles::of([Role::Engineer]), &admin())
        .await
        .unwrap_err();
    assert!(err.to_string().contains("last admin"), "{err}");
    db.add_account(&new_account("Bob", &[Role::Admin]), &admin())
        .await
        .unwrap();
    db.set_disabled(ada, true, &admin()).await.unwrap();
    assert!(db.account(ada).await.unwrap().unwrap().disabled);
}

#[tokio::test]
async fn a_disabled_accounts_session_and_api_token_stop_working_at_once() {
    let (_dir, db) = temp_db().await;
    db.add_account(&new_account("Ada", &[Role::Admin]), &admin())
        .await
        .unwrap();
    let sam = db
        .add_account(&new_account("Sam", &[Role::Supervisor]), &admin())
        .await
        .unwrap();
    let (session, api) = (token_hash(&new_token()), token_hash(&new_token()));
    db.create_session(&session, sam, None).await.unwrap();
    db.create_api_token(sam, "Sam", "MES", &api, &admin())
        .await
        .unwrap();
    let signed = db.session(&session).await.unwrap().unwrap();
    assert_eq!(signed.name, "Sam");
    assert!(signed.roles.holds(Role::Supervisor));
    assert!(db.api_token_account(&api).await.unwrap().is_some());
    db.set_disabled(sam, true, &admin()).await.unwrap();
    assert!(db.session(&session).await.unwrap().is_none());
    assert!(db.api_token_account(&api).await.unwrap().is_none());
}

#[tokio::test]
async fn the_session_is_found_by_its_primary_key() {
    let (_dir, db) = temp_db().await;
    let plan: Vec<(i64, i64, i64, String)> = sqlx::query_as(sqlx::AssertSqlSafe(format!(
        "EXPLAIN QUERY PLAN {}",
        super::sessions::SESSION
    )))
    .bind(token_hash("x"))
    .fetch_all(db.pool())
    .await
    .unwrap();
    let steps: Vec<&str> = plan.iter().map(|(.., step)| step.as_str()).collect();
    assert!(
        steps
            .iter()
            .any(|s| s.starts_with("SEARCH s USING INDEX sqlite_autoindex_sessions_1")),
        "{steps:?}"
    );
}

#[tokio::test]
async fn a_sessions_use_is_marked_with_the_writers_next_commit() {
    let (_dir, db) = temp_db().await;
    let sam = db
        .add_account(&new_account("Sam", &[Role::Supervisor]), &admin())
        .await
        .unwrap();
    let session = token_hash(&new_token());
    db.create_session(&session, sam, None).await.unwrap();
    sqlx::query("UPDATE sessions SET last_seen_at = 1")
        .execute(db.pool())
        .await
        .unwrap();
    db.touch_session(&session);
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    loop {
        let seen = db.session(&session).await.unwrap().unwrap().last_seen_at;
        if seen > 1 {
            assert!(seen >= super::now_ms() - 60_000);
            break;
        }
        assert!(std::time::Instant::now() < deadline, "never marked used");
        tokio::time::sleep(std::time::Duration::from_millis(10)).await;
    }
}

#[tokio::test]
async fn a_new_password_ends_every_other_session_of_the_account() {
    let (_dir, db) = temp_db().await;
    let sam = db
        .add_account(&new_account("Sam", &[Role::Supervisor]), &admin())
        .await
        .unwrap();
    let here = token_hash(&new_token());
    let elsewhere = token_hash(&new_token());
    db.create_session(&here, sam, None).await.unwrap();
    db.create_session(&elsewhere, sam, None).await.unwrap();
    db.set_password(
        sam,
        "$argon2id$new",
        Some(&here),
        &Author::account(sam, "Sam"),
    )
    .await
    .unwrap();
    assert!(db.session(&here).await.unwrap().is_some());
    assert!(db.session(&elsewhere).await.unwrap().is_none());
    db.set_password(sam, "$argon2id$newer", None, &admin())
        .await
        .unwrap();
    assert!(db.session(&here).await.unwrap().is_none());
}

#[tokio::test]
async fn signing_in_at_a_station_signs_out_whoever_was_there_and_revoking_it_signs_out_all() {
    let (_dir, db) = temp_db().await;
    let cell = db.add_cell("Cell 1").await.unwrap();
    let nora = db
        .add_account(&new_account("Nora", &[Role::Operator]), &admin())
        .await
        .unwrap();
    let erik = db
        .add_account(&new_account("Erik", &[Role::Operator]), &admin())
        .await
        .unwrap();
    let device = token_hash(&new_token());
    let station = db.enrol_station(cell, &device, &admin()).await.unwrap();
    assert_eq!(
        db.station_by_token(&device).await.unwrap().unwrap().cell_id,
        cell
    );
    let (first, second) = (token_hash(&new_token()), token_hash(&new_token()));
    db.create_session(&first, nora, Some(station))
        .await
        .unwrap();
    db.create_session(&second, erik, Some(station))
        .await
        .unwrap();
    assert!(db.session(&first).await.unwrap().is_none());
    assert_eq!(
        db.session(&second).await.unwrap().unwrap().station,
        Some(station)
    );
    assert!(db.revoke_station(station, &admin()).await.unwrap());
    assert!(db.station_by_token(&device).await.unwrap().is_none());
    assert!(db.session(&second).await.unwrap().is_none());
}

#[tokio::test]
async fn an_enrolment_link_enrols_one_device_once_and_not_after_it_expired() {
    let (_dir, db) = temp_db().await;
    let cell = db.add_cell("Cell 1").await.unwrap();
    let (code, late) = (new_token(), new_token());
    let soon = super::now_ms() + 60_000;
    db.create_enrolment(cell, &token_hash(&code), soon, &Author::command_line())
        .await
        .unwrap();
    db.create_enrolment(
        cell,
        &token_hash(&late),
        super::now_ms() - 1,
        &Author::command_line(),
    )
    .await
    .unwrap();
    let device = token_hash(&new_token());
    let station = db
        .redeem_enrolment(&token_hash(&code), &device)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(station.cell_id, cell);
    assert_eq!(station.enrolled_by, "command line, by link");
    let again = db
        .redeem_enrolment(&token_hash(&code), &token_hash(&new_token()))
        .await
        .unwrap();
    assert!(again.is_none(), "a link is used once");
    let expired = db
        .redeem_enrolment(&token_hash(&late), &token_hash(&new_token()))
        .await
        .unwrap();
    assert!(expired.is_none());
    assert_eq!(db.stations().await.unwrap().len(), 1);
}

#[tokio::test]
async fn a_robot_token_is_stored_as_its_hash_and_a_plain_one_of_before_is_moved_to_one() {
    let (_dir, db) = temp_db().await;
    let cell = db.add_cell("Cell 1").await.unwrap();
    db.add_cell_actor(cell, "panda", ActorKind::Robot, "Panda")
        .await
        .unwrap();
    let none = db.robot_credential(cell, "panda").await.unwrap().unwrap();
    assert_eq!((none.token_hash, none.demo), (None, false));
    sqlx::query("UPDATE cell_actors SET token = 's3cret' WHERE actor = 'panda'")
        .execute(db.pool())
        .await
        .unwrap();
    assert_eq!(db.hash_plain_robot_tokens().await.unwrap(), 1);
    let moved = db.robot_credential(cell, "panda").await.unwrap().unwrap();
    assert_eq!(moved.token_hash, Some(token_hash("s3cret")));
    let (plain,): (Option<String>,) = sqlx::query_as("SELECT token FROM cell_actors")
        .fetch_one(db.pool())
        .await
        .unwrap();
    assert_eq!(plain, None, "no token is left in plain text");
    assert_eq!(db.hash_plain_robot_tokens().await.unwrap(), 0, "once");
    let fresh = new_token();
    assert!(
        db.set_robot_token(cell, "panda", &token_hash(&fresh), &admin())
            .await
            .unwrap()
    );
    let now = db.robot_credential(cell, "panda").await.unwrap().unwrap();
    assert_eq!(now.token_hash, Some(token_hash(&fresh)));
    assert!(now.set_at.is_some());
    assert!(
        !db.set_robot_token(cell, "nobody", &token_hash(&fresh), &admin())
            .await
            .unwrap()
    );
}

#[tokio::test]
async fn each_change_writes_its_audit_row_with_the_account_that_made_it() {
    let (_dir, db) = temp_db().await;
    let sam = db
        .add_account(&new_account("Sam", &[Role::Supervisor]), &admin())
        .await
        .unwrap();
    db.set_roles(sam, Roles::of([Role::Supervisor, Role::Engineer]), &admin())
        .await
        .unwrap();
    let rows = db.audit(&AuditQuery::default(), None).await.unwrap();
    let actions: Vec<&str> = rows.iter().map(|r| r.action.as_str()).collect();
    assert_eq!(
        actions,
        ["roles changed", "account created"],
        "newest first"
    );
    assert!(
        rows.iter()
            .all(|r| r.account_name == "Ada Admin" && r.subject == "Sam")
    );
    let only = AuditQuery {
        action: Some(Action::AccountCreated),
        account: Some("ada admin".into()),
        ..AuditQuery::default()
    };
    assert_eq!(db.count_audit(&only).await.unwrap(), 1);
    let nobody = AuditQuery {
        account: Some("Sam".into()),
        ..AuditQuery::default()
    };
    assert_eq!(db.count_audit(&nobody).await.unwrap(), 0);
}

#[tokio::test]
async fn the_sign_in_key_is_made_once_and_kept() {
    let (dir, db) = temp_db().await;
    let first = db.sign_in_key().await.unwrap().hash("4711");
    assert_eq!(db.sign_in_key().await.unwrap().hash("4711"), first);
    let url = format!("sqlite://{}", dir.path().join("t.db").display());
    let reopened = Db::open(&url).await.unwrap();
    assert_eq!(reopened.sign_in_key().await.unwrap().hash("4711"), first);
}

#[tokio::test]
async fn operators_of_before_become_operator_accounts_keeping_their_levels() {
    let dir = tempfile::tempdir().unwrap();
    let url = format!("sqlite://{}", dir.path().join("old.db").display());
    {
        use std::str::FromStr;
        let options = sqlx::sqlite::SqliteConnectOptions::from_str(&url)
            .unwrap()
            .create_if_missing(true);
        let pool = sqlx::SqlitePool::connect_with(options).await.unwrap();
        let mut before = sqlx::migrate!("./migrations");
        before.migrations = before
            .migrations
            .iter()
            .filter(|m| m.version < 20261216200000)
            .cloned()
            .collect::<Vec<_>>()
            .into();
        before.run(&pool).await.unwrap();
        for sql in [
            "INSERT INTO operators (id, name) VALUES (1, 'Nora Novice'), (2, 'nora novice')",
            "INSERT INTO jobs (id, name) VALUES (1, 'Connector box')",
            "INSERT INTO operator_levels (operator_id, job_id, level) VALUES (1, 1, 2)",
        ] {
            sqlx::query(sql).execute(&pool).await.unwrap();
        }
        pool.close().await;
    }
    let db = Db::open(&url).await.unwrap();
    let accounts = db.accounts().await.unwrap();
    let names: Vec<&str> = accounts.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["Nora Novice", "nora novice (2)"]);
    for (account, profile) in accounts.iter().zip([1, 2]) {
        assert_eq!(account.roles, Roles::of([Role::Operator]));
        assert_eq!(account.operator, Some(profile), "{}", account.name);
        assert!(!account.has_password && !account.has_badge && !account.has_pin);
    }
    assert_eq!(db.level(1, 1).await.unwrap(), 2, "Nora keeps her level");
}
