//! The pages' heavy work, kept apart from the stations and the robots. A job's drawing and
//! analysis, a trial, a diff, a run's replay and a cost table take CPU that grows with the
//! job; done on the async threads, one big job made every cell's heartbeats and Done
//! answers wait for it. Here such work runs on tokio's blocking threads, at most
//! `heavy_work.at_once` pieces at a time (one semaphore for the whole server, first come
//! first served); a page that cannot start within `heavy_work.wait_s` is answered 503,
//! busy, try again (docs/server.md).

use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

use tokio::sync::Semaphore;

use axum::extract::{Request, State};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::AppState;
use super::error::WebError;
use crate::settings::HeavyWork;

/// The server's one bound on heavy work (cheap to clone: every clone shares it).
#[derive(Clone)]
pub(crate) struct Heavy {
    permits: Arc<Semaphore>,
    wait: Duration,
}

impl Heavy {
    pub(crate) fn new(settings: &HeavyWork) -> Heavy {
        Heavy {
            permits: Arc::new(Semaphore::new(settings.at_once.max(1))),
            wait: settings.wait,
        }
    }

    /// Runs `work` on a blocking thread once it has its turn, and returns what it made.
    /// Busy when the turn does not come within the wait; a panic in `work` is a 500 for
    /// this page only.
    pub(crate) async fn run<T, F>(&self, work: F) -> Result<T, WebError>
    where
        F: FnOnce() -> T + Send + 'static,
        T: Send + 'static,
    {
        let turn = tokio::time::timeout(self.wait, self.permits.clone().acquire_owned()).await;
        let Ok(Ok(permit)) = turn else {
            return Err(WebError::Busy(
                "The server is busy working out other large pages; try again in a moment."
                    .to_string(),
            ));
        };
        let answer = tokio::task::spawn_blocking(move || {
            let answer = work();
            drop(permit);
            answer
        })
        .await?;
        Ok(answer)
    }

    /// Makes a page whose reading and working out are interleaved (a run's review reads
    /// its log, then replays it) on a blocking thread, as [`Heavy::run`] does: the future
    /// is driven there, so its CPU never holds up the async threads.
    pub(crate) async fn page<T, F>(&self, page: F) -> Result<T, WebError>
    where
        F: Future<Output = Result<T, WebError>> + Send + 'static,
        T: Send + 'static,
    {
        let runtime = tokio::runtime::Handle::current();
        self.run(move || runtime.block_on(page)).await?
    }
}

/// A layer for routes whose pages are heavy through and through (the review replays every
/// run it shows): the whole answer is made as [`Heavy::page`] makes one. Such a page holds
/// its turn while it is made, so it must not ask [`Heavy`] for another: with every turn
/// taken by such pages, each would wait for the others.
pub(crate) async fn whole_pages(
    State(state): State<AppState>,
    request: Request,
    next: Next,
) -> Response {
    let heavy = state.heavy.clone();
    heavy
        .page(async move { Ok(next.run(request).await) })
        .await
        .unwrap_or_else(IntoResponse::into_response)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn work_past_the_bound_waits_its_turn_and_past_the_wait_is_told_busy() {
        let heavy = Heavy::new(&HeavyWork {
            at_once: 1,
            wait: Duration::from_millis(200),
        });
        let (started, on_start) = tokio::sync::oneshot::channel();
        let (finish, finishing) = std::sync::mpsc::channel::<()>();
        let first = tokio::spawn({
            let heavy = heavy.clone();
            async move {
                heavy
                    .run(move || {
                        let _ = started.send(());
                        let _ = finishing.recv();
                        1
                    })
                    .await
            }
        });
        on_start.await.expect("the first work starts");
        let second = heavy.run(|| 2).await;
        assert!(matches!(second, Err(WebError::Busy(_))), "{second:?}");
        finish.send(()).expect("the first work is told to finish");
        assert_eq!(first.await.expect("joined").expect("done"), 1);
        assert_eq!(heavy.run(|| 3).await.expect("its turn came"), 3);
    }
}
