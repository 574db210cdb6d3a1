//! `tandem serve` (also `tandem` alone): the server, with the simulated Panda in-process
//! when `--with-panda` is given. Logs go to stderr. Exit codes: 0 after a clean shutdown
//! (Ctrl-C or SIGTERM), 2 when the server cannot start.

use std::process::ExitCode;
use std::time::Duration;

use clap::Args;

use crate::cell::CellSettings;
use crate::panda::{self, PandaSettings};
use crate::web::app::{Application, Settings};

#[derive(Args, Debug, Clone)]
pub struct ServeArgs {
    /// Address to listen on.
    #[arg(long, env = "TANDEM_BIND", default_value = "127.0.0.1:8080")]
    bind: String,
    /// The SQLite database (created if missing).
    #[arg(long, env = "DATABASE_URL", default_value = "sqlite://tandem.db")]
    database: String,
    /// Also run the simulated Panda against this server.
    #[arg(long)]
    with_panda: bool,
    /// Speed factor of the in-process Panda (1.0 = nominal durations).
    #[arg(long, default_value_t = 1.0)]
    panda_speed: f64,
    /// Seconds a robot that left may take to come back before its running goal fails.
    #[arg(long, default_value_t = 10.0)]
    robot_grace: f64,
}

impl Default for ServeArgs {
    fn default() -> Self {
        ServeArgs {
            bind: std::env::var("TANDEM_BIND").unwrap_or_else(|_| "127.0.0.1:8080".into()),
            database: std::env::var("DATABASE_URL").unwrap_or_else(|_| "sqlite://tandem.db".into()),
            with_panda: false,
            panda_speed: 1.0,
            robot_grace: 10.0,
        }
    }
}

pub fn run(args: &ServeArgs) -> ExitCode {
    super::init_logging();
    if !(args.robot_grace.is_finite() && args.robot_grace >= 0.0) {
        eprintln!("--robot-grace must be a number of seconds >= 0");
        return ExitCode::from(1);
    }
    if !(args.panda_speed.is_finite() && args.panda_speed >= 0.0) {
        eprintln!("--panda-speed must be a number >= 0");
        return ExitCode::from(1);
    }
    let runtime = match tokio::runtime::Runtime::new() {
        Ok(runtime) => runtime,
        Err(err) => {
            eprintln!("cannot start the runtime: {err}");
            return ExitCode::from(2);
        }
    };
    runtime.block_on(serve(args))
}

async fn serve(args: &ServeArgs) -> ExitCode {
    let settings = Settings {
        bind: args.bind.clone(),
        database: args.database.clone(),
        cell: CellSettings {
            robot_grace: Duration::from_secs_f64(args.robot_grace),
        },
        ..Settings::default()
    };
    let app = match Application::build(&settings).await {
        Ok(app) => app,
        Err(err) => {
            eprintln!("tandem: {err}");
            return ExitCode::from(2);
        }
    };
    let address = app.address();
    eprintln!("Tandem is serving: open http://{address}/");
    if args.with_panda {
        let defaults = PandaSettings::default();
        // The demo's Panda is cell 1's: it gives the token set for it on /cells, if any.
        let token = app
            .db()
            .robot_token(defaults.cell, &defaults.actor)
            .await
            .unwrap_or_default();
        let panda = PandaSettings {
            url: format!("ws://{address}"),
            speed: args.panda_speed,
            token,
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
