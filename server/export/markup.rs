//! SVG written by construction: the one writer every server-made drawing goes through, and
//! [`Markup`], the only kind of text the pages insert without escaping. Element and
//! attribute names are `&'static str` (written in the code, never taken from data); every
//! attribute value and every piece of text is escaped on the way in, so a task id, an actor
//! or a reason holding `<script>` or `"` stays text. There is no method to write raw text.

use std::fmt::{self, Display, Write};

/// Escaped SVG (or HTML) made by [`Svg`]: askama writes it as it is, with no `|safe`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct Markup(String);

impl Markup {
    pub(crate) fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    pub(crate) fn into_string(self) -> String {
        self.0
    }
}

impl Display for Markup {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

// Only the writer below makes a Markup, and it escapes all it is given.
impl askama::filters::HtmlSafe for Markup {}

/// An attribute: its name and its value (anything displayed; escaped when written).
pub(crate) type Attr<'a> = (&'static str, &'a dyn Display);

/// A number with one decimal, the drawings' coordinates.
pub(crate) struct D1(pub(crate) f64);

impl Display for D1 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:.1}", self.0)
    }
}

/// An SVG document being written; [`Svg::finish`] closes what is open.
pub(crate) struct Svg {
    out: String,
    open: Vec<&'static str>,
}

impl Svg {
    /// A standalone `<svg>` of `width` x `height` with `attrs` besides its size.
    pub(crate) fn new(width: f64, height: f64, attrs: &[Attr<'_>]) -> Svg {
        let mut svg = Svg {
            out: String::new(),
            open: Vec::new(),
        };
        let view_box = format!("0 0 {width:.0} {height:.0}");
        let (w, h) = (format!("{width:.0}"), format!("{height:.0}"));
        let mut all: Vec<Attr<'_>> = vec![
            ("xmlns", &"http://www.w3.org/2000/svg"),
            ("viewBox", &view_box),
            ("width", &w),
            ("height", &h),
        ];
        all.extend_from_slice(attrs);
        svg.open("svg", &all);
        svg
    }

    /// `<name attrs>`: the next elements and text go inside it until [`Svg::close`].
    pub(crate) fn open(&mut self, name: &'static str, attrs: &[Attr<'_>]) -> &mut Svg {
        self.start(name, attrs);
        self.out.push('>');
        self.open.push(name);
        self
    }

    /// Closes the element opened last.
    pub(crate) fn close(&mut self) -> &mut Svg {
        if let Some(name) = self.open.pop() {
            let _ = write!(self.out, "</{name}>");
        }
        self
    }

    /// `<name attrs/>`, an element with nothing inside.
    pub(crate) fn leaf(&mut self, name: &'static str, attrs: &[Attr<'_>]) -> &mut Svg {
        self.start(name, attrs);
        self.out.push_str("/>");
        self
    }

    /// `<name attrs>text</name>`.
    pub(crate) fn element(
        &mut self,
        name: &'static str,
        attrs: &[Attr<'_>],
        text: impl Display,
    ) -> &mut Svg {
        self.open(name, attrs).text(text).close()
    }

    /// Text inside the element that is open, escaped.
    pub(crate) fn text(&mut self, text: impl Display) -> &mut Svg {
        let _ = write!(Escaping(&mut self.out), "{text}");
        self
    }

    pub(crate) fn finish(mut self) -> Markup {
        while !self.open.is_empty() {
            self.close();
        }
        Markup(self.out)
    }

    fn start(&mut self, name: &'static str, attrs: &[Attr<'_>]) {
        let _ = write!(self.out, "<{name}");
        for (key, value) in attrs {
            let _ = write!(self.out, " {key}=\"");
            let _ = write!(Escaping(&mut self.out), "{value}");
            self.out.push('"');
        }
    }
}

/// Writes through to a string, escaping what markup would read as markup. Control
/// characters XML does not allow (NUL and the like) become U+FFFD, or the drawing would
/// not be well-formed.
struct Escaping<'a>(&'a mut String);

impl Write for Escaping<'_> {
    fn write_str(&mut self, text: &str) -> fmt::Result {
        for c in text.chars() {
            match c {
                '&' => self.0.push_str("&amp;"),
                '<' => self.0.push_str("&lt;"),
                '>' => self.0.push_str("&gt;"),
                '"' => self.0.push_str("&quot;"),
                '\'' => self.0.push_str("&#39;"),
                '\t' | '\n' | '\r' => self.0.push(c),
                c if c.is_control() => self.0.push('\u{FFFD}'),
                c => self.0.push(c),
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HOSTILE: &str = "<script>alert(1)</script>\"><img src=x onerror=alert(2)>]]>&'\0";

    #[test]
    fn text_and_attribute_values_are_escaped_and_names_are_written_as_they_are() {
        let mut svg = Svg::new(10.0, 20.0, &[("class", &HOSTILE)]);
        svg.open("g", &[("data-id", &HOSTILE)])
            .element("title", &[], format_args!("{HOSTILE} waits"))
            .leaf("rect", &[("x", &D1(1.26)), ("fill", &"#fff")]);
        let out = svg.finish();
        let escaped = "&lt;script&gt;alert(1)&lt;/script&gt;&quot;&gt;&lt;img src=x onerror=alert(2)&gt;]]&gt;&amp;&#39;\u{FFFD}";
        assert_eq!(
            out.into_string(),
            format!(
                r##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 20" width="10" height="20" class="{escaped}"><g data-id="{escaped}"><title>{escaped} waits</title><rect x="1.3" fill="#fff"/></g></svg>"##
            )
        );
    }

    #[test]
    fn no_template_inserts_text_unescaped() {
        // A drawing reaches a page as Markup, which only the writer makes; `|safe` would let
        // any string through.
        for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/templates"))
            .expect("the templates")
        {
            let path = entry.expect("a template").path();
            let text = std::fs::read_to_string(&path).expect("a template's text");
            assert!(!text.contains("|safe"), "{} uses |safe", path.display());
        }
    }
}
