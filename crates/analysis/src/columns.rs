//! Typed access to a data frame's columns, with errors that name the column.

use polars::prelude::*;

use crate::error::{AnalysisError, Result};

fn wrong(name: &str) -> impl FnOnce(PolarsError) -> AnalysisError + '_ {
    move |e| AnalysisError::polars(format!("column {name}"), e)
}

/// The column `name`.
pub(crate) fn column<'a>(frame: &'a DataFrame, name: &str) -> Result<&'a Column> {
    frame.column(name).map_err(wrong(name))
}

/// The Boolean column `name`.
pub(crate) fn bools<'a>(frame: &'a DataFrame, name: &str) -> Result<&'a BooleanChunked> {
    column(frame, name)?.bool().map_err(wrong(name))
}

/// The Float64 column `name`.
pub(crate) fn floats<'a>(frame: &'a DataFrame, name: &str) -> Result<&'a Float64Chunked> {
    column(frame, name)?.f64().map_err(wrong(name))
}

/// The UInt32 column `name`.
pub(crate) fn counts<'a>(frame: &'a DataFrame, name: &str) -> Result<&'a UInt32Chunked> {
    column(frame, name)?.u32().map_err(wrong(name))
}

/// The String column `name`.
pub(crate) fn strings<'a>(frame: &'a DataFrame, name: &str) -> Result<&'a StringChunked> {
    column(frame, name)?.str().map_err(wrong(name))
}
