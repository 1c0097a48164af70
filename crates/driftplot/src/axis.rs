//! One axis of a figure: a linear or base-10 logarithmic map from data to pixels with
//! "nice" tick positions (1-2-5 steps; decades on a log axis) and tick labels, as a
//! plotters coordinate ([`plotters::coord::ranged1d::Ranged`]). One type for both scales
//! keeps the chart code free of a type per axis combination.
use plotters::coord::ranged1d::{
    KeyPointHint, KeyPointWeight, NoDefaultFormatting, Ranged, ValueFormatter,
};
use std::ops::Range;

/// A data range `[lo, hi]` (lo < hi; both > 0 on a log axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

impl Scale {
    pub fn linear(lo: f64, hi: f64) -> Self {
        Scale { lo, hi, log: false }
    }

    pub fn log(lo: f64, hi: f64) -> Self {
        Scale { lo, hi, log: true }
    }

    fn t(&self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }

    /// Position of `v` on the axis as a fraction: 0 at `lo`, 1 at `hi`.
    pub fn fraction(&self, v: f64) -> f64 {
        (self.t(v) - self.t(self.lo)) / (self.t(self.hi) - self.t(self.lo))
    }

    /// Pixel of `v` when `lo` is at pixel `a` and `hi` at pixel `b`.
    pub fn pixel(&self, v: f64, a: i32, b: i32) -> i32 {
        let f = self.fraction(v);
        let p = a as f64 + f * (b - a) as f64;
        p.clamp(-1e6, 1e6).round() as i32
    }

    /// Major tick positions, at most about `max` of them.
    pub fn ticks(&self, max: usize) -> Vec<f64> {
        if self.log {
            log_ticks(self.lo, self.hi, max)
        } else {
            linear_ticks(self.lo, self.hi, max)
        }
    }

    /// Minor tick positions (for the light grid): 2..9 × each decade on a log axis, a fifth
    /// of the major step on a linear one.
    pub fn minor_ticks(&self, max_major: usize) -> Vec<f64> {
        if self.log {
            let (a, b) = (
                self.lo.log10().floor() as i32,
                self.hi.log10().ceil() as i32,
            );
            if b - a > 6 {
                return vec![];
            }
            let mut out = vec![];
            for e in a..=b {
                for m in 1..10 {
                    let v = m as f64 * 10f64.powi(e);
                    if v >= self.lo && v <= self.hi {
                        out.push(v);
                    }
                }
            }
            out
        } else {
            let step = nice_step((self.hi - self.lo) / max_major.max(1) as f64) / 5.0;
            linear_ticks_with_step(self.lo, self.hi, step)
        }
    }

    /// The label of a tick at `v`.
    pub fn label(&self, v: f64) -> String {
        if self.log {
            format_log_tick(v)
        } else {
            let t = self.ticks(10);
            let step = if t.len() >= 2 {
                t[1] - t[0]
            } else {
                nice_step((self.hi - self.lo) / 8.0)
            };
            format_linear_tick(v, step)
        }
    }

    /// The label of a tick at `v` among ticks `step` apart (linear axes).
    pub fn label_with_step(&self, v: f64, step: f64) -> String {
        if self.log {
            format_log_tick(v)
        } else {
            format_linear_tick(v, step)
        }
    }
}

/// A step of 1, 2 or 5 × 10^k not smaller than `raw`.
pub fn nice_step(raw: f64) -> f64 {
    if raw.is_nan() || raw <= 0.0 || raw.is_infinite() {
        return 1.0;
    }
    let e = raw.log10().floor();
    let base = 10f64.powf(e);
    let m = raw / base;
    let nice = if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * base
}

fn linear_ticks_with_step(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    if last - first > 10_000 {
        return vec![];
    }
    // k × m × 10^e, computed so that 0.3 is the f64 nearest 0.3 and not 3 × 0.1.
    let e = (step.log10() + 1e-9).floor() as i32;
    let m = (step / 10f64.powi(e)).round() as i64;
    (first..=last)
        .map(|k| {
            let n = (k * m) as f64;
            if e < 0 {
                n / 10f64.powi(-e)
            } else {
                n * 10f64.powi(e)
            }
        })
        .collect()
}

/// Ticks at a 1-2-5 step with at most `max` of them within `[lo, hi]`.
pub fn linear_ticks(lo: f64, hi: f64, max: usize) -> Vec<f64> {
    let max = max.max(2);
    let mut step = nice_step((hi - lo) / max as f64);
    loop {
        let t = linear_ticks_with_step(lo, hi, step);
        if t.len() <= max {
            return t;
        }
        step = nice_step(step * 1.01);
    }
}

/// Decades within `[lo, hi]`; with 1 to 3 decades also 2 and 5 times each (or every
/// second decade when there are too many).
pub fn log_ticks(lo: f64, hi: f64, max: usize) -> Vec<f64> {
    let (a, b) = (lo.log10(), hi.log10());
    let (ea, eb) = ((a - 1e-9).floor() as i32, (b + 1e-9).ceil() as i32);
    let in_range = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let decades: Vec<f64> = (ea..=eb)
        .map(|e| 10f64.powi(e))
        .filter(|&v| in_range(v))
        .collect();
    if decades.len() < 2 || (b - a) < 1.5 {
        let mut out = vec![];
        for e in ea..=eb {
            for m in [1.0, 2.0, 5.0] {
                let v = m * 10f64.powi(e);
                if in_range(v) {
                    out.push(v);
                }
            }
        }
        if out.len() >= 2 {
            return out;
        }
        // Less than a factor 2: linear ticks read better.
        return linear_ticks(lo, hi, max);
    }
    let mut every = 1;
    while decades.len().div_ceil(every) > max.max(2) {
        every += 1;
    }
    decades.into_iter().step_by(every).collect()
}

fn format_linear_tick(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    // Scientific only for magnitudes no plan or chart needs written out; projected
    // coordinates (a UTM northing of 4,000,100 m on ticks 50 m apart) keep every digit the
    // step needs, else neighbouring ticks read the same ("4.0e6").
    if !(1e-4..1e9).contains(&a) {
        return format!("{v:.1e}");
    }
    let decimals = if step >= 1.0 {
        0
    } else {
        (-(step.log10() + 1e-9).floor()) as usize
    };
    format!("{v:.decimals$}")
}

fn format_log_tick(v: f64) -> String {
    let a = v.abs();
    if (1e-4..1e5).contains(&a) {
        // 0.0001 ... 10000 written out, without trailing zeros.
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        return s.to_string();
    }
    let e = a.log10().round() as i32;
    let m = v / 10f64.powi(e);
    if (m - 1.0).abs() < 1e-6 {
        format!("1e{e}")
    } else {
        format!("{m:.0}e{e}")
    }
}

impl Ranged for Scale {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.pixel(*value, limit.0, limit.1)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        let n = hint.max_num_points();
        match hint.weight() {
            KeyPointWeight::Bold => self.ticks(n.min(10)),
            KeyPointWeight::Any => self.minor_ticks(10),
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

impl ValueFormatter<f64> for Scale {
    fn format(value: &f64) -> String {
        format!("{value}")
    }

    fn format_ext(&self, value: &f64) -> String {
        self.label(*value)
    }
}

/// A data range for the finite values of `values` (positive ones only when `log`), padded
/// by 5 % on a linear axis and by a factor on a log axis; `None` when there is no such value.
pub fn auto_range(values: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return None;
    }
    if log {
        if hi / lo < 1.0 + 1e-9 {
            return Some((lo / 2.0, hi * 2.0));
        }
        let pad = (hi / lo).powf(0.05);
        Some((lo / pad, hi * pad))
    } else {
        if hi - lo <= 1e-12 * hi.abs().max(1.0) {
            let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            return Some((lo - d, hi + d));
        }
        let pad = 0.05 * (hi - lo);
        Some((lo - pad, hi + pad))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_use_1_2_5_steps() {
        assert_eq!(
            linear_ticks(0.0, 10.0, 6),
            vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
        );
        assert_eq!(linear_ticks(0.0, 1.0, 3), vec![0.0, 0.5, 1.0]);
        assert_eq!(
            linear_ticks(-0.3, 0.3, 8),
            vec![-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3]
        );
    }

    #[test]
    fn log_ticks_are_decades_or_1_2_5() {
        assert_eq!(log_ticks(1.0, 1000.0, 10), vec![1.0, 10.0, 100.0, 1000.0]);
        assert_eq!(log_ticks(1.0, 10.0, 10), vec![1.0, 2.0, 5.0, 10.0]);
        let many = log_ticks(1e-8, 1e2, 6);
        assert!(many.len() <= 6 && many.contains(&1e-8), "{many:?}");
    }

    #[test]
    fn log_scale_puts_the_geometric_mean_in_the_middle() {
        let s = Scale::log(1.0, 100.0);
        assert_eq!(s.pixel(10.0, 0, 200), 100);
        assert_eq!(s.pixel(1.0, 0, 200), 0);
        assert_eq!(Scale::linear(0.0, 100.0).pixel(10.0, 0, 200), 20);
    }

    #[test]
    fn labels_read_naturally() {
        let s = Scale::linear(0.0, 1.0);
        assert_eq!(s.label(0.5), "0.5");
        assert_eq!(Scale::linear(0.0, 300.0).label(100.0), "100");
        assert_eq!(Scale::linear(2.78, 3.12).label(2.8), "2.80");
        assert_eq!(Scale::linear(2.78, 3.12).label_with_step(2.8, 0.1), "2.8");
        let l = Scale::log(1e-6, 1.0);
        assert_eq!(l.label(1e-6), "1e-6");
        assert_eq!(l.label(2e-5), "2e-5");
        assert_eq!(l.label(1e-4), "0.0001");
        assert_eq!(l.label(0.01), "0.01");
        assert_eq!(l.label(100.0), "100");
    }
}

#[cfg(test)]
mod tick_tests {
    use super::format_linear_tick;

    /// Ticks of projected coordinates differ in their labels; small and huge values stay short.
    #[test]
    fn linear_ticks_of_large_coordinates_keep_their_digits() {
        let labels: Vec<String> = [4_000_000.0, 4_000_050.0, 4_000_100.0]
            .iter()
            .map(|&v| format_linear_tick(v, 50.0))
            .collect();
        assert_eq!(labels, ["4000000", "4000050", "4000100"]);
        assert_eq!(format_linear_tick(386_250.0, 50.0), "386250");
        assert_eq!(format_linear_tick(0.25, 0.05), "0.25");
        assert_eq!(format_linear_tick(3.0e10, 1.0e9), "3.0e10");
        assert_eq!(format_linear_tick(2.0e-5, 1.0e-5), "2.0e-5");
    }
}
