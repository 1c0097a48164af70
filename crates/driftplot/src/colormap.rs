//! Colour maps: a value in `[lo, hi]` → an RGB colour, by linear interpolation between
//! evenly spaced anchor colours.

/// A colour map given by evenly spaced anchors (the first at 0, the last at 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Colormap {
    pub name: &'static str,
    anchors: &'static [(u8, u8, u8)],
}

/// matplotlib's viridis sampled at 0, 1/8, ..., 1: perceptually uniform, readable in grey
/// and by most colour-blind readers.
pub const VIRIDIS: Colormap = Colormap {
    name: "viridis",
    anchors: &[
        (68, 1, 84),
        (71, 45, 123),
        (59, 82, 139),
        (44, 114, 142),
        (33, 145, 140),
        (40, 174, 128),
        (94, 201, 98),
        (173, 220, 48),
        (253, 231, 37),
    ],
};

impl Default for Colormap {
    fn default() -> Self {
        VIRIDIS
    }
}

impl Colormap {
    /// Colour at `t` in [0, 1] (clamped; NaN gives the colour at 0).
    pub fn at(&self, t: f64) -> (u8, u8, u8) {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let n = self.anchors.len() - 1;
        let pos = t * n as f64;
        let k = (pos.floor() as usize).min(n - 1);
        let f = pos - k as f64;
        let (a, b) = (self.anchors[k], self.anchors[k + 1]);
        let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
        (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
    }

    /// Colour of `value` on the range `[lo, hi]` (a degenerate range gives the middle).
    pub fn map(&self, value: f64, lo: f64, hi: f64) -> (u8, u8, u8) {
        if hi > lo {
            self.at((value - lo) / (hi - lo))
        } else {
            self.at(0.5)
        }
    }

    /// The colour at 0 and at 1.
    pub fn extremes(&self) -> [(u8, u8, u8); 2] {
        [self.anchors[0], self.anchors[self.anchors.len() - 1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_midpoints_are_the_anchors() {
        assert_eq!(VIRIDIS.at(0.0), (68, 1, 84));
        assert_eq!(VIRIDIS.at(1.0), (253, 231, 37));
        assert_eq!(VIRIDIS.at(0.5), (33, 145, 140));
        assert_eq!(VIRIDIS.at(-3.0), VIRIDIS.at(0.0));
        assert_eq!(VIRIDIS.at(7.0), VIRIDIS.at(1.0));
        assert_eq!(VIRIDIS.map(2.0, 1.0, 3.0), VIRIDIS.at(0.5));
    }

    #[test]
    fn interpolates_between_anchors() {
        let c = VIRIDIS.at(1.0 / 16.0);
        assert_eq!(c, (70, 23, 104)); // halfway between the first two anchors
    }
}
