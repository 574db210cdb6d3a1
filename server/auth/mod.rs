//! Who may do what, the parts that need no web: roles, the credentials people and devices
//! present (passwords, badges and PINs, random tokens) and how each is checked and stored,
//! the limits on guessing, the station's inactivity clock, and the checks on where a
//! request comes from and where a sign-in may send the browser back to. docs/security.md
//! says the whole of it.
//!
//! - [`role`]: the four roles and a set of them.
//! - [`credentials`]: account names, passwords, badges and PINs as checked newtypes; the
//!   Argon2 hashing of passwords, always on a blocking thread.
//! - [`secret`]: random tokens (sessions, stations, robots, API) and their SHA-256; the
//!   keyed hash of badges and PINs.
//! - [`new_account`]: a new account's typed fields read and hashed, for the command line
//!   and the `/users` form alike.
//! - [`limiter`]: sliding windows of failed sign-ins, per key, time as an input.
//! - [`idle`]: a station's inactivity clock: when to warn, when to sign out.
//! - [`origin`]: whether a request comes from a page of this server.
//! - [`next`]: the local path a sign-in may return to.
//! - [`settings`]: the idle times, cookie, proxy and limit settings, and the client address.
//!
//! Nothing here touches the database or a socket; `db` stores what this makes and `web`
//! asks it.

pub mod credentials;
pub mod idle;
pub mod limiter;
pub mod new_account;
pub mod next;
pub mod origin;
pub mod role;
pub mod secret;
pub mod settings;
