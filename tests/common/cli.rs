//! The `tandem` binary run as a user runs it, from the repository's top folder.

use std::io::Write;
use std::process::{Command, Stdio};

/// Runs `tandem` with `args`: its exit code, standard output and standard error.
pub fn tandem(args: &[&str]) -> (i32, String, String) {
    tandem_with(args, &[], "")
}

/// Runs `tandem` with `args`, extra environment variables and `stdin` as its input.
pub fn tandem_with(args: &[&str], env: &[(&str, &str)], stdin: &str) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tandem"))
        .args(args)
        .envs(env.iter().copied())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("tandem runs");
    if let Some(mut input) = child.stdin.take() {
        let _ = input.write_all(stdin.as_bytes());
    }
    let out = child.wait_with_output().expect("tandem ends");
    let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
    (
        out.status.code().unwrap_or(-1),
        text(out.stdout),
        text(out.stderr),
    )
}
