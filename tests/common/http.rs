//! The tests' one HTTP client: a person's browser without the JavaScript. It follows no
//! redirect (a test checks the 303 and where it points) and keeps one connection pool per
//! client, so a test that acts as two people makes two clients. Each answer is read whole:
//! status, headers, body.

use std::net::SocketAddr;

use reqwest::header::HeaderMap;
use reqwest::multipart;
use reqwest::redirect::Policy;

use super::WAIT;

/// One person's client of the app at `address`.
#[derive(Debug, Clone)]
pub struct Http {
    client: reqwest::Client,
    base: String,
}

/// An answer, read whole.
#[derive(Debug)]
pub struct Reply {
    pub status: u16,
    pub headers: HeaderMap,
    pub body: String,
}

impl Reply {
    /// A header's value as text ("" when absent).
    pub fn header(&self, name: &str) -> &str {
        self.headers
            .get(name)
            .and_then(|v| v.to_str().ok())
            .unwrap_or_default()
    }

    /// The body read as JSON.
    pub fn json(&self) -> serde_json::Value {
        serde_json::from_str(&self.body).unwrap_or_else(|err| panic!("JSON ({err}): {}", self.body))
    }

    /// Where a redirect points ("" when it is none).
    pub fn location(&self) -> &str {
        self.header("location")
    }
}

impl Http {
    pub fn new(address: SocketAddr) -> Http {
        let client = reqwest::Client::builder()
            .redirect(Policy::none())
            .timeout(WAIT)
            .build()
            .expect("an HTTP client");
        Http {
            client,
            base: format!("http://{address}"),
        }
    }

    /// A client whose every request carries `cookie` (a signed-in browser).
    pub fn with_cookie(address: SocketAddr, cookie: &str) -> Http {
        let mut headers = HeaderMap::new();
        headers.insert(
            reqwest::header::COOKIE,
            cookie.parse().expect("a cookie header"),
        );
        let client = reqwest::Client::builder()
            .redirect(Policy::none())
            .timeout(WAIT)
            .default_headers(headers)
            .build()
            .expect("an HTTP client");
        Http {
            client,
            base: format!("http://{address}"),
        }
    }

    pub async fn get(&self, path: &str) -> Reply {
        self.get_with(path, &[]).await
    }

    /// A GET that may take up to `wait` (a page of the largest job, in a debug build).
    pub async fn get_within(&self, path: &str, wait: std::time::Duration) -> Reply {
        self.send(self.client.get(self.url(path)).timeout(wait))
            .await
    }

    /// A GET with request headers, e.g. `If-None-Match`.
    pub async fn get_with(&self, path: &str, headers: &[(&str, &str)]) -> Reply {
        let mut request = self.client.get(self.url(path));
        for (name, value) in headers {
            request = request.header(*name, *value);
        }
        self.send(request).await
    }

    /// A form posted as a browser posts it (`application/x-www-form-urlencoded`).
    pub async fn post_form(&self, path: &str, fields: &[(&str, &str)]) -> Reply {
        self.send(self.client.post(self.url(path)).form(fields))
            .await
    }

    /// A form posted that may take up to `wait` (a server's first cost table, in a debug
    /// build on a loaded machine).
    pub async fn post_form_within(
        &self,
        path: &str,
        fields: &[(&str, &str)],
        wait: std::time::Duration,
    ) -> Reply {
        self.send(self.client.post(self.url(path)).form(fields).timeout(wait))
            .await
    }

    /// A form posted with request headers, e.g. another site's `Origin`.
    pub async fn post_form_with(
        &self,
        path: &str,
        fields: &[(&str, &str)],
        headers: &[(&str, &str)],
    ) -> Reply {
        let mut request = self.client.post(self.url(path)).form(fields);
        for (name, value) in headers {
            request = request.header(*name, *value);
        }
        self.send(request).await
    }

    /// A body as it is (e.g. JSON for an API), with request headers.
    pub async fn post_body(&self, path: &str, body: &str, headers: &[(&str, &str)]) -> Reply {
        let mut request = self.client.post(self.url(path)).body(body.to_string());
        for (name, value) in headers {
            request = request.header(*name, *value);
        }
        self.send(request).await
    }

    /// A form with files (`multipart/form-data`): each part is (field, file name, text).
    pub async fn post_multipart(&self, path: &str, parts: &[(&str, &str, &str)]) -> Reply {
        let mut form = multipart::Form::new();
        for (field, file, text) in parts {
            let part = multipart::Part::text(text.to_string())
                .file_name(file.to_string())
                .mime_str("text/plain")
                .expect("a mime type");
            form = form.part(field.to_string(), part);
        }
        self.send(self.client.post(self.url(path)).multipart(form))
            .await
    }

    /// A body of any bytes, as `content_type` says it is.
    pub async fn post_raw(&self, path: &str, content_type: &str, body: Vec<u8>) -> Reply {
        self.try_post_raw(path, content_type, body)
            .await
            .expect("the server answers")
    }

    /// [`Http::post_raw`], or the client's error: a server that refuses a body over its
    /// limit may close the connection before the client has sent it all.
    pub async fn try_post_raw(
        &self,
        path: &str,
        content_type: &str,
        body: Vec<u8>,
    ) -> Result<Reply, reqwest::Error> {
        let request = self.client.post(self.url(path));
        Self::try_send(request.header("content-type", content_type).body(body)).await
    }

    /// A file of any bytes in field `field` of a multipart form.
    pub async fn post_file(&self, path: &str, field: &str, bytes: Vec<u8>) -> Reply {
        let part = multipart::Part::bytes(bytes)
            .file_name("upload.toml")
            .mime_str("application/octet-stream")
            .expect("a mime type");
        let form = multipart::Form::new().part(field.to_string(), part);
        self.send(self.client.post(self.url(path)).multipart(form))
            .await
    }

    /// A file upload (`multipart/form-data`, field `file`) of `bytes` named `file`.
    pub async fn post_named_file(&self, path: &str, file: &str, bytes: &[u8]) -> Reply {
        let part = multipart::Part::bytes(bytes.to_vec()).file_name(file.to_string());
        let form = multipart::Form::new().part("file", part);
        self.send(self.client.post(self.url(path)).multipart(form))
            .await
    }

    /// A GET answered with bytes: (status, headers, body).
    pub async fn get_bytes(
        &self,
        path: &str,
        headers: &[(&str, &str)],
    ) -> (u16, reqwest::header::HeaderMap, Vec<u8>) {
        let mut request = self.client.get(self.url(path));
        for (name, value) in headers {
            request = request.header(*name, *value);
        }
        let response = request.send().await.expect("the server answers");
        let status = response.status().as_u16();
        let headers = response.headers().clone();
        let body = response.bytes().await.expect("the answer is read").to_vec();
        (status, headers, body)
    }

    fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    async fn send(&self, request: reqwest::RequestBuilder) -> Reply {
        Self::try_send(request).await.expect("the server answers")
    }

    async fn try_send(request: reqwest::RequestBuilder) -> Result<Reply, reqwest::Error> {
        let response = request.send().await?;
        let status = response.status().as_u16();
        let headers = response.headers().clone();
        let body = response.text().await?;
        Ok(Reply {
            status,
            headers,
            body,
        })
    }
}
