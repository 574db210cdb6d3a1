//! CSV (RFC 4180) for spreadsheets, the one writer every export goes through: a header of
//! column names, then one line per row, text fields quoted when they hold a separator.
//! A text field a spreadsheet would take for a formula (it begins with `=`, `+`, `-`, `@`,
//! a tab or a carriage return) is written with a leading `'`, as OWASP recommends against
//! CSV injection: an operator named `=HYPERLINK(...)` stays a name. Numbers are written as
//! they are (a negative number is a number, not a formula).

use serde::Serialize;
use serde_json::Value;

/// Rows as CSV: a header of `columns`, then each row's fields by those names (the row's
/// serde field names); a missing or null field is empty.
pub(crate) fn csv<T: Serialize>(columns: &[&str], rows: &[T]) -> String {
    let header: Vec<String> = columns.iter().map(|c| text(c)).collect();
    let mut out = header.join(",") + "\r\n";
    for row in rows {
        let value = serde_json::to_value(row).unwrap_or_default();
        let fields: Vec<String> = columns
            .iter()
            .map(|c| match value.get(c) {
                None | Some(Value::Null) => String::new(),
                Some(Value::String(s)) => text(s),
                Some(Value::Number(n)) => n.to_string(),
                Some(Value::Bool(b)) => b.to_string(),
                // Nothing exported is a list or a table; were one added, it is text.
                Some(other) => text(&other.to_string()),
            })
            .collect();
        out += &fields.join(",");
        out += "\r\n";
    }
    out
}

/// One text field: neutralised if a spreadsheet would read it as a formula, then quoted if
/// it holds a comma, a quote or a line break.
fn text(field: &str) -> String {
    let field = if field.starts_with(['=', '+', '-', '@', '\t', '\r']) {
        format!("'{field}")
    } else {
        field.to_string()
    };
    if field.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Row {
        name: String,
        note: Option<String>,
        delta: f64,
    }

    fn line(name: &str, note: Option<&str>, delta: f64) -> String {
        let row = Row {
            name: name.into(),
            note: note.map(str::to_string),
            delta,
        };
        let out = csv(&["name", "note", "delta"], &[row]);
        let (header, rest) = out.split_once("\r\n").unwrap_or_default();
        assert_eq!(header, "name,note,delta");
        rest.strip_suffix("\r\n").unwrap_or_default().to_string()
    }

    #[test]
    fn a_field_a_spreadsheet_would_take_for_a_formula_gets_a_leading_quote() {
        assert_eq!(
            line("=HYPERLINK(\"http://x\",\"y\")", Some("@SUM(1)"), 1.0),
            "\"'=HYPERLINK(\"\"http://x\"\",\"\"y\"\")\",'@SUM(1),1.0",
        );
        for start in ["+1", "-1", "@a", "\tx", "\rx"] {
            let got = line(start, None, 0.0);
            assert!(
                got.starts_with("'") || got.starts_with("\"'"),
                "{start:?}: {got}"
            );
        }
        assert_eq!(line("Nora", Some("@SUM(1)"), 0.5), "Nora,'@SUM(1),0.5");
    }

    #[test]
    fn numbers_and_plain_text_are_written_as_they_are_and_separators_quoted() {
        assert_eq!(line("Nora Novice", None, -2.5), "Nora Novice,,-2.5");
        assert_eq!(
            line("a, b", Some("say \"hi\""), 0.0),
            "\"a, b\",\"say \"\"hi\"\"\",0.0"
        );
        assert_eq!(line("two\nlines", None, 1.0), "\"two\nlines\",,1.0");
    }
}
