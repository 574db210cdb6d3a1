//! The server's settings, and the one place their defaults are written. Every setting has a
//! key in `tandem.toml` and an environment variable, the common ones a flag of `tandem
//! serve` too, and any key can be given as `--set KEY=VALUE`. A later source overrides an
//! earlier one: the defaults here, then the file, then the environment, then the flags
//! ([`load`] reads them). [`KEYS`] is the list of them all, with how each value is read and
//! checked; docs/settings.md documents each one (a test holds the two together).

mod access;
mod load;
mod mqtt;
mod plant_clock;
mod values;

use std::path::PathBuf;
use std::time::Duration;

pub use load::{Flag, Sources, load};

use values::{count, number, seconds, text, yes_or_no};

use crate::auth::settings::AccessSettings;
use crate::cell::CellSettings;
use crate::core::expertise::Rule;
use crate::floor::clock::PlantClock;
use crate::plant::settings::MqttSettings;

/// What the server runs with.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Address to listen on, e.g. 127.0.0.1:8080 (port 0: any free port).
    pub bind: String,
    /// sqlx SQLite URL, e.g. sqlite://tandem.db.
    pub database: String,
    /// Where to serve `/static/` from; `None` serves the files built into the binary.
    pub static_dir: Option<PathBuf>,
    /// How often heartbeats go out to stations and robots (see [`Settings::silence`]).
    pub heartbeat: Duration,
    /// Also run the simulated Panda against this server.
    pub with_panda: bool,
    /// Factor on the in-process Panda's nominal durations.
    pub panda_speed: f64,
    /// How long a new instruction shows on the station before its Done counts (a double
    /// tap must not confirm a step nobody saw).
    pub confirm_after: Duration,
    pub cell: CellSettings,
    pub heavy_work: HeavyWork,
    /// Sessions, stations, cookies, the proxy in front, sign-in limits (docs/security.md).
    pub access: AccessSettings,
    /// The plant's MQTT broker, off by default (docs/integration.md).
    pub mqtt: MqttSettings,
    /// The plant's time zone and shift hours (docs/floor.md).
    pub clock: PlantClock,
}

/// How the pages' heavy work (a drawing's layout, a trial, a diff, a run's replay, a cost
/// table) shares the machine: it runs off the threads that serve the sockets, this many
/// pages at once; a page that waits longer than `wait` for its turn is answered "busy".
#[derive(Debug, Clone, PartialEq)]
pub struct HeavyWork {
    pub at_once: usize,
    pub wait: Duration,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            bind: "127.0.0.1:8080".to_string(),
            database: "sqlite://tandem.db".to_string(),
            static_dir: None,
            heartbeat: Duration::from_secs(5),
            with_panda: false,
            panda_speed: 1.0,
            confirm_after: Duration::from_millis(700),
            cell: CellSettings {
                robot_grace: CellSettings::ROBOT_GRACE,
                // The rule's numbers are the core's, where docs/expertise.md explains them.
                rule: Rule::default(),
                topics: None,
            },
            heavy_work: HeavyWork {
                at_once: 2,
                wait: Duration::from_secs(10),
            },
            access: AccessSettings::default(),
            mqtt: MqttSettings::default(),
            clock: PlantClock::default(),
        }
    }
}

/// Heartbeats a peer may miss before it counts as gone.
const SILENT_BEATS: u32 = 3;

impl Settings {
    /// How long a robot or a station may be silent before its connection counts as gone.
    pub fn silence(&self) -> Duration {
        self.heartbeat * SILENT_BEATS
    }
}

/// One setting: its key in `tandem.toml` (a section and a name: `expertise.tolerance`), its
/// environment variable, and how a value written as text is checked and stored.
pub struct Key {
    pub name: &'static str,
    pub env: &'static str,
    set: fn(&mut Settings, &str) -> Result<(), String>,
}

impl Key {
    /// Stores `value` for this key, or says what is wrong with it.
    pub fn set(&self, settings: &mut Settings, value: &str) -> Result<(), String> {
        (self.set)(settings, value.trim())
    }
}

/// The key called `name`.
pub fn key(name: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.name == name)
}

/// Every setting.
pub(crate) const KEYS: &[Key] = &[
    Key {
        name: "bind",
        env: "TANDEM_BIND",
        set: |s, v| {
            s.bind = text(v)?;
            Ok(())
        },
    },
    Key {
        name: "database",
        env: "DATABASE_URL",
        set: |s, v| {
            s.database = text(v)?;
            Ok(())
        },
    },
    Key {
        name: "static_dir",
        env: "TANDEM_STATIC_DIR",
        set: |s, v| {
            s.static_dir = (!v.is_empty()).then(|| PathBuf::from(v));
            Ok(())
        },
    },
    Key {
        name: "heartbeat_s",
        env: "TANDEM_HEARTBEAT_S",
        set: |s, v| {
            s.heartbeat = seconds(v, 0.05)?;
            Ok(())
        },
    },
    Key {
        name: "with_panda",
        env: "TANDEM_WITH_PANDA",
        set: |s, v| {
            s.with_panda = yes_or_no(v)?;
            Ok(())
        },
    },
    Key {
        name: "panda_speed",
        env: "TANDEM_PANDA_SPEED",
        set: |s, v| {
            s.panda_speed = number(v, 0.0, f64::MAX)?;
            Ok(())
        },
    },
    Key {
        name: "station.confirm_after_s",
        env: "TANDEM_STATION_CONFIRM_AFTER_S",
        set: |s, v| {
            s.confirm_after = seconds(v, 0.0)?;
            Ok(())
        },
    },
    Key {
        name: "cell.robot_grace_s",
        env: "TANDEM_ROBOT_GRACE_S",
        set: |s, v| {
            s.cell.robot_grace = seconds(v, 0.0)?;
            Ok(())
        },
    },
    Key {
        name: "heavy_work.at_once",
        env: "TANDEM_HEAVY_WORK_AT_ONCE",
        set: |s, v| {
            s.heavy_work.at_once = count(v)?;
            Ok(())
        },
    },
    Key {
        name: "heavy_work.wait_s",
        env: "TANDEM_HEAVY_WORK_WAIT_S",
        set: |s, v| {
            s.heavy_work.wait = seconds(v, 0.0)?;
            Ok(())
        },
    },
    Key {
        name: "expertise.promote_after",
        env: "TANDEM_EXPERTISE_PROMOTE_AFTER",
        set: |s, v| {
            s.cell.rule.promote_after = count(v)?;
            Ok(())
        },
    },
    Key {
        name: "expertise.tolerance",
        env: "TANDEM_EXPERTISE_TOLERANCE",
        set: |s, v| {
            s.cell.rule.tolerance = number(v, 0.0, f64::MAX)?;
            Ok(())
        },
    },
    Key {
        name: "expertise.demote_failures",
        env: "TANDEM_EXPERTISE_DEMOTE_FAILURES",
        set: |s, v| {
            s.cell.rule.demote_failures = count(v)?;
            Ok(())
        },
    },
    Key {
        name: "expertise.demote_window",
        env: "TANDEM_EXPERTISE_DEMOTE_WINDOW",
        set: |s, v| {
            s.cell.rule.demote_window = count(v)?;
            Ok(())
        },
    },
    Key {
        name: "expertise.stale_days",
        env: "TANDEM_EXPERTISE_STALE_DAYS",
        set: |s, v| {
            s.cell.rule.stale_days = number(v, 0.0, f64::MAX)?;
            Ok(())
        },
    },
    access::SESSION_IDLE,
    access::STATION_IDLE,
    access::STATION_WARNING,
    access::SECURE_COOKIES,
    access::PUBLIC_URL,
    access::TRUSTED_PROXY,
    access::ENROLMENT_LINK,
    access::ACCOUNT_FAILURES,
    access::ADDRESS_FAILURES,
    access::STATION_FAILURES,
    access::FAILURE_WINDOW,
    mqtt::URL,
    mqtt::PREFIX,
    mqtt::CLIENT_ID,
    mqtt::USERNAME,
    mqtt::PASSWORD,
    mqtt::RETRY_MAX,
    plant_clock::TIME_ZONE,
    plant_clock::SHIFTS,
];
