//! A station enrolled, and its operator signed in, the way a browser does it: the one-time
//! link (made as `tandem stations enrol` makes it) opened, then the badge typed into the
//! station's sign-in field. The scripted station (`station`) signs in this way.

use std::net::SocketAddr;

use tandem::auth::secret::{new_token, token_hash};
use tandem::db::audit::Author;
use tandem::db::{Db, now_ms};

use super::http::{Http, Reply};

/// Enrols a station of `cell` by a one-time link (made as `tandem stations enrol` makes
/// it), opens the link as the station's browser does, and signs the operator in there with
/// `badge`: the `Cookie` header the station's browser then sends.
pub async fn sign_in(db: &Db, address: SocketAddr, cell: i64, badge: &str) -> String {
    let code = new_token();
    let expires = now_ms() + 10 * 60 * 1000;
    db.create_enrolment(cell, &token_hash(&code), expires, &Author::command_line())
        .await
        .expect("the link is made");
    let enrolled = Http::new(address)
        .post_form(&format!("/stations/enrol/{code}"), &[])
        .await;
    let station = cookie(&enrolled, "tandem_station");
    let signed = Http::with_cookie(address, &station)
        .post_form(&format!("/cells/{cell}/hmi/sign-in"), &[("code", badge)])
        .await;
    format!("{station}; {}", cookie(&signed, "tandem_session"))
}

/// The `name=value` of the cookie `name` a reply sets.
fn cookie(reply: &Reply, name: &str) -> String {
    reply
        .headers
        .get_all("set-cookie")
        .iter()
        .filter_map(|v| v.to_str().ok())
        .filter_map(|v| v.split(';').next())
        .find(|v| v.starts_with(&format!("{name}=")))
        .unwrap_or_else(|| panic!("no {name} cookie: {} {}", reply.status, reply.body))
        .to_string()
}
