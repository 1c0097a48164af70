//! The one font of every figure, compiled in, and the text layout done with it.
//!
//! The font is Ubuntu Light from the `epaint_default_fonts` crate (Ubuntu Font Licence 1.0,
//! which allows embedding and redistribution; the licence text ships with that crate). No
//! system font is looked up. Text is laid out here with `ab_glyph` (advance widths, kerning
//! and each glyph's side bearing) and drawn by [`crate::canvas::Canvas`]; plotters' own
//! `ab_glyph` path drops the side bearings, which spaces letters unevenly. The font is
//! also registered with plotters, as a fallback for any text plotters would draw itself.
use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use plotters::style::{register_font, FontStyle};
use std::sync::OnceLock;

/// The family every text style of this crate names.
pub const FAMILY: &str = "sans-serif";

/// The parsed font (registered with plotters on first use).
pub fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| {
        let bytes = epaint_default_fonts::UBUNTU_LIGHT;
        for style in [FontStyle::Normal, FontStyle::Bold] {
            // Cannot fail for a font that FontRef parses below.
            let _ = register_font(FAMILY, style, bytes);
        }
        match FontRef::try_from_slice(bytes) {
            Ok(f) => f,
            Err(_) => unreachable!("the bundled Ubuntu Light font parses"),
        }
    })
}

/// Makes sure the font is loaded and registered. Called by every figure function.
pub fn ensure_registered() {
    let _ = font();
}

/// The glyphs of `text` at the caret position [px] of each (advance widths and kerning), then
/// the caret after the last: the advance width of the whole.
fn layout(
    scaled: &impl ScaleFont<&'static FontRef<'static>>,
    text: &str,
) -> (Vec<(ab_glyph::GlyphId, f32)>, f32) {
    let font = font();
    let mut caret = 0.0f32;
    let mut prev = None;
    let mut glyphs = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            caret += scaled.kern(p, id);
        }
        glyphs.push((id, caret));
        caret += scaled.h_advance(id);
        prev = Some(id);
    }
    (glyphs, caret)
}

/// One positioned glyph coverage callback: (x, y, coverage) relative to the top left of the
/// text's layout box.
pub fn rasterize(text: &str, size_px: f64, mut put: impl FnMut(i32, i32, f32)) {
    let font = font();
    let scale = PxScale::from(size_px as f32);
    let scaled = font.as_scaled(scale);
    let ascent = scaled.ascent();
    for (id, caret) in layout(&scaled, text).0 {
        let glyph = id.with_scale_and_position(scale, ab_glyph::point(caret, ascent));
        if let Some(outline) = font.outline_glyph(glyph) {
            let b = outline.px_bounds();
            let (x0, y0) = (b.min.x as i32, b.min.y as i32);
            outline.draw(|gx, gy, cov| put(x0 + gx as i32, y0 + gy as i32, cov));
        }
    }
}

/// Width and height [px] of the layout box of `text` at `size_px`: the advance width and
/// ascent − descent.
pub fn text_size(text: &str, size_px: f64) -> (u32, u32) {
    let scaled = font().as_scaled(PxScale::from(size_px as f32));
    let w = layout(&scaled, text).1;
    let h = scaled.ascent() - scaled.descent();
    (w.ceil().max(0.0) as u32, h.ceil().max(0.0) as u32)
}
