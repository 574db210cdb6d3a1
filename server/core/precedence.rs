//! Precedence formulas: `&` (AND), `|` (OR) and parentheses over task ids, as engineers type
//! them (`(T3 & T4) | T5`). Owns parsing, printing and evaluation of the formula text; it
//! knows nothing of tasks beyond their ids.

use std::fmt;

/// A parsed precedence formula. `True` is the empty formula: no precedence.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Formula {
    True,
    Task(String),
    And(Vec<Formula>),
    Or(Vec<Formula>),
}

/// Where and why a formula failed to parse. `offset` is a byte offset into the text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    pub offset: usize,
    pub message: String,
}

/// The characters a task id may contain; recovery tasks add `/` and `-` (`T4/restore-1/1`).
pub(crate) fn is_id_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/' | ':')
}

impl Formula {
    /// Parses formula text; empty or blank text is `True`.
    pub fn parse(text: &str) -> Result<Formula, ParseError> {
        let mut parser = Parser { text, pos: 0 };
        parser.skip_space();
        if parser.pos == text.len() {
            return Ok(Formula::True);
        }
        let formula = parser.or()?;
        parser.skip_space();
        match parser.peek() {
            None => Ok(formula),
            Some(')') => Err(parser.error("')' without a matching '('")),
            Some(c) => Err(parser.error(&format!("expected '&', '|' or the end, found '{c}'"))),
        }
    }

    /// Every task id the formula names, in order of appearance (with repeats).
    pub(crate) fn task_ids(&self) -> Vec<&str> {
        let mut ids = Vec::new();
        self.collect_ids(&mut ids);
        ids
    }

    fn collect_ids<'a>(&'a self, ids: &mut Vec<&'a str>) {
        match self {
            Formula::True => {}
            Formula::Task(id) => ids.push(id),
            Formula::And(parts) | Formula::Or(parts) => {
                parts.iter().for_each(|p| p.collect_ids(ids))
            }
        }
    }

    /// Evaluates the formula, taking a task id to true when `holds` says so.
    pub fn eval(&self, holds: &impl Fn(&str) -> bool) -> bool {
        match self {
            Formula::True => true,
            Formula::Task(id) => holds(id),
            Formula::And(parts) => parts.iter().all(|p| p.eval(holds)),
            Formula::Or(parts) => parts.iter().any(|p| p.eval(holds)),
        }
    }

    /// `self & other`, flattening nested ANDs and dropping `True`.
    pub fn and(self, other: Formula) -> Formula {
        match (self, other) {
            (Formula::True, f) | (f, Formula::True) => f,
            (Formula::And(mut a), Formula::And(b)) => {
                a.extend(b);
                Formula::And(a)
            }
            (Formula::And(mut a), f) => {
                a.push(f);
                Formula::And(a)
            }
            (f, Formula::And(mut b)) => {
                b.insert(0, f);
                Formula::And(b)
            }
            (a, b) => Formula::And(vec![a, b]),
        }
    }

    /// The formula as alternatives of task sets (disjunctive normal form), each set sorted,
    /// none containing another; `None` past `cap` alternatives. `True` is one empty set.
    pub fn alternatives(&self, cap: usize) -> Option<Vec<Vec<String>>> {
        let mut sets: Vec<Vec<String>> = match self {
            Formula::True => vec![Vec::new()],
            Formula::Task(id) => vec![vec![id.clone()]],
            Formula::Or(parts) => {
                let mut all = Vec::new();
                for p in parts {
                    all.extend(p.alternatives(cap)?);
                }
                all
            }
            Formula::And(parts) => {
                let mut acc = vec![Vec::new()];
                for p in parts {
                    let theirs = p.alternatives(cap)?;
                    let mut next = Vec::new();
                    for a in &acc {
                        for b in &theirs {
                            let mut joined: Vec<String> = a.iter().chain(b).cloned().collect();
                            joined.sort();
                            joined.dedup();
                            next.push(joined);
                        }
                    }
                    if next.len() > cap * cap {
                        return None;
                    }
                    acc = next;
                }
                acc
            }
        };
        for set in &mut sets {
            set.sort();
            set.dedup();
        }
        sets.sort();
        sets.dedup();
        // Absorption: an alternative that contains another adds nothing.
        let minimal: Vec<Vec<String>> = sets
            .iter()
            .filter(|s| {
                !sets
                    .iter()
                    .any(|o| o != *s && o.iter().all(|x| s.contains(x)))
            })
            .cloned()
            .collect();
        (minimal.len() <= cap).then_some(minimal)
    }

    /// Replaces every occurrence of task `id` with `by`.
    pub(crate) fn replace_task(&mut self, id: &str, by: &Formula) {
        match self {
            Formula::Task(t) if t == id => *self = by.clone(),
            Formula::True | Formula::Task(_) => {}
            Formula::And(parts) | Formula::Or(parts) => {
                parts.iter_mut().for_each(|p| p.replace_task(id, by))
            }
        }
    }

    /// The formula with task `id` taken out (the task was deleted): from an AND it is
    /// dropped, from an OR its alternative goes. Nothing left is no precedence (`True`).
    pub(crate) fn without_task(&self, id: &str) -> Formula {
        self.without(id).unwrap_or(Formula::True)
    }

    /// `None` when nothing is left, so that an OR loses the alternative.
    fn without(&self, id: &str) -> Option<Formula> {
        match self {
            Formula::Task(t) if t == id => None,
            Formula::True | Formula::Task(_) => Some(self.clone()),
            Formula::And(parts) => {
                let mut kept: Vec<Formula> = parts.iter().filter_map(|p| p.without(id)).collect();
                Some(match kept.len() {
                    0 => Formula::True,
                    1 => kept.remove(0),
                    _ => Formula::And(kept),
                })
            }
            Formula::Or(parts) => {
                let mut kept: Vec<Formula> = parts.iter().filter_map(|p| p.without(id)).collect();
                match kept.len() {
                    0 => None,
                    1 => Some(kept.remove(0)),
                    _ => Some(Formula::Or(kept)),
                }
            }
        }
    }
}

impl fmt::Display for Formula {
    /// Prints the formula so that parsing the text gives it back.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Formula::True => Ok(()),
            Formula::Task(id) => write!(f, "{id}"),
            Formula::And(parts) | Formula::Or(parts) => {
                let is_and = matches!(self, Formula::And(_));
                for (i, p) in parts.iter().enumerate() {
                    if i > 0 {
                        f.write_str(if is_and { " & " } else { " | " })?;
                    }
                    // `&` binds tighter than `|`, so only an AND's parts need parentheses;
                    // nested ORs keep theirs so the structure survives a round trip.
                    let parenthesise =
                        matches!(p, Formula::Or(_)) || (is_and && matches!(p, Formula::And(_)));
                    if parenthesise {
                        write!(f, "({p})")?;
                    } else {
                        write!(f, "{p}")?;
                    }
                }
                Ok(())
            }
        }
    }
}

/// Recursive descent: `or := and ('|' and)*`, `and := atom ('&' atom)*`,
/// `atom := id | '(' or ')'`.
struct Parser<'a> {
    text: &'a str,
    pos: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<char> {
        self.text[self.pos..].chars().next()
    }

    fn skip_space(&mut self) {
        while self.peek().is_some_and(char::is_whitespace) {
            self.pos += self.peek().map_or(0, char::len_utf8);
        }
    }

    fn error(&self, message: &str) -> ParseError {
        ParseError {
            offset: self.pos,
            message: message.to_string(),
        }
    }

    fn or(&mut self) -> Result<Formula, ParseError> {
        let mut parts = vec![self.and()?];
        loop {
            self.skip_space();
            if self.peek() != Some('|') {
                break;
            }
            self.pos += 1;
            parts.push(self.and()?);
        }
        Ok(if parts.len() == 1 {
            parts.remove(0)
        } else {
            Formula::Or(parts)
        })
    }

    fn and(&mut self) -> Result<Formula, ParseError> {
        let mut parts = vec![self.atom()?];
        loop {
            self.skip_space();
            if self.peek() != Some('&') {
                break;
            }
            self.pos += 1;
            parts.push(self.atom()?);
        }
        Ok(if parts.len() == 1 {
            parts.remove(0)
        } else {
            Formula::And(parts)
        })
    }

    fn atom(&mut self) -> Result<Formula, ParseError> {
        self.skip_space();
        match self.peek() {
            Some('(') => {
                let open = self.pos;
                self.pos += 1;
                self.skip_space();
                if self.peek() == Some(')') {
                    return Err(self.error("empty parentheses"));
                }
                let inner = self.or()?;
                self.skip_space();
                if self.peek() != Some(')') {
                    return Err(ParseError {
                        offset: open,
                        message: "'(' is never closed".to_string(),
                    });
                }
                self.pos += 1;
                Ok(inner)
            }
            Some(c) if is_id_char(c) => {
                let start = self.pos;
                while self.peek().is_some_and(is_id_char) {
                    self.pos += 1;
                }
                Ok(Formula::Task(self.text[start..self.pos].to_string()))
            }
            Some(c) => Err(self.error(&format!("expected a task id or '(', found '{c}'"))),
            None => Err(self.error("expected a task id or '(' at the end")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(id: &str) -> Formula {
        Formula::Task(id.to_string())
    }

    fn minus(text: &str, id: &str) -> String {
        let formula = Formula::parse(text).expect("a formula");
        match formula.without_task(id) {
            Formula::True => "(nothing)".to_string(),
            left => left.to_string(),
        }
    }

    #[test]
    fn a_deleted_task_leaves_an_and_as_a_part_and_an_or_as_an_alternative() {
        assert_eq!(minus("(T3 & T4) | T5", "T3"), "T4 | T5");
        assert_eq!(minus("(T3 & T4) | T5", "T5"), "T3 & T4");
        assert_eq!(minus("T6 | T9", "T9"), "T6");
        assert_eq!(minus("T9", "T9"), "(nothing)");
        assert_eq!(minus("T1 & T9", "T9"), "T1");
        assert_eq!(minus("T1 & (T8 | T9)", "T2"), "T1 & (T8 | T9)");
    }

    #[test]
    fn and_binds_tighter_than_or() {
        let f = Formula::parse("T3 & T4 | T5").unwrap();
        assert_eq!(
            f,
            Formula::Or(vec![Formula::And(vec![t("T3"), t("T4")]), t("T5")])
        );
    }

    #[test]
    fn printing_then_parsing_gives_the_same_formula() {
        for text in [
            "(T3 & T4) | T5",
            "T1 & (T2 | T3)",
            "a",
            "(a | b) & (c | d & e)",
        ] {
            let f = Formula::parse(text).unwrap();
            assert_eq!(Formula::parse(&f.to_string()).unwrap(), f, "{text}");
        }
    }

    #[test]
    fn errors_say_where_the_formula_breaks() {
        let e = Formula::parse("T1 & ").unwrap_err();
        assert_eq!(e.offset, 5);
        let e = Formula::parse("(T1 | T2").unwrap_err();
        assert_eq!((e.offset, e.message.as_str()), (0, "'(' is never closed"));
        let e = Formula::parse("T1 T2").unwrap_err();
        assert!(e.message.contains("found 'T'"), "{}", e.message);
        assert!(Formula::parse("T1 & ()").is_err());
        assert!(
            Formula::parse("T1)")
                .unwrap_err()
                .message
                .contains("matching")
        );
    }

    #[test]
    fn alternatives_are_the_minimal_task_sets() {
        let f = Formula::parse("(T3 & T4) | T5 | (T5 & T6)").unwrap();
        let sets = f.alternatives(16).unwrap();
        assert_eq!(
            sets,
            vec![
                vec!["T3".to_string(), "T4".to_string()],
                vec!["T5".to_string()]
            ]
        );
        let f = Formula::parse("(a | b) & (c | d)").unwrap();
        assert_eq!(f.alternatives(16).unwrap().len(), 4);
        assert_eq!(f.alternatives(3), None);
        assert_eq!(
            Formula::True.alternatives(1).unwrap(),
            vec![Vec::<String>::new()]
        );
    }

    #[test]
    fn empty_text_means_no_precedence() {
        assert_eq!(Formula::parse("  ").unwrap(), Formula::True);
    }
}
