//! Idealised dam breaks on a flat, frictionless, infinite bed.
//!
//! SWASHES "Dam break on a wet domain without friction" (Stoker 1957) and
//! "Dam break on a dry domain without friction" (Ritter 1892). The SWASHES
//! cases use h_l = 0.005 m, h_r = 0.001 m (wet) or 0 (dry), x0 = 5 m on a
//! 10 m channel, t = 6 s. Both solutions are self-similar in ξ = (x − x0)/t
//! and exact only while no wave has reached a boundary.

use super::{find_root_bracketed, ROOT_RELATIVE_TOLERANCE};

/// The constant state between the rarefaction and the shock of Stoker's dam
/// break, plus the initial data it was computed from.
///
/// Built by [`stoker_state`]. Works for either side deeper: when
/// `h_right > h_left` the problem is the mirror image, so `u_m` and
/// `shock_speed` are negative (waves travel towards −x).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StokerState {
    /// Initial depth for x < x0 (m).
    pub h_left: f64,
    /// Initial depth for x > x0 (m).
    pub h_right: f64,
    /// Gravity (m/s²).
    pub g: f64,
    /// Depth of the intermediate constant state (m), between the two depths.
    pub h_m: f64,
    /// Velocity of the intermediate state (m/s), signed.
    pub u_m: f64,
    /// Speed of the shock (m/s), signed; for a dry side this is the wet front
    /// speed 2√(g h).
    pub shock_speed: f64,
}

/// Intermediate state of the wet dam break (SWASHES, Stoker 1957).
///
/// With c = √(g h), for h_left ≥ h_right the intermediate depth h_m solves the
/// matching of the left rarefaction (Riemann invariant) and the right shock
/// (Rankine–Hugoniot):
///
/// ```text
/// u_m = 2 (c_l − c_m)                                   (rarefaction)
/// u_m = (h_m − h_r) √( g (h_m + h_r) / (2 h_m h_r) )     (shock into still water)
/// shock speed  s = h_m u_m / (h_m − h_r)
///             = 2 c_m² (c_l − c_m) / (c_m² − c_r²)      (SWASHES x_B'(t))
/// ```
///
/// which is equivalent to SWASHES' polynomial
/// `−8 g h_r c_m² (√(g h_l) − c_m)² + (c_m² − g h_r)² (c_m² + g h_r) = 0`
/// (checked in the tests). It is solved by safeguarded Newton on
/// h_m ∈ [h_r, h_l], where the matching function is monotone with exactly one
/// root, to a few ulps.
///
/// Limits: h_left = h_right gives u_m = 0 and the weak-shock speed c_r; a dry
/// side (depth 0) gives Ritter's solution (h_m = 0, front speed 2 c). Negative
/// depths or g ≤ 0 give NaN fields.
pub fn stoker_state(h_left: f64, h_right: f64, g: f64) -> StokerState {
    let mirrored = h_right > h_left;
    let (h_deep, h_shallow) = if mirrored {
        (h_right, h_left)
    } else {
        (h_left, h_right)
    };
    let (h_m, u_m, shock_speed) = if h_shallow.is_nan() || h_shallow < 0.0 || g.is_nan() || g <= 0.0
    {
        (f64::NAN, f64::NAN, f64::NAN)
    } else {
        deep_left_star_state(h_deep, h_shallow, g)
    };
    let sign = if mirrored { -1.0 } else { 1.0 };
    StokerState {
        h_left,
        h_right,
        g,
        h_m,
        u_m: sign * u_m,
        shock_speed: sign * shock_speed,
    }
}

/// (h_m, u_m, s) for the deep side on the left, `h_deep ≥ h_shallow ≥ 0`.
fn deep_left_star_state(h_deep: f64, h_shallow: f64, g: f64) -> (f64, f64, f64) {
    let c_deep = (g * h_deep).sqrt();
    if h_deep == 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if h_shallow == 0.0 {
        return (0.0, 2.0 * c_deep, 2.0 * c_deep);
    }
    if h_deep == h_shallow {
        return (h_deep, 0.0, c_deep);
    }
    let matching = |h: f64| {
        let rarefaction_u = 2.0 * (c_deep - (g * h).sqrt());
        let a = 0.5 * g * (h + h_shallow) / (h * h_shallow);
        let shock_u = (h - h_shallow) * a.sqrt();
        let da_dh = -0.5 * g / (h * h);
        let dshock_u = a.sqrt() + (h - h_shallow) * da_dh / (2.0 * a.sqrt());
        (rarefaction_u - shock_u, -(g / h).sqrt() - dshock_u)
    };
    let h_m = find_root_bracketed(
        matching,
        h_shallow,
        h_deep,
        ROOT_RELATIVE_TOLERANCE * h_deep,
    );
    let u_m = 2.0 * (c_deep - (g * h_m).sqrt());
    let shock_speed = h_m * u_m / (h_m - h_shallow);
    (h_m, u_m, shock_speed)
}

impl StokerState {
    /// Positions (m) of the rarefaction head x_A, rarefaction tail x_C and
    /// shock x_B at time `t` (s) for a dam at `x0` (m):
    ///
    /// ```text
    /// x_A = x0 − t c_l,   x_C = x0 + t (u_m − c_m) = x0 + t (2 c_l − 3 c_m),   x_B = x0 + t s
    /// ```
    ///
    /// (deep side on the left). For the mirrored case the same waves are
    /// reflected about x0, so the order becomes x_B < x_C < x_A.
    #[cfg(test)]
    pub(crate) fn wave_positions(&self, t: f64, x0: f64) -> [f64; 3] {
        let (h_deep, mirror) = self.orientation();
        let c_deep = (self.g * h_deep).sqrt();
        let c_m = (self.g * self.h_m).sqrt();
        let xi = [-c_deep, 2.0 * c_deep - 3.0 * c_m, self.shock_speed.abs()];
        xi.map(|xi| x0 + mirror * xi * t)
    }

    /// Exact (h, u) in (m, m/s) at position `x` (m) and time `t` (s) for a dam
    /// at `x0` (m). Deep side on the left, with ξ = (x − x0)/t:
    ///
    /// ```text
    /// ξ ≤ −c_l                 h = h_l,                          u = 0
    /// −c_l < ξ < 2c_l − 3c_m   h = 4/(9g) (c_l − ξ/2)²,          u = 2/3 (ξ + c_l)
    /// 2c_l − 3c_m ≤ ξ < s      h = h_m,                          u = u_m
    /// ξ ≥ s                    h = h_r,                          u = 0
    /// ```
    ///
    /// For t ≤ 0 the initial step (h_l for x < x0, h_r for x ≥ x0, u = 0).
    /// Exact only while the waves stay inside the computational domain.
    /// (NaN, NaN) if the state came from invalid input.
    pub fn sample(&self, x: f64, t: f64, x0: f64) -> (f64, f64) {
        if self.h_m.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        if t <= 0.0 {
            let h = if x < x0 { self.h_left } else { self.h_right };
            return (h, 0.0);
        }
        let (h_deep, mirror) = self.orientation();
        let h_shallow = if mirror > 0.0 {
            self.h_right
        } else {
            self.h_left
        };
        let g = self.g;
        let c_deep = (g * h_deep).sqrt();
        let c_m = (g * self.h_m).sqrt();
        let xi = mirror * (x - x0) / t;
        let (h, u) = if xi <= -c_deep {
            (h_deep, 0.0)
        } else if xi < 2.0 * c_deep - 3.0 * c_m {
            let c = (2.0 * c_deep - xi) / 3.0;
            (c * c / g, 2.0 / 3.0 * (xi + c_deep))
        } else if xi < self.shock_speed.abs() {
            (self.h_m, self.u_m.abs())
        } else {
            (h_shallow, 0.0)
        };
        (h, mirror * u)
    }

    /// (deeper initial depth, +1 if it is on the left else −1).
    fn orientation(&self) -> (f64, f64) {
        if self.h_right > self.h_left {
            (self.h_right, -1.0)
        } else {
            (self.h_left, 1.0)
        }
    }
}

/// Stoker's wet dam break (SWASHES "Dam break on a wet domain without
/// friction"): exact (h, u) in (m, m/s) at `x` (m), time `t` (s), for a dam at
/// `x0` (m) separating still water of depth `h_left` (x < x0) and `h_right`
/// (x > x0), both in m.
///
/// Profile: rarefaction fan, constant state (h_m, u_m), shock; see
/// [`StokerState::sample`] for the piecewise formula and [`stoker_state`] for
/// how h_m is found. t ≤ 0 returns the initial step. Either side may be the
/// deeper one; `h_right = 0` gives [`ritter`] (to round-off). Invalid input
/// (negative depth, g ≤ 0, NaN) gives (NaN, NaN).
///
/// This solves for h_m on every call (a short Newton solve); to sample a whole
/// field call [`stoker_state`] once and use [`StokerState::sample`].
pub fn stoker(x: f64, t: f64, x0: f64, h_left: f64, h_right: f64, g: f64) -> (f64, f64) {
    stoker_state(h_left, h_right, g).sample(x, t, x0)
}

/// Ritter's dry dam break (SWASHES "Dam break on a dry domain without
/// friction"): exact (h, u) in (m, m/s) at `x` (m), time `t` (s), for still
/// water of depth `h_left` (m) for x < x0 and a dry bed for x > x0.
///
/// With c_l = √(g h_l), x_A = x0 − t c_l and x_B = x0 + 2 t c_l:
///
/// ```text
/// x ≤ x_A         h = h_l,                                  u = 0
/// x_A < x < x_B   h = 4/(9g) (c_l − (x − x0)/(2t))²,        u = 2/3 ((x − x0)/t + c_l)
/// x ≥ x_B         h = 0,                                    u = 0   (dry)
/// ```
///
/// h is continuous at both ends (h = h_l at x_A, h = 0 at x_B). t ≤ 0 returns
/// the initial step. h_left ≤ 0 gives a dry bed.
pub fn ritter(x: f64, t: f64, x0: f64, h_left: f64, g: f64) -> (f64, f64) {
    if t <= 0.0 {
        let h = if x < x0 { h_left.max(0.0) } else { 0.0 };
        return (h, 0.0);
    }
    if h_left.is_nan() || h_left <= 0.0 {
        return (0.0, 0.0);
    }
    let c_left = (g * h_left).sqrt();
    // Compare positions, not ξ, so that x = ritter_front(..) is dry exactly.
    if x <= x0 - t * c_left {
        (h_left, 0.0)
    } else if x < ritter_front(t, x0, h_left, g) {
        let xi = (x - x0) / t;
        let c = c_left - 0.5 * xi;
        (4.0 / (9.0 * g) * c * c, 2.0 / 3.0 * (xi + c_left))
    } else {
        (0.0, 0.0)
    }
}

/// Position (m) of Ritter's wet/dry front, x_B = x0 + 2 t √(g h_left), for
/// t ≥ 0 (s); x0 for t ≤ 0.
pub fn ritter_front(t: f64, x0: f64, h_left: f64, g: f64) -> f64 {
    x0 + 2.0 * t.max(0.0) * (g * h_left.max(0.0)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.81;
    // SWASHES dam-break cases.
    const H_LEFT: f64 = 0.005;
    const H_RIGHT: f64 = 0.001;
    const X0: f64 = 5.0;
    const T: f64 = 6.0;

    /// ∫ h dx over [a, b] by 5-point Gauss–Legendre on sub-intervals split at
    /// the given breakpoints; exact for the piecewise-quadratic Stoker/Ritter
    /// profiles up to round-off.
    fn integrate_piecewise(f: impl Fn(f64) -> f64, a: f64, b: f64, breaks: &[f64]) -> f64 {
        const NODES: [f64; 5] = [
            0.0,
            -0.538_469_310_105_683,
            0.538_469_310_105_683,
            -0.906_179_845_938_664,
            0.906_179_845_938_664,
        ];
        const WEIGHTS: [f64; 5] = [
            0.568_888_888_888_889,
            0.478_628_670_499_366,
            0.478_628_670_499_366,
            0.236_926_885_056_189,
            0.236_926_885_056_189,
        ];
        let mut points: Vec<f64> = breaks.iter().copied().filter(|&p| p > a && p < b).collect();
        points.push(a);
        points.push(b);
        points.sort_by(f64::total_cmp);
        points
            .windows(2)
            .map(|w| {
                let (mid, half) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
                half * NODES
                    .iter()
                    .zip(WEIGHTS)
                    .map(|(&n, w)| w * f(mid + half * n))
                    .sum::<f64>()
            })
            .sum()
    }

    #[test]
    fn stoker_satisfies_rankine_hugoniot_across_shock() {
        let s = stoker_state(H_LEFT, H_RIGHT, G);
        assert!(s.h_m > H_RIGHT && s.h_m < H_LEFT && s.u_m > 0.0);
        // Mass: s [h] = [h u];  momentum: s [h u] = [h u² + g h²/2].
        let mass = s.shock_speed * (s.h_m - H_RIGHT) - s.h_m * s.u_m;
        let momentum = s.shock_speed * s.h_m * s.u_m
            - (s.h_m * s.u_m * s.u_m + 0.5 * G * (s.h_m * s.h_m - H_RIGHT * H_RIGHT));
        assert!(mass.abs() < 1e-14 * s.h_m * s.u_m, "mass jump {mass}");
        assert!(
            momentum.abs() < 1e-14 * G * H_LEFT * H_LEFT,
            "momentum jump {momentum}"
        );
        // Entropy condition (Lax): the shock is supersonic relative to the
        // still water ahead and subsonic relative to the state behind.
        assert!(s.shock_speed > (G * H_RIGHT).sqrt());
        assert!(s.shock_speed < s.u_m + (G * s.h_m).sqrt());
    }

    #[test]
    fn stoker_matches_swashes_polynomial() {
        let s = stoker_state(H_LEFT, H_RIGHT, G);
        let cm2 = G * s.h_m;
        let cr2 = G * H_RIGHT;
        let cl = (G * H_LEFT).sqrt();
        let residual =
            -8.0 * cr2 * cm2 * (cl - cm2.sqrt()).powi(2) + (cm2 - cr2).powi(2) * (cm2 + cr2);
        assert!(
            residual.abs() < 1e-12 * (G * H_LEFT).powi(3),
            "residual {residual}"
        );
        let swashes_shock_speed = 2.0 * cm2 * (cl - cm2.sqrt()) / (cm2 - cr2);
        assert!((s.shock_speed - swashes_shock_speed).abs() < 1e-13 * s.shock_speed);
    }

    #[test]
    fn stoker_conserves_mass_and_is_continuous_at_fan_ends() {
        let s = stoker_state(H_LEFT, H_RIGHT, G);
        let [x_a, x_c, x_b] = s.wave_positions(T, X0);
        let (a, b) = (0.0, 10.0);
        assert!(a < x_a && x_a < x_c && x_c < x_b && x_b < b);
        let mass = integrate_piecewise(|x| s.sample(x, T, X0).0, a, b, &[x_a, x_c, x_b]);
        let initial = (X0 - a) * H_LEFT + (b - X0) * H_RIGHT;
        assert!(
            ((mass - initial) / initial).abs() < 1e-6,
            "mass {mass} vs {initial}"
        );
        // The exact piecewise integral is in fact conserved to round-off.
        assert!(((mass - initial) / initial).abs() < 1e-12);
        let eps = 1e-9;
        for x in [x_a, x_c] {
            let (h_minus, u_minus) = s.sample(x - eps, T, X0);
            let (h_plus, u_plus) = s.sample(x + eps, T, X0);
            assert!((h_minus - h_plus).abs() < 1e-10 && (u_minus - u_plus).abs() < 1e-9);
        }
        assert_eq!(s.sample(x_b - eps, T, X0), (s.h_m, s.u_m));
        assert_eq!(s.sample(x_b + eps, T, X0), (H_RIGHT, 0.0));
    }

    #[test]
    fn stoker_mirror_initial_step_and_dry_limit() {
        let s = stoker_state(H_LEFT, H_RIGHT, G);
        let m = stoker_state(H_RIGHT, H_LEFT, G);
        assert_eq!(
            (m.h_m, m.u_m, m.shock_speed),
            (s.h_m, -s.u_m, -s.shock_speed)
        );
        for x in [1.0, 4.0, 5.5, 6.0, 7.5, 9.0] {
            let (h, u) = stoker(x, T, X0, H_LEFT, H_RIGHT, G);
            let (hm, um) = stoker(2.0 * X0 - x, T, X0, H_RIGHT, H_LEFT, G);
            assert!(
                (h - hm).abs() < 1e-15 * h && (u + um).abs() < 1e-15,
                "x={x}"
            );
        }
        assert_eq!(stoker(4.9, 0.0, X0, H_LEFT, H_RIGHT, G), (H_LEFT, 0.0));
        assert_eq!(stoker(5.1, 0.0, X0, H_LEFT, H_RIGHT, G), (H_RIGHT, 0.0));
        // h_right → 0 tends to Ritter, and h_right = 0 is Ritter exactly.
        for x in [2.0, 4.0, 5.0, 6.0, 7.0, 8.0] {
            let (h_r, u_r) = ritter(x, T, X0, H_LEFT, G);
            let (h_s, u_s) = stoker(x, T, X0, H_LEFT, 0.0, G);
            assert!(
                (h_s - h_r).abs() < 1e-15 * H_LEFT && (u_s - u_r).abs() < 1e-15,
                "x={x}"
            );
            let (h, _) = stoker(x, T, X0, H_LEFT, 1e-12, G);
            assert!((h - h_r).abs() < 1e-4 * H_LEFT, "x={x}: {h} vs {h_r}");
        }
        let flat = stoker_state(H_LEFT, H_LEFT, G);
        assert_eq!((flat.h_m, flat.u_m), (H_LEFT, 0.0));
        assert_eq!(stoker(4.9, T, X0, H_LEFT, H_LEFT, G), (H_LEFT, 0.0));
        let (h_bad, u_bad) = stoker(4.9, T, X0, H_LEFT, -1.0, G);
        assert!(h_bad.is_nan() && u_bad.is_nan());
        assert!(stoker(4.9, T, X0, H_LEFT, H_RIGHT, 0.0).0.is_nan());
    }

    #[test]
    fn ritter_is_continuous_at_rarefaction_head_and_dry_at_front() {
        let c = (G * H_LEFT).sqrt();
        let x_a = X0 - T * c;
        let x_b = ritter_front(T, X0, H_LEFT, G);
        assert!((x_b - (X0 + 2.0 * T * c)).abs() < 1e-15);
        let eps = 1e-9;
        let (h_minus, u_minus) = ritter(x_a - eps, T, X0, H_LEFT, G);
        let (h_plus, u_plus) = ritter(x_a + eps, T, X0, H_LEFT, G);
        assert_eq!((h_minus, u_minus), (H_LEFT, 0.0));
        assert!((h_plus - H_LEFT).abs() < 1e-10 && u_plus.abs() < 1e-9);
        assert_eq!(ritter(x_b, T, X0, H_LEFT, G), (0.0, 0.0));
        let (h_front, u_front) = ritter(x_b - eps, T, X0, H_LEFT, G);
        assert!(h_front < 1e-18 && h_front > 0.0);
        assert!((u_front - 2.0 * c).abs() < 1e-9);
        // Fixed point of the fan: at x0 the depth is 4/9 h_l and u = 2/3 c_l.
        let (h0, u0) = ritter(X0, T, X0, H_LEFT, G);
        assert!((h0 - 4.0 / 9.0 * H_LEFT).abs() < 1e-16 && (u0 - 2.0 / 3.0 * c).abs() < 1e-15);
        let mass = integrate_piecewise(|x| ritter(x, T, X0, H_LEFT, G).0, 0.0, 10.0, &[x_a, x_b]);
        assert!((mass - X0 * H_LEFT).abs() < 1e-12 * X0 * H_LEFT);
    }
}
