//! How a setting's value written as text is read and checked: text, numbers, seconds,
//! counts, yes or no. Each says what is wrong with a value in words.

use std::time::Duration;

pub(super) fn text(value: &str) -> Result<String, String> {
    if value.is_empty() {
        return Err("give a value, it may not be empty".to_string());
    }
    Ok(value.to_string())
}

pub(super) fn number(value: &str, min: f64, max: f64) -> Result<f64, String> {
    match value.parse::<f64>() {
        Ok(n) if n.is_finite() && (min..=max).contains(&n) => Ok(n),
        _ => Err(format!("'{value}' is not a number of {min} or more")),
    }
}

/// Seconds of at least `min`.
pub(super) fn seconds(value: &str, min: f64) -> Result<Duration, String> {
    match value.parse::<f64>() {
        // Up to a week: a longer heartbeat or grace period is a typing mistake.
        Ok(n) if n.is_finite() && n >= min && n <= 7.0 * 86_400.0 => Ok(Duration::from_secs_f64(n)),
        _ => Err(format!(
            "'{value}' is not a number of seconds from {min} to 604800 (a week)"
        )),
    }
}

/// A whole number from 1.
pub(super) fn count(value: &str) -> Result<usize, String> {
    match value.parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("'{value}' is not a whole number from 1")),
    }
}

pub(super) fn yes_or_no(value: &str) -> Result<bool, String> {
    match value {
        "true" | "1" | "yes" | "on" => Ok(true),
        "false" | "0" | "no" | "off" => Ok(false),
        _ => Err(format!("'{value}' is neither true nor false")),
    }
}
