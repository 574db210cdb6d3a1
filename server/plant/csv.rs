//! Work orders from an uploaded CSV file (docs/plant.md): a header naming the columns, then
//! one order a line. Owns reading RFC 4180 text (quoted fields, doubled quotes, line breaks
//! inside quotes) and naming each problem by its line; the file is taken whole or not at
//! all. Pure.

use super::orders::{NewOrder, OrderInput};

/// The columns a file may have; `number` and `job` it must.
pub const COLUMNS: [&str; 7] = [
    "number", "job", "version", "quantity", "due", "serials", "rework",
];

/// The most lines one upload may have.
const MAX_LINES: usize = 10_000;

/// The records of `text`, each with the line it starts on.
fn records(text: &str) -> Result<Vec<(usize, Vec<String>)>, String> {
    let mut out = Vec::new();
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut line = 1;
    let mut start = 1;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                field.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => {
                if c == '\n' {
                    line += 1;
                }
                field.push(c);
            }
            (false, '"') if field.is_empty() => quoted = true,
            (false, ',') => fields.push(std::mem::take(&mut field)),
            (false, '\r') => {}
            (false, '\n') => {
                fields.push(std::mem::take(&mut field));
                out.push((start, std::mem::take(&mut fields)));
                line += 1;
                start = line;
                if out.len() > MAX_LINES {
                    return Err(format!(
                        "more than {MAX_LINES} lines: upload fewer at a time"
                    ));
                }
            }
            (false, c) => field.push(c),
        }
    }
    if quoted {
        return Err(format!("line {start}: a quote is not closed"));
    }
    if !field.is_empty() || !fields.is_empty() {
        fields.push(field);
        out.push((start, fields));
    }
    // Blank lines (a trailing newline, an empty line between orders) are no orders.
    out.retain(|(_, f)| !(f.len() == 1 && f[0].trim().is_empty()));
    Ok(out)
}

/// Every order of the file with its line, or every problem, each naming its line.
pub fn read(text: &str) -> Result<Vec<(usize, NewOrder)>, Vec<String>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = records(text).map_err(|e| vec![e])?.into_iter();
    let Some((_, header)) = lines.next() else {
        return Err(vec![
            "the file is empty: it needs a header line and one order a line".into(),
        ]);
    };
    let header: Vec<String> = header.iter().map(|h| h.trim().to_lowercase()).collect();
    let mut problems = Vec::new();
    for name in &header {
        if !COLUMNS.contains(&name.as_str()) {
            problems.push(format!(
                "line 1: unknown column '{name}' (the columns are {})",
                COLUMNS.join(", ")
            ));
        }
    }
    for needed in ["number", "job"] {
        if !header.iter().any(|h| h == needed) {
            problems.push(format!("line 1: the header has no '{needed}' column"));
        }
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    let mut orders = Vec::new();
    let mut numbers = std::collections::HashMap::new();
    for (line, fields) in lines {
        if fields.len() != header.len() {
            problems.push(format!(
                "line {line}: {} fields where the header has {}",
                fields.len(),
                header.len()
            ));
            continue;
        }
        let mut input = OrderInput::default();
        for (name, value) in header.iter().zip(fields) {
            match name.as_str() {
                "number" => input.number = value,
                "job" => input.job = value,
                "version" => input.version = Some(value),
                "quantity" => input.quantity = Some(value),
                "due" => input.due = Some(value),
                "serials" => input.serials = Some(value),
                _ => input.rework = Some(value),
            }
        }
        match input.check() {
            Ok(order) => {
                if let Some(first) = numbers.insert(order.number.clone(), line) {
                    problems.push(format!(
                        "line {line}: order {} is on line {first} already",
                        order.number
                    ));
                }
                orders.push((line, order));
            }
            Err(wrong) => problems.extend(
                wrong
                    .into_iter()
                    .map(|p| format!("line {line}, {}: {}", p.field, p.message)),
            ),
        }
    }
    if orders.is_empty() && problems.is_empty() {
        problems.push("the file has a header but no order".into());
    }
    if problems.is_empty() {
        Ok(orders)
    } else {
        Err(problems)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_with_quoted_fields_reads_one_order_a_line() {
        let text = "number,job,quantity,serials\r\n4711,\"Connector box\",2,\"SN-0001,SN-0002\"\r\n\r\n4712,\"Box \"\"B\"\"\",1,\n";
        let orders = read(text).unwrap();
        assert_eq!(orders.len(), 2);
        assert_eq!(orders[0].0, 2);
        assert_eq!(orders[0].1.serials, ["SN-0001", "SN-0002"]);
        assert_eq!(orders[1].0, 4);
        assert_eq!(orders[1].1.job, "Box \"B\"");
    }

    #[test]
    fn every_problem_names_its_line_and_field() {
        let text = "number,job,quantity\n4711,Box,2\n,Box,x\n4711,Box,1\n4713,Box\n";
        let problems = read(text).unwrap_err();
        assert_eq!(
            problems,
            [
                "line 3, number: give the order's number",
                "line 3, quantity: quantity 'x' is not a whole number from 1 to 100000",
                "line 4: order 4711 is on line 2 already",
                "line 5: 2 fields where the header has 3",
            ]
        );
    }

    #[test]
    fn an_unknown_column_or_a_missing_one_is_named() {
        let problems = read("order,jobb\n1,2\n").unwrap_err();
        assert!(
            problems[0].contains("unknown column 'order'"),
            "{problems:?}"
        );
        assert!(
            problems.iter().any(|p| p.contains("no 'number' column")),
            "{problems:?}"
        );
        assert!(read("").unwrap_err()[0].contains("empty"));
        assert!(read("number,job\n\"4711,Box\n").unwrap_err()[0].contains("line 2: a quote"));
    }
}
