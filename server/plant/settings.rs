//! How Tandem reaches the plant's MQTT broker (docs/integration.md, docs/settings.md): off unless
//! a broker address is given. Owns reading the address (`mqtt://host:port`).

use std::time::Duration;

use super::messages::Topics;

/// The broker's address.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Broker {
    pub host: String,
    pub port: u16,
}

impl Broker {
    /// `mqtt://host[:port]` (1883 when no port is given). `mqtts://` is refused by name:
    /// this build carries no TLS stack (docs/integration.md says how to reach a TLS broker).
    pub fn parse(text: &str) -> Result<Broker, String> {
        let rest = match text.split_once("://") {
            Some(("mqtt" | "tcp", rest)) => rest,
            Some(("mqtts" | "ssl", _)) => {
                return Err(format!(
                    "'{text}': TLS to the broker is not built in; use mqtt:// to a local bridge"
                ));
            }
            _ => {
                return Err(format!(
                    "'{text}' is not a broker address like mqtt://host:1883"
                ));
            }
        };
        let rest = rest.trim_end_matches('/');
        let (host, port) = match rest.rsplit_once(':') {
            Some((host, port)) => match port.parse::<u16>() {
                Ok(port) if port > 0 => (host, port),
                _ => return Err(format!("'{text}': '{port}' is not a port")),
            },
            None => (rest, 1883),
        };
        if host.is_empty() || host.contains(['/', '@', ' ']) {
            return Err(format!("'{text}' names no host"));
        }
        Ok(Broker {
            host: host.to_string(),
            port,
        })
    }
}

#[derive(Debug, Clone)]
pub struct MqttSettings {
    /// `None`: no events are published and none are kept for a broker.
    pub broker: Option<Broker>,
    /// The ISA-95 levels above the cell: `{enterprise}/{site}/{area}/{line}`.
    pub prefix: String,
    pub client_id: String,
    pub username: Option<String>,
    pub password: Option<String>,
    /// The longest wait between two attempts to reach the broker.
    pub retry_max: Duration,
}

impl Default for MqttSettings {
    fn default() -> Self {
        MqttSettings {
            broker: None,
            prefix: "plant/site/area/line".to_string(),
            client_id: "tandem".to_string(),
            username: None,
            password: None,
            retry_max: Duration::from_secs(10),
        }
    }
}

impl MqttSettings {
    /// The topics messages go to, when a broker is configured.
    pub fn topics(&self) -> Option<Topics> {
        self.broker.as_ref().map(|_| Topics {
            prefix: self.prefix.clone(),
        })
    }
}

/// A prefix of topic levels: no wildcards, no empty level, no leading or trailing `/`.
pub fn check_prefix(text: &str) -> Result<String, String> {
    if text.is_empty()
        || text
            .split('/')
            .any(|l| l.is_empty() || l.contains(['+', '#']))
    {
        return Err(format!(
            "'{text}' is not a topic prefix like acme/plant1/assembly/line2 (no +, #, or empty level)"
        ));
    }
    Ok(text.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_broker_address_gives_its_host_and_port() {
        let broker = Broker::parse("mqtt://broker.plant:1884").unwrap();
        assert_eq!((broker.host.as_str(), broker.port), ("broker.plant", 1884));
        assert_eq!(Broker::parse("mqtt://10.0.0.5").unwrap().port, 1883);
        assert!(Broker::parse("mqtts://b:8883").unwrap_err().contains("TLS"));
        assert!(Broker::parse("http://b").is_err());
        assert!(
            Broker::parse("mqtt://b:x")
                .unwrap_err()
                .contains("'x' is not a port")
        );
    }

    #[test]
    fn a_prefix_with_a_wildcard_or_an_empty_level_is_refused() {
        assert!(check_prefix("acme/site/area/line").is_ok());
        assert!(check_prefix("acme/+/area").is_err());
        assert!(check_prefix("acme//area").is_err());
        assert!(check_prefix("/acme").is_err());
    }
}
