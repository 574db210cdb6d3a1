//! The application: opens the database (migrating and seeding it), starts the cells, binds
//! its own listener (port 0 in tests) and serves until the shutdown future completes.

use std::future::Future;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use axum::serve::ListenerExt;
use tokio::net::TcpListener;
use tokio::sync::watch;
use tower_http::services::ServeDir;
use tower_http::trace::{DefaultMakeSpan, DefaultOnResponse, TraceLayer};
use tracing::Level;

use super::{AppState, router};
use crate::cell::{CellSettings, Cells};
use crate::db::{Db, OpenError};

#[derive(Debug, Clone)]
pub struct Settings {
    /// Address to listen on, e.g. 127.0.0.1:8080 (port 0: any free port).
    pub bind: String,
    /// sqlx SQLite URL, e.g. sqlite://tandem.db.
    pub database: String,
    pub cell: CellSettings,
    pub heartbeat: Duration,
    /// Where static/ is.
    pub static_dir: PathBuf,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            bind: "127.0.0.1:8080".to_string(),
            database: "sqlite://tandem.db".to_string(),
            cell: CellSettings::default(),
            heartbeat: Duration::from_secs(5),
            static_dir: PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/static")),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Database(#[from] OpenError),
    #[error("cannot prepare the database: {0}")]
    Prepare(#[from] sqlx::Error),
    #[error("cannot listen on {0}: {1}")]
    Bind(String, std::io::Error),
}

pub struct Application {
    listener: TcpListener,
    address: SocketAddr,
    state: AppState,
    static_dir: PathBuf,
    closing: watch::Sender<bool>,
}

impl Application {
    pub async fn build(settings: &Settings) -> Result<Application, BuildError> {
        let db = Db::open(&settings.database).await?;
        if db.seed_demo_if_empty().await? {
            tracing::info!("seeded the demo: Cell 1, the example jobs, two operators");
        }
        let cells = Cells::start(&db, &settings.cell).await?;
        let listener = TcpListener::bind(&settings.bind)
            .await
            .map_err(|err| BuildError::Bind(settings.bind.clone(), err))?;
        let address = listener
            .local_addr()
            .map_err(|err| BuildError::Bind(settings.bind.clone(), err))?;
        let (closing, closing_rx) = watch::channel(false);
        Ok(Application {
            closing,
            listener,
            address,
            state: AppState {
                db,
                cells,
                heartbeat: settings.heartbeat,
                closing: closing_rx,
                cost_tables: Default::default(),
            },
            static_dir: settings.static_dir.clone(),
        })
    }

    pub fn address(&self) -> SocketAddr {
        self.address
    }

    pub fn db(&self) -> &Db {
        &self.state.db
    }

    /// Serves until `shutdown` completes.
    pub async fn run_until(
        self,
        shutdown: impl Future<Output = ()> + Send + 'static,
    ) -> std::io::Result<()> {
        let app = router(self.state)
            .nest_service("/static", ServeDir::new(self.static_dir))
            .layer(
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
        axum::serve(listener, app)
            .with_graceful_shutdown(signal)
            .await
    }
}
