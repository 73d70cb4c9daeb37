//! Shared plot vocabulary: colours, titles and labels, the returned file names, and the text
//! styles and colours every plot uses.

use plotters::style::{
    Color, FontDesc, FontFamily, FontStyle, HSLColor, RGBColor, TextStyle, text_anchor,
};

/// An sRGB colour, independent of plotters' types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// Light grey used for unreachable cells in every map.
    pub const UNREACHABLE: Rgb = Rgb(200, 200, 200);
    /// White used for cells without data (NaN values).
    pub const NO_DATA: Rgb = Rgb(255, 255, 255);

    /// The `i`-th colour of a qualitative palette (Okabe-Ito, colour-blind safe), cycling.
    pub fn categorical(i: usize) -> Rgb {
        const P: [Rgb; 8] = [
            Rgb(0, 114, 178),
            Rgb(230, 159, 0),
            Rgb(0, 158, 115),
            Rgb(204, 121, 167),
            Rgb(86, 180, 233),
            Rgb(213, 94, 0),
            Rgb(240, 228, 66),
            Rgb(0, 0, 0),
        ];
        P[i % P.len()]
    }

    /// A colour of plotters' viridis map for `t` in `[0, 1]` (clamped).
    pub fn viridis(t: f64) -> Rgb {
        use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let c = ViridisRGB.get_color(t as f32);
        Rgb(c.0, c.1, c.2)
    }

    /// Converts from HSL (`h`, `s`, `l` in `[0, 1]`).
    pub(crate) fn from_hsl(h: f64, s: f64, l: f64) -> Rgb {
        let c = HSLColor(h, s, l).to_rgba();
        Rgb(c.0, c.1, c.2)
    }

    /// This colour as plotters' type.
    pub(crate) fn rgb(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// Title and axis labels of a plot. Axis labels should carry units, e.g. `"x (m)"`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Labels {
    /// Figure title, drawn bold across the top.
    pub title: String,
    /// Horizontal axis label, with unit.
    pub x: String,
    /// Vertical axis label, with unit.
    pub y: String,
}

impl Labels {
    /// Builds labels from a title and the two axis labels.
    pub fn new(title: impl Into<String>, x: impl Into<String>, y: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x: x.into(),
            y: y.into(),
        }
    }
}

/// The two files a plot function wrote, as file names relative to the output directory.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct PlotFiles {
    /// `<stem>.png`, drawn with the embedded font.
    pub png: String,
    /// `<stem>.svg`, text left to the viewer's sans-serif font.
    pub svg: String,
}

pub(crate) const TITLE_SIZE: f64 = 24.0;
pub(crate) const LABEL_SIZE: f64 = 17.0;
pub(crate) const TICK_SIZE: f64 = 14.0;
pub(crate) const LEGEND_SIZE: f64 = 15.0;
pub(crate) const TEXT: RGBColor = RGBColor(20, 20, 20);
pub(crate) const AXIS_GREY: RGBColor = RGBColor(90, 90, 90);
pub(crate) const GRID_GREY: RGBColor = RGBColor(225, 225, 225);

/// A text style in the embedded family.
pub(crate) fn font(size: f64, bold: bool) -> TextStyle<'static> {
    let style = if bold {
        FontStyle::Bold
    } else {
        FontStyle::Normal
    };
    TextStyle::from(FontDesc::new(FontFamily::SansSerif, size, style)).color(&TEXT)
}

/// A text style anchored at the given position.
pub(crate) fn anchored(
    size: f64,
    bold: bool,
    h: text_anchor::HPos,
    v: text_anchor::VPos,
) -> TextStyle<'static> {
    font(size, bold).pos(text_anchor::Pos::new(h, v))
}

/// Compact number text for ticks and legends: `0`, `0.25`, `-1.5`, `123.4`, `1e-4`, `2.5e6`
/// (never `-0.0`, at most four decimals, trailing zeros trimmed).
pub(crate) fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a < 1e-12 {
        return "0".to_string();
    }
    let trim = |s: String| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if (1e-3..1e5).contains(&a) {
        let s = trim(format!("{v:.4}"));
        if s == "-0" { "0".to_string() } else { s }
    } else {
        let s = format!("{v:.3e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        format!("{}e{e}", trim(m.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::fmt_num;

    #[test]
    fn numbers_are_compact() {
        assert_eq!(fmt_num(-0.0), "0");
        assert_eq!(fmt_num(-1e-17), "0");
        assert_eq!(fmt_num(0.35000000000000003), "0.35");
        assert_eq!(fmt_num(100.0), "100");
        assert_eq!(fmt_num(1e-4), "1e-4");
        assert_eq!(fmt_num(0.01), "0.01");
        assert_eq!(fmt_num(2.5e6), "2.5e6");
    }
}
