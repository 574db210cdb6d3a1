//! The settings of the plant's MQTT broker (docs/integration.md): its address, the topic prefix,
//! the client id and credentials, how long to wait at most between attempts to reach it.

use super::Key;
use super::values::{seconds, text};
use crate::plant::settings::{Broker, check_prefix};

pub(super) const URL: Key = Key {
    name: "mqtt.url",
    env: "TANDEM_MQTT",
    set: |s, v| {
        s.mqtt.broker = if v.is_empty() {
            None
        } else {
            Some(Broker::parse(v)?)
        };
        s.cell.topics = s.mqtt.topics();
        Ok(())
    },
};

pub(super) const PREFIX: Key = Key {
    name: "mqtt.prefix",
    env: "TANDEM_MQTT_PREFIX",
    set: |s, v| {
        s.mqtt.prefix = check_prefix(v)?;
        s.cell.topics = s.mqtt.topics();
        Ok(())
    },
};

pub(super) const CLIENT_ID: Key = Key {
    name: "mqtt.client_id",
    env: "TANDEM_MQTT_CLIENT_ID",
    set: |s, v| {
        s.mqtt.client_id = text(v)?;
        Ok(())
    },
};

pub(super) const USERNAME: Key = Key {
    name: "mqtt.username",
    env: "TANDEM_MQTT_USERNAME",
    set: |s, v| {
        s.mqtt.username = (!v.is_empty()).then(|| v.to_string());
        Ok(())
    },
};

pub(super) const PASSWORD: Key = Key {
    name: "mqtt.password",
    env: "TANDEM_MQTT_PASSWORD",
    set: |s, v| {
        s.mqtt.password = (!v.is_empty()).then(|| v.to_string());
        Ok(())
    },
};

pub(super) const RETRY_MAX: Key = Key {
    name: "mqtt.retry_max_s",
    env: "TANDEM_MQTT_RETRY_MAX_S",
    set: |s, v| {
        s.mqtt.retry_max = seconds(v, 0.1)?;
        Ok(())
    },
};
