//! Random tokens and how they are stored. A token is 256 random bits from the operating
//! system, written base64url (43 characters): session cookies, station cookies, robot
//! credentials, one-time enrolment links and API tokens. Only its SHA-256 is stored; a
//! token that random needs no salt or slow hash, since no one can guess one to try.
//!
//! Badges and PINs are not random, so a plain hash of one could be found by trying every
//! PIN: they are stored as HMAC-SHA256 under a key of the server's own (`SignInKey`), made
//! at first start and kept in the database, so a copy of the hashes alone gives nothing.

use base64::Engine;
use base64::engine::general_purpose::URL_SAFE_NO_PAD;
use hmac::{Hmac, KeyInit, Mac};
use sha2::{Digest, Sha256};

/// Bytes of randomness in a token.
pub const TOKEN_BYTES: usize = 32;

/// The longest text taken as a token: anything longer is no token of ours, refused before
/// it is hashed.
pub const MAX_TOKEN_CHARS: usize = 128;

/// A new random token, in the form it is shown once and then presented.
pub fn new_token() -> String {
    URL_SAFE_NO_PAD.encode(random_bytes())
}

/// 32 random bytes from the operating system. Without a source of randomness the server
/// cannot make a credential at all; that is a broken machine, not a request to answer.
pub fn random_bytes() -> [u8; TOKEN_BYTES] {
    let mut bytes = [0u8; TOKEN_BYTES];
    getrandom::fill(&mut bytes).expect("the operating system gives random numbers");
    bytes
}

/// `len` characters drawn evenly from `alphabet` (at most 256 of them), for what a person
/// types: the demo's passwords, badges and PINs.
pub fn random_text(len: usize, alphabet: &[u8]) -> String {
    let n = alphabet.len().clamp(1, 256);
    // Bytes past the last whole multiple of n are drawn again, so no character is likelier.
    let limit = 256 - 256 % n;
    let mut out = String::with_capacity(len);
    while out.len() < len {
        for b in random_bytes() {
            if (b as usize) < limit && out.len() < len {
                out.push(char::from(alphabet[b as usize % n]));
            }
        }
    }
    out
}

/// What is stored of a token: its SHA-256.
pub fn token_hash(token: &str) -> Vec<u8> {
    Sha256::digest(token.as_bytes()).to_vec()
}

/// The stored form of a presented token, or `None` for text that cannot be one of ours
/// (empty, too long, or not base64url), so it is never looked up.
pub fn presented_hash(token: &str) -> Option<Vec<u8>> {
    let token = token.trim();
    let plausible = !token.is_empty()
        && token.len() <= MAX_TOKEN_CHARS
        && token
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_');
    plausible.then(|| token_hash(token))
}

/// The server's key for hashing badges and PINs.
#[derive(Clone)]
pub struct SignInKey([u8; TOKEN_BYTES]);

impl SignInKey {
    pub fn new(bytes: [u8; TOKEN_BYTES]) -> SignInKey {
        SignInKey(bytes)
    }

    /// The stored form of a badge or PIN (already normalised by `credentials`).
    pub fn hash(&self, code: &str) -> Vec<u8> {
        // HMAC takes a key of any length; 32 bytes cannot be refused.
        let mut mac = <Hmac<Sha256> as KeyInit>::new_from_slice(&self.0)
            .expect("HMAC takes a key of any length");
        mac.update(code.as_bytes());
        mac.finalize().into_bytes().to_vec()
    }
}

impl std::fmt::Debug for SignInKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SignInKey(..)")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_tokens_differ_and_each_is_43_url_safe_characters() {
        let (a, b) = (new_token(), new_token());
        assert_ne!(a, b);
        assert_eq!(a.len(), 43);
        assert!(presented_hash(&a).is_some());
    }

    #[test]
    fn random_text_is_drawn_from_its_alphabet_only() {
        let pin = random_text(6, b"0123456789");
        assert_eq!(pin.len(), 6);
        assert!(pin.bytes().all(|b| b.is_ascii_digit()), "{pin}");
        assert_ne!(random_text(20, b"abc"), random_text(20, b"abc"));
    }

    #[test]
    fn a_token_is_stored_as_its_sha256_and_found_again_by_it() {
        let token = new_token();
        let stored = token_hash(&token);
        assert_eq!(stored.len(), 32);
        assert_ne!(stored, token.as_bytes());
        assert_eq!(presented_hash(&token), Some(stored));
        assert_ne!(presented_hash(&new_token()), Some(token_hash(&token)));
    }

    #[test]
    fn text_that_cannot_be_a_token_is_never_looked_up() {
        assert_eq!(presented_hash(""), None);
        assert_eq!(presented_hash("has space"), None);
        assert_eq!(presented_hash("x'; DROP TABLE"), None);
        assert_eq!(presented_hash(&"a".repeat(MAX_TOKEN_CHARS + 1)), None);
    }

    #[test]
    fn a_pin_hashed_under_another_servers_key_does_not_match() {
        let ours = SignInKey::new([1; 32]);
        let theirs = SignInKey::new([2; 32]);
        assert_eq!(ours.hash("1234"), ours.hash("1234"));
        assert_ne!(ours.hash("1234"), ours.hash("1235"));
        assert_ne!(ours.hash("1234"), theirs.hash("1234"));
        // Keyed: not the plain SHA-256 anyone could work out for every PIN.
        assert_ne!(ours.hash("1234"), token_hash("1234"));
    }
}
