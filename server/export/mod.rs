//! Views of a job for people and other tools: the server-made SVG drawing of its AND/OR
//! graph (with its layered layout) and Graphviz DOT. The job file itself is written by
//! `core::jobfile::write`.

mod dot;
mod layout;
mod svg;

pub use dot::dot;
pub use svg::draw;
