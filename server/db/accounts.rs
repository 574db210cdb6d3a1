//! Accounts: a name, roles, whether it is disabled, and the operator profile (`operators`)
//! an account with the role operator has, which runs and levels hang off. What an account
//! signs in with is `credentials`'. Every change writes its audit row in the same
//! transaction.

use sqlx::{AssertSqlSafe, FromRow, SqliteConnection};

use super::audit::{self, Action, Author};
use super::{Db, now_ms};
use crate::auth::credentials::CodeKind;
use crate::auth::new_account::NewAccount;
use crate::auth::role::{Role, Roles};

/// An account as the pages and the command line show it; never its hash.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Account {
    pub id: i64,
    pub name: String,
    pub roles: Roles,
    pub disabled: bool,
    pub has_password: bool,
    pub has_badge: bool,
    pub has_pin: bool,
    /// The operator profile, for an account that has (or had) the role operator.
    pub operator: Option<i64>,
    /// ms.
    pub created_at: i64,
}

#[derive(FromRow)]
pub(super) struct AccountRow {
    id: i64,
    name: String,
    password_hash: Option<String>,
    disabled_at: Option<i64>,
    created_at: i64,
    roles: Option<String>,
    has_badge: bool,
    has_pin: bool,
    operator_id: Option<i64>,
}

impl AccountRow {
    pub(super) fn account(self) -> (Account, Option<String>) {
        let account = Account {
            id: self.id,
            name: self.name,
            roles: Roles::from_list(self.roles.as_deref().unwrap_or_default()),
            disabled: self.disabled_at.is_some(),
            has_password: self.password_hash.is_some(),
            has_badge: self.has_badge,
            has_pin: self.has_pin,
            operator: self.operator_id,
            created_at: self.created_at,
        };
        (account, self.password_hash)
    }
}

// Joined with constant tails only (`AssertSqlSafe`); every value is bound.
pub(super) const SELECT: &str = "SELECT a.id, a.name, a.password_hash, a.disabled_at, a.created_at,
    (SELECT group_concat(role) FROM account_roles r WHERE r.account_id = a.id) AS roles,
    EXISTS (SELECT 1 FROM sign_in_codes c WHERE c.account_id = a.id AND c.kind = 'badge')
        AS has_badge,
    EXISTS (SELECT 1 FROM sign_in_codes c WHERE c.account_id = a.id AND c.kind = 'pin')
        AS has_pin,
    (SELECT o.id FROM operators o WHERE o.account_id = a.id) AS operator_id
    FROM accounts a";

/// Why a change to an account was refused; each message names its field.
#[derive(Debug, thiserror::Error)]
pub enum AccountError {
    #[error("name: there is already an account named '{0}'")]
    NameTaken(String),
    #[error("{}: this {} is already in use; choose another", .0.name(), .0.label())]
    CodeTaken(CodeKind),
    #[error("{}: only an operator signs in by {}; give the account the role operator", .0.name(), .0.label())]
    NotAnOperator(CodeKind),
    #[error("roles: give the account at least one role")]
    NoRole,
    #[error("roles: '{0}' is the last admin; make another admin first")]
    LastAdmin(String),
    #[error("there is no account named '{0}'")]
    NoSuchName(String),
    #[error("there is no account {0}")]
    NoSuchAccount(i64),
    #[error("database: {0}")]
    Database(#[from] sqlx::Error),
}

pub(super) fn unique_violation(err: &sqlx::Error) -> bool {
    err.as_database_error()
        .is_some_and(|e| e.is_unique_violation())
}

impl Db {
    pub async fn accounts(&self) -> Result<Vec<Account>, sqlx::Error> {
        let rows: Vec<AccountRow> =
            sqlx::query_as(AssertSqlSafe(format!("{SELECT} ORDER BY a.name")))
                .fetch_all(&self.pool)
                .await?;
        Ok(rows.into_iter().map(|r| r.account().0).collect())
    }

    pub async fn account(&self, id: i64) -> Result<Option<Account>, sqlx::Error> {
        let row: Option<AccountRow> =
            sqlx::query_as(AssertSqlSafe(format!("{SELECT} WHERE a.id = ?")))
                .bind(id)
                .fetch_optional(&self.pool)
                .await?;
        Ok(row.map(|r| r.account().0))
    }

    /// The account a name names (in any case), with its password hash, for signing in.
    pub async fn account_named(
        &self,
        name: &str,
    ) -> Result<Option<(Account, Option<String>)>, sqlx::Error> {
        let row: Option<AccountRow> =
            sqlx::query_as(AssertSqlSafe(format!("{SELECT} WHERE a.name = ?")))
                .bind(name.trim())
                .fetch_optional(&self.pool)
                .await?;
        Ok(row.map(AccountRow::account))
    }

    /// Adds an account (with its operator profile when it is an operator); its id.
    pub async fn add_account(&self, new: &NewAccount, by: &Author) -> Result<i64, AccountError> {
        if new.roles.is_empty() {
            return Err(AccountError::NoRole);
        }
        let operator = new.roles.holds(Role::Operator);
        for (code, kind) in [(&new.badge, CodeKind::Badge), (&new.pin, CodeKind::Pin)] {
            if code.is_some() && !operator {
                return Err(AccountError::NotAnOperator(kind));
            }
        }
        let name = new.name.as_str();
        let mut tx = self.begin_write().await?;
        let inserted: Result<(i64,), sqlx::Error> = sqlx::query_as(
            "INSERT INTO accounts (name, password_hash, created_at) VALUES (?, ?, ?) RETURNING id",
        )
        .bind(name)
        .bind(&new.password_hash)
        .bind(now_ms())
        .fetch_one(&mut *tx)
        .await;
        let id = match inserted {
            Ok((id,)) => id,
            Err(err) if unique_violation(&err) => {
                return Err(AccountError::NameTaken(name.to_string()));
            }
            Err(err) => return Err(err.into()),
        };
        write_roles(&mut tx, id, name, new.roles).await?;
        for (code, kind) in [(&new.badge, CodeKind::Badge), (&new.pin, CodeKind::Pin)] {
            if let Some(hash) = code {
                super::credentials::write_code(&mut tx, id, kind, hash).await?;
            }
        }
        let details = serde_json::json!({
            "roles": new.roles.iter().map(Role::name).collect::<Vec<_>>(),
            "password": new.password_hash.is_some(),
            "badge": new.badge.is_some(),
            "pin": new.pin.is_some(),
        });
        audit::record(&mut tx, by, Action::AccountCreated, name, details).await?;
        tx.commit().await?;
        Ok(id)
    }

    /// Replaces an account's roles; the last admin keeps the role admin.
    pub async fn set_roles(&self, id: i64, roles: Roles, by: &Author) -> Result<(), AccountError> {
        if roles.is_empty() {
            return Err(AccountError::NoRole);
        }
        let mut tx = self.begin_write().await?;
        let name = account_name(&mut tx, id).await?;
        if !roles.holds(Role::Admin) {
            last_admin_stays(&mut tx, id, &name).await?;
        }
        sqlx::query("DELETE FROM account_roles WHERE account_id = ?")
            .bind(id)
            .execute(&mut *tx)
            .await?;
        write_roles(&mut tx, id, &name, roles).await?;
        let details =
            serde_json::json!({ "roles": roles.iter().map(Role::name).collect::<Vec<_>>() });
        audit::record(&mut tx, by, Action::AccountRoles, &name, details).await?;
        tx.commit().await?;
        Ok(())
    }

    /// Disables (its sessions end at once) or enables an account; the last admin stays.
    pub async fn set_disabled(
        &self,
        id: i64,
        disabled: bool,
        by: &Author,
    ) -> Result<(), AccountError> {
        let mut tx = self.begin_write().await?;
        let name = account_name(&mut tx, id).await?;
        if disabled {
            last_admin_stays(&mut tx, id, &name).await?;
            sqlx::query("DELETE FROM sessions WHERE account_id = ?")
                .bind(id)
                .execute(&mut *tx)
                .await?;
        }
        sqlx::query("UPDATE accounts SET disabled_at = ? WHERE id = ?")
            .bind(disabled.then(now_ms))
            .bind(id)
            .execute(&mut *tx)
            .await?;
        let action = if disabled {
            Action::AccountDisabled
        } else {
            Action::AccountEnabled
        };
        audit::record(&mut tx, by, action, &name, serde_json::json!({})).await?;
        tx.commit().await?;
        Ok(())
    }
}

pub(super) async fn account_name(
    conn: &mut SqliteConnection,
    id: i64,
) -> Result<String, AccountError> {
    let row: Option<(String,)> = sqlx::query_as("SELECT name FROM accounts WHERE id = ?")
        .bind(id)
        .fetch_optional(&mut *conn)
        .await?;
    row.map(|(n,)| n).ok_or(AccountError::NoSuchAccount(id))
}

/// Refuses to take admin away from the last enabled admin.
async fn last_admin_stays(
    conn: &mut SqliteConnection,
    id: i64,
    name: &str,
) -> Result<(), AccountError> {
    let (others,): (i64,) = sqlx::query_as(
        "SELECT COUNT(*) FROM account_roles r JOIN accounts a ON a.id = r.account_id
         WHERE r.role = 'admin' AND a.disabled_at IS NULL AND a.id != ?",
    )
    .bind(id)
    .fetch_one(&mut *conn)
    .await?;
    let (is_admin,): (bool,) = sqlx::query_as(
        "SELECT EXISTS (SELECT 1 FROM account_roles WHERE account_id = ? AND role = 'admin')",
    )
    .bind(id)
    .fetch_one(&mut *conn)
    .await?;
    if is_admin && others == 0 {
        return Err(AccountError::LastAdmin(name.to_string()));
    }
    Ok(())
}

/// Writes the roles; an operator gets a profile of their name (kept if they had one).
async fn write_roles(
    conn: &mut SqliteConnection,
    id: i64,
    name: &str,
    roles: Roles,
) -> Result<(), AccountError> {
    for role in roles.iter() {
        sqlx::query("INSERT INTO account_roles (account_id, role) VALUES (?, ?)")
            .bind(id)
            .bind(role.name())
            .execute(&mut *conn)
            .await?;
    }
    if roles.holds(Role::Operator) {
        let inserted = sqlx::query(
            "INSERT INTO operators (name, account_id) SELECT ?, ?
             WHERE NOT EXISTS (SELECT 1 FROM operators WHERE account_id = ?)",
        )
        .bind(name)
        .bind(id)
        .bind(id)
        .execute(&mut *conn)
        .await;
        match inserted {
            Ok(_) => {}
            // An operator profile of that name without an account cannot be: the accounts
            // migration gave each one.
            Err(err) if unique_violation(&err) => {
                return Err(AccountError::NameTaken(name.to_string()));
            }
            Err(err) => return Err(err.into()),
        }
    }
    Ok(())
}
