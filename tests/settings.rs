//! The server's settings as the person who runs it meets them: the real binary started in
//! an empty folder reads its `tandem.toml`, the environment over it and a flag over both; a
//! mistake in the file stops the start naming the key; the station page carries the
//! server's timings; the static files come from the binary, or from a folder; the expertise
//! rule's numbers reach the cells.

use std::net::SocketAddr;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use crate::common::http::Reply;
use crate::common::{Hmi, WAIT, free_port, settings, start, tasks};

/// The server process; killed when dropped, so a failing test leaves nothing behind.
struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

async fn wait_for_port(address: SocketAddr) {
    let deadline = tokio::time::Instant::now() + WAIT;
    while tokio::net::TcpStream::connect(address).await.is_err() {
        assert!(
            tokio::time::Instant::now() < deadline,
            "no server on {address}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

#[tokio::test]
async fn the_server_reads_the_tandem_toml_of_its_folder_under_the_environment_and_the_flags() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let (in_file, by_flag) = (free_port(), free_port());
    let toml = format!("bind = \"127.0.0.1:{in_file}\"\nheartbeat_s = 2\n");
    std::fs::write(dir.path().join("tandem.toml"), toml).expect("written");
    let _server = Server(
        Command::new(env!("CARGO_BIN_EXE_tandem"))
            .args(["serve", "--bind", &format!("127.0.0.1:{by_flag}")])
            .env("TANDEM_HEARTBEAT_S", "1.5")
            .env_remove("DATABASE_URL")
            .current_dir(dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("tandem serve starts"),
    );
    let address: SocketAddr = format!("127.0.0.1:{by_flag}").parse().expect("an address");
    wait_for_port(address).await;
    let db = tandem::db::Db::open(&format!(
        "sqlite://{}",
        dir.path().join("tandem.db").display()
    ))
    .await
    .expect("the server's database");
    let http = crate::common::people::station(&db, address, 1).await;
    let page = http.get("/cells/1/hmi").await;
    assert_eq!(page.status, 200);
    assert!(
        page.body
            .contains(r#"data-heartbeat-ms="1500" data-silence-ms="4500""#),
        "the environment's heartbeat over the file's, three of them of silence: {}",
        page.body
    );
    assert!(
        dir.path().join("tandem.db").exists(),
        "the default database, in the folder it started in"
    );

    let Reply {
        status,
        headers,
        body,
    } = http.get("/static/hmi.js").await;
    assert_eq!(status, 200);
    assert!(body.contains("The station screen"), "the built-in script");
    let kind = headers.get("content-type").and_then(|v| v.to_str().ok());
    assert!(kind.is_some_and(|k| k.contains("javascript")), "{kind:?}");
    let etag = headers
        .get("etag")
        .and_then(|v| v.to_str().ok())
        .expect("an ETag")
        .to_string();
    assert_eq!(
        headers.get("cache-control").and_then(|v| v.to_str().ok()),
        Some("no-cache")
    );
    let again = http
        .get_with("/static/hmi.js", &[("if-none-match", &etag)])
        .await;
    assert_eq!(again.status, 304, "unchanged, so not sent again");
    assert!(again.body.is_empty());
    assert_eq!(http.get("/static/nothing.js").await.status, 404);
}

/// `tandem serve` in a folder holding `toml` as its tandem.toml: exit code and stderr.
fn refused(toml: &str, env: &[(&str, &str)]) -> (i32, String) {
    let dir = tempfile::tempdir().expect("a temp dir");
    std::fs::write(dir.path().join("tandem.toml"), toml).expect("written");
    let out = Command::new(env!("CARGO_BIN_EXE_tandem"))
        .args(["serve", "--bind", "127.0.0.1:0"])
        .envs(env.iter().copied())
        .current_dir(dir.path())
        .output()
        .expect("tandem runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_mistake_in_the_settings_stops_the_start_with_the_key_named() {
    let (code, stderr) = refused("[expertise]\npromote_afterr = 3\n", &[]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("tandem.toml: 'expertise.promote_afterr' is not a setting"),
        "{stderr}"
    );
    let (code, stderr) = refused("heartbeat_s = \"fast\"\n", &[]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("tandem.toml: heartbeat_s: 'fast' is not a number of seconds"),
        "{stderr}"
    );
    let (code, stderr) = refused("", &[("TANDEM_ROBOT_GRACE_S", "soon")]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("TANDEM_ROBOT_GRACE_S: cell.robot_grace_s: 'soon'"),
        "{stderr}"
    );
}

#[tokio::test]
async fn static_files_come_from_a_folder_when_the_setting_names_one() {
    let folder = tempfile::tempdir().expect("a folder");
    std::fs::write(folder.path().join("hmi.js"), "// edited in the folder\n").expect("written");
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut s = settings(&dir, "127.0.0.1:0");
    s.static_dir = Some(folder.path().to_path_buf());
    let app = start(dir, &s).await;
    let script = app.http.get("/static/hmi.js").await;
    assert_eq!(script.status, 200);
    assert_eq!(script.body, "// edited in the folder\n");
}

#[tokio::test]
async fn the_expertise_rule_the_settings_give_is_the_one_the_cells_apply() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut s = settings(&dir, "127.0.0.1:0");
    s.cell.rule.promote_after = 1;
    let app = start(dir, &s).await;
    let _panda = app.panda(0.005, &[]);
    let mut hmi = Hmi::connect(&app, 1).await;
    hmi.wait_for_robot().await;
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    let first = hmi.done_to_the_end().await;
    assert_eq!(
        tasks(&first),
        ["T1", "T2", "T10", "T11", "T12", "T13", "T15"]
    );
    hmi.start_run(&app, "Nora Novice", "Connector box").await;
    assert_eq!(
        hmi.last.run.as_ref().map(|r| r.level),
        Some(2),
        "one clean run promotes under this rule (the default asks for five)"
    );
}
