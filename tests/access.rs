//! Who may do what, over every route the server has: the route table (`web::routes`) is
//! walked entry by entry and asked as nobody, as each role, as the role it names, as a
//! station and as an API token; and every form is posted from another site's page with a
//! valid session, which changes nothing.

use tandem::auth::role::Role;
use tandem::auth::secret::{new_token, token_hash};
use tandem::db::audit::{AuditQuery, Author};
use tandem::web::identity::rules::{Entry, Rule};

use crate::common::http::{Http, Reply};
use crate::common::people::{self, enrol, name_of};
use crate::common::{TestApp, spawn_app};

/// The entry's path with its parameters filled in with things the demo has.
fn concrete(path: &str) -> String {
    path.replace("{cell}", "1")
        .replace("{job}", "1")
        .replace("{version}", "1")
        .replace("{run}", "1")
        .replace("{task}", "T1")
        .replace("{template}", "restore")
        .replace("{actor}", "panda")
        .replace("{operator}", "1")
        .replace("{account}", "1")
        .replace("{station}", "1")
        .replace("{token}", "1")
        .replace("{code}", "not-a-code")
        .replace("{order}", "4711")
        .replace("{serial}", "SN-0001")
        .replace("{call}", "1")
        .replace("{*file}", "hmi.css")
}

async fn ask(client: &Http, entry: &Entry) -> Reply {
    let path = concrete(entry.path);
    let path = if entry.path == "/static" {
        "/static/hmi.css".to_string()
    } else {
        path
    };
    match entry.method.as_str() {
        "GET" => client.get(&path).await,
        _ => client.post_form(&path, &[]).await,
    }
}

/// A fresh client signed in with `roles` (a new session each time: a sign-out route must
/// not end the session the next entry is asked with).
async fn as_role(app: &TestApp, role: Role) -> Http {
    people::signed_in(&app.db, app.address, role).await
}

fn refused_for_role(reply: &Reply) -> bool {
    reply.status == 403 && reply.body.contains("role")
}

fn sent_to_sign_in(reply: &Reply, path: &str) -> bool {
    let next = serde_urlencoded::to_string([("next", path)]).unwrap();
    reply.status == 303 && reply.location() == format!("/sign-in?{next}")
}

/// The access layer let the request through to its handler (which may still refuse it:
/// a 404 for a run the demo does not have, a 422 for an empty form).
fn let_through(reply: &Reply) -> bool {
    reply.status != 401 && reply.status != 403 && !reply.location().starts_with("/sign-in?next=")
}

#[tokio::test]
async fn every_route_refuses_whoever_its_rule_does_not_name_and_lets_in_whom_it_does() {
    let app = spawn_app().await;
    let table = tandem::web::routes(None).table();
    assert!(table.len() > 50, "the whole table: {}", table.len());
    let anonymous = Http::new(app.address);
    for entry in &table {
        let what = format!("{} {} ({:?})", entry.method, entry.path, entry.rule);
        let path = concrete(entry.path);
        let nobody = ask(&anonymous, entry).await;
        match entry.rule {
            // The sign-in form itself answers a wrong (here: empty) password with 401.
            Rule::Public if entry.path == "/sign-in" => assert!(
                nobody.body.contains("The name or password is wrong") || nobody.status == 200,
                "{what}"
            ),
            Rule::Public | Rule::Robot => {
                assert!(let_through(&nobody), "{what}: {}", nobody.status)
            }
            Rule::Person | Rule::Role(_) | Rule::AnyRole(_) if entry.method == "GET" => {
                assert!(
                    sent_to_sign_in(&nobody, &path),
                    "{what}: {} {}",
                    nobody.status,
                    nobody.location()
                );
            }
            Rule::Person | Rule::Role(_) | Rule::AnyRole(_) => {
                assert_eq!(nobody.status, 303, "{what}");
                assert!(nobody.location().starts_with("/sign-in?next="), "{what}");
            }
            Rule::Export(_) | Rule::Api(_) | Rule::AnyApi(_) => {
                assert_eq!(nobody.status, 401, "{what}")
            }
            Rule::Station => {
                assert_eq!(nobody.status, 403, "{what}");
                assert!(
                    nobody.body.contains("not a station"),
                    "{what}: {}",
                    nobody.body
                );
            }
        }
        for role in Role::ALL {
            let reply = ask(&as_role(&app, role).await, entry).await;
            let allowed = match entry.rule {
                Rule::Public | Rule::Robot | Rule::Person => true,
                Rule::Role(needed) | Rule::Export(needed) | Rule::Api(needed) => {
                    role == needed || role == Role::Admin
                }
                Rule::AnyRole(needs) | Rule::AnyApi(needs) => {
                    needs.roles.contains(&role) || role == Role::Admin
                }
                Rule::Station => false,
            };
            if allowed && entry.path == "/sign-in" && entry.method == "POST" {
                assert!(
                    reply.body.contains("The name or password is wrong"),
                    "{what}"
                );
            } else if allowed {
                assert!(
                    let_through(&reply),
                    "{what} as {role}: {} {}",
                    reply.status,
                    reply.body
                );
            } else if entry.rule == Rule::Station {
                assert!(reply.body.contains("not a station"), "{what} as {role}");
            } else {
                assert!(
                    refused_for_role(&reply),
                    "{what} as {role}: {}",
                    reply.status
                );
                let needed = match entry.rule {
                    Rule::Role(needed) | Rule::Export(needed) | Rule::Api(needed) => needed.name(),
                    Rule::AnyRole(needs) | Rule::AnyApi(needs) => needs.name,
                    _ => unreachable!("the other rules allow every role or none"),
                };
                let said = format!("needs the {needed} role");
                assert!(
                    reply.body.contains(&said),
                    "{what} as {role}: {}",
                    reply.body
                );
            }
        }
    }
}

#[tokio::test]
async fn a_station_reaches_only_its_own_cells_screen() {
    let app = spawn_app().await;
    let table = tandem::web::routes(None).table();
    let key = enrol(&app.db, 1).await;
    let station = Http::with_cookie(app.address, &key.cookie());
    let added = app
        .engineer
        .post_form("/cells", &[("name", "Cell 2")])
        .await;
    assert_eq!(added.status, 303);
    let other = app.db.cells().await.unwrap()[1].id;
    let elsewhere = Http::with_cookie(app.address, &enrol(&app.db, other).await.cookie());
    for entry in table.iter().filter(|e| e.rule == Rule::Station) {
        let here = ask(&station, entry).await;
        assert!(
            let_through(&here),
            "{} {}: {}",
            entry.method,
            entry.path,
            here.status
        );
        let there = ask(&elsewhere, entry).await;
        assert_eq!(there.status, 403, "{}", entry.path);
        assert!(
            there.body.contains("This device is Cell 2's station"),
            "{}",
            there.body
        );
    }
    // A station is no person: the workbench sends it to the sign-in.
    let jobs = station.get("/jobs").await;
    assert!(sent_to_sign_in(&jobs, "/jobs"), "{}", jobs.status);
}

#[tokio::test]
async fn an_api_token_opens_the_api_exports_of_its_accounts_role_and_nothing_else() {
    let app = spawn_app().await;
    let supervisor =
        people::account(&app.db, &name_of(Role::Supervisor), &[Role::Supervisor]).await;
    let token = new_token();
    let name = name_of(Role::Supervisor);
    app.db
        .create_api_token(
            supervisor,
            &name,
            "MES",
            &token_hash(&token),
            &Author::command_line(),
        )
        .await
        .unwrap();
    let bearer = format!("Bearer {token}");
    let headers = [("authorization", bearer.as_str())];
    let table = tandem::web::routes(None).table();
    for entry in table.iter().filter(|e| e.method == "GET") {
        let reply = Http::new(app.address)
            .get_with(&concrete(entry.path), &headers)
            .await;
        match entry.rule {
            Rule::Api(_) | Rule::AnyApi(_) => {
                assert!(let_through(&reply), "{}: {}", entry.path, reply.status)
            }
            Rule::Export(_) => assert_eq!(reply.status, 401, "{}", entry.path),
            Rule::Person | Rule::Role(_) | Rule::AnyRole(_) => {
                assert!(reply.location().starts_with("/sign-in"), "{}", entry.path)
            }
            _ => {}
        }
    }
    let runs = Http::new(app.address).get_with("/api/runs", &headers).await;
    assert_eq!(runs.status, 200);
    assert!(runs.body.contains("\"total\""), "{}", runs.body);
    let wrong = Http::new(app.address)
        .get_with("/api/runs", &[("authorization", "Bearer nope")])
        .await;
    assert_eq!(wrong.status, 401);
    assert!(wrong.header("content-type").starts_with("application/json"));
}

#[tokio::test]
async fn a_form_posted_from_another_sites_page_is_refused_and_changes_nothing() {
    let app = spawn_app().await;
    let table = tandem::web::routes(None).table();
    let key = enrol(&app.db, 1).await;
    let admin = as_role(&app, Role::Admin).await;
    let before = app.db.count_audit(&AuditQuery::default()).await.unwrap();
    let accounts = app.db.accounts().await.unwrap();
    let jobs = app.db.job_names().await.unwrap().len();
    let station = Http::with_cookie(app.address, &key.cookie());
    let foreign = [("origin", "http://evil.example")];
    let posts: Vec<&Entry> = table.iter().filter(|e| e.method == "POST").collect();
    assert!(posts.len() > 30, "{}", posts.len());
    for entry in posts {
        let client = if entry.rule == Rule::Station {
            &station
        } else {
            &admin
        };
        let fields = [("name", "Mallory"), ("role", "admin"), ("reason", "x")];
        let reply = client
            .post_form_with(&concrete(entry.path), &fields, &foreign)
            .await;
        assert_eq!(reply.status, 403, "{}: {}", entry.path, reply.body);
        assert!(
            reply.body.contains("another site"),
            "{}: {}",
            entry.path,
            reply.body
        );
        let fetched = client
            .post_form_with(
                &concrete(entry.path),
                &fields,
                &[("sec-fetch-site", "cross-site")],
            )
            .await;
        assert_eq!(fetched.status, 403, "{} without Origin", entry.path);
    }
    assert_eq!(
        app.db.count_audit(&AuditQuery::default()).await.unwrap(),
        before
    );
    assert_eq!(app.db.accounts().await.unwrap(), accounts);
    assert_eq!(app.db.job_names().await.unwrap().len(), jobs);
    // The same form from a page of this server goes through.
    let own = format!("http://{}", app.address);
    let made = admin
        .post_form_with("/jobs", &[("name", "Bracket")], &[("origin", &own)])
        .await;
    assert_eq!(made.status, 303, "{}", made.body);
}

#[tokio::test]
async fn another_sites_page_cannot_open_a_station_or_robot_socket() {
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    let app = spawn_app().await;
    let key = enrol(&app.db, 1).await;
    for path in ["/ws/hmi/1", "/ws/robot/1"] {
        let mut request = app.ws(path).into_client_request().unwrap();
        request
            .headers_mut()
            .insert("origin", "http://evil.example".parse().unwrap());
        request
            .headers_mut()
            .insert("cookie", key.cookie().parse().unwrap());
        let refused = tokio_tungstenite::connect_async(request).await;
        let Err(tokio_tungstenite::tungstenite::Error::Http(response)) = refused else {
            panic!("{path}: a foreign page's upgrade is refused");
        };
        assert_eq!(response.status(), 403, "{path}");
    }
}

#[tokio::test]
async fn an_unenrolled_browsers_station_socket_is_refused_before_the_upgrade() {
    let app = spawn_app().await;
    let refused = tokio_tungstenite::connect_async(app.ws("/ws/hmi/1")).await;
    let Err(tokio_tungstenite::tungstenite::Error::Http(response)) = refused else {
        panic!("an unenrolled browser's upgrade is refused");
    };
    assert_eq!(response.status(), 403);
}

#[test]
fn the_security_page_lists_every_route_with_its_rule() {
    let page = include_str!("../docs/security.md");
    let missing: Vec<String> = tandem::web::routes(None)
        .table()
        .iter()
        .map(|e| format!("| {} | `{}` | {} |", e.method, e.path, e.rule.describe()))
        .filter(|row| !page.contains(row.as_str()))
        .collect();
    assert!(
        missing.is_empty(),
        "docs/security.md lacks:\n{}",
        missing.join("\n")
    );
}
