//! Precedence formulas: `&` (AND), `|` (OR) and parentheses over task ids, as engineers type
//! them (`(T3 & T4) | T5`). Owns parsing, printing and evaluation of the formula text; it
//! knows nothing of tasks beyond their ids.
//!
//! Every walk over a formula here and elsewhere (evaluation, printing, the AND/OR graph)
//! recurses once per level of nesting. The parser refuses formulas nested deeper than
//! [`MAX_NESTING`] parentheses, and recovery never adds more than one level (an OR put in
//! for a task inside an OR joins it), so no input can take a walk near the end of a stack.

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

impl ParseError {
    /// The text just before the place the formula breaks (at most 24 characters), to quote
    /// in a message without echoing a whole long formula.
    pub fn before<'t>(&self, text: &'t str) -> &'t str {
        let at = (0..=self.offset.min(text.len()))
            .rev()
            .find(|&i| text.is_char_boundary(i))
            .unwrap_or(0);
        let head = text[..at].trim_end();
        let start = head.char_indices().rev().nth(23).map_or(0, |(i, _)| i);
        &head[start..]
    }
}

/// Parentheses may nest this deep. Engineers write a few levels; 4,000 in an upload once
/// overflowed the stack of the thread parsing it and took the server down.
pub const MAX_NESTING: usize = 32;

/// The characters a task id may contain; recovery tasks add `/` and `-` (`T4/restore-1/1`).
pub(crate) fn is_id_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/' | ':')
}

impl Formula {
    /// Parses formula text; empty or blank text is `True`.
    pub fn parse(text: &str) -> Result<Formula, ParseError> {
        let mut parser = Parser {
            text,
            pos: 0,
            depth: 0,
        };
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
    pub fn task_ids(&self) -> Vec<&str> {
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
    /// none containing another; `None` past `cap` alternatives (at any step of an AND, too).
    /// It never holds more than `cap * cap` sets at once, so a formula whose form would blow
    /// up (`(a | b) & (c | d) & ...`) costs no more than one that fits. `True` is one empty
    /// set.
    pub fn alternatives(&self, cap: usize) -> Option<Vec<Vec<String>>> {
        let sets = match self {
            Formula::True => vec![Vec::new()],
            Formula::Task(id) => vec![vec![id.clone()]],
            Formula::Or(parts) => {
                let mut all = Vec::new();
                for p in parts {
                    all.extend(p.alternatives(cap)?);
                    if all.len() > cap * cap {
                        all = absorbed(all);
                    }
                    if all.len() > cap * cap {
                        return None;
                    }
                }
                absorbed(all)
            }
            Formula::And(parts) => {
                let mut acc = vec![Vec::new()];
                for p in parts {
                    let theirs = p.alternatives(cap)?;
                    if acc.len() * theirs.len() > cap * cap {
                        return None;
                    }
                    let mut next = Vec::with_capacity(acc.len() * theirs.len());
                    for a in &acc {
                        for b in &theirs {
                            next.push(a.iter().chain(b).cloned().collect());
                        }
                    }
                    acc = absorbed(next);
                    if acc.len() > cap {
                        return None;
                    }
                }
                acc
            }
        };
        (sets.len() <= cap).then_some(sets)
    }

    /// Replaces every occurrence of task `id` with `by`. An OR put in for a task that is
    /// an alternative of an OR joins that OR, so recovery does not deepen a formula each
    /// time it goes around a task.
    pub(crate) fn replace_task(&mut self, id: &str, by: &Formula) {
        match self {
            Formula::Task(t) if t == id => *self = by.clone(),
            Formula::True | Formula::Task(_) => {}
            Formula::And(parts) => parts.iter_mut().for_each(|p| p.replace_task(id, by)),
            Formula::Or(parts) => {
                let mut joined = Vec::with_capacity(parts.len());
                for mut part in std::mem::take(parts) {
                    match (&part, by) {
                        (Formula::Task(t), Formula::Or(others)) if t == id => {
                            joined.extend(others.iter().cloned());
                        }
                        _ => {
                            part.replace_task(id, by);
                            joined.push(part);
                        }
                    }
                }
                *parts = joined;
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

/// The sets sorted, each without repeats, and without a set that contains another
/// (absorption: `a | (a & b)` is `a`).
fn absorbed(mut sets: Vec<Vec<String>>) -> Vec<Vec<String>> {
    for set in &mut sets {
        set.sort();
        set.dedup();
    }
    sets.sort();
    sets.dedup();
    let contains = |big: &Vec<String>, small: &Vec<String>| {
        small.len() < big.len() && small.iter().all(|x| big.binary_search(x).is_ok())
    };
    sets.iter()
        .filter(|s| !sets.iter().any(|o| contains(s, o)))
        .cloned()
        .collect()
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
/// `atom := id | '(' or ')'`; it recurses once per open parenthesis, at most
/// [`MAX_NESTING`] deep.
struct Parser<'a> {
    text: &'a str,
    pos: usize,
    /// Parentheses open at `pos`.
    depth: usize,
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
                if self.depth == MAX_NESTING {
                    return Err(self.error(&format!(
                        "parentheses nested deeper than {MAX_NESTING} levels"
                    )));
                }
                let open = self.pos;
                self.pos += 1;
                self.depth += 1;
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
                self.depth -= 1;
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
    fn parentheses_nested_deeper_than_the_limit_are_refused_where_the_limit_is_passed() {
        let deepest = format!("{}a{}", "(".repeat(MAX_NESTING), ")".repeat(MAX_NESTING));
        assert_eq!(Formula::parse(&deepest).unwrap(), t("a"));
        let deep = format!("b & {}a{}", "(".repeat(100_000), ")".repeat(100_000));
        let e = Formula::parse(&deep).unwrap_err();
        assert_eq!(
            e.offset,
            4 + MAX_NESTING,
            "at the first parenthesis too many"
        );
        assert_eq!(e.message, "parentheses nested deeper than 32 levels");
    }

    #[test]
    fn an_or_put_in_for_an_alternative_joins_that_or() {
        let around = Formula::parse("a | a2").unwrap();
        let mut f = Formula::parse("a | (b & a)").unwrap();
        f.replace_task("a", &around);
        assert_eq!(f.to_string(), "a | a2 | b & (a | a2)");
        let mut g = Formula::parse("b & a").unwrap();
        g.replace_task("a", &around);
        assert_eq!(g.to_string(), "b & (a | a2)");
    }

    #[test]
    fn a_formula_whose_normal_form_would_blow_up_is_given_up_at_once() {
        let pairs: Vec<String> = (0..40).map(|i| format!("(a{i} | b{i})")).collect();
        let f = Formula::parse(&pairs.join(" & ")).unwrap();
        assert_eq!(f.alternatives(64), None);
        let same = Formula::parse(&vec!["a"; 10_000].join(" | ")).unwrap();
        assert_eq!(same.alternatives(4), Some(vec![vec!["a".to_string()]]));
    }

    #[test]
    fn empty_text_means_no_precedence() {
        assert_eq!(Formula::parse("  ").unwrap(), Formula::True);
    }
}
