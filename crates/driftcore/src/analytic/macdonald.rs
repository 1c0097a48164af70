//! MacDonald-type steady flow with Manning friction (MacDonald et al. 1997;
//! SWASHES "Long channel: 1000 m long, subcritical flow").
//!
//! The depth is prescribed and the bed is the one that makes it a steady
//! solution: for a wide rectangular channel (hydraulic radius R = h, the 1D
//! form SWASHES uses) with constant discharge q, steady momentum
//! `d/dx (q²/h + g h²/2) = −g h z' − g n² q² / h^{7/3}` gives
//!
//! ```text
//! z'(x) = (q² / (g h³) − 1) h'(x) − n² q² / h^{10/3}
//! ```

/// Steady subcritical flow with Manning friction over a manufactured bed.
///
/// Depth (m), with L the channel length and h_c = (q²/g)^{1/3}:
///
/// ```text
/// h(x) = h_c (1 + ½ exp(−16 (x/L − ½)²)),   0 ≤ x ≤ L
/// ```
///
/// For the SWASHES case (L = 1000 m, q = 2 m²/s, n = 0.033 s/m^{1/3})
/// h_c = (4/g)^{1/3}, which is SWASHES' prefactor; writing it as (q²/g)^{1/3}
/// keeps the flow subcritical (h > h_c) for any q. Boundary conditions for a
/// solver: inflow q at x = 0, outlet depth [`MacDonald::downstream_depth`].
///
/// The bed is integrated from the outlet, z(x) = −∫ₓᴸ z'(s) ds, so z(L) = 0
/// and the bed rises upstream. The cumulative integral is tabulated once at
/// construction on 4096 panels with 8-point Gauss–Legendre (compensated
/// summation); [`MacDonald::bed`] adds the same quadrature from the nearest
/// table node to x. For this smooth integrand both are exact to round-off
/// (the tests check 1e-10 of the total drop against an independent Simpson
/// rule; the observed difference at x = 0 is ~3e-16 relative).
#[derive(Debug, Clone)]
pub struct MacDonald {
    length_m: f64,
    q: f64,
    manning_n: f64,
    g: f64,
    /// h₀ in h(x) = h₀ (1 + ½ e^{−16(x/L − ½)²}): the critical depth (q²/g)^{1/3} times a
    /// scale (1 in SWASHES, where the ends sit at Froude 0.987).
    critical_depth: f64,
    /// Which depth profile (the SWASHES family member).
    profile: MacDonaldProfile,
    /// z at x_i = i L / N, i = 0..=N; the last entry is 0.
    bed_at_nodes: Vec<f64>,
}

/// The depth profiles of the family (h_c = (q²/g)^{1/3}, r = x/L; the bed follows from each).
///
/// - `Subcritical` (SWASHES long channel, 1000 m): h = s h_c (1 + ½ exp(−16 (r − ½)²)), s the
///   depth scale; both ends at Froude 0.987 for s = 1.
/// - `Supercritical` (SWASHES short domain, 100 m): h = s h_c (1 − ⅕ exp(−36 (r − ½)²)),
///   supercritical everywhere (Froude 1.00004 at the ends, 1.40 in the middle for s = 1).
///   Boundary conditions: depth and discharge at the inflow, free outflow.
/// - `SubSuperSubJump` (MacDonald et al. 1997, the SWASHES short-domain case with a shock,
///   n = 0.0328): subcritical inflow, a smooth transition through critical depth, supercritical
///   down to a hydraulic jump at r_s = 2/3, subcritical after it:
///   h = h_c (4/3 − r) − 0.9 r (r − 2/3) [m] for r ≤ 2/3, and with ρ = r − 2/3,
///   h = h_c (a₁ ρ⁴ + a₁ ρ³ − a₂ ρ² + a₃ ρ + a₄), (a₁ … a₄) = (0.674202, 21.7112, 14.492,
///   1.4305), for r > 2/3 (the depth scale is not used). The depths either side of the jump,
///   ⅔ h_c and 1.4305 h_c, are conjugate (Bélanger) to 1e-4 for q = 2 m²/s. The bed is
///   continuous across the jump (its slope is not).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MacDonaldProfile {
    Subcritical,
    Supercritical,
    SubSuperSubJump,
}

/// Polynomial coefficients of the subcritical branch after the jump (see [`MacDonaldProfile`]).
const JUMP_A: [f64; 4] = [0.674202, 21.7112, 14.492, 1.4305];
/// Position of the jump as a fraction of L.
const JUMP_R: f64 = 2.0 / 3.0;

/// Number of panels of the precomputed bed table (panel ≈ L/4096; accuracy
/// is at round-off long before this, the size only bounds the work per call).
const BED_TABLE_INTERVALS: usize = 4096;

/// 8-point Gauss–Legendre abscissae on [−1, 1] (positive half) and weights.
const GAUSS_NODES: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GAUSS_WEIGHTS: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

fn gauss_legendre_8(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let mid = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let sum: f64 = GAUSS_NODES
        .iter()
        .zip(GAUSS_WEIGHTS)
        .map(|(&node, weight)| weight * (f(mid - half * node) + f(mid + half * node)))
        .sum();
    half * sum
}

impl MacDonald {
    /// Case of length `length_m` (m), discharge per unit width `q` (m²/s),
    /// Manning coefficient `manning_n` (s/m^{1/3}) and gravity `g` (m/s²).
    /// SWASHES: `MacDonald::new(1000.0, 2.0, 0.033, 9.81)`.
    pub fn new(length_m: f64, q: f64, manning_n: f64, g: f64) -> Self {
        Self::with_depth_scale(length_m, q, manning_n, g, 1.0)
    }

    /// The same family with the depth scaled: h(x) = s (q²/g)^{1/3} (1 + ½ e^{−16(x/L−½)²}).
    /// With s = 1 (SWASHES) the ends are at Froude 0.987, so close to critical that boundary
    /// errors are amplified by 1/(1 − Fr²) ≈ 38; s = 1.5 keeps the whole reach clearly
    /// subcritical (Fr ≤ 0.54), which is what a convergence-order test needs.
    pub fn with_depth_scale(
        length_m: f64,
        q: f64,
        manning_n: f64,
        g: f64,
        depth_scale: f64,
    ) -> Self {
        Self::with_profile(
            length_m,
            q,
            manning_n,
            g,
            depth_scale,
            MacDonaldProfile::Subcritical,
        )
    }

    /// The member `profile` of the family ([`MacDonaldProfile`]) with depth scale
    /// `depth_scale` (1 = SWASHES).
    pub(crate) fn with_profile(
        length_m: f64,
        q: f64,
        manning_n: f64,
        g: f64,
        depth_scale: f64,
        profile: MacDonaldProfile,
    ) -> Self {
        let mut case = MacDonald {
            length_m,
            q,
            manning_n,
            g,
            critical_depth: depth_scale * (q * q / g).cbrt(),
            profile,
            bed_at_nodes: vec![0.0; BED_TABLE_INTERVALS + 1],
        };
        if profile == MacDonaldProfile::SubSuperSubJump {
            case.critical_depth = (q * q / g).cbrt();
        }
        // Integrate upstream from z(L) = 0 with Neumaier-compensated sums.
        let (mut sum, mut compensation) = (0.0_f64, 0.0_f64);
        for i in (0..BED_TABLE_INTERVALS).rev() {
            let rise = -case.integrate_slope(case.node(i), case.node(i + 1));
            let t = sum + rise;
            compensation += if sum.abs() >= rise.abs() {
                (sum - t) + rise
            } else {
                (rise - t) + sum
            };
            sum = t;
            case.bed_at_nodes[i] = sum + compensation;
        }
        case
    }

    /// ∫ₐᵇ z'(s) ds by 8-point Gauss–Legendre, split at the jump when it lies inside (z' is
    /// discontinuous there).
    fn integrate_slope(&self, a: f64, b: f64) -> f64 {
        let f = |x| self.bed_slope(x);
        match self.jump_position() {
            Some(xs) if (a - xs) * (b - xs) < 0.0 => {
                gauss_legendre_8(f, a, xs) + gauss_legendre_8(f, xs, b)
            }
            _ => gauss_legendre_8(f, a, b),
        }
    }

    /// Position of the hydraulic jump x_s [m] (the `SubSuperSubJump` profile), else None.
    pub fn jump_position(&self) -> Option<f64> {
        (self.profile == MacDonaldProfile::SubSuperSubJump).then_some(JUMP_R * self.length_m)
    }

    /// The profile of the family.
    pub fn profile(&self) -> MacDonaldProfile {
        self.profile
    }

    /// The SWASHES long-channel subcritical case: L = 1000 m, q = 2 m²/s,
    /// n = 0.033 s/m^{1/3}.
    #[cfg(test)]
    pub(crate) fn swashes_long_subcritical(g: f64) -> Self {
        Self::new(1000.0, 2.0, 0.033, g)
    }

    /// Channel length L (m).
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Discharge per unit width q (m²/s).
    pub fn q(&self) -> f64 {
        self.q
    }

    /// Manning coefficient n (s/m^{1/3}).
    pub fn manning_n(&self) -> f64 {
        self.manning_n
    }

    /// Gravity g (m/s²).
    pub fn g(&self) -> f64 {
        self.g
    }

    /// Exact depth h(x) (m), formulas on [`MacDonaldProfile`]. Defined for any x; the case
    /// is posed on [0, L].
    pub fn depth(&self, x: f64) -> f64 {
        let r = x / self.length_m;
        let hc = self.critical_depth;
        match self.profile {
            MacDonaldProfile::Subcritical => hc * (1.0 + 0.5 * (-16.0 * (r - 0.5).powi(2)).exp()),
            MacDonaldProfile::Supercritical => hc * (1.0 - 0.2 * (-36.0 * (r - 0.5).powi(2)).exp()),
            MacDonaldProfile::SubSuperSubJump => {
                if r <= JUMP_R {
                    hc * (4.0 / 3.0 - r) - 0.9 * r * (r - JUMP_R)
                } else {
                    let p = r - JUMP_R;
                    let [a1, a2, a3, a4] = JUMP_A;
                    hc * ((((a1 * p + a1) * p - a2) * p + a3) * p + a4)
                }
            }
        }
    }

    /// Analytic derivative h'(x) [m/m] of [`MacDonald::depth`] (one-sided at the jump: the
    /// upstream branch at x_s).
    pub(crate) fn depth_slope(&self, x: f64) -> f64 {
        let l = self.length_m;
        let r = x / l;
        let hc = self.critical_depth;
        match self.profile {
            MacDonaldProfile::Subcritical => {
                let s = r - 0.5;
                -16.0 * hc * s * (-16.0 * s * s).exp() / l
            }
            MacDonaldProfile::Supercritical => {
                let s = r - 0.5;
                0.2 * 72.0 * hc * s * (-36.0 * s * s).exp() / l
            }
            MacDonaldProfile::SubSuperSubJump => {
                if r <= JUMP_R {
                    (-hc - 0.9 * (2.0 * r - JUMP_R)) / l
                } else {
                    let p = r - JUMP_R;
                    let [a1, a2, a3, _] = JUMP_A;
                    hc * (((4.0 * a1 * p + 3.0 * a1) * p - 2.0 * a2) * p + a3) / l
                }
            }
        }
    }

    /// Bed slope z'(x) (m/m) from the steady equation (module docs):
    /// `(q²/(g h³) − 1) h' − n² q² / h^{10/3}`.
    pub fn bed_slope(&self, x: f64) -> f64 {
        let h = self.depth(x);
        let q2 = self.q * self.q;
        (q2 / (self.g * h * h * h) - 1.0) * self.depth_slope(x)
            - self.manning_n * self.manning_n * q2 / h.powf(10.0 / 3.0)
    }

    /// Bed elevation z(x) (m) with z(L) = 0, integrated from the outlet (see
    /// the type docs). Accurate to round-off on [0, L]; outside it the same
    /// quadrature extrapolates from the end node (accurate within a few
    /// table panels, ≈ L/1000).
    pub fn bed(&self, x: f64) -> f64 {
        let panel = self.length_m / BED_TABLE_INTERVALS as f64;
        let nearest = (x / panel).round().clamp(0.0, BED_TABLE_INTERVALS as f64) as usize;
        let x_node = self.node(nearest);
        if x == x_node {
            return self.bed_at_nodes[nearest];
        }
        self.bed_at_nodes[nearest] + self.integrate_slope(x_node, x)
    }

    /// Outlet depth h(L) (m), the downstream boundary condition.
    pub fn downstream_depth(&self) -> f64 {
        self.depth(self.length_m)
    }

    /// Upstream depth h(0) (m); equals h(L) for the symmetric profiles.
    pub fn upstream_depth(&self) -> f64 {
        self.depth(0.0)
    }

    fn node(&self, i: usize) -> f64 {
        if i == BED_TABLE_INTERVALS {
            self.length_m
        } else {
            self.length_m * i as f64 / BED_TABLE_INTERVALS as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.81;

    /// Composite Simpson on [a, b] with `n` (even) intervals.
    fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        let dx = (b - a) / n as f64;
        let interior: f64 = (1..n)
            .map(|i| if i % 2 == 1 { 4.0 } else { 2.0 } * f(a + i as f64 * dx))
            .sum();
        dx / 3.0 * (f(a) + f(b) + interior)
    }

    #[test]
    fn gauss_legendre_is_exact_to_degree_15() {
        for degree in 0..=15 {
            let exact = if degree % 2 == 0 {
                2.0 / (degree as f64 + 1.0)
            } else {
                0.0
            };
            let quad = gauss_legendre_8(|x| x.powi(degree), -1.0, 1.0);
            assert!(
                (quad - exact).abs() < 1e-15,
                "degree {degree}: {quad} vs {exact}"
            );
        }
    }

    #[test]
    fn depths_match_swashes() {
        let case = MacDonald::swashes_long_subcritical(G);
        let expected = (4.0 / G).cbrt() * (1.0 + 0.5 * (-4.0f64).exp());
        assert!((case.upstream_depth() - expected).abs() < 1e-15);
        assert!((case.downstream_depth() - expected).abs() < 1e-15);
        assert!(
            (case.downstream_depth() - 0.748_324).abs() < 1e-6,
            "{}",
            case.downstream_depth()
        );
        assert!((case.depth(500.0) - 1.5 * (4.0 / G).cbrt()).abs() < 1e-15);
    }

    #[test]
    fn depth_slope_matches_finite_difference() {
        let case = MacDonald::swashes_long_subcritical(G);
        let delta = 1e-3;
        for i in 0..=20 {
            let x = 50.0 * i as f64;
            let fd = (case.depth(x + delta) - case.depth(x - delta)) / (2.0 * delta);
            assert!((fd - case.depth_slope(x)).abs() < 1e-11, "x={x}");
        }
    }

    #[test]
    fn bed_satisfies_steady_momentum_equation() {
        let case = MacDonald::swashes_long_subcritical(G);
        let (q, n) = (case.q(), case.manning_n());
        let delta = 1e-2;
        let momentum = |h: f64| q * q / h + 0.5 * G * h * h;
        // Includes points straddling table nodes and the two ends.
        for i in 0..=97 {
            let x = (delta + 10.3 * i as f64).min(1000.0 - delta);
            let h = case.depth(x);
            let d_momentum =
                (momentum(case.depth(x + delta)) - momentum(case.depth(x - delta))) / (2.0 * delta);
            let dz = (case.bed(x + delta) - case.bed(x - delta)) / (2.0 * delta);
            // d/dx(q²/h + g h²/2) + g h z' + g n² q² / h^{7/3} = 0, per unit g h.
            let residual =
                (d_momentum + G * h * dz + G * n * n * q * q / h.powf(7.0 / 3.0)) / (G * h);
            assert!(residual.abs() < 1e-8, "x={x}: residual {residual}");
        }
    }

    #[test]
    fn bed_quadrature_matches_independent_simpson() {
        let case = MacDonald::swashes_long_subcritical(G);
        assert_eq!(case.bed(1000.0), 0.0);
        let total_drop = case.bed(0.0);
        assert!(total_drop > 1.0, "bed should rise upstream: {total_drop}");
        for x in [0.0, 0.1, 123.456, 499.9, 500.0, 777.7, 999.99] {
            let reference = -simpson(|s| case.bed_slope(s), x, 1000.0, 200_000);
            let error = (case.bed(x) - reference).abs();
            assert!(
                error < 1e-10 * total_drop,
                "x={x}: {} vs {reference}",
                case.bed(x)
            );
        }
        // Node values and off-node evaluation agree (continuity across nodes).
        let panel = 1000.0 / BED_TABLE_INTERVALS as f64;
        let x_mid = 100.5 * panel;
        let via_left =
            case.bed_at_nodes[100] + gauss_legendre_8(|s| case.bed_slope(s), 100.0 * panel, x_mid);
        assert!((case.bed(x_mid) - via_left).abs() < 1e-14 * total_drop);
    }

    #[test]
    fn flow_is_subcritical_everywhere() {
        let case = MacDonald::new(1000.0, 5.0, 0.02, G);
        for i in 0..=100 {
            let x = 10.0 * i as f64;
            let h = case.depth(x);
            assert!(case.q() / (h * (G * h).sqrt()) < 1.0);
        }
    }

    fn profiles() -> Vec<MacDonald> {
        vec![
            MacDonald::swashes_long_subcritical(G),
            MacDonald::with_profile(100.0, 2.0, 0.033, G, 1.0, MacDonaldProfile::Supercritical),
            MacDonald::with_profile(
                100.0,
                2.0,
                0.0328,
                G,
                1.0,
                MacDonaldProfile::SubSuperSubJump,
            ),
        ]
    }

    #[test]
    fn every_profile_has_its_slope_and_satisfies_the_steady_equation() {
        for case in profiles() {
            let (q, n, l) = (case.q(), case.manning_n(), case.length_m());
            let delta = 1e-4 * l;
            let momentum = |h: f64| q * q / h + 0.5 * G * h * h;
            for i in 0..=97 {
                let x = (delta + 0.0103 * l * i as f64).min(l - delta);
                if case
                    .jump_position()
                    .is_some_and(|xs| (x - xs).abs() < 2.0 * delta)
                {
                    continue;
                }
                let fd = (case.depth(x + delta) - case.depth(x - delta)) / (2.0 * delta);
                assert!(
                    (fd - case.depth_slope(x)).abs() < 1e-8,
                    "{:?} x={x}",
                    case.profile()
                );
                let h = case.depth(x);
                let dm = (momentum(case.depth(x + delta)) - momentum(case.depth(x - delta)))
                    / (2.0 * delta);
                let dz = (case.bed(x + delta) - case.bed(x - delta)) / (2.0 * delta);
                let residual = (dm + G * h * dz + G * n * n * q * q / h.powf(7.0 / 3.0)) / (G * h);
                assert!(
                    residual.abs() < 1e-7,
                    "{:?} x={x}: {residual}",
                    case.profile()
                );
            }
            assert_eq!(case.bed(l), 0.0);
        }
    }

    #[test]
    fn regimes_of_the_short_profiles() {
        let fr = |c: &MacDonald, x: f64| c.q() / (c.depth(x) * (G * c.depth(x)).sqrt());
        let [_, sup, jump] = &profiles()[..] else {
            unreachable!()
        };
        for i in 0..=100 {
            assert!(fr(sup, i as f64) > 1.0, "x = {i}: Fr {}", fr(sup, i as f64));
        }
        let xs = jump.jump_position().unwrap();
        assert!(fr(jump, 0.0) < 1.0 && fr(jump, xs - 1e-9) > 1.0 && fr(jump, xs + 1e-9) < 1.0);
        assert!(fr(jump, 100.0) < 1.0);
        // The depths either side of the jump are conjugate (Bélanger) to 1e-4.
        let (h1, h2) = (jump.depth(xs), jump.depth(xs + 1e-12));
        let f1 = fr(jump, xs);
        let conjugate = 0.5 * h1 * ((1.0 + 8.0 * f1 * f1).sqrt() - 1.0);
        assert!((conjugate - h2).abs() < 1e-4 * h2, "{conjugate} vs {h2}");
        // The bed is continuous across the jump.
        assert!((jump.bed(xs - 1e-9) - jump.bed(xs + 1e-9)).abs() < 1e-8);
    }
}
