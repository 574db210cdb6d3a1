//! Secrets the server makes for itself: made at first use with the operating system's
//! random numbers and kept in the database, so they survive restarts and travel with a
//! backup (docs/security.md: the database file is as secret as what it keys).

use super::Db;
use crate::auth::secret::{SignInKey, TOKEN_BYTES, random_bytes};

const SIGN_IN_KEY: &str = "sign_in_code_key";

impl Db {
    /// The key badges and PINs are hashed under, made at first start.
    pub async fn sign_in_key(&self) -> Result<SignInKey, sqlx::Error> {
        // Two servers starting at once on a new file: the first insert wins, both read it.
        sqlx::query("INSERT OR IGNORE INTO server_secrets (name, value) VALUES (?, ?)")
            .bind(SIGN_IN_KEY)
            .bind(random_bytes().to_vec())
            .execute(&self.pool)
            .await?;
        let (value,): (Vec<u8>,) =
            sqlx::query_as("SELECT value FROM server_secrets WHERE name = ?")
                .bind(SIGN_IN_KEY)
                .fetch_one(&self.pool)
                .await?;
        let bytes: [u8; TOKEN_BYTES] = value.try_into().map_err(|_| {
            sqlx::Error::Protocol("the stored sign-in key is not 32 bytes".to_string())
        })?;
        Ok(SignInKey::new(bytes))
    }
}
