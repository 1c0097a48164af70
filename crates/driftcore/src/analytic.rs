//! Exact solutions of the shallow-water equations, used as references by the
//! validation tests, the `verify` command and the Python tooling.
//!
//! Every solution comes from, or is checked against, Delestre et al. (2013),
//! "SWASHES: a compilation of shallow water analytic solutions for hydraulic
//! and environmental studies", Int. J. Numer. Meth. Fluids 72:269–300
//! (cited below as SWASHES, with the case title), plus the original papers:
//! Stoker (1957), Ritter (1892), Thacker (1981), MacDonald et al. (1997).
//!
//! Conventions shared by every function:
//! * SI units: lengths and depths in m, time in s, velocities in m/s,
//!   discharge per unit width `q` in m²/s, total discharge in m³/s.
//! * `g` (m/s²) is always an explicit argument; nothing assumes 9.81.
//! * `x` increases downstream; `z` is the bed elevation, `h` the depth, and the
//!   free surface is `h + z`.
//! * Everything is a pure `f64` function or a small `Copy` value, except
//!   [`MacDonald`], which owns one precomputed bed table.
//! * Parameters outside a solution's range give NaN rather than a panic, so a
//!   bad case shows up as a NaN error norm instead of aborting a verify run.
//!   Only [`norms`] panics, on mismatched slice lengths (a programming error).

mod bridge;
mod bump;
mod channel;
mod dam_break;
mod macdonald;
mod step;
mod thacker;

pub(crate) use bridge::{momentum_cd, momentum_upstream_depth, yarnell_afflux, yarnell_k};
pub(crate) use bump::BUMP_CHANNEL_LENGTH_M;
pub use bump::{bump_bed, subcritical_bump, transcritical_bump_shock, TranscriticalBump};
pub use channel::{critical_depth, normal_depth_rectangular};
pub use dam_break::{ritter, ritter_front, stoker, stoker_state, StokerState};
pub use macdonald::{MacDonald, MacDonaldProfile};
pub use step::StepDamBreak;
pub(crate) use thacker::ThackerRadial;
pub use thacker::{ThackerParabola, ThackerPlanar};

/// Depth of a lake at rest: `h = max(0, level − z)`.
///
/// `level` is the free-surface elevation (m) and `z` the bed elevation (m),
/// both above the same datum. Points above the level are dry (h = 0).
/// SWASHES, "Lake at rest with an immersed bump" / "with an emerged bump".
pub fn lake_at_rest_depth(level: f64, z: f64) -> f64 {
    (level - z).max(0.0)
}

/// Weighted L1 and (masked) L∞ norms of the error `numeric − exact`.
///
/// ```text
/// L1   = Σ wᵢ |numericᵢ − exactᵢ| / Σ wᵢ
/// L∞   = max over wᵢ > 0 of |numericᵢ − exactᵢ|
/// ```
///
/// Weights are typically cell areas (m²) or lengths (m), so L1 is the
/// area-averaged error in the units of the field. A zero weight excludes the
/// entry from both norms (ghost cells, masked cells).
///
/// Returns `(NaN, NaN)` if no weight is positive. A NaN in `numeric` or
/// `exact` makes both norms NaN (deliberately, unlike `f64::max`, which would
/// silently skip it).
///
/// # Panics
/// If the three slices differ in length or a weight is negative or NaN.
pub fn norms(numeric: &[f64], exact: &[f64], weights: &[f64]) -> (f64, f64) {
    assert_eq!(
        numeric.len(),
        exact.len(),
        "norms: numeric and exact lengths differ"
    );
    assert_eq!(
        numeric.len(),
        weights.len(),
        "norms: numeric and weights lengths differ"
    );
    let mut weighted_error_sum = 0.0;
    let mut weight_sum = 0.0;
    let mut max_error: f64 = 0.0;
    for ((&num, &ex), &w) in numeric.iter().zip(exact).zip(weights) {
        assert!(w >= 0.0, "norms: weight {w} is negative or NaN");
        if w == 0.0 {
            continue;
        }
        let error = (num - ex).abs();
        weighted_error_sum += w * error;
        weight_sum += w;
        if error.is_nan() || error > max_error {
            max_error = error;
        }
        if max_error.is_nan() {
            return (f64::NAN, f64::NAN);
        }
    }
    if weight_sum > 0.0 {
        (weighted_error_sum / weight_sum, max_error)
    } else {
        (f64::NAN, f64::NAN)
    }
}

/// Observed order of convergence between two resolutions:
/// `p = ln(err_coarse / err_fine) / ln(ratio)`.
///
/// `ratio` is the refinement factor (Δx_coarse / Δx_fine, e.g. 2). Errors are
/// any consistent norm (e.g. from [`norms`]). Equal errors give 0; a zero
/// fine error gives +∞.
pub fn observed_order(err_coarse: f64, err_fine: f64, ratio: f64) -> f64 {
    (err_coarse / err_fine).ln() / ratio.ln()
}

/// The root on [a, b] when the values `fa`, `fb` at the ends decide it: an end where f is 0,
/// or NaN when they do not have opposite signs (or are NaN); None when it is strictly inside.
fn root_at_ends(a: f64, fa: f64, b: f64, fb: f64) -> Option<f64> {
    if fa == 0.0 {
        return Some(a);
    }
    if fb == 0.0 {
        return Some(b);
    }
    // Signs, not the product, which could underflow to 0.
    if fa.is_nan() || fb.is_nan() || fa.signum() == fb.signum() {
        return Some(f64::NAN);
    }
    None
}

/// Root of `f` bracketed by `a` and `b` by Newton's method safeguarded with
/// bisection (the "rtsafe" scheme of Numerical Recipes §9.4): a Newton step is
/// taken only if it stays inside the current bracket and shrinks it fast
/// enough, so convergence is guaranteed and quadratic near simple roots.
///
/// `f` returns `(value, derivative)`. A non-finite derivative forces bisection.
/// Stops when the last step is at most `x_tol` (absolute, in units of x).
/// Returns NaN if `f(a)` and `f(b)` do not have opposite signs.
fn find_root_bracketed(f: impl Fn(f64) -> (f64, f64), a: f64, b: f64, x_tol: f64) -> f64 {
    const MAX_ITERATIONS: usize = 200;
    let (fa, _) = f(a);
    let (fb, _) = f(b);
    if let Some(root) = root_at_ends(a, fa, b, fb) {
        return root;
    }
    // Keep f(neg) < 0 < f(pos); the two ends may be in either order.
    let (mut neg, mut pos) = if fa < 0.0 { (a, b) } else { (b, a) };
    let mut x = 0.5 * (a + b);
    let mut step_before_last = (b - a).abs();
    let mut step = step_before_last;
    let (mut fx, mut dfx) = f(x);
    for _ in 0..MAX_ITERATIONS {
        if fx == 0.0 {
            return x;
        }
        if fx.is_nan() {
            return f64::NAN;
        }
        let newton_leaves_bracket = ((x - pos) * dfx - fx) * ((x - neg) * dfx - fx) > 0.0;
        let newton_too_slow = (2.0 * fx).abs() > (step_before_last * dfx).abs();
        step_before_last = step;
        if !dfx.is_finite() || newton_leaves_bracket || newton_too_slow {
            step = 0.5 * (pos - neg);
            x = neg + step;
        } else {
            step = fx / dfx;
            x -= step;
        }
        if step.abs() <= x_tol {
            return x;
        }
        (fx, dfx) = f(x);
        if fx < 0.0 {
            neg = x;
        } else {
            pos = x;
        }
    }
    x
}

/// Relative tolerance for the root finders: a few ulps, so results are exact
/// to round-off wherever the root is well conditioned.
const ROOT_RELATIVE_TOLERANCE: f64 = 4.0 * f64::EPSILON;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lake_at_rest_clips_dry_points() {
        assert_eq!(lake_at_rest_depth(0.5, 0.2), 0.3);
        assert_eq!(lake_at_rest_depth(0.5, 0.7), 0.0);
        assert_eq!(lake_at_rest_depth(0.5, 0.5), 0.0);
    }

    #[test]
    fn norms_are_weighted_and_masked() {
        let numeric = [1.0, 2.0, 3.0, 100.0];
        let exact = [1.5, 2.0, 2.0, 0.0];
        let weights = [1.0, 2.0, 1.0, 0.0];
        let (l1, linf) = norms(&numeric, &exact, &weights);
        // (1·0.5 + 2·0 + 1·1) / 4; the zero-weight 100 is excluded from both.
        assert!((l1 - 0.375).abs() < 1e-15);
        assert_eq!(linf, 1.0);
    }

    #[test]
    fn norms_propagate_nan_and_handle_empty() {
        let (l1, linf) = norms(&[1.0, f64::NAN, 0.0], &[1.0, 1.0, 5.0], &[1.0, 1.0, 1.0]);
        assert!(l1.is_nan() && linf.is_nan());
        let (l1, linf) = norms(&[], &[], &[]);
        assert!(l1.is_nan() && linf.is_nan());
    }

    #[test]
    #[should_panic]
    fn norms_reject_length_mismatch() {
        norms(&[1.0], &[1.0, 2.0], &[1.0]);
    }

    #[test]
    fn observed_order_of_second_order_errors() {
        assert!((observed_order(4e-3, 1e-3, 2.0) - 2.0).abs() < 1e-12);
        assert!((observed_order(2.7e-2, 1e-3, 3.0) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn root_finder_converges_and_rejects_bad_brackets() {
        let root = find_root_bracketed(|x| (x * x - 2.0, 2.0 * x), 0.0, 3.0, 1e-15);
        assert!((root - 2f64.sqrt()).abs() < 1e-15);
        // Reversed bracket, derivative unusable (forces bisection).
        let root = find_root_bracketed(|x| (x.cos() - x, f64::NAN), 1.0, 0.0, 1e-15);
        assert!((root.cos() - root).abs() < 1e-14);
        assert!(find_root_bracketed(|x| (x * x + 1.0, 2.0 * x), -1.0, 1.0, 1e-15).is_nan());
    }
}
