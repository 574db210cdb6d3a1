//! A work order as the plant gives it (docs/plant.md), checked field by field before anything
//! is stored: from the `/orders` form, a line of an uploaded CSV file or `POST /api/orders`.
//! Whether the job has a released version, and whether the order number is new, only the
//! database can tell (`db::orders`). Pure.

use serde::Deserialize;

use crate::core::serial::MAX_SERIAL;

/// An order as typed, posted or read from a CSV line; every field text, as it came.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct OrderInput {
    #[serde(default)]
    pub number: String,
    /// The job's name.
    #[serde(default)]
    pub job: String,
    /// A released version of it; empty: the newest released one.
    #[serde(default)]
    pub version: Option<String>,
    #[serde(default)]
    pub quantity: Option<String>,
    /// YYYY-MM-DD.
    #[serde(default)]
    pub due: Option<String>,
    /// Serial numbers separated by spaces, commas or semicolons.
    #[serde(default)]
    pub serials: Option<String>,
    /// "yes"/"true"/"on"/"1": the order rebuilds serials already built.
    #[serde(default)]
    pub rework: Option<String>,
}

/// An order whose fields are all well formed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NewOrder {
    pub number: String,
    pub job: String,
    pub version: Option<i64>,
    pub quantity: i64,
    pub due: Option<String>,
    pub serials: Vec<String>,
    pub rework: bool,
}

/// What is wrong with one field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldProblem {
    pub field: &'static str,
    pub message: String,
}

fn problem(field: &'static str, message: impl Into<String>) -> FieldProblem {
    FieldProblem {
        field,
        message: message.into(),
    }
}

/// The most products one order may ask for.
const MAX_QUANTITY: i64 = 100_000;

fn blank(value: &Option<String>) -> Option<&str> {
    value.as_deref().map(str::trim).filter(|v| !v.is_empty())
}

impl OrderInput {
    /// The order, or every field that is wrong.
    pub fn check(&self) -> Result<NewOrder, Vec<FieldProblem>> {
        let mut problems = Vec::new();
        let number = self.number.trim().to_string();
        if number.is_empty() {
            problems.push(problem("number", "give the order's number"));
        } else if number.chars().count() > 64 || number.chars().any(char::is_control) {
            problems.push(problem(
                "number",
                "an order number is at most 64 printable characters",
            ));
        }
        let job = self.job.trim().to_string();
        if job.is_empty() {
            problems.push(problem("job", "name the job the order builds"));
        }
        let version = match blank(&self.version) {
            None => None,
            Some(v) => match v.parse::<i64>() {
                Ok(n) if n >= 1 => Some(n),
                _ => {
                    problems.push(problem(
                        "version",
                        format!("version '{v}' is not a version number"),
                    ));
                    None
                }
            },
        };
        let serials: Vec<String> = blank(&self.serials)
            .map(|s| {
                s.split([' ', ',', ';', '\t', '\n', '\r'])
                    .filter(|s| !s.is_empty())
                    .map(str::to_string)
                    .collect()
            })
            .unwrap_or_default();
        if let Some(long) = serials.iter().find(|s| s.chars().count() > MAX_SERIAL) {
            problems.push(problem(
                "serials",
                format!("serial '{long}' is longer than {MAX_SERIAL} characters"),
            ));
        }
        let mut seen = std::collections::HashSet::new();
        if let Some(twice) = serials.iter().find(|s| !seen.insert(s.as_str())) {
            problems.push(problem(
                "serials",
                format!("serial '{twice}' is listed twice"),
            ));
        }
        let quantity = match blank(&self.quantity) {
            // The serials listed say how many, when the quantity is left out.
            None if !serials.is_empty() => serials.len() as i64,
            None => {
                problems.push(problem(
                    "quantity",
                    "give how many products the order asks for",
                ));
                0
            }
            Some(q) => match q.parse::<i64>() {
                Ok(n) if (1..=MAX_QUANTITY).contains(&n) => n,
                _ => {
                    problems.push(problem(
                        "quantity",
                        format!("quantity '{q}' is not a whole number from 1 to {MAX_QUANTITY}"),
                    ));
                    0
                }
            },
        };
        if !serials.is_empty() && quantity != 0 && serials.len() as i64 != quantity {
            problems.push(problem(
                "serials",
                format!(
                    "{} serials listed for a quantity of {quantity}",
                    serials.len()
                ),
            ));
        }
        let due = blank(&self.due).map(str::to_string);
        if let Some(d) = &due {
            if !is_date(d) {
                problems.push(problem(
                    "due",
                    format!("due date '{d}' is not a date like 2026-12-31"),
                ));
            }
        }
        let rework = match blank(&self.rework) {
            None => false,
            Some("yes" | "true" | "on" | "1") => true,
            Some("no" | "false" | "off" | "0") => false,
            Some(other) => {
                problems.push(problem(
                    "rework",
                    format!("rework '{other}' is neither yes nor no"),
                ));
                false
            }
        };
        if !problems.is_empty() {
            return Err(problems);
        }
        Ok(NewOrder {
            number,
            job,
            version,
            quantity,
            due,
            serials,
            rework,
        })
    }
}

/// YYYY-MM-DD with a month and a day that exist (February up to the 29th).
fn is_date(text: &str) -> bool {
    let parts: Vec<&str> = text.split('-').collect();
    let [y, m, d] = parts.as_slice() else {
        return false;
    };
    let digits = |s: &str, n: usize| s.len() == n && s.bytes().all(|b| b.is_ascii_digit());
    if !(digits(y, 4) && digits(m, 2) && digits(d, 2)) {
        return false;
    }
    let (m, d): (u32, u32) = (m.parse().unwrap_or(0), d.parse().unwrap_or(0));
    let days = [31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    (1..=12).contains(&m) && d >= 1 && d <= days[(m - 1) as usize]
}

/// How an order's state is shown and filtered: open (nothing built yet), in progress, done
/// (as many finished runs as the quantity), cancelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OrderState {
    Open,
    InProgress,
    Done,
    Cancelled,
}

impl OrderState {
    /// From what is stored: cancelled or not, products built, runs started.
    pub fn of(cancelled: bool, built: i64, quantity: i64, runs: i64) -> OrderState {
        match () {
            () if cancelled => OrderState::Cancelled,
            () if built >= quantity => OrderState::Done,
            () if runs > 0 => OrderState::InProgress,
            () => OrderState::Open,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            OrderState::Open => "open",
            OrderState::InProgress => "in progress",
            OrderState::Done => "done",
            OrderState::Cancelled => "cancelled",
        }
    }

    /// Whether a run may still be started for it.
    pub fn takes_runs(self) -> bool {
        matches!(self, OrderState::Open | OrderState::InProgress)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(number: &str, job: &str, quantity: &str) -> OrderInput {
        OrderInput {
            number: number.into(),
            job: job.into(),
            quantity: Some(quantity.into()),
            ..OrderInput::default()
        }
    }

    #[test]
    fn a_well_formed_order_is_taken_with_its_serials() {
        let mut order = input(" 4711 ", "Connector box", "");
        order.serials = Some("SN-0001, SN-0002;SN-0003".into());
        order.due = Some("2026-12-31".into());
        let order = order.check().unwrap();
        assert_eq!(order.number, "4711");
        assert_eq!(order.quantity, 3);
        assert_eq!(order.serials, ["SN-0001", "SN-0002", "SN-0003"]);
        assert_eq!(order.due.as_deref(), Some("2026-12-31"));
    }

    #[test]
    fn every_wrong_field_is_named() {
        let mut order = input("", "", "zero");
        order.due = Some("2026-02-30".into());
        order.rework = Some("maybe".into());
        let fields: Vec<&str> = order.check().unwrap_err().iter().map(|p| p.field).collect();
        assert_eq!(fields, ["number", "job", "quantity", "due", "rework"]);
    }

    #[test]
    fn serials_that_do_not_add_up_to_the_quantity_or_repeat_are_refused() {
        let mut order = input("1", "J", "2");
        order.serials = Some("A A".into());
        let problems = order.check().unwrap_err();
        assert!(
            problems
                .iter()
                .any(|p| p.message.contains("'A' is listed twice")),
            "{problems:?}"
        );
        order.serials = Some("A B C".into());
        let problems = order.check().unwrap_err();
        assert!(
            problems[0]
                .message
                .contains("3 serials listed for a quantity of 2"),
            "{problems:?}"
        );
    }

    #[test]
    fn an_order_is_done_once_as_many_products_are_built_as_it_asks() {
        assert_eq!(OrderState::of(false, 0, 2, 0), OrderState::Open);
        assert_eq!(OrderState::of(false, 1, 2, 1), OrderState::InProgress);
        assert_eq!(OrderState::of(false, 2, 2, 3), OrderState::Done);
        assert_eq!(OrderState::of(true, 0, 2, 0), OrderState::Cancelled);
    }
}
