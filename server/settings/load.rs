//! Reading the settings from their sources, each over the one before: the defaults, the
//! settings file, the environment, the flags. The file is the one `--config` or
//! `TANDEM_CONFIG` names (it must exist), else `tandem.toml` in the folder the server
//! starts in, if there is one. A key nobody knows, or a value that does not read, stops the
//! start with a message naming where it was written (the file, the variable, the flag) and
//! the key.

use std::path::{Path, PathBuf};

use super::{KEYS, Settings, key};

/// The environment variable that names the settings file.
pub(super) const CONFIG_ENV: &str = "TANDEM_CONFIG";

/// The settings file read when none is named, if it exists.
pub(super) const DEFAULT_FILE: &str = "tandem.toml";

/// A setting given on the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct Flag {
    /// As the person wrote it, for messages: `--bind`, `--set heartbeat_s`.
    pub written: String,
    pub key: String,
    pub value: String,
}

/// Where settings come from, besides their defaults.
pub struct Sources<'a> {
    /// The settings file named by `--config`.
    pub config: Option<PathBuf>,
    /// The environment (`std::env::var` in the server; a table in tests).
    pub env: &'a dyn Fn(&str) -> Option<String>,
    /// The command line's settings, in the order given.
    pub flags: Vec<Flag>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SettingsError {
    #[error("{0}: cannot read the settings file: {1}")]
    Read(String, String),
    #[error("{0}: {1}")]
    Syntax(String, String),
    #[error("{place}: '{key}' is not a setting; the settings are {}", known())]
    Unknown { place: String, key: String },
    #[error("{place}: {key}: {problem}")]
    Bad {
        place: String,
        key: String,
        problem: String,
    },
}

fn known() -> String {
    KEYS.iter().map(|k| k.name).collect::<Vec<_>>().join(", ")
}

/// The settings the sources give, over the defaults.
pub fn load(sources: &Sources) -> Result<Settings, SettingsError> {
    let mut settings = Settings::default();
    let named = sources
        .config
        .clone()
        .or_else(|| (sources.env)(CONFIG_ENV).map(PathBuf::from));
    let file = named.or_else(|| {
        let default = PathBuf::from(DEFAULT_FILE);
        default.exists().then_some(default)
    });
    if let Some(path) = file {
        read_file(&mut settings, &path)?;
    }
    for key in KEYS {
        if let Some(value) = (sources.env)(key.env) {
            key.set(&mut settings, &value)
                .map_err(|problem| SettingsError::Bad {
                    place: key.env.to_string(),
                    key: key.name.to_string(),
                    problem,
                })?;
        }
    }
    for flag in &sources.flags {
        set(&mut settings, &flag.written, &flag.key, &flag.value)?;
    }
    Ok(settings)
}

fn set(settings: &mut Settings, place: &str, name: &str, value: &str) -> Result<(), SettingsError> {
    let key = key(name).ok_or_else(|| SettingsError::Unknown {
        place: place.to_string(),
        key: name.to_string(),
    })?;
    key.set(settings, value)
        .map_err(|problem| SettingsError::Bad {
            place: place.to_string(),
            key: name.to_string(),
            problem,
        })
}

/// Applies a settings file: top-level keys and one level of sections (`[expertise]`).
fn read_file(settings: &mut Settings, path: &Path) -> Result<(), SettingsError> {
    let place = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|err| SettingsError::Read(place.clone(), err.to_string()))?;
    let table: toml::Table = toml::from_str(&text)
        .map_err(|err| SettingsError::Syntax(place.clone(), err.to_string().trim().to_string()))?;
    for (name, value) in &table {
        match value {
            toml::Value::Table(section) => {
                for (inner, value) in section {
                    let name = format!("{name}.{inner}");
                    set(settings, &place, &name, &value_text(&place, &name, value)?)?;
                }
            }
            value => set(settings, &place, name, &value_text(&place, name, value)?)?,
        }
    }
    Ok(())
}

/// A TOML value as the text every source gives its values in.
fn value_text(place: &str, name: &str, value: &toml::Value) -> Result<String, SettingsError> {
    match value {
        toml::Value::String(text) => Ok(text.clone()),
        toml::Value::Integer(n) => Ok(n.to_string()),
        toml::Value::Float(x) => Ok(x.to_string()),
        toml::Value::Boolean(b) => Ok(b.to_string()),
        _ => Err(SettingsError::Bad {
            place: place.to_string(),
            key: name.to_string(),
            problem: "give one value: text, a number, or true or false".to_string(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;

    fn file(text: &str) -> tempfile::NamedTempFile {
        let file = tempfile::NamedTempFile::new().expect("a temp file");
        std::fs::write(file.path(), text).expect("written");
        file
    }

    fn from(
        config: Option<&Path>,
        env: &[(&str, &str)],
        flags: &[(&str, &str, &str)],
    ) -> Result<Settings, SettingsError> {
        let env: Vec<(String, String)> = env
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        let lookup = move |name: &str| env.iter().find(|(k, _)| k == name).map(|(_, v)| v.clone());
        load(&Sources {
            config: config.map(Path::to_path_buf),
            env: &lookup,
            flags: flags
                .iter()
                .map(|(written, key, value)| Flag {
                    written: written.to_string(),
                    key: key.to_string(),
                    value: value.to_string(),
                })
                .collect(),
        })
    }

    #[test]
    fn the_file_overrides_the_defaults_the_environment_the_file_and_a_flag_them_all() {
        let toml = file(
            "bind = \"0.0.0.0:9000\"\nheartbeat_s = 2\n[cell]\nrobot_grace_s = 4.5\n[expertise]\npromote_after = 3\n",
        );
        let s = from(Some(toml.path()), &[], &[]).expect("settings");
        assert_eq!(s.bind, "0.0.0.0:9000");
        assert_eq!(s.heartbeat, Duration::from_secs(2));
        assert_eq!(s.cell.robot_grace, Duration::from_millis(4500));
        assert_eq!(s.cell.rule.promote_after, 3);
        assert_eq!(
            s.database,
            Settings::default().database,
            "the rest as default"
        );

        let env = [
            ("TANDEM_BIND", "127.0.0.1:9001"),
            ("TANDEM_HEARTBEAT_S", "1"),
        ];
        let s = from(Some(toml.path()), &env, &[]).expect("settings");
        assert_eq!(
            (s.bind.as_str(), s.heartbeat),
            ("127.0.0.1:9001", Duration::from_secs(1))
        );

        let flags = [("--bind", "bind", "127.0.0.1:9002")];
        let s = from(Some(toml.path()), &env, &flags).expect("settings");
        assert_eq!(s.bind, "127.0.0.1:9002");
        assert_eq!(
            s.heartbeat,
            Duration::from_secs(1),
            "the environment's still"
        );
    }

    #[test]
    fn the_file_may_be_named_in_the_environment_and_a_named_file_must_exist() {
        let toml = file("database = \"sqlite://elsewhere.db\"\n");
        let named = toml.path().display().to_string();
        let s = from(None, &[("TANDEM_CONFIG", &named)], &[]).expect("settings");
        assert_eq!(s.database, "sqlite://elsewhere.db");
        let missing = Path::new("/nonexistent/tandem.toml");
        let err = from(Some(missing), &[], &[]).expect_err("no such file");
        assert!(matches!(err, SettingsError::Read(..)), "{err}");
    }

    #[test]
    fn an_unknown_key_is_refused_with_its_name_and_where_it_was_written() {
        let toml = file("[expertise]\npromote_afterr = 3\n");
        let err = from(Some(toml.path()), &[], &[]).expect_err("unknown");
        let text = err.to_string();
        assert!(
            text.starts_with(&toml.path().display().to_string()),
            "{text}"
        );
        assert!(
            text.contains("'expertise.promote_afterr' is not a setting"),
            "{text}"
        );
        assert!(
            text.contains("expertise.promote_after,"),
            "the settings named: {text}"
        );
        let err = from(None, &[], &[("--set colour", "colour", "red")]).expect_err("unknown");
        assert!(
            err.to_string().starts_with("--set colour: 'colour' is not"),
            "{err}"
        );
    }

    #[test]
    fn a_bad_value_is_refused_with_its_key() {
        let toml = file("heartbeat_s = \"fast\"\n");
        let err = from(Some(toml.path()), &[], &[]).expect_err("bad");
        assert!(
            err.to_string().ends_with(
                "heartbeat_s: 'fast' is not a number of seconds from 0.05 to 604800 (a week)"
            ),
            "{err}"
        );
        let err = from(None, &[("TANDEM_ROBOT_GRACE_S", "-1")], &[]).expect_err("bad");
        assert!(
            err.to_string()
                .starts_with("TANDEM_ROBOT_GRACE_S: cell.robot_grace_s: '-1'"),
            "{err}"
        );
        let err = from(None, &[], &[("--panda-speed", "panda_speed", "NaN")]).expect_err("bad");
        assert!(
            err.to_string().starts_with("--panda-speed: panda_speed:"),
            "{err}"
        );
        let toml = file("with_panda = [true]\n");
        let err = from(Some(toml.path()), &[], &[]).expect_err("bad");
        assert!(
            err.to_string()
                .ends_with("with_panda: give one value: text, a number, or true or false"),
            "{err}"
        );
        let toml = file("bind = \n");
        let err = from(Some(toml.path()), &[], &[]).expect_err("bad");
        assert!(matches!(err, SettingsError::Syntax(..)), "{err}");
        assert!(err.to_string().contains("line 1"), "{err}");
    }

    #[test]
    fn the_example_file_writes_out_every_setting_at_its_default() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/tandem.toml");
        let s = from(Some(&path), &[], &[]).expect("the example reads");
        assert_eq!(format!("{s:?}"), format!("{:?}", Settings::default()));
        let text = std::fs::read_to_string(&path).expect("the example");
        let mut written = Vec::new();
        for (name, value) in toml::from_str::<toml::Table>(&text).expect("TOML") {
            match value {
                toml::Value::Table(section) => {
                    written.extend(section.keys().map(|k| format!("{name}.{k}")))
                }
                _ => written.push(name),
            }
        }
        // The settings whose default is none are shown commented out.
        let unset = [
            "static_dir",
            "access.public_url",
            "access.trusted_proxy",
            "mqtt.url",
            "mqtt.username",
            "mqtt.password",
            "plant.time_zone",
        ];
        let mut expected: Vec<String> = KEYS
            .iter()
            .map(|k| k.name.to_string())
            .filter(|k| !unset.contains(&k.as_str()))
            .collect();
        written.sort();
        expected.sort();
        assert_eq!(written, expected);
        for key in ["static_dir", "public_url", "trusted_proxy"] {
            assert!(text.contains(&format!("# {key} = ")), "{key} is shown");
        }
    }

    #[test]
    fn the_settings_page_documents_every_key_and_its_variable() {
        let page = include_str!("../../docs/settings.md");
        for key in KEYS {
            let row = format!("| `{}` | `{}` |", key.name, key.env);
            assert!(
                page.contains(&row),
                "docs/settings.md has no row starting {row}"
            );
        }
    }
}
