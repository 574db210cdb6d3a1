//! Views of a job and of a run for people and other tools: the server-made SVG drawing of
//! a job's AND/OR graph (with its layered layout), Graphviz DOT, and a run's Gantt
//! timeline, and CSV for spreadsheets; [`archive`]: a job file with its pictures and videos
//! as one tar. Every drawing is written through [`markup::Svg`], which escapes all text it
//! is given. The job file itself is written by `core::jobfile::write`.

pub(crate) mod archive;
mod csv;
mod dot;
mod gantt;
pub mod layout;
pub(crate) mod markup;
mod svg;

pub(crate) use csv::csv;
pub(crate) use dot::dot;
pub(crate) use gantt::gantt;
pub(crate) use markup::Markup;
pub(crate) use svg::draw;
