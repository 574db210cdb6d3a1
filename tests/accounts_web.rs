//! Accounts over plain HTTP against the app on port 0: signing in and out, the own account
//! (a new password, API tokens), `/users`, a station's one-time link, the audit trail and
//! its export, and the demo's accounts as the real binary prints them at first start.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

use tandem::auth::role::Role;

use crate::common::browser::PASSWORD;
use crate::common::http::{Http, Reply};
use crate::common::{free_port, people, settings, spawn_app, start};

/// The session cookie a sign-in's answer sets, as the browser sends it back.
fn session_cookie(reply: &Reply) -> String {
    let set = reply.header("set-cookie");
    assert!(set.starts_with("tandem_session="), "{set}");
    set.split(';').next().unwrap_or_default().to_string()
}

/// An engineer account with the tests' password.
async fn engineer_with_password(app: &crate::common::TestApp) -> String {
    let name = people::name_of(Role::Engineer);
    let id = people::account(&app.db, &name, &[Role::Engineer]).await;
    let password = tandem::auth::credentials::Password::parse(PASSWORD).unwrap();
    let hash = tandem::auth::credentials::hash_password(&password)
        .await
        .unwrap();
    app.db
        .set_password(id, &hash, None, &tandem::db::audit::Author::command_line())
        .await
        .unwrap();
    name
}

async fn sign_in(app: &crate::common::TestApp, name: &str, password: &str, next: &str) -> Reply {
    Http::new(app.address)
        .post_form(
            "/sign-in",
            &[("name", name), ("password", password), ("next", next)],
        )
        .await
}

#[tokio::test]
async fn signing_in_goes_back_to_a_local_page_only_and_signing_out_ends_the_session() {
    let app = spawn_app().await;
    let name = engineer_with_password(&app).await;
    let anonymous = app.http.get("/jobs/1?try=1").await;
    assert_eq!(anonymous.location(), "/sign-in?next=%2Fjobs%2F1%3Ftry%3D1");
    let page = app.http.get(anonymous.location()).await.body;
    assert!(
        page.contains(r#"name="next" value="/jobs/1?try=1""#),
        "{page}"
    );

    let reply = sign_in(&app, &name, PASSWORD, "/jobs/1?try=1").await;
    assert_eq!((reply.status, reply.location()), (303, "/jobs/1?try=1"));
    let set = reply.header("set-cookie");
    assert!(
        set.contains("HttpOnly") && set.contains("SameSite=Lax"),
        "{set}"
    );
    assert!(
        !set.contains("Secure"),
        "plain HTTP stations must work: {set}"
    );
    let cookie = session_cookie(&reply);
    let browser = Http::with_cookie(app.address, &cookie);
    assert_eq!(browser.get("/jobs").await.status, 200);

    for outside in ["https://evil.example/", "//evil.example", "/\\evil.example"] {
        let reply = sign_in(&app, &name, PASSWORD, outside).await;
        assert_eq!(reply.location(), "/", "{outside}");
    }

    let out = browser.post_form("/sign-out", &[]).await;
    assert_eq!((out.status, out.location()), (303, "/sign-in"));
    assert!(out.header("set-cookie").contains("Max-Age=0"));
    let after = browser.get("/jobs").await;
    assert!(
        after.location().starts_with("/sign-in"),
        "the session has ended"
    );
}

#[tokio::test]
async fn behind_tls_the_cookies_are_secure() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = settings(&dir, "127.0.0.1:0");
    s.access.secure_cookies = true;
    let app = start(dir, &s).await;
    let name = engineer_with_password(&app).await;
    let reply = sign_in(&app, &name, PASSWORD, "/").await;
    assert!(
        reply.header("set-cookie").ends_with("; Secure"),
        "{}",
        reply.header("set-cookie")
    );
}

#[tokio::test]
async fn a_new_password_ends_the_other_sessions_and_keeps_this_one() {
    let app = spawn_app().await;
    let name = engineer_with_password(&app).await;
    let here = Http::with_cookie(
        app.address,
        &session_cookie(&sign_in(&app, &name, PASSWORD, "/").await),
    );
    let there = Http::with_cookie(
        app.address,
        &session_cookie(&sign_in(&app, &name, PASSWORD, "/").await),
    );
    let wrong = here
        .post_form(
            "/account/password",
            &[
                ("current", "nope"),
                ("new", "a new long password"),
                ("repeat", "a new long password"),
            ],
        )
        .await;
    assert_eq!(wrong.status, 422);
    assert!(
        wrong
            .body
            .contains("current: The name or password is wrong."),
        "{}",
        wrong.body
    );
    let differ = here
        .post_form(
            "/account/password",
            &[
                ("current", PASSWORD),
                ("new", "a new long password"),
                ("repeat", "another"),
            ],
        )
        .await;
    assert!(
        differ.body.contains("repeat: the two new passwords differ"),
        "{}",
        differ.body
    );
    let done = here
        .post_form(
            "/account/password",
            &[
                ("current", PASSWORD),
                ("new", "a new long password"),
                ("repeat", "a new long password"),
            ],
        )
        .await;
    assert_eq!(done.status, 200, "{}", done.body);
    assert!(done.body.contains("your other sessions have ended"));
    assert_eq!(here.get("/jobs").await.status, 200, "this session goes on");
    assert!(
        there.get("/jobs").await.location().starts_with("/sign-in"),
        "the other ended"
    );
    assert_eq!(
        sign_in(&app, &name, PASSWORD, "/").await.status,
        401,
        "the old password is gone"
    );
    assert_eq!(
        sign_in(&app, &name, "a new long password", "/")
            .await
            .status,
        303
    );
}

#[tokio::test]
async fn an_api_token_is_shown_once_opens_the_api_and_stops_when_revoked() {
    let app = spawn_app().await;
    let made = app
        .supervisor
        .post_form("/account/tokens", &[("label", "MES")])
        .await;
    assert_eq!(made.status, 200);
    let token = made
        .body
        .split(r#"<code id="new-token">"#)
        .nth(1)
        .and_then(|t| t.split('<').next())
        .expect("the token is shown")
        .to_string();
    let page = app.supervisor.get("/account").await.body;
    assert!(page.contains("MES") && !page.contains(&token), "shown once");
    let bearer = format!("Bearer {token}");
    let api = Http::new(app.address);
    let reply = api
        .get_with("/api/runs", &[("authorization", &bearer)])
        .await;
    assert_eq!(reply.status, 200, "{}", reply.body);
    let id = app
        .db
        .api_tokens(people::account(&app.db, &people::name_of(Role::Supervisor), &[]).await)
        .await
        .unwrap()[0]
        .id;
    let revoked = app
        .supervisor
        .post_form(&format!("/account/tokens/{id}/revoke"), &[])
        .await;
    assert_eq!(revoked.status, 303);
    let reply = api
        .get_with("/api/runs", &[("authorization", &bearer)])
        .await;
    assert_eq!(reply.status, 401);
}

#[tokio::test]
async fn an_admin_adds_an_operator_with_badge_and_pin_and_a_pin_in_use_is_refused_by_field() {
    let app = spawn_app().await;
    let add = |name: &'static str, pin: &'static str| {
        let admin = app.admin.clone();
        async move {
            admin
                .post_form(
                    "/users",
                    &[
                        ("name", name),
                        ("role", "operator"),
                        ("badge", &format!("B-{name}")),
                        ("pin", pin),
                    ],
                )
                .await
        }
    };
    assert_eq!(add("Olga Operator", "5151").await.status, 303);
    let refused = add("Otto Operator", "5151").await;
    assert_eq!(refused.status, 422);
    assert!(
        refused
            .body
            .contains("pin: this PIN is already in use; choose another"),
        "{}",
        refused.body
    );
    let unknown = app
        .admin
        .post_form("/users", &[("name", "X"), ("role", "boss")])
        .await;
    assert!(
        unknown.body.contains("roles: &#39;boss&#39; is not a role")
            || unknown.body.contains("'boss' is not a role"),
        "{}",
        unknown.body
    );
    let list = app.admin.get("/users").await.body;
    assert!(
        list.contains("Olga Operator") && !list.contains("Otto Operator"),
        "{list}"
    );
    assert_eq!(
        app.engineer.get("/users").await.status,
        403,
        "only an admin"
    );

    // Disabling an account ends its sessions at once.
    let sam = people::account(&app.db, &people::name_of(Role::Supervisor), &[]).await;
    assert_eq!(app.supervisor.get("/runs").await.status, 200);
    assert_eq!(
        app.admin
            .post_form(&format!("/users/{sam}/disable"), &[])
            .await
            .status,
        303
    );
    assert!(
        app.supervisor
            .get("/runs")
            .await
            .location()
            .starts_with("/sign-in")
    );
    let trail = app.supervisor.get("/audit").await;
    assert!(trail.location().starts_with("/sign-in"));
    let trail = app.admin.get("/audit?action=account+disabled").await.body;
    assert!(
        trail.contains("Test Admin") && trail.contains("Test Supervisor"),
        "{trail}"
    );
}

#[tokio::test]
async fn the_demo_prints_its_accounts_once_and_the_admins_password_signs_in() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let mut server = Command::new(env!("CARGO_BIN_EXE_tandem"))
        .args(["serve", "--bind", &format!("127.0.0.1:{port}")])
        .env_remove("DATABASE_URL")
        .env("RUST_LOG", "info")
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("tandem serve starts");
    let stderr = server.stderr.take().expect("its log");
    let mut accounts = Vec::new();
    for line in BufReader::new(stderr).lines() {
        let line = line.expect("a log line");
        if let Some(at) = line.find("demo account ") {
            accounts.push(line[at + 13..].to_string());
        }
        if line.contains("Tandem is serving") {
            break;
        }
    }
    let _ = server.kill();
    let _ = server.wait();
    assert_eq!(accounts.len(), 5, "{accounts:?}");
    let admin = accounts
        .iter()
        .find(|a| a.starts_with("Ada Admin (admin): password "))
        .expect("the admin");
    let password = admin.rsplit(' ').next().unwrap().to_string();
    assert_eq!(password.len(), 19, "four groups of four: {password}");
    assert!(
        accounts
            .iter()
            .any(|a| a.starts_with("Nora Novice (operator): badge ")),
        "{accounts:?}"
    );

    // Started again, it prints none, and the printed password is the admin's.
    let settings = settings(&dir, "127.0.0.1:0");
    let app = start(
        tempfile::tempdir().unwrap(),
        &tandem::settings::Settings {
            database: format!("sqlite://{}", dir.path().join("tandem.db").display()),
            ..settings
        },
    )
    .await;
    let reply = sign_in(&app, "ada admin", &password, "/users").await;
    assert_eq!(
        (reply.status, reply.location()),
        (303, "/users"),
        "{}",
        reply.body
    );
    let other = accounts.iter().filter(|a| a.contains("password")).count();
    assert_eq!(other, 3, "admin, engineer, supervisor sign in by password");
}
