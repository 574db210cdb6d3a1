//! Strategies that draw documents from the readers' grammars: a tree of scalars, lists and
//! tables rendered as TOML or JSON (keys from the format's own, some repeated, values odd:
//! huge and malformed numbers, control characters, right-to-left marks, long strings,
//! nesting thousands deep); XML shaped like URDF; FlexHRC graphs; and valid documents with
//! a few of their values replaced.

use proptest::collection::vec;
use proptest::prelude::*;

/// A document before it is written down in one format or another.
#[derive(Debug, Clone)]
pub enum Tree {
    /// A scalar, as its format writes it.
    Scalar(Scalar),
    List(Vec<Tree>),
    /// Keys in order, repeats allowed.
    Table(Vec<(String, Tree)>),
    /// A value inside `levels` lists (deep nesting).
    Deep(usize, Box<Tree>),
}

#[derive(Debug, Clone)]
pub enum Scalar {
    Text(String),
    /// Written as it is: a number in range, out of range, or not quite a number.
    Number(String),
    Bool(bool),
}

/// Text a reader may meet: plain, markup, control characters, odd Unicode, very long.
pub fn odd_text() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => "[a-zA-Z0-9_ .:-]{0,12}",
        2 => any::<String>(),
        1 => Just("<script>alert(1)</script>\"'&]]>".to_string()),
        1 => Just("\u{0}\u{1}\u{7f}\u{202e}\u{feff}\u{fffd}\u{10ffff}e\u{301}".to_string()),
        1 => (1usize..200_000).prop_map(|n| "x".repeat(n)),
        1 => "(T[0-9]{1,2} ?[&|] ?){0,8}T1",
    ]
}

pub fn odd_number() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|n| n.to_string()),
        any::<f64>().prop_map(|x| format!("{x:?}")),
        Just("9223372036854775808".to_string()),
        Just("-9223372036854775809".to_string()),
        Just("1e400".to_string()),
        Just("-0".to_string()),
        Just("123456789012345678901234567890.5".to_string()),
        Just("0x7fffffff".to_string()),
        Just("1_000".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("00".to_string()),
    ]
}

fn scalar() -> impl Strategy<Value = Scalar> {
    prop_oneof![
        3 => odd_text().prop_map(Scalar::Text),
        2 => odd_number().prop_map(Scalar::Number),
        1 => any::<bool>().prop_map(Scalar::Bool),
    ]
}

/// A tree whose table keys come mostly from `keys` (so the reader gets past its first
/// check), sometimes repeated, sometimes unknown.
pub fn tree(keys: &'static [&'static str]) -> impl Strategy<Value = Tree> {
    let key = prop_oneof![
        4 => proptest::sample::select(keys).prop_map(str::to_string),
        1 => odd_text(),
    ];
    let leaf = prop_oneof![
        6 => scalar().prop_map(Tree::Scalar),
        1 => (1usize..5_000, scalar()).prop_map(|(n, s)| Tree::Deep(n, Box::new(Tree::Scalar(s)))),
    ];
    leaf.prop_recursive(4, 48, 8, move |inner| {
        prop_oneof![
            vec(inner.clone(), 0..6).prop_map(Tree::List),
            vec((key.clone(), inner), 0..8).prop_map(Tree::Table),
        ]
    })
}

/// A TOML string, with TOML's escapes.
fn toml_text(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32 & 0xFFFF)),
            c => out.push(c),
        }
    }
    out + "\""
}

/// A TOML key, bare when it can be.
fn toml_key(key: &str) -> String {
    let bare = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        key.to_string()
    } else {
        toml_text(key)
    }
}

/// A value as TOML writes it inline.
pub fn toml_value(tree: &Tree) -> String {
    match tree {
        Tree::Scalar(Scalar::Text(t)) => toml_text(t),
        Tree::Scalar(Scalar::Number(n)) => n.clone(),
        Tree::Scalar(Scalar::Bool(b)) => b.to_string(),
        Tree::List(items) => {
            let items: Vec<String> = items.iter().map(toml_value).collect();
            format!("[{}]", items.join(", "))
        }
        Tree::Table(entries) => {
            let entries: Vec<String> = entries
                .iter()
                .map(|(k, v)| format!("{} = {}", toml_key(k), toml_value(v)))
                .collect();
            format!("{{ {} }}", entries.join(", "))
        }
        Tree::Deep(levels, inner) => {
            "[".repeat(*levels) + &toml_value(inner) + &"]".repeat(*levels)
        }
    }
}

/// The entries of one table, in order.
pub type Entries = Vec<(String, Tree)>;

/// A TOML document: the top table's entries as `key = value` lines, each listed section a
/// run of `[[section]]` tables.
pub fn toml_document(top: &Entries, sections: &[(String, Vec<Entries>)]) -> String {
    let mut out = String::new();
    for (key, value) in top {
        out += &format!("{} = {}\n", toml_key(key), toml_value(value));
    }
    for (name, tables) in sections {
        for table in tables {
            out += &format!("\n[[{}]]\n", toml_key(name));
            for (key, value) in table {
                out += &format!("{} = {}\n", toml_key(key), toml_value(value));
            }
        }
    }
    out
}

/// A TOML document of `sections`, each table's keys from `keys`.
pub fn toml_file(
    top: &'static [&'static str],
    sections: &'static [&'static str],
    keys: &'static [&'static str],
) -> impl Strategy<Value = String> {
    let entry = move |keys: &'static [&'static str]| {
        (
            prop_oneof![4 => proptest::sample::select(keys).prop_map(str::to_string), 1 => odd_text()],
            tree(keys),
        )
    };
    let table = vec(entry(keys), 0..10);
    (
        vec(entry(top), 0..4),
        vec(
            (
                proptest::sample::select(sections).prop_map(str::to_string),
                vec(table, 0..6),
            ),
            0..4,
        ),
    )
        .prop_map(|(top, sections)| toml_document(&top, &sections))
}

/// A JSON string.
fn json_text(text: &str) -> String {
    serde_json::Value::String(text.to_string()).to_string()
}

/// A value as JSON writes it; a table may repeat a key, as JSON text can.
pub fn json_value(tree: &Tree) -> String {
    match tree {
        Tree::Scalar(Scalar::Text(t)) => json_text(t),
        Tree::Scalar(Scalar::Number(n)) => n.clone(),
        Tree::Scalar(Scalar::Bool(b)) => b.to_string(),
        Tree::List(items) => {
            let items: Vec<String> = items.iter().map(json_value).collect();
            format!("[{}]", items.join(","))
        }
        Tree::Table(entries) => {
            let entries: Vec<String> = entries
                .iter()
                .map(|(k, v)| format!("{}:{}", json_text(k), json_value(v)))
                .collect();
            format!("{{{}}}", entries.join(","))
        }
        Tree::Deep(levels, inner) => {
            "[".repeat(*levels) + &json_value(inner) + &"]".repeat(*levels)
        }
    }
}

/// A message of one of the protocol's `types`, its other fields from `fields`.
pub fn json_message(
    types: &'static [&'static str],
    fields: &'static [&'static str],
) -> impl Strategy<Value = String> {
    (
        prop_oneof![4 => proptest::sample::select(types).prop_map(str::to_string), 1 => odd_text()],
        vec(
            (
                proptest::sample::select(fields).prop_map(str::to_string),
                tree(fields),
            ),
            0..6,
        ),
    )
        .prop_map(|(kind, fields)| {
            let mut entries = vec![("type".to_string(), Tree::Scalar(Scalar::Text(kind)))];
            entries.extend(fields);
            json_value(&Tree::Table(entries))
        })
}

/// Raw bytes read as text the way a reader of text gets them.
pub fn raw_text() -> impl Strategy<Value = String> {
    prop_oneof![
        vec(any::<u8>(), 0..2_000).prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
        "[\\[\\]{}()\"=,.:&|#<>/ a-z0-9\n]{0,400}",
    ]
}

/// `seed` with a few of its values replaced by odd ones: the file keeps most of its
/// shape, so the reader gets deep into it before it meets the odd value.
pub fn mutated_lines(seed: &'static str) -> impl Strategy<Value = String> {
    let lines: Vec<&'static str> = seed.lines().collect();
    let count = lines.len().max(1);
    vec((0..count, tree(&["id", "x"])), 1..4).prop_map(move |edits| {
        let mut lines: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        for (at, value) in edits {
            if let Some((key, _)) = lines[at].split_once(" = ") {
                lines[at] = format!("{key} = {}", toml_value(&value));
            } else {
                lines.insert(at, format!("{} = {}", toml_key("id"), toml_value(&value)));
            }
        }
        lines.join("\n")
    })
}

/// `seed`, a JSON document, with a few of its values replaced by odd ones.
pub fn mutated_json(seed: &'static str) -> impl Strategy<Value = String> {
    let value: serde_json::Value = serde_json::from_str(seed).expect("the seed is JSON");
    vec((any::<u32>(), tree(&["id", "parts", "cost"])), 1..4).prop_map(move |edits| {
        let mut value = value.clone();
        for (path, tree) in edits {
            let replacement: serde_json::Value =
                serde_json::from_str(&json_value(&tree)).unwrap_or(serde_json::Value::Null);
            replace_somewhere(&mut value, path, replacement);
        }
        value.to_string()
    })
}

/// Replaces the value `path` picks (its bits choose a child at each level).
fn replace_somewhere(value: &mut serde_json::Value, mut path: u32, by: serde_json::Value) {
    let mut at = value;
    loop {
        let children = match at {
            serde_json::Value::Array(items) if !items.is_empty() => items.len(),
            serde_json::Value::Object(map) if !map.is_empty() => map.len(),
            _ => 0,
        };
        if children == 0 || path.is_multiple_of(4) {
            *at = by;
            return;
        }
        let pick = (path as usize / 4) % children;
        path /= 4 * children as u32 + 1;
        at = match at {
            serde_json::Value::Array(items) => &mut items[pick],
            serde_json::Value::Object(map) => map.values_mut().nth(pick).expect("a child"),
            _ => return,
        };
    }
}

/// An XML document shaped like a URDF: links and joints with odd attributes, entities,
/// unknown elements and nesting thousands deep.
pub fn urdf() -> impl Strategy<Value = String> {
    let attribute = (
        proptest::sample::select(
            &["name", "type", "link", "xyz", "rpy", "lower", "upper", "x"][..],
        ),
        prop_oneof![
            odd_text(),
            "(-?[0-9]{1,3}(\\.[0-9]{1,3})? ){0,4}",
            Just("&amp;&#0;&#x110000;&unknown;".to_string()),
        ],
    );
    let element = (
        proptest::sample::select(
            &[
                "link", "joint", "parent", "child", "origin", "axis", "limit", "visual", "x",
            ][..],
        ),
        vec(attribute, 0..4),
        0usize..3,
    );
    (vec(element, 0..12), 0usize..4_000, odd_text()).prop_map(|(elements, depth, name)| {
        let escape = |t: &str| {
            t.replace('&', "&amp;")
                .replace('<', "&lt;")
                .replace('"', "&quot;")
        };
        let mut out = format!(
            "<?xml version=\"1.0\"?>\n<robot name=\"{}\">\n",
            escape(&name)
        );
        for (tag, attributes, children) in elements {
            let attributes: String = attributes
                .iter()
                .map(|(k, v)| format!(" {k}=\"{}\"", v.replace('"', "&quot;").replace('<', "&lt;")))
                .collect();
            out += &format!("<{tag}{attributes}>");
            for _ in 0..children {
                out += "<parent link=\"a\"/><child link=\"b\"/>";
            }
            out += &format!("</{tag}>\n");
        }
        out += &"<x>".repeat(depth);
        out += &"</x>".repeat(depth);
        out + "</robot>\n"
    })
}

/// A FlexHRC graph file: a header, node lines and action lines, with odd words and
/// numbers and names of other files (which may name this one).
pub fn flexhrc() -> impl Strategy<Value = String> {
    let word = prop_oneof![
        4 => "[A-Za-z][A-Za-z0-9_]{0,8}",
        1 => odd_text().prop_map(|t| t.split_whitespace().collect::<String>()),
        1 => Just("sub.txt".to_string()),
        1 => Just("graph.txt".to_string()),
    ];
    let number = prop_oneof![3 => (0u32..20).prop_map(|n| n.to_string()), 1 => odd_number()];
    let node = (word.clone(), number.clone()).prop_map(|(n, c)| format!("{n} {c}"));
    let action = (
        word.clone(),
        number.clone(),
        word.clone(),
        number.clone(),
        vec(word.clone(), 0..4),
    )
        .prop_map(|(id, k, output, cost, inputs)| {
            format!("{id} {k} {output} {cost} -\n{}", inputs.join("\n"))
        });
    (word, number, vec(node, 0..8), vec(action, 0..8)).prop_map(|(name, count, nodes, actions)| {
        format!(
            "{name} {count} {name}\n{}\n{}\n",
            nodes.join("\n"),
            actions.join("\n")
        )
    })
}
