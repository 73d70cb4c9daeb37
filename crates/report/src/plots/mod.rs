//! The plot kinds. Every function takes plain data, a title and axis labels (with units), and
//! writes both `<stem>.png` and `<stem>.svg` into a directory, returning their names.

pub mod discrete;
pub mod family_map;
pub mod heatmap;
pub mod histogram;
pub mod joints;
pub mod lines;
mod map;
pub mod tcp_path;
