//! The gate against a real database: what a person signing in is told, and when.

use std::net::IpAddr;
use std::time::Duration;

use super::gate::{Gate, Refusal};
use crate::auth::limiter::Limit;
use crate::auth::new_account::AccountFields;
use crate::auth::settings::AccessSettings;
use crate::db::Db;
use crate::db::audit::Author;

const PASSWORD: &str = "correct horse battery";

async fn gate_with(settings: AccessSettings) -> (tempfile::TempDir, Db, Gate) {
    let dir = tempfile::tempdir().expect("a temp dir");
    let url = format!("sqlite://{}", dir.path().join("t.db").display());
    let db = Db::open(&url).await.expect("the database opens");
    let gate = Gate::new(&db, &settings).await.expect("the gate");
    for (name, role, password, pin) in [
        ("Sam", "supervisor", Some(PASSWORD), None),
        ("Nora", "operator", None, Some("4711")),
    ] {
        let fields = AccountFields {
            name: name.into(),
            roles: vec![role.into()],
            password: password.map(str::to_string),
            pin: pin.map(str::to_string),
            ..AccountFields::default()
        };
        let new = fields.read(gate.key()).await.expect("a valid account");
        db.add_account(&new, &Author::command_line())
            .await
            .expect("added");
    }
    (dir, db, gate)
}

fn here() -> IpAddr {
    "192.0.2.10".parse().unwrap()
}

#[tokio::test]
async fn the_right_password_opens_a_session_that_is_found_again_by_its_token() {
    let (_dir, _db, gate) = gate_with(AccessSettings::default()).await;
    let session = gate.password("sam", PASSWORD, here()).await.unwrap();
    let found = gate.session(&session.token).await.unwrap().unwrap();
    assert_eq!(found.name, "Sam");
    gate.sign_out(&session.token).await.unwrap();
    assert!(gate.session(&session.token).await.unwrap().is_none());
}

#[tokio::test]
async fn a_wrong_password_and_an_unknown_name_get_the_same_answer() {
    let (_dir, _db, gate) = gate_with(AccessSettings::default()).await;
    let wrong = gate
        .password("Sam", "not the password", here())
        .await
        .unwrap_err();
    let unknown = gate.password("Nobody", PASSWORD, here()).await.unwrap_err();
    assert_eq!(wrong, unknown);
    assert_eq!(wrong.to_string(), "The name or password is wrong.");
    let no_password = gate.password("Nora", "", here()).await.unwrap_err();
    assert_eq!(
        no_password,
        Refusal::Password,
        "an operator has no password to sign in with"
    );
}

#[tokio::test]
async fn after_five_wrong_passwords_even_the_right_one_waits() {
    let (_dir, _db, gate) = gate_with(AccessSettings::default()).await;
    for _ in 0..5 {
        gate.password("Sam", "guess", here()).await.unwrap_err();
    }
    let locked = gate.password("Sam", PASSWORD, here()).await.unwrap_err();
    assert_eq!(
        locked.to_string(),
        "Too many attempts; try again in 15 minutes."
    );
    let elsewhere: IpAddr = "192.0.2.11".parse().unwrap();
    let still = gate.password("SAM", PASSWORD, elsewhere).await.unwrap_err();
    assert!(
        matches!(still, Refusal::TooMany(_)),
        "the account's limit holds from anywhere"
    );
}

#[tokio::test]
async fn one_address_trying_many_names_is_stopped_too() {
    let settings = AccessSettings {
        address_limit: Limit {
            failures: 3,
            window: Duration::from_secs(900),
        },
        ..AccessSettings::default()
    };
    let (_dir, _db, gate) = gate_with(settings).await;
    for name in ["a", "b", "c"] {
        gate.password(name, "guess", here()).await.unwrap_err();
    }
    let locked = gate.password("Sam", PASSWORD, here()).await.unwrap_err();
    assert!(matches!(locked, Refusal::TooMany(_)), "{locked}");
}

#[tokio::test]
async fn an_operator_signs_in_at_a_station_by_pin_and_a_wrong_pin_is_not_known() {
    let (_dir, db, gate) = gate_with(AccessSettings::default()).await;
    let cell = db.add_cell("Cell 1").await.unwrap();
    let device = crate::auth::secret::token_hash("device");
    let id = db
        .enrol_station(cell, &device, &Author::command_line())
        .await
        .unwrap();
    let station = db.station(id).await.unwrap().unwrap();
    let session = gate.badge_or_pin(&station, "4711\n", here()).await.unwrap();
    let signed = gate.session(&session.token).await.unwrap().unwrap();
    assert_eq!((signed.name.as_str(), signed.station), ("Nora", Some(id)));
    let wrong = gate
        .badge_or_pin(&station, "4712", here())
        .await
        .unwrap_err();
    assert_eq!(wrong.to_string(), "That badge or PIN is not known here.");
}

#[tokio::test]
async fn a_session_unused_longer_than_the_idle_time_has_ended() {
    let settings = AccessSettings {
        session_idle: Duration::from_millis(50),
        ..AccessSettings::default()
    };
    let (_dir, _db, gate) = gate_with(settings).await;
    let session = gate.password("Sam", PASSWORD, here()).await.unwrap();
    tokio::time::sleep(Duration::from_millis(120)).await;
    assert!(gate.session(&session.token).await.unwrap().is_none());
}
