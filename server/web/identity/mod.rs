//! Who is asking: a person signed in with a session cookie, an operator signed in at an
//! enrolled station, a station device, a script with an API token. [`gate`] lets them in
//! and checks their sessions; [`cookies`] are the two cookies that carry the tokens.

pub mod cookies;
pub mod gate;

#[cfg(test)]
mod gate_tests;
