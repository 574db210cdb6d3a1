//! Views of a job and of a run for people and other tools: the server-made SVG drawing of
//! a job's AND/OR graph (with its layered layout), Graphviz DOT, and a run's Gantt
//! timeline; [`archive`]: a job file with its pictures and videos as one tar. The job file
//! itself is written by `core::jobfile::write`.

pub(crate) mod archive;
mod dot;
mod gantt;
mod layout;
mod svg;

pub(crate) use dot::dot;
pub(crate) use gantt::gantt;
pub(crate) use svg::draw;

/// Text made safe to put in SVG (or HTML) made by hand: every drawing escapes through here.
pub(crate) fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
