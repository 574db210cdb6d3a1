//! `/static/...`: the station's script, the pages' style sheets and any task images. They
//! are built into the binary from static/ (one file to deploy), each served with its content
//! type and an ETag made from its hash; a browser asks again each time (`Cache-Control:
//! no-cache`) and gets a 304 while the file is unchanged, so an upgraded server's files are
//! never stale. With the `static_dir` setting a folder is served instead, to edit the files
//! without a rebuild.

use std::fmt::Write;
use std::path::Path;

use axum::extract::Path as UrlPath;
use axum::http::header::{CACHE_CONTROL, CONTENT_TYPE, ETAG, IF_NONE_MATCH};
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use tower_http::services::ServeDir;

use super::error::WebError;
use super::identity::rules::{Routes, Rule};

#[derive(rust_embed::Embed)]
#[folder = "static/"]
struct BuiltIn;

/// The static files, for anyone: from `folder` when one is set, else the built-in ones.
pub(crate) fn routes(folder: Option<&Path>) -> Routes {
    match folder {
        Some(folder) => Routes::new().service("/static", Rule::Public, ServeDir::new(folder)),
        None => Routes::new().get("/static/{*file}", Rule::Public, built_in),
    }
}

async fn built_in(
    UrlPath(name): UrlPath<String>,
    headers: HeaderMap,
) -> Result<Response, WebError> {
    let file = BuiltIn::get(&name)
        .ok_or_else(|| WebError::NotFound(format!("There is no file '{name}'.")))?;
    let etag =
        file.metadata.sha256_hash()[..12]
            .iter()
            .fold(String::from("\""), |mut tag, byte| {
                let _ = write!(tag, "{byte:02x}");
                tag
            })
            + "\"";
    let kind = file.metadata.mimetype().to_string();
    Ok(revalidated(&headers, etag, kind, file.data.into_owned()))
}

/// A file under its `etag` that the browser asks for again each time: a 304 when its
/// `If-None-Match` names the tag, else the body with its content type.
pub(crate) fn revalidated(
    headers: &HeaderMap,
    etag: String,
    content_type: String,
    body: Vec<u8>,
) -> Response {
    let unchanged = headers
        .get(IF_NONE_MATCH)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|tags| tags.split(',').any(|t| t.trim() == etag));
    let caching = [(ETAG, etag), (CACHE_CONTROL, "no-cache".to_string())];
    if unchanged {
        return (StatusCode::NOT_MODIFIED, caching).into_response();
    }
    (caching, [(CONTENT_TYPE, content_type)], body).into_response()
}
