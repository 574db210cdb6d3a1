//! What the station's and the robots' WebSockets share when a peer breaks the rules of the
//! socket itself: the close frame that says why (docs/protocol.md). A frame over the limit
//! closes with 1009, a text frame that is not UTF-8 with 1007, any other breach of RFC 6455
//! with 1002, each with a reason a person can read; a connection that is simply gone gets
//! nothing, as there is no one to tell.

use axum::extract::ws::{CloseFrame, close_code};
use tokio_tungstenite::tungstenite::Error;
use tokio_tungstenite::tungstenite::error::ProtocolError;

use crate::protocol::MAX_MESSAGE_BYTES;

/// The close frame for a read from the peer that failed, if the peer is to blame.
pub(crate) fn close_for(err: axum::Error) -> Option<CloseFrame> {
    let err = err.into_inner().downcast::<Error>().ok()?;
    let (code, reason) = match *err {
        Error::Capacity(_) => (
            close_code::SIZE,
            format!("a message may have at most {MAX_MESSAGE_BYTES} bytes"),
        ),
        Error::Utf8(_) => (
            close_code::INVALID,
            "a text message must be UTF-8".to_string(),
        ),
        Error::Protocol(
            ProtocolError::ResetWithoutClosingHandshake | ProtocolError::ReceivedAfterClosing,
        ) => return None,
        Error::Protocol(breach) => (
            close_code::PROTOCOL,
            format!("a WebSocket protocol error: {breach}"),
        ),
        _ => return None,
    };
    // A close frame's reason has room for 123 bytes.
    let mut end = reason.len().min(123);
    while !reason.is_char_boundary(end) {
        end -= 1;
    }
    Some(CloseFrame {
        code,
        reason: reason[..end].to_string().into(),
    })
}
