//! A request answered before its body was read to the end (refused by its route's rule,
//! too large, of a kind the route does not take, a multipart that cannot be read): the
//! rest of the body is still on the connection, so hyper closes it after the answer. This
//! layer says so in the answer (`Connection: close`), or a client that sends its next
//! request on the same connection finds it gone (the fuzzer found it on `/jobs/import`,
//! then on `/capabilities`). A body read to its end changes nothing.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::task::Poll;

use axum::body::{Body, HttpBody};
use axum::extract::Request;
use axum::http::{HeaderValue, header};
use axum::middleware::Next;
use axum::response::Response;
use futures_util::{StreamExt, stream};

/// The layer in front of every route: `Connection: close` on an answer to a request whose
/// body was not read to its end.
pub(crate) async fn close_when_unread(request: Request, next: Next) -> Response {
    if request.body().is_end_stream() {
        return next.run(request).await;
    }
    let (parts, body) = request.into_parts();
    let read = Arc::new(AtomicBool::new(false));
    let at_end = read.clone();
    // The body as it was, and a mark when whoever reads it reaches its end.
    let watched = body.into_data_stream().chain(stream::poll_fn(move |_| {
        at_end.store(true, Ordering::Relaxed);
        Poll::Ready(None)
    }));
    let request = Request::from_parts(parts, Body::from_stream(watched));
    let mut response = next.run(request).await;
    if !read.load(Ordering::Relaxed) {
        let close = HeaderValue::from_static("close");
        response.headers_mut().insert(header::CONNECTION, close);
    }
    response
}
