//! The drawing backend of every figure: plotters' RGB bitmap backend, with text drawn by
//! [`crate::font`] (so letters are spaced by their real side bearings and kerning).
use plotters::prelude::BitMapBackend;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

use crate::error::draw_err;
use crate::font;
use crate::image::Image;
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, IntoDrawingArea, WHITE};

/// A `w` × `h` image: a white canvas that `draw` draws on, with what `draw` returns.
pub(crate) fn draw_image<T>(
    (w, h): (u32, u32),
    draw: impl FnOnce(DrawingArea<Canvas<'_>, Shift>) -> crate::Result<T>,
) -> crate::Result<(Image, T)> {
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let out = {
        let root = Canvas::new(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let out = draw(root.clone())?;
        root.present().map_err(draw_err)?;
        out
    };
    let image = Image {
        width: w,
        height: h,
        rgb: buf,
    };
    Ok((image, out))
}

/// An RGB buffer to draw on.
pub struct Canvas<'a> {
    inner: BitMapBackend<'a>,
}

impl<'a> Canvas<'a> {
    /// Draws into `buf`, which holds `w * h * 3` bytes.
    pub fn new(buf: &'a mut [u8], (w, h): (u32, u32)) -> Self {
        Canvas {
            inner: BitMapBackend::with_buffer(buf, (w, h)),
        }
    }
}

type Error = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

/// The primitives `BitMapBackend` implements itself are handed on to it; paths, circles and
/// polygons keep the trait's default rasterisation, which draws through those primitives (as
/// it does inside `BitMapBackend`); text is drawn by [`crate::font`].
impl DrawingBackend for Canvas<'_> {
    type ErrorType = Error;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        p: BackendCoord,
        c: BackendColor,
    ) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.draw_pixel(p, c)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Error>> {
        Ok(font::text_size(text, style.size()))
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Error>> {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let (w, h) = font::text_size(text, style.size());
        let (w, h) = (w as i32, h as i32);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -w,
            HPos::Center => -w / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -h / 2,
            VPos::Bottom => -h,
        };
        let trans = style.transform();
        let (cw, ch) = self.get_size();
        let mut result = Ok(());
        font::rasterize(text, style.size(), |x, y, cov| {
            if result.is_err() || cov <= 0.0 {
                return;
            }
            let (x, y) = trans.transform(x + dx, y + dy);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && y >= 0 && (x as u32) < cw && (y as u32) < ch {
                let c = BackendColor {
                    alpha: colour.alpha * cov.min(1.0) as f64,
                    rgb: colour.rgb,
                };
                result = self.inner.draw_pixel((x, y), c);
            }
        });
        result
    }
}
