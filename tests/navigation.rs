//! The one navigation of the whole application: the same on every page, only the pages
//! the person's roles may open, the page they are on marked; each link's rule is its
//! route's.

use tandem::auth::role::Role;
use tandem::web::identity::nav::LINKS;

use crate::common::people;
use crate::common::spawn_app;

/// The navigation of a page: its links' words, the one marked as where you are.
fn nav_of(page: &str) -> (Vec<String>, Option<String>) {
    let start = page.find(r#"<nav class="site-nav""#).expect("a navigation");
    let nav = &page[start..start + page[start..].find("</nav>").expect("its end")];
    let mut words = Vec::new();
    let mut here = None;
    for part in nav.split("<a href=").skip(1) {
        let label = part[part.find('>').expect("a tag") + 1..]
            .split("</a>")
            .next()
            .unwrap_or_default()
            .to_string();
        if part.contains(r#"aria-current="page""#) {
            here = Some(label.clone());
        }
        words.push(label);
    }
    (words, here)
}

#[tokio::test]
async fn every_page_has_the_same_navigation_of_what_the_role_may_open_and_marks_where_you_are() {
    let app = spawn_app().await;
    let engineer = people::signed_in(&app.db, app.address, Role::Engineer).await;
    let supervisor = people::signed_in(&app.db, app.address, Role::Supervisor).await;
    let engineers = [
        "Cells",
        "Jobs",
        "Pictures",
        "Costs",
        "Manage cells",
        "Operators",
        "Orders",
        "Account",
    ];
    for (path, here) in [
        ("/", "Cells"),
        ("/jobs", "Jobs"),
        ("/jobs/1", "Jobs"),
        ("/jobs/1/versions/1", "Jobs"),
        ("/capabilities", "Costs"),
        ("/cells", "Manage cells"),
        ("/account", "Account"),
    ] {
        let page = engineer.get(path).await;
        assert_eq!(page.status, 200, "{path}");
        assert_eq!(
            nav_of(&page.body),
            (engineers.map(String::from).to_vec(), Some(here.to_string())),
            "{path}"
        );
    }
    let page = supervisor.get("/runs").await.body;
    let (links, here) = nav_of(&page);
    assert_eq!(here.as_deref(), Some("Runs"));
    for link in ["Board", "Runs", "Shift", "Audit", "Orders"] {
        assert!(links.iter().any(|l| l == link), "{link} in {links:?}");
    }
    assert!(
        !links.iter().any(|l| l == "Jobs"),
        "no engineer's pages: {links:?}"
    );
    let admin = people::signed_in(&app.db, app.address, Role::Admin).await;
    let (links, _) = nav_of(&admin.get("/users").await.body);
    assert_eq!(links.len(), LINKS.len(), "an admin may open every page");
}

#[test]
fn each_link_of_the_navigation_has_the_rule_of_its_route() {
    let table = tandem::web::routes(None).table();
    for link in &LINKS {
        let route = table
            .iter()
            .find(|e| e.method == "GET" && e.path == link.path)
            .unwrap_or_else(|| panic!("{} is a page", link.path));
        assert_eq!(route.rule, link.rule, "{}", link.path);
    }
}
