//! Accounts, stations and robot tokens from the command line, on a database of its own, as
//! an operator of the server runs them at first start and in operations.

use tandem::auth::secret::token_hash;
use tandem::core::job::ActorKind;
use tandem::db::Db;

use crate::common::cli::tandem_with;

struct Scratch {
    _dir: tempfile::TempDir,
    url: String,
}

fn scratch() -> Scratch {
    let dir = tempfile::tempdir().expect("a temp dir");
    let url = format!("sqlite://{}", dir.path().join("tandem.db").display());
    Scratch { _dir: dir, url }
}

impl Scratch {
    fn run(&self, args: &[&str], stdin: &str) -> (i32, String, String) {
        tandem_with(args, &[("DATABASE_URL", &self.url)], stdin)
    }
}

#[test]
fn the_first_admin_is_added_on_an_empty_database_and_listed_with_how_they_sign_in() {
    let db = scratch();
    let (code, out, _) = db.run(&["users", "list"], "");
    assert_eq!(code, 0);
    assert!(out.contains("no accounts yet"), "{out}");
    let (code, out, err) = db.run(
        &[
            "users",
            "add",
            "Ada Admin",
            "--role",
            "admin",
            "--password-stdin",
        ],
        "correct horse battery\n",
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, "added Ada Admin: admin; signs in by password\n");
    let (code, _, err) = db.run(
        &[
            "users",
            "add",
            "Nora Novice",
            "--role",
            "operator",
            "--badge",
            "0004521337",
            "--pin",
            "4711",
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    let (_, list, _) = db.run(&["users", "list"], "");
    assert_eq!(
        list,
        "Ada Admin: admin; signs in by password\nNora Novice: operator; signs in by badge, PIN\n"
    );
}

#[test]
fn an_unknown_role_is_refused_by_name_and_nothing_is_stored() {
    let db = scratch();
    let (code, _, err) = db.run(&["users", "add", "Sam", "--role", "boss"], "");
    assert_eq!(code, 1);
    assert!(err.contains("'boss' is not a role"), "{err}");
    let (_, list, _) = db.run(&["users", "list"], "");
    assert!(list.contains("no accounts yet"), "{list}");
}

#[test]
fn a_short_password_or_a_pin_in_use_is_refused_naming_the_field() {
    let db = scratch();
    let (code, _, err) = db.run(
        &[
            "users",
            "add",
            "Sam",
            "--role",
            "supervisor",
            "--password-stdin",
        ],
        "short\n",
    );
    assert_eq!(code, 1);
    assert!(
        err.starts_with("password: a password has at least 12 characters"),
        "{err}"
    );
    db.run(
        &[
            "users", "add", "Nora", "--role", "operator", "--pin", "4711",
        ],
        "",
    );
    let (code, _, err) = db.run(
        &[
            "users", "add", "Erik", "--role", "operator", "--pin", "4711",
        ],
        "",
    );
    assert_eq!(code, 1);
    assert!(err.starts_with("pin: this PIN is already in use"), "{err}");
    let (_, list, _) = db.run(&["users", "list"], "");
    assert!(!list.contains("Erik") && !list.contains("Sam"), "{list}");
}

#[test]
fn disabling_and_a_new_password_are_said_and_the_last_admin_stays() {
    let db = scratch();
    db.run(
        &["users", "add", "Ada", "--role", "admin", "--password-stdin"],
        "correct horse battery\n",
    );
    db.run(&["users", "add", "Sam", "--role", "supervisor"], "");
    let (code, out, _) = db.run(
        &["users", "password", "sam", "--password-stdin"],
        "a long enough password\n",
    );
    assert_eq!(code, 0);
    assert!(out.contains("new password for 'Sam'"), "{out}");
    let (code, out, _) = db.run(&["users", "disable", "Sam"], "");
    assert_eq!(code, 0);
    assert!(out.contains("disabled 'Sam'"), "{out}");
    let (_, list, _) = db.run(&["users", "list"], "");
    assert!(
        list.contains("Sam: supervisor; signs in by password (disabled)"),
        "{list}"
    );
    let (code, _, err) = db.run(&["users", "disable", "Ada"], "");
    assert_eq!(code, 1);
    assert!(err.contains("last admin"), "{err}");
    let (code, _, err) = db.run(&["users", "disable", "Nobody"], "");
    assert_eq!(code, 1);
    assert_eq!(err, "there is no account named 'Nobody'\n");
}

#[tokio::test]
async fn a_robot_token_is_printed_once_and_only_its_hash_is_stored() {
    let db = scratch();
    let store = Db::open(&db.url).await.expect("the database");
    let cell = store.add_cell("Cell 7").await.unwrap();
    store
        .add_cell_actor(cell, "panda", ActorKind::Robot, "Panda")
        .await
        .unwrap();
    let cell_arg = cell.to_string();
    let (code, out, err) = db.run(
        &["robots", "token", "--cell", &cell_arg, "--actor", "panda"],
        "",
    );
    assert_eq!(code, 0, "{err}");
    let token = out
        .lines()
        .nth(1)
        .expect("the token on its own line")
        .to_string();
    assert_eq!(token.len(), 43, "{out}");
    let stored = store
        .robot_credential(cell, "panda")
        .await
        .unwrap()
        .unwrap();
    assert_eq!(stored.token_hash, Some(token_hash(&token)));
    let (code, _, err) = db.run(
        &["robots", "token", "--cell", &cell_arg, "--actor", "arm"],
        "",
    );
    assert_eq!(code, 1);
    assert_eq!(err, "Cell 7 has no robot 'arm'; its robots: panda\n");
}

#[tokio::test]
async fn a_station_link_names_the_cell_its_lifetime_and_the_servers_address() {
    let db = scratch();
    let store = Db::open(&db.url).await.expect("the database");
    let cell = store.add_cell("Cell 7").await.unwrap().to_string();
    let (code, out, err) = db.run(
        &[
            "stations",
            "enrol",
            "--cell",
            &cell,
            "--url",
            "http://tandem.plant:8080/",
            "--minutes",
            "5",
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("to be Cell 7's station, within 5 minutes; it works once"),
        "{out}"
    );
    let link = out.lines().nth(1).unwrap_or_default();
    assert!(
        link.starts_with("http://tandem.plant:8080/stations/enrol/"),
        "{out}"
    );
    let public = [
        ("DATABASE_URL", db.url.as_str()),
        ("TANDEM_PUBLIC_URL", "https://tandem.plant.example"),
    ];
    let (code, out, err) = tandem_with(&["stations", "enrol", "--cell", &cell], &public, "");
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("within 15 minutes"),
        "the setting's lifetime: {out}"
    );
    let link = out.lines().nth(1).unwrap_or_default();
    assert!(
        link.starts_with("https://tandem.plant.example/stations/enrol/"),
        "{out}"
    );
    let (code, _, err) = db.run(&["stations", "enrol", "--cell", "99"], "");
    assert_eq!(code, 1);
    assert_eq!(err, "--cell: there is no cell 99\n");
}
