//! The way in: a password sign-in (engineers, supervisors, admins), a badge or PIN sign-in
//! at an enrolled station (operators), and the session each leaves behind, checked on every
//! request. Failed attempts are counted per account name, per client address and per
//! station (`auth::limiter`); a wrong name and a wrong password get the same answer, and
//! take as long, so nobody learns which names exist.

use std::net::IpAddr;
use std::sync::Arc;
use std::time::Instant;

use crate::auth::credentials::{station_input, verify_password};
use crate::auth::limiter::{Limiter, minutes};
use crate::auth::secret::{SignInKey, new_token, presented_hash, token_hash};
use crate::auth::settings::AccessSettings;
use crate::db::accounts::Account;
use crate::db::sessions::Signed;
use crate::db::stations::StationRow;
use crate::db::{Db, now_ms};

/// Why a sign-in was refused, in the words the person is shown.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub(crate) enum Refusal {
    #[error("The name or password is wrong.")]
    Password,
    #[error("That badge or PIN is not known here.")]
    Code,
    #[error("Too many attempts; try again in {0} minutes.")]
    TooMany(u64),
    #[error("The sign-in could not be checked; try again. (The error was logged.)")]
    Broken,
}

/// A new session: the token for the cookie (shown to nobody else).
#[derive(Debug, Clone)]
pub(crate) struct NewSession {
    pub token: String,
}

#[derive(Debug, Clone)]
pub(crate) struct Gate {
    inner: Arc<Inner>,
}

#[derive(Debug)]
struct Inner {
    db: Db,
    key: SignInKey,
    settings: AccessSettings,
    accounts: Limiter,
    addresses: Limiter,
    stations: Limiter,
}

/// A session is marked used at most this often: the mark rides with the event log's
/// writer's next commit, but a write per request would still be a row per request.
const TOUCH_EVERY_MS: i64 = 60_000;

impl Gate {
    pub(crate) async fn new(db: &Db, settings: &AccessSettings) -> Result<Gate, sqlx::Error> {
        let key = db.sign_in_key().await?;
        Ok(Gate {
            inner: Arc::new(Inner {
                db: db.clone(),
                key,
                accounts: Limiter::new(settings.account_limit),
                addresses: Limiter::new(settings.address_limit),
                stations: Limiter::new(settings.station_limit),
                settings: settings.clone(),
            }),
        })
    }

    pub(crate) fn settings(&self) -> &AccessSettings {
        &self.inner.settings
    }

    pub(crate) fn key(&self) -> &SignInKey {
        &self.inner.key
    }

    /// Signs a person in with name and password.
    pub(crate) async fn password(
        &self,
        name: &str,
        password: &str,
        from: IpAddr,
    ) -> Result<NewSession, Refusal> {
        let account = self.check_password(name, password, from).await?;
        tracing::info!(account = %account.name, %from, "signed in");
        self.open(account.id, None).await
    }

    /// Checks a name and password under the same limits as a sign-in (a person confirming
    /// their password before changing it, too) without opening a session.
    pub(crate) async fn check_password(
        &self,
        name: &str,
        password: &str,
        from: IpAddr,
    ) -> Result<Account, Refusal> {
        let me = &self.inner;
        let now = Instant::now();
        let account_key = name.trim().to_lowercase();
        let address_key = from.to_string();
        for (limiter, key) in [(&me.accounts, &account_key), (&me.addresses, &address_key)] {
            limiter
                .check(key, now)
                .map_err(|wait| Refusal::TooMany(minutes(wait)))?;
        }
        let found = me.db.account_named(name).await.map_err(broken)?;
        let (account, hash) = match found {
            Some((account, hash)) if !account.disabled => (Some(account), hash),
            _ => (None, None),
        };
        let right = verify_password(password, hash).await.map_err(broken)?;
        let Some(account) = account.filter(|_| right) else {
            me.accounts.fail(&account_key, now);
            me.addresses.fail(&address_key, now);
            tracing::warn!(%from, "a password sign-in failed");
            return Err(Refusal::Password);
        };
        me.accounts.clear(&account_key);
        Ok(account)
    }

    /// Signs an operator in at a station with what its one field was given.
    pub(crate) async fn badge_or_pin(
        &self,
        station: &StationRow,
        input: &str,
        from: IpAddr,
    ) -> Result<NewSession, Refusal> {
        let me = &self.inner;
        let now = Instant::now();
        let station_key = station.id.to_string();
        let address_key = from.to_string();
        for (limiter, key) in [(&me.stations, &station_key), (&me.addresses, &address_key)] {
            limiter
                .check(key, now)
                .map_err(|wait| Refusal::TooMany(minutes(wait)))?;
        }
        let operator = match station_input(input) {
            Some(code) => me
                .db
                .operator_by_code(&me.key.hash(code))
                .await
                .map_err(broken)?,
            None => None,
        };
        let Some(operator) = operator else {
            me.stations.fail(&station_key, now);
            me.addresses.fail(&address_key, now);
            tracing::warn!(station = station.id, %from, "a badge or PIN sign-in failed");
            return Err(Refusal::Code);
        };
        tracing::info!(account = %operator.name, station = station.id, "signed in at a station");
        self.open(operator.id, Some(station.id)).await
    }

    async fn open(&self, account: i64, station: Option<i64>) -> Result<NewSession, Refusal> {
        let token = new_token();
        let hash = token_hash(&token);
        let db = &self.inner.db;
        // Sessions nobody came back to are forgotten when someone signs in.
        let settings = &self.inner.settings;
        let ago = |idle: std::time::Duration| {
            now_ms() - i64::try_from(idle.as_millis()).unwrap_or(i64::MAX / 2)
        };
        let (web, at_station) = (
            ago(settings.session_idle),
            ago(settings.station_idle.sign_out_after),
        );
        db.purge_sessions(web, at_station).await.map_err(broken)?;
        db.create_session(&hash, account, station)
            .await
            .map_err(broken)?;
        Ok(NewSession { token })
    }

    /// Who a session cookie's token speaks for, if it is still fresh; a stale one is
    /// deleted. Marks it used now and then.
    pub(crate) async fn session(&self, token: &str) -> Result<Option<Signed>, sqlx::Error> {
        let Some(hash) = presented_hash(token) else {
            return Ok(None);
        };
        let db = &self.inner.db;
        let Some(signed) = db.session(&hash).await? else {
            return Ok(None);
        };
        let idle = match signed.station {
            Some(_) => self.inner.settings.station_idle.sign_out_after,
            None => self.inner.settings.session_idle,
        };
        let now = now_ms();
        let unused = now - signed.last_seen_at;
        if unused > i64::try_from(idle.as_millis()).unwrap_or(i64::MAX) {
            db.end_session(&hash).await?;
            return Ok(None);
        }
        if unused > TOUCH_EVERY_MS {
            db.touch_session(&hash);
        }
        Ok(Some(signed))
    }

    /// Marks a session used now (an operator's action at a station), with the writer's
    /// next commit: nobody waits for it.
    pub(crate) fn touch(&self, token: &str) {
        if let Some(hash) = presented_hash(token) {
            self.inner.db.touch_session(&hash);
        }
    }

    /// Signing out: the session is gone.
    pub(crate) async fn sign_out(&self, token: &str) -> Result<(), sqlx::Error> {
        match presented_hash(token) {
            Some(hash) => self.inner.db.end_session(&hash).await,
            None => Ok(()),
        }
    }
}

fn broken(err: impl std::fmt::Display) -> Refusal {
    tracing::error!(%err, "a sign-in could not be checked");
    Refusal::Broken
}
