//! The application: opens the database (migrating and seeding it), starts the cells, binds
//! its own listener (port 0 in tests) and serves until the shutdown future completes.

use std::future::Future;
use std::net::SocketAddr;

use axum::serve::ListenerExt;
use tokio::net::TcpListener;
use tokio::sync::watch;
use tower_http::trace::{DefaultMakeSpan, DefaultOnResponse, TraceLayer};
use tracing::Level;

use super::heavy::Heavy;
use super::identity::gate::Gate;
use super::{AppState, router};
use crate::cell::Cells;
use crate::db::{Db, OpenError};
use crate::settings::Settings;

#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Database(#[from] OpenError),
    #[error("cannot prepare the database: {0}")]
    Prepare(#[from] sqlx::Error),
    #[error("cannot seed the demo: {0}")]
    Seed(#[from] crate::db::seed::SeedError),
    #[error("cannot listen on {0}: {1}")]
    Bind(String, std::io::Error),
}

pub struct Application {
    listener: TcpListener,
    address: SocketAddr,
    state: AppState,
    closing: watch::Sender<bool>,
}

impl Application {
    pub async fn build(settings: &Settings) -> Result<Application, BuildError> {
        let db = Db::open(&settings.database).await?;
        let demo = db.seed_demo_if_empty().await?;
        if !demo.is_empty() {
            tracing::info!(
                "seeded the demo: Cell 1, the example jobs, and these accounts (their passwords, badges and PINs are shown only now):"
            );
            for account in &demo {
                tracing::info!("demo account {account}");
            }
        }
        let cells = Cells::start(&db, &settings.cell).await?;
        let gate = Gate::new(&db, &settings.access).await?;
        let listener = TcpListener::bind(&settings.bind)
            .await
            .map_err(|err| BuildError::Bind(settings.bind.clone(), err))?;
        let address = listener
            .local_addr()
            .map_err(|err| BuildError::Bind(settings.bind.clone(), err))?;
        let (closing, closing_rx) = watch::channel(false);
        crate::plant::publisher::start(db.clone(), settings.mqtt.clone(), closing_rx.clone());
        Ok(Application {
            closing,
            listener,
            address,
            state: AppState {
                db,
                cells,
                heartbeat: settings.heartbeat,
                silence: settings.silence(),
                confirm_after: settings.confirm_after,
                static_dir: settings.static_dir.clone(),
                closing: closing_rx,
                cost_tables: Default::default(),
                heavy: Heavy::new(&settings.heavy_work),
                gate,
                clock: settings.clock.clone(),
                nominals: Default::default(),
            },
        })
    }

    pub fn address(&self) -> SocketAddr {
        self.address
    }

    pub fn db(&self) -> &Db {
        &self.state.db
    }

    /// The token a robot driven from inside this process (the simulated Panda of
    /// `serve --with-panda`) connects with: `token` now, and each new one an admin makes on
    /// `/cells` from then on.
    pub fn in_process_robot(
        &self,
        cell: i64,
        actor: &str,
        token: Option<String>,
    ) -> watch::Receiver<Option<String>> {
        self.state.cells.in_process_robot(cell, actor, token)
    }

    /// Serves until `shutdown` completes.
    pub async fn run_until(
        self,
        shutdown: impl Future<Output = ()> + Send + 'static,
    ) -> std::io::Result<()> {
        let app = router(self.state).layer(
            TraceLayer::new_for_http()
                .make_span_with(DefaultMakeSpan::new().level(Level::INFO))
                .on_response(DefaultOnResponse::new().level(Level::INFO)),
        );
        tracing::info!(address = %self.address, "serving");
        let closing = self.closing;
        // WebSockets never end by themselves: they are told to close, or graceful shutdown
        // would wait for them forever.
        let signal = async move {
            shutdown.await;
            let _ = closing.send(true);
        };
        // Small messages one at a time: without TCP_NODELAY, Nagle's algorithm and delayed
        // ACKs hold some of them back by 40 ms.
        let listener = self.listener.tap_io(|tcp| {
            let _ = tcp.set_nodelay(true);
        });
        // The peer's address is the client a sign-in's limits count (identity::access).
        let app = app.into_make_service_with_connect_info::<SocketAddr>();
        axum::serve(listener, app)
            .with_graceful_shutdown(signal)
            .await
    }
}
