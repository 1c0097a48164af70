//! The root of a monotone function of one variable, for the closed-form-less equations of the
//! models (a floating sphere's draft, the inlet's Riemann-invariant depth).

/// The root of a monotone `f` in the bracket `[lo, hi]`: Newton's method from the middle,
/// `f_df(x)` giving f(x) and f′(x), the bracket shrunk by the sign of f at every iterate; a
/// step that leaves the bracket (or a zero slope) bisects instead. `decreasing`: f falls
/// across the bracket (it rises otherwise). Stops when a step is at most `tol(x)`, or after
/// 100 iterations.
#[inline]
pub(crate) fn bracketed_newton(
    f_df: impl Fn(f64) -> (f64, f64),
    decreasing: bool,
    mut lo: f64,
    mut hi: f64,
    tol: impl Fn(f64) -> f64,
) -> f64 {
    let mut x = 0.5 * (lo + hi);
    for _ in 0..100 {
        let (f, df) = f_df(x);
        if (f > 0.0) != decreasing {
            hi = x;
        } else {
            lo = x;
        }
        let mut next = if df != 0.0 {
            x - f / df
        } else {
            0.5 * (lo + hi)
        };
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - x).abs() <= tol(x) {
            return next;
        }
        x = next;
    }
    x
}
