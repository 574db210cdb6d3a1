//! The navigation in a real headless Chromium: an engineer goes from page to page by it,
//! and it marks where they are.

use fantoccini::{Client, Locator};

use crate::common::browser::signed_in;
use crate::common::spawn_app;
use tandem::auth::role::Role;

/// The words of the navigation's link marked as the page you are on.
async fn here(client: &Client) -> String {
    client
        .find(Locator::Css(r#".site-nav a[aria-current="page"]"#))
        .await
        .expect("a link marked")
        .text()
        .await
        .expect("its words")
}

#[tokio::test]
async fn an_engineer_goes_from_page_to_page_by_the_navigation_which_marks_where_they_are() {
    let app = spawn_app().await;
    let b = signed_in(&app, Role::Engineer).await;
    let client = &b.client;
    client.goto(&app.url("/")).await.expect("the cells open");
    assert_eq!(here(client).await, "Cells");
    for page in ["Jobs", "Costs", "Manage cells", "Operators", "Pictures"] {
        client
            .find(Locator::LinkText(page))
            .await
            .unwrap_or_else(|err| panic!("{page} in the navigation: {err}"))
            .click()
            .await
            .expect("followed");
        assert_eq!(here(client).await, page);
    }
    assert!(
        client.find(Locator::LinkText("Users")).await.is_err(),
        "no admin's page for an engineer"
    );
    let _ = b.client.clone().close().await;
}
