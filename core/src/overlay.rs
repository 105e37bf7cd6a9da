//! Annotations drawn over a finished picture: a [`Picture`] and an [`Overlay`] (a title, a
//! scalar bar with its colour map, range, ticks and title) in, the annotated picture out.
//!
//! Text is DejaVu Sans (`core/assets/DejaVuSans-subset.ttf`, its licence beside it) rasterised
//! by `ab_glyph`: the font is compiled in, so the text is the same on every machine. Overlays
//! are not depth-tested. Each overlay pixel has a colour `S` and a coverage `a` (0-255; glyph
//! coverage is `round(255 c)` of ab_glyph's coverage `c`, bar pixels 255), blended into the
//! picture's byte `D` as `(S a + D (255 - a) + 127) / 255` (integer division); an RGBA
//! picture's alpha becomes `a + (A (255 - a) + 127) / 255`.

use crate::color_map::ColorMap;
use crate::postprocess::Picture;
use crate::shade::color_byte;
use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};

/// The compiled-in font.
const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans-subset.ttf");

/// Where the scalar bar goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BarPosition {
    /// A vertical bar at the right edge, low values at the bottom.
    #[default]
    Right,
    /// A horizontal bar along the bottom edge, low values at the left.
    Bottom,
}

crate::named::named_enum!(BarPosition, "scalar bar position", {
    Right => "right",
    Bottom => "bottom",
});

/// A scalar bar: the colour map over its range, `ticks` labelled values, the array's name.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarBar {
    /// The bar's title (the colouring array's name).
    pub title: String,
    /// The map as the mesh was drawn with it (its range and scale give the labels).
    pub map: ColorMap,
    /// Where it goes.
    pub position: BarPosition,
    /// Labelled values, 3 to 7, evenly spaced over the range (geometrically on a log scale).
    pub ticks: usize,
}

/// Everything drawn over a picture.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Overlay {
    /// Text centred along the top edge.
    pub title: Option<String>,
    /// The scalar bar.
    pub scalar_bar: Option<ScalarBar>,
    /// The colour of text, tick marks and the bar's frame.
    pub text_color: [u8; 3],
}

impl Overlay {
    /// True when there is nothing to draw.
    pub fn is_empty(&self) -> bool {
        self.title.is_none() && self.scalar_bar.is_none()
    }
}

/// Text that reads on `background`: black on a light one, white on a dark one (by the Rec. 601
/// luma `299 R + 587 G + 114 B` against half of its maximum).
pub fn text_color_for(background: [u8; 3]) -> [u8; 3] {
    let [r, g, b] = background.map(|v| v as u32);
    if 299 * r + 587 * g + 114 * b > 127_500 {
        [0, 0, 0]
    } else {
        [255, 255, 255]
    }
}

/// A tick label: `%g`-like with 4 significant digits (`0`, `0.25`, `1500`, `1.5e-05`).
pub fn tick_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_finite() {
            "0".into()
        } else {
            format!("{v}")
        };
    }
    let e = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&e) {
        let s = format!("{v:.3e}");
        let (mant, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let mant = trim_zeros(mant);
        let exp: i32 = exp.parse().unwrap_or(0);
        let sign = if exp < 0 { "-" } else { "+" };
        return format!("{mant}e{sign}{:02}", exp.abs());
    }
    let decimals = (3 - e).max(0) as usize;
    trim_zeros(&format!("{v:.decimals$}")).to_string()
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// The values a bar labels: `ticks` of them from `lo` to `hi`.
pub fn tick_values(map: &ColorMap, ticks: usize) -> Vec<f64> {
    let (lo, hi) = map.range();
    let n = ticks.clamp(2, 16);
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            if map.log {
                let (a, b) = (lo.log10(), hi.log10());
                10f64.powf(a + t * (b - a))
            } else {
                lo + t * (hi - lo)
            }
        })
        .collect()
}

/// Blends `color` at coverage `a` into pixel `(x, y)` (top-left origin); outside is ignored.
fn blend(p: &mut Picture, x: i64, y: i64, color: [u8; 3], a: u8) {
    if x < 0 || y < 0 || x as usize >= p.width || y as usize >= p.height || a == 0 {
        return;
    }
    let i = p.channels * (y as usize * p.width + x as usize);
    let a = a as u32;
    for (byte, &src) in p.pixels[i..i + 3].iter_mut().zip(&color) {
        let d = *byte as u32;
        *byte = ((src as u32 * a + d * (255 - a) + 127) / 255) as u8;
    }
    if p.channels == 4 {
        let d = p.pixels[i + 3] as u32;
        p.pixels[i + 3] = (a + (d * (255 - a) + 127) / 255) as u8;
    }
}

fn fill_rect(p: &mut Picture, x0: i64, y0: i64, w: i64, h: i64, color: [u8; 3]) {
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            blend(p, x, y, color, 255);
        }
    }
}

/// Text laid out at one size.
struct Text<'f> {
    font: &'f FontRef<'static>,
    scale: PxScale,
}

impl Text<'_> {
    /// Width in pixels of `s` (advances and kerning), and the line's ascent.
    fn width(&self, s: &str) -> f32 {
        let f = self.font.as_scaled(self.scale);
        let mut w = 0.0;
        let mut prev = None;
        for ch in s.chars() {
            let id = f.glyph_id(ch);
            if let Some(p) = prev {
                w += f.kern(p, id);
            }
            w += f.h_advance(id);
            prev = Some(id);
        }
        w
    }

    fn ascent(&self) -> f32 {
        self.font.as_scaled(self.scale).ascent()
    }

    /// Draws `s` with its baseline's left end at `(x, baseline)` (pixels, top-left origin).
    fn draw(&self, p: &mut Picture, s: &str, x: f32, baseline: f32, color: [u8; 3]) {
        let f = self.font.as_scaled(self.scale);
        let mut caret = x;
        let mut prev = None;
        for ch in s.chars() {
            let id = f.glyph_id(ch);
            if let Some(pr) = prev {
                caret += f.kern(pr, id);
            }
            let glyph = id.with_scale_and_position(self.scale, point(caret, baseline));
            caret += f.h_advance(id);
            prev = Some(id);
            if let Some(outline) = self.font.outline_glyph(glyph) {
                let b = outline.px_bounds();
                let (bx, by) = (b.min.x as i64, b.min.y as i64);
                outline.draw(|gx, gy, c| {
                    let a = (c.clamp(0.0, 1.0) * 255.0).round() as u8;
                    blend(p, bx + gx as i64, by + gy as i64, color, a);
                });
            }
        }
    }
}

/// Draws the overlay over the picture.
pub fn draw(p: &mut Picture, overlay: &Overlay) {
    if overlay.is_empty() || p.width == 0 || p.height == 0 {
        return;
    }
    let font = FontRef::try_from_slice(FONT_BYTES).expect("the compiled-in font parses");
    let short = p.width.min(p.height) as f32;
    let ink = overlay.text_color;
    if let Some(title) = &overlay.title {
        let text = Text {
            font: &font,
            scale: PxScale::from((short / 22.0).max(12.0)),
        };
        let w = text.width(title);
        let x = ((p.width as f32 - w) / 2.0).round();
        let baseline = (short / 60.0).max(4.0).round() + text.ascent().round();
        text.draw(p, title, x, baseline, ink);
    }
    if let Some(bar) = &overlay.scalar_bar {
        draw_bar(p, bar, &font, ink);
    }
}

fn draw_bar(p: &mut Picture, bar: &ScalarBar, font: &FontRef<'static>, ink: [u8; 3]) {
    let (w, h) = (p.width as i64, p.height as i64);
    let short = w.min(h) as f32;
    let text = Text {
        font,
        scale: PxScale::from((short / 40.0).max(10.0)),
    };
    let values = tick_values(&bar.map, bar.ticks);
    let labels: Vec<String> = values.iter().map(|&v| tick_label(v)).collect();
    let label_w = labels.iter().map(|l| text.width(l)).fold(0.0f32, f32::max) as i64;
    let asc = text.ascent().round() as i64;
    let margin = (short / 30.0).max(4.0) as i64;
    let thick = (short / 30.0).max(8.0) as i64;
    let tick_len = (thick / 3).max(2);
    let color_at = |t: f64| bar.map.at_fraction(t).map(color_byte);
    match bar.position {
        BarPosition::Right => {
            let len = (h as f64 * 0.6) as i64;
            let x0 = w - margin - label_w - tick_len - 2 - thick;
            let y0 = (h - len) / 2;
            // Row k from the bottom shows the map at the middle of its share.
            for k in 0..len {
                let c = color_at((k as f64 + 0.5) / len as f64);
                fill_rect(p, x0, y0 + len - 1 - k, thick, 1, c);
            }
            frame(p, x0, y0, thick, len, ink);
            for (i, label) in labels.iter().enumerate() {
                let t = i as f64 / (labels.len() - 1) as f64;
                let y = y0 + len - 1 - (t * (len - 1) as f64).round() as i64;
                fill_rect(p, x0 + thick, y, tick_len, 1, ink);
                let baseline = (y + asc / 2) as f32;
                text.draw(p, label, (x0 + thick + tick_len + 2) as f32, baseline, ink);
            }
            let tw = text.width(&bar.title);
            let tx = ((x0 + thick / 2) as f32 - tw / 2.0)
                .min((w - 2) as f32 - tw)
                .max(0.0);
            text.draw(p, &bar.title, tx.round(), (y0 - asc / 2 - 2) as f32, ink);
        }
        BarPosition::Bottom => {
            let len = (w as f64 * 0.6) as i64;
            let x0 = (w - len) / 2;
            let y0 = h - margin - asc - tick_len - 4 - thick;
            for k in 0..len {
                let c = color_at((k as f64 + 0.5) / len as f64);
                fill_rect(p, x0 + k, y0, 1, thick, c);
            }
            frame(p, x0, y0, len, thick, ink);
            for (i, label) in labels.iter().enumerate() {
                let t = i as f64 / (labels.len() - 1) as f64;
                let x = x0 + (t * (len - 1) as f64).round() as i64;
                fill_rect(p, x, y0 + thick, 1, tick_len, ink);
                let lw = text.width(label);
                let baseline = (y0 + thick + tick_len + 2 + asc) as f32;
                text.draw(p, label, (x as f32 - lw / 2.0).round(), baseline, ink);
            }
            let tw = text.width(&bar.title);
            text.draw(
                p,
                &bar.title,
                ((w as f32 - tw) / 2.0).round(),
                (y0 - asc / 2) as f32,
                ink,
            );
        }
    }
}

/// A one-pixel frame just outside the rectangle.
fn frame(p: &mut Picture, x0: i64, y0: i64, w: i64, h: i64, ink: [u8; 3]) {
    fill_rect(p, x0 - 1, y0 - 1, w + 2, 1, ink);
    fill_rect(p, x0 - 1, y0 + h, w + 2, 1, ink);
    fill_rect(p, x0 - 1, y0, 1, h, ink);
    fill_rect(p, x0 + w, y0, 1, h, ink);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_read_like_printf_g() {
        assert_eq!(tick_label(0.0), "0");
        assert_eq!(tick_label(0.25), "0.25");
        assert_eq!(tick_label(1500.0), "1500");
        assert_eq!(tick_label(-2.5), "-2.5");
        assert_eq!(tick_label(1.0 / 3.0), "0.3333");
        assert_eq!(tick_label(1.5e-5), "1.5e-05");
        assert_eq!(tick_label(2.0e7), "2e+07");
    }

    #[test]
    fn blending_is_the_stated_integer_rule() {
        let mut p = Picture {
            width: 1,
            height: 1,
            channels: 4,
            pixels: vec![100, 0, 255, 0],
        };
        blend(&mut p, 0, 0, [200, 255, 0], 128);
        // (200·128 + 100·127 + 127) / 255 = 150; (255·128 + 127)/255 = 128; (255·127+127)/255 = 127.
        assert_eq!(p.pixels, vec![150, 128, 127, 128]);
    }
}
