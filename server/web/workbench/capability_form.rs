//! The capability file as `/capabilities` receives it: pasted into the form (field `text`,
//! url-encoded or multipart) or uploaded (multipart field `file`, which wins when it is
//! not empty). Only reads the request; the table is worked out elsewhere.

use axum::Form;
use axum::extract::{FromRequest, Multipart, Request};
use axum::http::{StatusCode, header};
use serde::Deserialize;

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct Pasted {
    text: String,
}

/// The posted capability file's text, or the status and the problem to show (a body over
/// the limit is `413`, a field that is not UTF-8 is named).
pub(crate) async fn posted_text(request: Request) -> Result<String, (StatusCode, String)> {
    let multipart = request
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|t| t.starts_with("multipart/form-data"));
    if !multipart {
        return Form::<Pasted>::from_request(request, &())
            .await
            .map(|Form(pasted)| pasted.text)
            .map_err(|r| {
                let problem = format!("the form could not be read: {}", r.body_text());
                (r.status(), problem)
            });
    }
    let unreadable = |status: StatusCode, text: String| {
        (status, format!("the upload could not be read: {text}"))
    };
    let mut form = Multipart::from_request(request, &())
        .await
        .map_err(|r| unreadable(r.status(), r.body_text()))?;
    let (mut text, mut file) = (String::new(), String::new());
    while let Some(field) = form
        .next_field()
        .await
        .map_err(|e| unreadable(e.status(), e.body_text()))?
    {
        let name = field.name().unwrap_or_default().to_string();
        let bytes = field
            .bytes()
            .await
            .map_err(|e| unreadable(e.status(), e.body_text()))?;
        let slot = match name.as_str() {
            "text" => &mut text,
            "file" => &mut file,
            _ => continue,
        };
        *slot = String::from_utf8(bytes.to_vec()).map_err(|err| {
            let at = err.utf8_error().valid_up_to();
            let problem = format!("{name}: the file is not text (UTF-8): byte {at} is not");
            (StatusCode::UNPROCESSABLE_ENTITY, problem)
        })?;
    }
    Ok(if file.trim().is_empty() { text } else { file })
}
