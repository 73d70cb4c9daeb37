//! Reading TOML text: where in the text an error is, and the parser's message on one line.

use crate::error::TextLocation;

/// The location of byte `offset` of `text`, for an error's `location`.
pub(crate) fn location_of(text: &str, offset: usize) -> Option<TextLocation> {
    Some(TextLocation::of_offset(text, offset))
}

/// Where the TOML parser stopped, when it says.
pub(crate) fn toml_error_location(text: &str, error: &toml::de::Error) -> Option<TextLocation> {
    error
        .span()
        .map(|span| TextLocation::of_offset(text, span.start))
}

/// The TOML parser's full message (it quotes the offending line and gives its line and column)
/// on one line, for formats whose errors are one line of free text.
pub(crate) fn one_line(error: &toml::de::Error) -> String {
    error.to_string().replace('\n', " ")
}
