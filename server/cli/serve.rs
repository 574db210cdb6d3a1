//! `tandem serve` (also `tandem` alone): the server, with the simulated Panda in-process
//! when `--with-panda` is given. Its flags are settings (docs/settings.md): they override
//! `tandem.toml` and the environment; none has a default of its own. Logs go to stderr.
//! Exit codes: 0 after a clean shutdown (Ctrl-C or SIGTERM), 1 for bad settings, 2 when the
//! server cannot start.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::auth::secret::{new_token, token_hash};
use crate::db::Db;
use crate::db::audit::Author;
use crate::panda::{self, PandaSettings};
use crate::settings::{self, Flag, Settings, Sources};
use crate::web::app::Application;

#[derive(Args, Debug, Clone, Default)]
pub(super) struct ServeArgs {
    /// The settings file (default: ./tandem.toml when there is one). Also TANDEM_CONFIG.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Address to listen on (setting `bind`).
    #[arg(long, value_name = "ADDRESS")]
    bind: Option<String>,
    /// The SQLite database, created if missing (setting `database`).
    #[arg(long, value_name = "URL")]
    database: Option<String>,
    /// Serve static/ from this folder instead of the files built in (setting `static_dir`).
    #[arg(long, value_name = "DIR")]
    static_dir: Option<String>,
    /// Also run the simulated Panda against this server (setting `with_panda`).
    #[arg(long)]
    with_panda: bool,
    /// Speed factor of the in-process Panda, 1.0 = nominal durations (setting `panda_speed`).
    #[arg(long, value_name = "FACTOR")]
    panda_speed: Option<String>,
    /// Seconds a robot that left may take to come back before its running goal fails
    /// (setting `cell.robot_grace_s`).
    #[arg(long, value_name = "SECONDS")]
    robot_grace: Option<String>,
    /// Publish run events to the plant's MQTT broker, e.g. mqtt://broker:1883 (setting
    /// `mqtt.url`; docs/integration.md).
    #[arg(long, value_name = "URL")]
    mqtt: Option<String>,
    /// Any setting, as KEY=VALUE (repeatable), e.g. --set expertise.promote_after=3.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

impl ServeArgs {
    /// The flags given, as settings, in a fixed order (the named flags, then each `--set`).
    fn flags(&self) -> Result<Vec<Flag>, String> {
        let named = [
            ("--bind", "bind", self.bind.clone()),
            ("--database", "database", self.database.clone()),
            ("--static-dir", "static_dir", self.static_dir.clone()),
            (
                "--with-panda",
                "with_panda",
                self.with_panda.then(|| "true".to_string()),
            ),
            ("--panda-speed", "panda_speed", self.panda_speed.clone()),
            ("--mqtt", "mqtt.url", self.mqtt.clone()),
            (
                "--robot-grace",
                "cell.robot_grace_s",
                self.robot_grace.clone(),
            ),
        ];
        let mut flags: Vec<Flag> = named
            .into_iter()
            .filter_map(|(written, key, value)| {
                value.map(|value| Flag {
                    written: written.to_string(),
                    key: key.to_string(),
                    value,
                })
            })
            .collect();
        for item in &self.set {
            let (key, value) = item
                .split_once('=')
                .ok_or_else(|| format!("--set {item}: write it as KEY=VALUE"))?;
            flags.push(Flag {
                written: format!("--set {}", key.trim()),
                key: key.trim().to_string(),
                value: value.to_string(),
            });
        }
        Ok(flags)
    }
}

pub(super) fn run(args: &ServeArgs) -> ExitCode {
    super::init_logging();
    let loaded = args.flags().and_then(|flags| {
        let env = |name: &str| std::env::var(name).ok();
        settings::load(&Sources {
            config: args.config.clone(),
            env: &env,
            flags,
        })
        .map_err(|err| err.to_string())
    });
    let settings = match loaded {
        Ok(settings) => settings,
        Err(err) => {
            eprintln!("tandem: {err}");
            return ExitCode::from(1);
        }
    };
    let runtime = match tokio::runtime::Runtime::new() {
        Ok(runtime) => runtime,
        Err(err) => {
            eprintln!("cannot start the runtime: {err}");
            return ExitCode::from(2);
        }
    };
    runtime.block_on(serve(&settings))
}

async fn serve(settings: &Settings) -> ExitCode {
    let app = match Application::build(settings).await {
        Ok(app) => app,
        Err(err) => {
            eprintln!("tandem: {err}");
            return ExitCode::from(2);
        }
    };
    let address = app.address();
    eprintln!("Tandem is serving: open http://{address}/");
    if settings.with_panda {
        let defaults = PandaSettings::default();
        let token = panda_token(app.db(), defaults.cell, &defaults.actor).await;
        let tokens = app.in_process_robot(defaults.cell, &defaults.actor, token);
        let panda = PandaSettings {
            url: format!("ws://{address}"),
            speed: settings.panda_speed,
            heartbeat: settings.heartbeat,
            tokens: Some(tokens),
            ..defaults
        };
        tokio::spawn(panda::run(panda));
    }
    match app.run_until(shutdown_signal()).await {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("tandem: the server stopped: {err}");
            ExitCode::from(2)
        }
    }
}

/// The token the in-process Panda connects with at start (one an admin makes on `/cells`
/// later reaches it through `Application::in_process_robot`). In the demo cell a robot never given a
/// token needs none, so a separate `tandem panda` can join the demo as well; otherwise (a
/// token was made, or the cell is no demo) the Panda gets a new one at every start, as only
/// a hash of the old one is kept, and the old one stops working.
async fn panda_token(db: &Db, cell: i64, actor: &str) -> Option<String> {
    match db.robot_credential(cell, actor).await {
        Ok(Some(c)) if c.demo && c.token_hash.is_none() => return None,
        Ok(Some(_)) => {}
        Ok(None) => {
            tracing::warn!(
                cell,
                actor,
                "the cell has no such robot: the simulated Panda cannot connect"
            );
            return None;
        }
        Err(err) => {
            tracing::error!(%err, "the simulated Panda's robot could not be read");
            return None;
        }
    }
    let token = new_token();
    match db
        .set_robot_token(cell, actor, &token_hash(&token), &Author::server())
        .await
    {
        Ok(_) => Some(token),
        Err(err) => {
            tracing::error!(%err, "the simulated Panda's token was not stored");
            None
        }
    }
}

async fn shutdown_signal() {
    let interrupt = tokio::signal::ctrl_c();
    #[cfg(unix)]
    {
        let mut term =
            match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
                Ok(term) => term,
                Err(_) => {
                    let _ = interrupt.await;
                    return;
                }
            };
        tokio::select! {
            _ = interrupt => {}
            _ = term.recv() => {}
        }
    }
    #[cfg(not(unix))]
    {
        let _ = interrupt.await;
    }
    tracing::info!("shutting down");
}
