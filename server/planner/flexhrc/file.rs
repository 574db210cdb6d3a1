//! One FlexHRC AND/OR graph file, read line by line into its nodes and hyper-arcs as
//! written: a line `<name> <node count> <root>`; one line `<node> <cost>` per node; then
//! per hyper-arc a line `<arc> <child count> <parent> <cost> <subgraph or ->` followed by
//! one child name per line. Blank lines are skipped. It checks what one file can say
//! (counts, numbers, names known, nothing listed twice) and owns no splicing of subgraphs.

use std::collections::HashSet;

use super::FlexError;

/// A file's graph as written, in the order of its lines.
#[derive(Debug)]
pub(crate) struct FileGraph {
    pub root: String,
    /// Nodes with their costs, in the order listed.
    pub nodes: Vec<(String, f64)>,
    pub arcs: Vec<HyperArc>,
}

#[derive(Debug)]
pub(crate) struct HyperArc {
    /// The line of the hyper-arc's own line, for errors about it.
    pub line: usize,
    pub name: String,
    pub parent: String,
    pub cost: f64,
    /// The subgraph's name as written (`-` is none), without `.txt`.
    pub subgraph: Option<String>,
    pub children: Vec<String>,
}

impl FileGraph {
    /// The nodes no hyper-arc of this file builds, other than the root, in listed order:
    /// what a subgraph's hyper-arc children stand for.
    pub(crate) fn leaves(&self) -> Vec<&str> {
        let built: HashSet<&str> = self.arcs.iter().map(|a| a.parent.as_str()).collect();
        (self.nodes.iter())
            .map(|(n, _)| n.as_str())
            .filter(|n| !built.contains(n) && *n != self.root)
            .collect()
    }
}

struct Lines<'t> {
    file: &'t str,
    lines: std::iter::Peekable<std::iter::Enumerate<std::str::Lines<'t>>>,
    /// The last line read, for "the file ends where ... was expected".
    last: usize,
}

impl<'t> Lines<'t> {
    fn error(&self, line: usize, message: String) -> FlexError {
        FlexError {
            file: self.file.to_string(),
            line,
            message,
        }
    }

    /// The next non-blank line's number and words; `what` says what was expected.
    fn next(&mut self, what: &str) -> Result<(usize, Vec<&'t str>), FlexError> {
        for (i, text) in self.lines.by_ref() {
            let words: Vec<&str> = text.split_whitespace().collect();
            if !words.is_empty() {
                self.last = i + 1;
                return Ok((i + 1, words));
            }
        }
        Err(self.error(
            self.last + 1,
            format!("the file ends where {what} was expected"),
        ))
    }

    fn at_end(&mut self) -> bool {
        while self.lines.peek().is_some_and(|(_, t)| t.trim().is_empty()) {
            self.lines.next();
        }
        self.lines.peek().is_none()
    }

    fn number<T: std::str::FromStr>(
        &self,
        line: usize,
        word: &str,
        what: &str,
    ) -> Result<T, FlexError> {
        word.parse()
            .map_err(|_| self.error(line, format!("{what} {word:?} is not a number")))
    }
}

/// Reads the text of `file` (its name, for errors).
pub(crate) fn parse(file: &str, text: &str) -> Result<FileGraph, FlexError> {
    let mut lines = Lines {
        file,
        lines: text.lines().enumerate().peekable(),
        last: 0,
    };
    let (line, header) = lines.next("the header `<name> <node count> <root>`")?;
    let [_, count, root] = header[..] else {
        return Err(lines.error(
            line,
            "the header must be `<name> <node count> <root>`".into(),
        ));
    };
    let header_line = line;
    let count: usize = lines.number(line, count, "node count")?;
    let mut nodes = Vec::new();
    let mut known = HashSet::new();
    for _ in 0..count {
        let (line, words) = lines.next("a line `<node> <cost>`")?;
        let [name, cost] = words[..] else {
            return Err(lines.error(line, "a node line must be `<node> <cost>`".into()));
        };
        let cost: f64 = lines.number(line, cost, "node cost")?;
        if !known.insert(name) {
            return Err(lines.error(line, format!("node {name:?} is listed twice")));
        }
        nodes.push((name.to_string(), cost));
    }
    if !known.contains(root) {
        return Err(lines.error(
            header_line,
            format!("the root {root:?} is not among the nodes"),
        ));
    }
    let mut arcs: Vec<HyperArc> = Vec::new();
    let mut arc_names = HashSet::new();
    while !lines.at_end() {
        let (line, words) = lines.next("a hyper-arc")?;
        let [name, k, parent, cost, subgraph] = words[..] else {
            return Err(lines.error(
                line,
                "a hyper-arc line must be `<arc> <child count> <parent> <cost> <subgraph or ->`"
                    .into(),
            ));
        };
        if !arc_names.insert(name) {
            return Err(lines.error(line, format!("hyper-arc {name:?} is listed twice")));
        }
        let k: usize = lines.number(line, k, "child count")?;
        let cost: f64 = lines.number(line, cost, "hyper-arc cost")?;
        let mut children = Vec::new();
        let mut at = vec![(line, parent)];
        for _ in 0..k {
            let (child_line, child) = lines.next("a child name")?;
            let [child] = child[..] else {
                return Err(lines.error(child_line, "a child line holds one node name".into()));
            };
            children.push(child.to_string());
            at.push((child_line, child));
        }
        if let Some(&(line, unknown)) = at.iter().find(|(_, n)| !known.contains(n)) {
            return Err(lines.error(
                line,
                format!("hyper-arc {name:?} names unknown node {unknown:?}"),
            ));
        }
        arcs.push(HyperArc {
            line,
            name: name.to_string(),
            parent: parent.to_string(),
            cost,
            subgraph: (subgraph != "-").then(|| subgraph.to_string()),
            children,
        });
    }
    Ok(FileGraph {
        root: root.to_string(),
        nodes,
        arcs,
    })
}
