//! The embedded font: DejaVu Sans (regular and bold) registered with plotters' `ab_glyph` text
//! renderer under the family name `"sans-serif"`, so PNG text renders on machines with no fonts
//! installed. (SVG files name the family and leave rendering to the viewer.)

use std::sync::OnceLock;

use plotters::style::{FontStyle, register_font};

use crate::error::{ReportError, Result};

/// The font family every plot uses; [`ensure_fonts`] registers the embedded DejaVu Sans under it.
pub const FONT_FAMILY: &str = "sans-serif";

static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();

/// Registers DejaVu Sans regular and bold under [`FONT_FAMILY`], once per process.
///
/// Every plot function calls this first; calling it again is cheap. Callers only need it when they
/// draw with plotters themselves.
pub fn ensure_fonts() -> Result<()> {
    REGISTERED
        .get_or_init(|| {
            register_font(FONT_FAMILY, FontStyle::Normal, dejavu::sans::regular())
                .map_err(|_| "DejaVu Sans (regular)".to_string())?;
            register_font(FONT_FAMILY, FontStyle::Bold, dejavu::sans::bold())
                .map_err(|_| "DejaVu Sans (bold)".to_string())?;
            Ok(())
        })
        .clone()
        .map_err(ReportError::Font)
}
