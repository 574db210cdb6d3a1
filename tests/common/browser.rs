//! A headless Chromium (Debian's chromium and chromium-driver) driven over WebDriver, for
//! the browser tests, and the station-screen steps several of them take (read a field,
//! wait for it, press a button, confirm every instruction to the end), and a watch for the
//! content security policy's violations.

use std::os::unix::process::CommandExt;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use axum::http::Method;
use fantoccini::wd::WebDriverCompatibleCommand;
use fantoccini::{Client, ClientBuilder, Locator};
use hyper_util::client::legacy::connect::HttpConnector;
use serde_json::json;

use tandem::auth::credentials::{Password, hash_password};
use tandem::auth::role::Role;
use tandem::auth::secret::{new_token, token_hash};
use tandem::db::audit::Author;

use crate::common::people;
use crate::common::{TestApp, WAIT, free_port};

pub const CHROMIUM: &str = "/usr/bin/chromium";
pub const CHROMEDRIVER: &str = "/usr/bin/chromedriver";

/// A browser session. When dropped, the driver's whole process group is killed: Chromium
/// too, which would outlive a driver killed alone (a failing test must leave nothing).
pub struct Browser {
    pub client: Client,
    driver: Child,
    _profile: tempfile::TempDir,
}

impl Drop for Browser {
    fn drop(&mut self) {
        let group = format!("-{}", self.driver.id());
        let _ = Command::new("kill").args(["-KILL", "--", &group]).status();
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

pub async fn browser() -> Browser {
    browser_with(json!({})).await
}

/// A browser whose page is exactly `width` x `height` CSS pixels, as on a tablet or a phone
/// (Chromium's device emulation: its windows are never narrower than 500 pixels).
pub async fn browser_sized(width: u32, height: u32) -> Browser {
    let metrics = json!({ "width": width, "height": height, "pixelRatio": 1.0, "touch": true });
    browser_with(json!({ "mobileEmulation": { "deviceMetrics": metrics } })).await
}

/// A browser with `options` added to its Chromium options.
async fn browser_with(options: serde_json::Value) -> Browser {
    let port = free_port();
    let driver = Command::new(CHROMEDRIVER)
        .arg(format!("--port={port}"))
        .process_group(0)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("chromedriver starts (apt-get install chromium chromium-driver)");
    let profile = tempfile::tempdir().expect("a profile dir");
    let args = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-dev-shm-usage",
        "--window-size=1280,800",
        &format!("--user-data-dir={}", profile.path().display()),
    ];
    let mut chrome = json!({ "binary": CHROMIUM, "args": args });
    if let (Some(chrome), Some(options)) = (chrome.as_object_mut(), options.as_object()) {
        chrome.extend(options.clone());
    }
    let capabilities = json!({ "goog:chromeOptions": chrome });
    let capabilities = capabilities.as_object().cloned().unwrap_or_default();
    let deadline = tokio::time::Instant::now() + WAIT;
    let client = loop {
        let attempt = ClientBuilder::new(HttpConnector::new())
            .capabilities(capabilities.clone())
            .connect(&format!("http://127.0.0.1:{port}"))
            .await;
        match attempt {
            Ok(client) => break client,
            Err(err) => {
                assert!(tokio::time::Instant::now() < deadline, "no browser: {err}");
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
        }
    };
    Browser {
        client,
        driver,
        _profile: profile,
    }
}

/// The password of the test accounts a browser signs in with.
pub const PASSWORD: &str = "correct horse battery staple";

/// A browser signed in as the test account of `role`, through the sign-in form.
pub async fn signed_in(app: &TestApp, role: Role) -> Browser {
    let name = people::name_of(role);
    let id = people::account(&app.db, &name, &[role]).await;
    let password = Password::parse(PASSWORD).expect("a good password");
    let hash = hash_password(&password).await.expect("hashed");
    app.db
        .set_password(id, &hash, None, &Author::command_line())
        .await
        .expect("the password is set");
    let b = browser().await;
    b.client
        .goto(&app.url("/sign-in?next=/account"))
        .await
        .expect("the sign-in opens");
    type_into(&b.client, "name", &name).await;
    type_into(&b.client, "password", PASSWORD).await;
    click(&b.client, "sign-in").await;
    wait_text(&b.client, "account-name", "the sign-in", |t| t == name).await;
    b
}

/// A browser made an enrolled station of `cell` by opening a one-time link, as
/// `tandem stations enrol` prints it, with `operator` signed in at it by PIN.
pub async fn station_with(app: &TestApp, cell: i64, operator: Option<&str>) -> Browser {
    station_on(browser().await, app, cell, operator).await
}

/// The browser `b` made an enrolled station of `cell`, as `station_with` does.
pub async fn station_on(b: Browser, app: &TestApp, cell: i64, operator: Option<&str>) -> Browser {
    let code = new_token();
    let expires = tandem::db::now_ms() + 60_000;
    app.db
        .create_enrolment(cell, &token_hash(&code), expires, &Author::command_line())
        .await
        .expect("a link");
    b.client
        .goto(&app.url(&format!("/stations/enrol/{code}")))
        .await
        .expect("the link opens");
    click(&b.client, "enrol").await;
    wait_text(&b.client, "connection", "online", |t| t == "Online").await;
    if let Some(operator) = operator {
        let pin = people::give_pin(&app.db, operator).await;
        badge_in(&b.client, &pin).await;
        wait_text(&b.client, "signed-in", "the operator signed in", |t| {
            t == operator
        })
        .await;
        wait_text(&b.client, "connection", "online", |t| t == "Online").await;
    }
    b
}

/// Types a badge or PIN into the station's field and presses Enter, as a scanner does.
pub async fn badge_in(client: &Client, code: &str) {
    wait_text(client, "sign-in", "the sign-in", |t| !t.is_empty()).await;
    type_into(client, "code", &format!("{code}\u{E007}")).await;
}

/// Types `text` into the field `id`.
pub async fn type_into(client: &Client, id: &str, text: &str) {
    client
        .find(Locator::Id(id))
        .await
        .unwrap_or_else(|err| panic!("#{id} is on the page: {err}"))
        .send_keys(text)
        .await
        .unwrap_or_else(|err| panic!("#{id} takes typing: {err}"));
}

/// Types `value` into the field with this id, replacing what it held.
pub async fn fill(client: &Client, id: &str, value: &str) {
    let field = client
        .find(Locator::Id(id))
        .await
        .unwrap_or_else(|err| panic!("#{id} is on the page: {err}"));
    field
        .clear()
        .await
        .unwrap_or_else(|err| panic!("#{id} clears: {err}"));
    if !value.is_empty() {
        field.send_keys(value).await.expect("typing");
    }
}

/// Waits until an element with this id is on the page.
pub async fn wait_for(client: &Client, id: &str) {
    let deadline = tokio::time::Instant::now() + WAIT;
    while client.find(Locator::Id(id)).await.is_err() {
        assert!(
            tokio::time::Instant::now() < deadline,
            "#{id} never appeared"
        );
        tokio::time::sleep(Duration::from_millis(30)).await;
    }
}

/// The visible text of an element ("" when hidden or missing).
pub async fn text(client: &Client, id: &str) -> String {
    match client.find(Locator::Id(id)).await {
        Ok(element) => element.text().await.unwrap_or_default(),
        Err(_) => String::new(),
    }
}

/// Waits until the element's visible text satisfies `pred`; returns it.
pub async fn wait_text(
    client: &Client,
    id: &str,
    what: &str,
    pred: impl Fn(&str) -> bool,
) -> String {
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let now = text(client, id).await;
        if pred(&now) {
            return now;
        }
        assert!(
            tokio::time::Instant::now() < deadline,
            "timed out waiting for {what}; #{id} shows '{now}'"
        );
        tokio::time::sleep(Duration::from_millis(30)).await;
    }
}

pub async fn click(client: &Client, id: &str) {
    client
        .find(Locator::Id(id))
        .await
        .unwrap_or_else(|err| panic!("#{id} is on the page: {err}"))
        .click()
        .await
        .unwrap_or_else(|err| panic!("#{id} can be clicked: {err}"));
}

/// Presses Done once it takes effect: a new instruction shows for the server's confirm
/// time first (the button fills up and is disabled meanwhile).
pub async fn press_done(client: &Client) {
    wait_done_enabled(client).await;
    click(client, "done").await;
}

/// Whether Done can be pressed now.
pub async fn done_pressable(client: &Client) -> bool {
    let done = client.find(Locator::Id("done")).await.expect("#done");
    done.is_enabled().await.unwrap_or(false) && done.is_displayed().await.unwrap_or(false)
}

/// Waits until Done can be pressed.
pub async fn wait_done_enabled(client: &Client) {
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        if done_pressable(client).await {
            return;
        }
        assert!(
            tokio::time::Instant::now() < deadline,
            "Done never became pressable"
        );
        tokio::time::sleep(Duration::from_millis(30)).await;
    }
}

/// The id of the instruction on screen.
pub async fn instruction_id(client: &Client) -> String {
    client
        .execute(
            "return document.getElementById('hmi').dataset.instruction || ''",
            vec![],
        )
        .await
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// With TANDEM_SCREENSHOTS=DIR set, saves what the page shows, for a person to look at.
pub async fn screenshot(client: &Client, name: &str) {
    if let Ok(dir) = std::env::var("TANDEM_SCREENSHOTS") {
        if let Ok(png) = client.screenshot().await {
            let _ = std::fs::write(format!("{dir}/{name}.png"), png);
        }
    }
}

/// Presses Done on each instruction until the screen says the run finished; returns the
/// titles shown. Every third press uses the Space key instead of the button.
pub async fn done_to_the_end(client: &Client) -> Vec<String> {
    let mut titles = Vec::new();
    let mut last = String::new();
    loop {
        let deadline = tokio::time::Instant::now() + WAIT;
        loop {
            if text(client, "last-outcome").await.contains("finished") {
                screenshot(client, "finished").await;
                return titles;
            }
            let id = instruction_id(client).await;
            if id != last && !text(client, "title").await.is_empty() {
                last = id;
                break;
            }
            assert!(
                tokio::time::Instant::now() < deadline,
                "no new instruction; have {titles:?}"
            );
            tokio::time::sleep(Duration::from_millis(30)).await;
        }
        titles.push(text(client, "title").await);
        screenshot(client, &format!("step-{}", titles.len())).await;
        if titles.len() % 3 == 0 {
            wait_done_enabled(client).await;
            let body = client.find(Locator::Css("body")).await.expect("a body");
            body.send_keys(" ").await.expect("Space is pressed");
        } else {
            press_done(client).await;
        }
    }
}

/// A Chrome DevTools command sent through chromedriver.
#[derive(Debug)]
struct DevTools {
    command: &'static str,
    params: serde_json::Value,
}

impl WebDriverCompatibleCommand for DevTools {
    fn endpoint(
        &self,
        base: &url::Url,
        session: Option<&str>,
    ) -> Result<url::Url, url::ParseError> {
        base.join(&format!(
            "session/{}/goog/cdp/execute",
            session.unwrap_or_default()
        ))
    }

    fn method_and_body(&self, _: &url::Url) -> (Method, Option<String>) {
        let body = json!({ "cmd": self.command, "params": self.params });
        (Method::POST, Some(body.to_string()))
    }
}

/// From now on every page the browser opens records the content security policy's
/// violations from its first line on (read them with [`csp_violations`]).
pub async fn watch_csp(client: &Client) {
    let source = "window.cspViolations = []; document.addEventListener('securitypolicyviolation', \
        (e) => window.cspViolations.push(e.violatedDirective + ' ' + e.blockedURI));";
    client
        .issue_cmd(DevTools {
            command: "Page.addScriptToEvaluateOnNewDocument",
            params: json!({ "source": source }),
        })
        .await
        .expect("the browser takes the watch");
}

/// The violations of the page open now ("not watched" when [`watch_csp`] was not called).
pub async fn csp_violations(client: &Client) -> Vec<String> {
    let found = client
        .execute("return window.cspViolations || ['not watched'];", vec![])
        .await
        .expect("the page answers");
    serde_json::from_value(found).unwrap_or_default()
}
