//! Steady flows over the SWASHES bump (Goutal & Maurel 1997), frictionless.
//!
//! SWASHES "Subcritical flow" and "Transcritical flow with shock" over a bump:
//! a 25 m channel with bed `z(x) = 0.2 − 0.05 (x − 10)²` for 8 < x < 12 m and
//! 0 elsewhere. The discharge per unit width q (m²/s) is constant, and on each
//! smooth stretch Bernoulli holds:
//!
//! ```text
//! E(h) + z = H,   E(h) = h + q² / (2 g h²)   (specific energy, m)
//! ⇔ h³ + (z − H) h² + q² / (2 g) = 0
//! ```
//!
//! E is convex in h with its minimum E_c = 3/2 h_c at the critical depth
//! h_c = (q²/g)^{1/3}. For E > E_c the cubic has two positive roots: the
//! subcritical one (h > h_c, Froude < 1) and the supercritical one
//! (h < h_c, Froude > 1); the third root is negative and never used.

use super::{critical_depth, find_root_bracketed, ROOT_RELATIVE_TOLERANCE};

/// Length of the SWASHES bump channel (m).
pub(crate) const BUMP_CHANNEL_LENGTH_M: f64 = 25.0;
/// Abscissa of the bump crest (m).
pub(crate) const BUMP_CREST_X_M: f64 = 10.0;
/// Height of the bump crest above the flat bed (m).
pub(crate) const BUMP_CREST_HEIGHT_M: f64 = 0.2;

/// Bed elevation (m) of the SWASHES bump at `x` (m):
/// `z = 0.2 − 0.05 (x − 10)²` for 8 < x < 12, else 0. Continuous, with kinks
/// at x = 8 and 12.
pub fn bump_bed(x: f64) -> f64 {
    if x > 8.0 && x < 12.0 {
        let dx = x - BUMP_CREST_X_M;
        BUMP_CREST_HEIGHT_M - 0.05 * dx * dx
    } else {
        0.0
    }
}

/// Which root of the Bernoulli equation to take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FlowBranch {
    /// h ≥ h_c, Froude ≤ 1 (the larger positive root).
    Subcritical,
    /// h ≤ h_c, Froude ≥ 1 (the smaller positive root).
    Supercritical,
}

/// Specific energy `E = h + q²/(2 g h²)` (m) of depth `h` (m) carrying `q`
/// (m²/s).
pub(crate) fn specific_energy(h: f64, q: f64, g: f64) -> f64 {
    h + q * q / (2.0 * g * h * h)
}

/// Depth h (m) with specific energy `specific_energy_m` = H − z (m) at
/// discharge `q` (m²/s), on the requested branch: the root of
/// `h + q²/(2 g h²) = E`.
///
/// Both roots are found by safeguarded Newton inside a bracket on which E is
/// monotone: subcritical in [h_c, E], supercritical in [q/√(2gE), h_c]
/// (at both outer ends E(h) > target). E equal to the critical energy
/// 3/2 h_c, to within round-off, returns h_c; E below it has no real flow and
/// returns NaN. q = 0 gives E (subcritical) or 0 (supercritical).
///
/// Near critical the two roots merge, so there h is only accurate to about
/// √ε relative (≈ 1e-8); elsewhere to a few ulps.
pub(crate) fn bernoulli_depth(specific_energy_m: f64, q: f64, g: f64, branch: FlowBranch) -> f64 {
    let target = specific_energy_m;
    if q == 0.0 {
        return match branch {
            FlowBranch::Subcritical => target,
            FlowBranch::Supercritical => 0.0,
        };
    }
    let h_c = critical_depth(q, g);
    let excess = |h: f64| {
        (
            specific_energy(h, q, g) - target,
            1.0 - q * q / (g * h * h * h),
        )
    };
    let excess_at_critical = excess(h_c).0;
    if excess_at_critical >= 0.0 {
        // Rounding in E itself is ~ε·E; allow a little more.
        return if excess_at_critical <= 16.0 * f64::EPSILON * target {
            h_c
        } else {
            f64::NAN
        };
    }
    let tolerance = ROOT_RELATIVE_TOLERANCE * h_c;
    match branch {
        FlowBranch::Subcritical => find_root_bracketed(excess, h_c, target, tolerance),
        FlowBranch::Supercritical => {
            let h_min = q.abs() / (2.0 * g * target).sqrt();
            find_root_bracketed(excess, h_min, h_c, tolerance)
        }
    }
}

/// Momentum function `M(h) = q²/h + g h²/2` (m³/s²); a hydraulic jump joins
/// two depths with equal M (Rankine–Hugoniot for a steady jump).
fn momentum_function(h: f64, q: f64, g: f64) -> f64 {
    q * q / h + 0.5 * g * h * h
}

/// Depth (m) of the SWASHES subcritical flow over the bump at `x` (m), for
/// discharge `q` (m²/s) and imposed outlet depth `h_out` (m) where z = 0.
/// SWASHES case: q = 4.42 m²/s, h_out = 2 m.
///
/// Bernoulli with the outlet head H = h_out + q²/(2 g h_out²):
/// `h³ + (z − q²/(2 g h_out²) − h_out) h² + q²/(2g) = 0`, subcritical
/// (largest) root everywhere.
///
/// Returns NaN if the case is not subcritical throughout: h_out below
/// critical, or too little head to pass the crest without going critical
/// (H − 0.2 < 3/2 h_c).
pub fn subcritical_bump(x: f64, q: f64, h_out: f64, g: f64) -> f64 {
    let head = specific_energy(h_out, q, g);
    let h_c = critical_depth(q, g);
    if h_out < h_c || head - BUMP_CREST_HEIGHT_M < 1.5 * h_c {
        return f64::NAN;
    }
    bernoulli_depth(head - bump_bed(x), q, g, FlowBranch::Subcritical)
}

/// The SWASHES transcritical flow with a hydraulic jump over the bump, with
/// its jump position precomputed (cheap to copy; use it to sample a field).
///
/// Structure, for discharge q and outlet depth h_out (SWASHES case q =
/// 0.18 m²/s, h_out = 0.33 m):
/// * x ≤ 10 (upstream of the crest): subcritical root with the critical head
///   H₁ = 3/2 h_c + 0.2, so that h = h_c and Froude = 1 exactly at the crest;
/// * 10 < x < x_s: supercritical root with the same head H₁;
/// * x ≥ x_s: subcritical root with the outlet head
///   H₂ = h_out + q²/(2 g h_out²).
///
/// The jump position x_s ∈ (10, 12) is where the supercritical depth h₁(x)
/// and the downstream subcritical depth h₂(x) satisfy Rankine–Hugoniot,
/// `q² (1/h₁ − 1/h₂) + g/2 (h₁² − h₂²) = 0` (equal momentum function
/// M = q²/h + g h²/2), found by bisection to ~1e-13 m. For the SWASHES case
/// (g = 9.81) this gives x_s ≈ 11.6656 m, h₁ ≈ 0.0760 m, h₂ ≈ 0.2593 m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TranscriticalBump {
    q: f64,
    g: f64,
    critical_depth: f64,
    downstream_head: f64,
    jump_x: f64,
}

impl TranscriticalBump {
    /// Sets up the case for discharge `q` (m²/s), outlet depth `h_out` (m) and
    /// gravity `g` (m/s²). If the parameters give no jump on the lee face of
    /// the bump (10 < x_s ≤ 12) the jump position is NaN and depths
    /// downstream of the crest are NaN: h_out too high pushes the jump over
    /// the crest (the flow is subcritical throughout), too low pushes it off
    /// the bump onto the flat bed, where its position is not determined.
    pub fn new(q: f64, h_out: f64, g: f64) -> Self {
        let critical_depth = critical_depth(q, g);
        let downstream_head = specific_energy(h_out, q, g);
        let mut case = TranscriticalBump {
            q,
            g,
            critical_depth,
            downstream_head,
            jump_x: f64::NAN,
        };
        // The downstream subcritical branch exists only where H₂ − z ≥ 3/2 h_c,
        // i.e. downstream of x_exist on the lee face. There h₂ = h_c minimises
        // M, so the mismatch M(h₁) − M(h₂) is positive; it must be negative at
        // the foot (x = 12) for a jump to sit on the bump. A downstream head
        // that exists everywhere over the crest drowns the jump (mismatch
        // already negative at the crest): no transcritical solution.
        let crest_clearance = downstream_head - 1.5 * critical_depth - BUMP_CREST_HEIGHT_M;
        if crest_clearance.is_nan() || crest_clearance >= 0.0 {
            return case;
        }
        // Nudged downstream so rounding cannot leave h₂ undefined at the end.
        let x_exist = BUMP_CREST_X_M + (-crest_clearance / 0.05).sqrt() + 1e-9;
        let jump_mismatch = |x: f64| {
            let (h1, h2) = case.conjugate_candidates(x);
            momentum_function(h1, q, g) - momentum_function(h2, q, g)
        };
        case.jump_x = bisect(jump_mismatch, x_exist, 12.0, 1e-13);
        case
    }

    /// Jump position x_s (m), NaN if there is none on the lee face.
    pub fn jump_position(&self) -> f64 {
        self.jump_x
    }

    /// Depths (m) just upstream (supercritical) and downstream (subcritical)
    /// of the jump.
    pub fn jump_depths(&self) -> (f64, f64) {
        self.conjugate_candidates(self.jump_x)
    }

    /// Upstream energy head H₁ = 3/2 h_c + 0.2 (m above the flat bed).
    pub fn upstream_head(&self) -> f64 {
        1.5 * self.critical_depth + BUMP_CREST_HEIGHT_M
    }

    /// Outlet energy head H₂ = h_out + q²/(2 g h_out²) (m).
    pub fn downstream_head(&self) -> f64 {
        self.downstream_head
    }

    /// Exact depth h (m) at `x` (m); branches as described on the type.
    pub fn depth(&self, x: f64) -> f64 {
        if x <= BUMP_CREST_X_M {
            bernoulli_depth(
                self.upstream_energy(x),
                self.q,
                self.g,
                FlowBranch::Subcritical,
            )
        } else if x < self.jump_x {
            bernoulli_depth(
                self.upstream_energy(x),
                self.q,
                self.g,
                FlowBranch::Supercritical,
            )
        } else if self.jump_x.is_nan() {
            f64::NAN
        } else {
            let energy = self.downstream_head - bump_bed(x);
            bernoulli_depth(energy, self.q, self.g, FlowBranch::Subcritical)
        }
    }

    /// Specific energy on the upstream head, written relative to the crest so
    /// that it is exactly 3/2 h_c at x = 10 (Froude exactly 1 there).
    fn upstream_energy(&self, x: f64) -> f64 {
        1.5 * self.critical_depth + (BUMP_CREST_HEIGHT_M - bump_bed(x))
    }

    /// (supercritical depth on H₁, subcritical depth on H₂) at x.
    fn conjugate_candidates(&self, x: f64) -> (f64, f64) {
        let h1 = bernoulli_depth(
            self.upstream_energy(x),
            self.q,
            self.g,
            FlowBranch::Supercritical,
        );
        let h2 = bernoulli_depth(
            self.downstream_head - bump_bed(x),
            self.q,
            self.g,
            FlowBranch::Subcritical,
        );
        (h1, h2)
    }
}

/// Depth (m) of the SWASHES transcritical flow with shock at `x` (m); see
/// [`TranscriticalBump`] for the branches. SWASHES case: q = 0.18 m²/s,
/// h_out = 0.33 m. Recomputes the jump position on every call; to sample a
/// field build a [`TranscriticalBump`] once.
pub fn transcritical_bump_shock(x: f64, q: f64, h_out: f64, g: f64) -> f64 {
    TranscriticalBump::new(q, h_out, g).depth(x)
}

/// Jump position x_s (m) of the transcritical flow with shock (NaN if none on
/// the lee face of the bump); see [`TranscriticalBump`].
#[cfg(test)]
pub(crate) fn transcritical_bump_jump_position(q: f64, h_out: f64, g: f64) -> f64 {
    TranscriticalBump::new(q, h_out, g).jump_position()
}

/// Root of `f` on [a, b] by bisection to an interval of width `x_tol`; NaN if
/// f(a), f(b) do not have opposite signs (or are NaN).
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, x_tol: f64) -> f64 {
    let fa = f(a);
    let fb = f(b);
    if let Some(root) = super::root_at_ends(a, fa, b, fb) {
        return root;
    }
    let a_is_negative = fa < 0.0;
    while (b - a).abs() > x_tol {
        let mid = 0.5 * (a + b);
        let f_mid = f(mid);
        if f_mid.is_nan() {
            return f64::NAN;
        }
        if (f_mid < 0.0) == a_is_negative {
            a = mid;
        } else {
            b = mid;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.81;

    fn froude(h: f64, q: f64) -> f64 {
        q / (h * (G * h).sqrt())
    }

    #[test]
    fn bed_shape() {
        assert_eq!(bump_bed(10.0), 0.2);
        assert_eq!(bump_bed(8.0), 0.0);
        assert_eq!(bump_bed(12.0), 0.0);
        assert!((bump_bed(9.0) - 0.15).abs() < 1e-15);
        assert_eq!(bump_bed(20.0), 0.0);
    }

    #[test]
    fn bernoulli_roots_lie_on_the_requested_branch() {
        let q = 1.0;
        let h_c = critical_depth(q, G);
        let energy = 2.0 * h_c;
        let sub = bernoulli_depth(energy, q, G, FlowBranch::Subcritical);
        let sup = bernoulli_depth(energy, q, G, FlowBranch::Supercritical);
        assert!(sub > h_c && sup < h_c);
        for h in [sub, sup] {
            // Root of the cubic h³ − E h² + q²/(2g).
            let cubic = h * h * h - energy * h * h + q * q / (2.0 * G);
            assert!(cubic.abs() < 1e-14, "cubic residual {cubic}");
        }
        assert_eq!(
            bernoulli_depth(1.5 * h_c, q, G, FlowBranch::Supercritical),
            h_c
        );
        assert!(bernoulli_depth(1.4 * h_c, q, G, FlowBranch::Subcritical).is_nan());
    }

    #[test]
    fn subcritical_bump_keeps_bernoulli_head_constant() {
        let (q, h_out) = (4.42, 2.0);
        let head = h_out + q * q / (2.0 * G * h_out * h_out);
        let mut min_depth = f64::INFINITY;
        for i in 0..=2500 {
            let x = 0.01 * i as f64;
            let h = subcritical_bump(x, q, h_out, G);
            let bernoulli = h + q * q / (2.0 * G * h * h) + bump_bed(x);
            assert!(
                (bernoulli - head).abs() < 1e-10,
                "x={x}: {bernoulli} vs {head}"
            );
            assert!(froude(h, q) < 1.0);
            min_depth = min_depth.min(h);
        }
        assert!((subcritical_bump(25.0, q, h_out, G) - h_out).abs() < 1e-14);
        // Subcritical flow dips over the bump: minimum depth at the crest.
        assert_eq!(min_depth, subcritical_bump(10.0, q, h_out, G));
        assert!(subcritical_bump(10.0, q, 0.5, G).is_nan());
    }

    #[test]
    fn transcritical_is_critical_at_crest_and_jump_satisfies_rankine_hugoniot() {
        let (q, h_out) = (0.18, 0.33);
        let case = TranscriticalBump::new(q, h_out, G);
        let h_crest = case.depth(BUMP_CREST_X_M);
        assert!((froude(h_crest, q) - 1.0).abs() < 1e-12);
        assert!((transcritical_bump_shock(BUMP_CREST_X_M, q, h_out, G) - h_crest).abs() < 1e-15);

        let x_s = transcritical_bump_jump_position(q, h_out, G);
        assert_eq!(x_s, case.jump_position());
        assert!((x_s - 11.6656).abs() < 1e-4, "jump at {x_s}");
        let (h1, h2) = case.jump_depths();
        let rh = q * q * (1.0 / h1 - 1.0 / h2) + 0.5 * G * (h1 * h1 - h2 * h2);
        assert!(
            rh.abs() < 1e-10 * momentum_function(h1, q, G),
            "RH residual {rh}"
        );
        assert!(froude(h1, q) > 1.0 && froude(h2, q) < 1.0 && h2 > h1);
        let eps = 1e-9;
        assert!((case.depth(x_s - eps) - h1).abs() < 1e-8);
        assert!((case.depth(x_s + eps) - h2).abs() < 1e-8);
        assert!((case.depth(BUMP_CHANNEL_LENGTH_M) - h_out).abs() < 1e-14);
    }

    #[test]
    fn transcritical_branches_and_heads() {
        let (q, h_out) = (0.18, 0.33);
        let case = TranscriticalBump::new(q, h_out, G);
        let x_s = case.jump_position();
        for i in 0..=2500 {
            let x = 0.01 * i as f64;
            let h = case.depth(x);
            let head = specific_energy(h, q, G) + bump_bed(x);
            if x < x_s {
                assert!((head - case.upstream_head()).abs() < 1e-10, "x={x}");
            } else {
                assert!((head - case.downstream_head()).abs() < 1e-10, "x={x}");
            }
            let fr = froude(h, q);
            if x < BUMP_CREST_X_M - 1e-6 || x > x_s {
                assert!(fr < 1.0, "x={x}: Fr={fr}");
            } else if x > BUMP_CREST_X_M + 1e-6 {
                assert!(fr > 1.0, "x={x}: Fr={fr}");
            }
        }
        // Continuous through the crest (the two roots merge there).
        let left = case.depth(BUMP_CREST_X_M - 1e-6);
        let right = case.depth(BUMP_CREST_X_M + 1e-6);
        assert!((left - right).abs() < 1e-5 * case.depth(BUMP_CREST_X_M));
        // A downstream level too high drowns the jump; too low pushes it off
        // the bump. Neither is this transcritical case.
        assert!(transcritical_bump_jump_position(q, 0.6, G).is_nan());
        assert!(transcritical_bump_shock(15.0, q, 0.6, G).is_nan());
        assert!(transcritical_bump_jump_position(q, 0.2, G).is_nan());
        // Higher tailwater pushes the jump upstream, towards the crest.
        assert!(transcritical_bump_jump_position(q, 0.34, G) < x_s);
    }
}
