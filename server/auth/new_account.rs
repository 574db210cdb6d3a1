//! What `tandem users add` and the `/users` form share: the typed fields of a new account
//! read into a [`NewAccount`] (every problem named by its field, all of them at once) with
//! the password hashed and the badge and PIN keyed-hashed, ready to store.

use super::credentials::{AccountName, Password, SignInCode, hash_password};
use super::role::{Role, Roles};
use super::secret::SignInKey;

/// A new account, its credentials already hashed.
#[derive(Debug, Clone)]
pub struct NewAccount {
    pub name: AccountName,
    pub roles: Roles,
    /// Argon2 PHC string.
    pub password_hash: Option<String>,
    pub badge: Option<Vec<u8>>,
    pub pin: Option<Vec<u8>>,
}

/// The fields as typed; an empty one is a field left out.
#[derive(Debug, Clone, Default)]
pub struct AccountFields {
    pub name: String,
    pub roles: Vec<String>,
    pub password: Option<String>,
    pub badge: Option<String>,
    pub pin: Option<String>,
}

fn given(field: &Option<String>) -> Option<&str> {
    field.as_deref().filter(|t| !t.trim().is_empty())
}

impl AccountFields {
    /// The account to store, or every problem, each starting with its field's name.
    pub async fn read(&self, key: &SignInKey) -> Result<NewAccount, Vec<String>> {
        let mut problems = Vec::new();
        let name = AccountName::parse(&self.name)
            .map_err(|e| problems.push(e))
            .ok();
        let mut roles = Vec::new();
        for text in self.roles.iter().filter(|r| !r.trim().is_empty()) {
            match Role::parse(text) {
                Ok(role) => roles.push(role),
                Err(e) => problems.push(format!("roles: {e}")),
            }
        }
        let roles = Roles::of(roles);
        if roles.is_empty() && problems.iter().all(|p| !p.starts_with("roles:")) {
            problems.push("roles: give the account at least one role".into());
        }
        let password = given(&self.password)
            .map(Password::parse)
            .transpose()
            .map_err(|e| problems.push(e))
            .ok()
            .flatten();
        let badge = given(&self.badge)
            .map(SignInCode::badge)
            .transpose()
            .map_err(|e| problems.push(e))
            .ok()
            .flatten();
        let pin = given(&self.pin)
            .map(SignInCode::pin)
            .transpose()
            .map_err(|e| problems.push(e))
            .ok()
            .flatten();
        if let (Some(badge), Some(pin)) = (&badge, &pin) {
            if badge.as_str() == pin.as_str() {
                problems.push("pin: the PIN cannot be the same as the badge".into());
            }
        }
        let Some(name) = name.filter(|_| problems.is_empty()) else {
            return Err(problems);
        };
        let password_hash = match password {
            Some(p) => Some(
                hash_password(&p)
                    .await
                    .map_err(|e| vec![format!("password: {e}")])?,
            ),
            None => None,
        };
        Ok(NewAccount {
            name,
            roles,
            password_hash,
            badge: badge.map(|b| key.hash(b.as_str())),
            pin: pin.map(|p| key.hash(p.as_str())),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key() -> SignInKey {
        SignInKey::new([7; 32])
    }

    #[tokio::test]
    async fn every_problem_of_the_form_is_named_by_its_field_at_once() {
        let fields = AccountFields {
            name: " ".into(),
            roles: vec!["engineer".into(), "boss".into()],
            password: Some("short".into()),
            badge: None,
            pin: Some("12ab".into()),
        };
        let problems = fields.read(&key()).await.unwrap_err();
        let fields: Vec<&str> = problems
            .iter()
            .filter_map(|p| p.split(':').next())
            .collect();
        assert_eq!(fields, ["name", "roles", "password", "pin"], "{problems:?}");
        assert!(problems[1].contains("'boss' is not a role"), "{problems:?}");
    }

    #[tokio::test]
    async fn an_operator_with_a_badge_and_pin_is_stored_hashed() {
        let fields = AccountFields {
            name: "Nora Novice".into(),
            roles: vec!["operator".into()],
            badge: Some("0004521337".into()),
            pin: Some("4711".into()),
            ..AccountFields::default()
        };
        let new = fields.read(&key()).await.unwrap();
        assert_eq!(new.roles, Roles::of([Role::Operator]));
        assert_eq!(new.badge, Some(key().hash("0004521337")));
        assert_eq!(new.pin, Some(key().hash("4711")));
        assert_eq!(new.password_hash, None);
    }

    #[tokio::test]
    async fn an_account_without_a_role_is_refused() {
        let fields = AccountFields {
            name: "Sam".into(),
            ..AccountFields::default()
        };
        let problems = fields.read(&key()).await.unwrap_err();
        assert_eq!(problems, ["roles: give the account at least one role"]);
    }
}
