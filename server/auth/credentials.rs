//! What a person signs in with, each as a checked newtype whose `parse` names what is wrong:
//! an account name, a password (engineers, supervisors, admins), and an operator's badge
//! (what a scanner types) or PIN. Passwords are hashed with Argon2 (the `password-auth`
//! crate's parameters) on a blocking thread: a hash takes tens of milliseconds of CPU,
//! which must never hold up an async worker that other cells' messages wait for.

use std::sync::OnceLock;

use tokio::task::JoinError;

/// An account's name: what a person types to sign in, and how they are named everywhere.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AccountName(String);

/// Names that already mean someone else in the audit trail.
const RESERVED: [&str; 3] = ["rule", "command line", "server"];

impl AccountName {
    pub fn parse(text: &str) -> Result<AccountName, String> {
        let name = text.trim();
        if name.is_empty() {
            return Err("name: give the account a name".into());
        }
        if name.chars().count() > 100 {
            return Err("name: a name has at most 100 characters".into());
        }
        if name.chars().any(char::is_control) {
            return Err("name: a name cannot hold control characters".into());
        }
        if RESERVED.iter().any(|r| r.eq_ignore_ascii_case(name)) {
            return Err(format!(
                "name: '{name}' is how the audit trail names the server itself; choose another"
            ));
        }
        Ok(AccountName(name.to_string()))
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }
}

/// A new password, long enough. Only its hash is ever stored.
#[derive(Clone, PartialEq, Eq)]
pub struct Password(String);

pub const MIN_PASSWORD_CHARS: usize = 12;
/// Argon2 reads all of it: a bound keeps a pasted novel from costing more than a password.
pub const MAX_PASSWORD_BYTES: usize = 1024;

impl Password {
    pub fn parse(text: &str) -> Result<Password, String> {
        if text.chars().count() < MIN_PASSWORD_CHARS {
            return Err(format!(
                "password: a password has at least {MIN_PASSWORD_CHARS} characters"
            ));
        }
        if text.len() > MAX_PASSWORD_BYTES {
            return Err(format!(
                "password: a password has at most {MAX_PASSWORD_BYTES} bytes"
            ));
        }
        if text.trim().is_empty() {
            return Err("password: a password cannot be only spaces".into());
        }
        Ok(Password(text.to_string()))
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl std::fmt::Debug for Password {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Password(..)")
    }
}

/// Which of an operator's two codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CodeKind {
    Badge,
    Pin,
}

impl CodeKind {
    pub fn name(self) -> &'static str {
        match self {
            CodeKind::Badge => "badge",
            CodeKind::Pin => "pin",
        }
    }

    /// How the forms and messages call it.
    pub fn label(self) -> &'static str {
        match self {
            CodeKind::Badge => "badge",
            CodeKind::Pin => "PIN",
        }
    }
}

/// A badge number or PIN being set for an operator, normalised as the station's field
/// normalises what it is given (`station_input`), so the two hash alike.
#[derive(Clone, PartialEq, Eq)]
pub struct SignInCode {
    pub kind: CodeKind,
    code: String,
}

impl SignInCode {
    /// A badge: what the scanner types, 4 to 64 visible characters.
    pub fn badge(text: &str) -> Result<SignInCode, String> {
        let code = text.trim();
        let n = code.chars().count();
        if !(4..=64).contains(&n) || code.chars().any(char::is_control) {
            return Err("badge: a badge is 4 to 64 characters, as the scanner types it".into());
        }
        Ok(SignInCode {
            kind: CodeKind::Badge,
            code: code.to_string(),
        })
    }

    /// A PIN: 4 to 12 digits.
    pub fn pin(text: &str) -> Result<SignInCode, String> {
        let code = text.trim();
        if !(4..=12).contains(&code.len()) || !code.bytes().all(|b| b.is_ascii_digit()) {
            return Err("pin: a PIN is 4 to 12 digits".into());
        }
        Ok(SignInCode {
            kind: CodeKind::Pin,
            code: code.to_string(),
        })
    }

    pub fn as_str(&self) -> &str {
        &self.code
    }
}

impl std::fmt::Debug for SignInCode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SignInCode({}, ..)", self.kind.name())
    }
}

/// What the station's one field was given, as it is hashed to find the operator: a
/// badge or a PIN alike. `None` when it cannot be either, so it is not looked up.
pub fn station_input(text: &str) -> Option<&str> {
    let code = text.trim();
    let n = code.chars().count();
    ((4..=64).contains(&n) && !code.chars().any(char::is_control)).then_some(code)
}

/// The Argon2 hash (PHC string) of a password, worked out on a blocking thread.
pub async fn hash_password(password: &Password) -> Result<String, JoinError> {
    let password = password.0.clone();
    tokio::task::spawn_blocking(move || password_auth::generate_hash(password)).await
}

/// Whether `password` is the one `hash` was made of. Without a hash (no such account, or
/// one without a password) a hash is still checked, so that the answer takes as long and
/// nobody learns from the time which names exist.
pub async fn verify_password(password: &str, hash: Option<String>) -> Result<bool, JoinError> {
    if password.len() > MAX_PASSWORD_BYTES {
        return Ok(false);
    }
    let password = password.to_string();
    tokio::task::spawn_blocking(move || match hash {
        Some(hash) => password_auth::verify_password(password, &hash).is_ok(),
        None => {
            let _ = password_auth::verify_password(password, stand_in_hash());
            false
        }
    })
    .await
}

/// A hash of nothing anyone knows, checked against when there is no real one.
fn stand_in_hash() -> &'static str {
    static HASH: OnceLock<String> = OnceLock::new();
    HASH.get_or_init(|| password_auth::generate_hash(super::secret::new_token()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_is_trimmed_and_an_empty_or_reserved_one_is_refused_naming_the_field() {
        assert_eq!(
            AccountName::parse("  Nora Novice ").unwrap().as_str(),
            "Nora Novice"
        );
        assert!(AccountName::parse("   ").unwrap_err().starts_with("name:"));
        assert!(
            AccountName::parse("Rule")
                .unwrap_err()
                .contains("choose another")
        );
        assert!(AccountName::parse("a\u{7}b").is_err());
    }

    #[test]
    fn a_short_password_is_refused_with_the_length_it_needs() {
        let err = Password::parse("short").unwrap_err();
        assert!(err.contains("at least 12 characters"), "{err}");
        assert!(Password::parse("            ").is_err());
        assert!(Password::parse(&"x".repeat(MAX_PASSWORD_BYTES + 1)).is_err());
        assert!(Password::parse("correct horse battery").is_ok());
    }

    #[test]
    fn a_pin_is_digits_and_a_badge_is_what_the_scanner_typed_without_its_enter() {
        assert!(SignInCode::pin("12a4").unwrap_err().starts_with("pin:"));
        assert!(SignInCode::pin("123").is_err());
        assert_eq!(SignInCode::pin(" 4711 ").unwrap().as_str(), "4711");
        let badge = SignInCode::badge("0004521337\r\n").unwrap();
        assert_eq!(badge.as_str(), "0004521337");
        assert_eq!(station_input("0004521337\n"), Some(badge.as_str()));
        assert_eq!(station_input("12"), None);
    }

    #[tokio::test]
    async fn a_password_verifies_against_its_hash_and_no_other_password_does() {
        let password = Password::parse("correct horse battery").unwrap();
        let hash = hash_password(&password).await.unwrap();
        assert!(hash.starts_with("$argon2"), "{hash}");
        assert!(!hash.contains("correct horse"));
        assert!(
            verify_password("correct horse battery", Some(hash.clone()))
                .await
                .unwrap()
        );
        assert!(
            !verify_password("correct horse batterY", Some(hash))
                .await
                .unwrap()
        );
    }

    #[tokio::test]
    async fn without_a_hash_no_password_verifies() {
        assert!(!verify_password("anything at all", None).await.unwrap());
    }

    #[tokio::test]
    async fn the_same_password_hashes_differently_each_time() {
        let password = Password::parse("correct horse battery").unwrap();
        let a = hash_password(&password).await.unwrap();
        let b = hash_password(&password).await.unwrap();
        assert_ne!(a, b, "each hash has its own salt");
    }
}
