//! A call for help from a station (docs/floor.md): why it was raised, from a short list the
//! operator picks with a glove, and how it stands.

use std::fmt;

use serde::{Deserialize, Serialize};

/// Why an operator calls for help.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HelpReason {
    Material,
    Quality,
    Robot,
    Safety,
    Other,
}

impl HelpReason {
    pub const ALL: [HelpReason; 5] = [
        HelpReason::Material,
        HelpReason::Quality,
        HelpReason::Robot,
        HelpReason::Safety,
        HelpReason::Other,
    ];

    /// The word stored and sent (the `help_calls.reason` CHECK, the MQTT payload).
    pub fn name(self) -> &'static str {
        match self {
            HelpReason::Material => "material",
            HelpReason::Quality => "quality",
            HelpReason::Robot => "robot",
            HelpReason::Safety => "safety",
            HelpReason::Other => "other",
        }
    }

    /// As the station's button and the board say it.
    pub fn words(self) -> &'static str {
        match self {
            HelpReason::Material => "Material missing",
            HelpReason::Quality => "Quality problem",
            HelpReason::Robot => "Robot problem",
            HelpReason::Safety => "Safety",
            HelpReason::Other => "Something else",
        }
    }
}

impl fmt::Display for HelpReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl TryFrom<String> for HelpReason {
    type Error = String;

    fn try_from(text: String) -> Result<HelpReason, String> {
        HelpReason::ALL
            .into_iter()
            .find(|r| r.name() == text)
            .ok_or_else(|| format!("'{text}' is not a reason for a help call"))
    }
}

/// The longest note a call may carry, in characters.
pub const NOTE_MAX: usize = 500;

/// A call's note as stored: trimmed, `None` when empty; too long or with control
/// characters is refused, saying so.
pub fn note(text: Option<&str>) -> Result<Option<String>, String> {
    let Some(text) = text.map(str::trim).filter(|t| !t.is_empty()) else {
        return Ok(None);
    };
    if text.chars().count() > NOTE_MAX {
        return Err(format!("note: at most {NOTE_MAX} characters"));
    }
    if text.chars().any(|c| c.is_control() && c != '\n') {
        return Err("note: no control characters".into());
    }
    Ok(Some(text.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reasons_read_back_as_stored() {
        for reason in HelpReason::ALL {
            assert_eq!(HelpReason::try_from(reason.name().to_string()), Ok(reason));
        }
        assert!(HelpReason::try_from("coffee".to_string()).is_err());
    }

    #[test]
    fn notes_are_trimmed_and_bounded() {
        assert_eq!(note(Some("  ")), Ok(None));
        assert_eq!(note(Some(" bin 4 empty ")), Ok(Some("bin 4 empty".into())));
        assert!(
            note(Some(&"x".repeat(NOTE_MAX + 1)))
                .unwrap_err()
                .starts_with("note:")
        );
        assert!(note(Some("a\u{7}b")).is_err());
    }
}
