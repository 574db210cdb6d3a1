//! Who is asking: a person signed in with a session cookie, an operator signed in at an
//! enrolled station, a station device, a script with an API token. [`gate`] lets them in
//! and checks their sessions; [`cookies`] are the two cookies that carry the tokens.
//! [`rules`] is the route table (every route with its rule); [`access`] enforces the rules
//! and gives handlers their identities (`Person`, `Station`); [`refused`] is the page a
//! device that is not the cell's station gets; [`nav`] is the navigation a person's roles
//! may open.

pub(crate) mod access;
pub(crate) mod cookies;
pub(crate) mod cross_site;
pub(crate) mod gate;
pub mod nav;
pub(crate) mod refused;
pub mod rules;

#[cfg(test)]
mod gate_tests;
