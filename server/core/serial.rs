//! A job's serial-number rule (docs/plant.md): whether each product built by the job gets a
//! serial number before its first step (none, optional, required) and the pattern the
//! number must match. Owns checking one typed or scanned serial against the rule; whether
//! the serial was built before is the database's question, not this module's.

use regex::Regex;

/// Whether a run of the job asks for a serial number.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum SerialNeed {
    #[default]
    None,
    Optional,
    Required,
}

impl SerialNeed {
    /// How a job file writes it.
    pub fn name(self) -> &'static str {
        match self {
            SerialNeed::None => "none",
            SerialNeed::Optional => "optional",
            SerialNeed::Required => "required",
        }
    }

    pub fn parse(text: &str) -> Option<SerialNeed> {
        [SerialNeed::None, SerialNeed::Optional, SerialNeed::Required]
            .into_iter()
            .find(|n| n.name() == text)
    }
}

/// The longest serial number taken: a barcode scanner's input, not a document.
pub const MAX_SERIAL: usize = 64;

#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SerialRule {
    pub need: SerialNeed,
    /// A regular expression the whole serial must match, e.g. `^SN-[0-9]{4}$`.
    pub pattern: Option<String>,
}

impl SerialRule {
    /// Checks a pattern as a job file gives it; the message says what is wrong.
    pub fn check_pattern(pattern: &str) -> Result<(), String> {
        Regex::new(pattern)
            .map(|_| ())
            .map_err(|err| format!("serial_pattern is not a regular expression: {err}"))
    }

    /// The serial a run is started with, trimmed (`None`: the run has none), or why it is
    /// refused.
    pub fn accept(&self, serial: Option<&str>) -> Result<Option<String>, String> {
        let serial = serial.map(str::trim).filter(|s| !s.is_empty());
        let Some(serial) = serial else {
            return match self.need {
                SerialNeed::Required => {
                    Err("this job needs the product's serial number: scan or type it".into())
                }
                _ => Ok(None),
            };
        };
        if self.need == SerialNeed::None {
            return Err("this job takes no serial number".into());
        }
        if serial.chars().count() > MAX_SERIAL || serial.chars().any(char::is_control) {
            return Err(format!(
                "a serial number is at most {MAX_SERIAL} printable characters"
            ));
        }
        if let Some(pattern) = &self.pattern {
            // Checked when the job was read; a pattern that does not compile refuses all.
            let matches = Regex::new(pattern).is_ok_and(|re| re.is_match(serial));
            if !matches {
                return Err(format!(
                    "serial number '{serial}' does not have this job's form ({pattern})"
                ));
            }
        }
        Ok(Some(serial.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn required() -> SerialRule {
        SerialRule {
            need: SerialNeed::Required,
            pattern: Some("^SN-[0-9]{4}$".into()),
        }
    }

    #[test]
    fn a_required_serial_must_be_given_and_match_the_pattern() {
        assert_eq!(
            required().accept(Some(" SN-0042 ")),
            Ok(Some("SN-0042".into()))
        );
        let missing = required().accept(Some("  ")).unwrap_err();
        assert!(missing.contains("needs the product's serial"), "{missing}");
        let wrong = required().accept(Some("SN-42")).unwrap_err();
        assert!(
            wrong.contains("'SN-42'") && wrong.contains("^SN-[0-9]{4}$"),
            "{wrong}"
        );
    }

    #[test]
    fn an_optional_serial_may_be_left_out_and_a_job_without_serials_refuses_one() {
        let optional = SerialRule {
            need: SerialNeed::Optional,
            pattern: None,
        };
        assert_eq!(optional.accept(None), Ok(None));
        assert_eq!(optional.accept(Some("A1")), Ok(Some("A1".into())));
        assert!(SerialRule::default().accept(Some("A1")).is_err());
        assert_eq!(SerialRule::default().accept(None), Ok(None));
    }

    #[test]
    fn a_serial_with_control_characters_or_too_long_is_refused() {
        let optional = SerialRule {
            need: SerialNeed::Optional,
            pattern: None,
        };
        assert!(optional.accept(Some("A\u{7}1")).is_err());
        assert!(optional.accept(Some(&"9".repeat(65))).is_err());
    }

    #[test]
    fn a_pattern_that_is_no_regular_expression_is_named() {
        let err = SerialRule::check_pattern("^SN-[0-9").unwrap_err();
        assert!(err.contains("serial_pattern"), "{err}");
    }
}
