//! MUSCL reconstruction and the hydrostatic reconstruction of Audusse et al. (2004).
//!
//! Second order reconstructs the free surface η = h + z_b, the depth h and the velocities
//! (u, v) linearly inside each cell, dimension by dimension in index space, with a slope
//! limiter; the bed at a face side is z = η − h, so a lake at rest (η constant) is
//! reconstructed exactly whatever h does. Limited h stays between the neighbouring means, so
//! it is never negative.
//!
//! The hydrostatic reconstruction then sets, at each face, z* = max(z_L, z_R) and
//! h*_{L,R} = max(0, η_{L,R} − z*): the Riemann problem sees depths that are equal at rest, and
//! the depth can never be driven negative by the bed slope (positivity).
//!
//! At a standing hydraulic jump the reconstruction is first order: a cell whose two neighbours
//! in a grid direction straddle a jump ([`standing_jump`]) takes zero slopes in that direction.
//! With the limiter's slopes there (van Leer, mc, superbee) the semi-discrete scheme has no
//! stable steady state: the cell inside the jump and the one behind it oscillate (period 1.26 s
//! in the transcritical bump at 100 cells, ±2.4 mm in the cell behind the jump) and send waves
//! down the subcritical reach, whatever the time step. Minmod at those cells does not settle
//! either; zero slopes do, and the jump stays within a cell of the exact position. A flow
//! without a standing jump never meets the test, so smooth flows, moving shocks and fronts
//! are reconstructed exactly as before.

/// Slope limiters, applied to the backward and forward differences of a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Limiter {
    /// Most diffusive, strictly TVD.
    Minmod,
    /// van Leer's harmonic limiter: sharper, still TVD.
    VanLeer,
    /// Monotonised central.
    Mc,
    /// van Albada's limiter b f (b + f) / (b² + f²) (TVD form, zero at extrema): like van
    /// Leer near smooth profiles, with a gentler slope as one difference goes to zero (1 where
    /// van Leer has 2).
    VanAlbada,
    /// Roe's superbee: the most compressive TVD limiter, for discontinuities (dam breaks,
    /// fronts); it steepens smooth profiles, so smooth flows are better served by the others.
    Superbee,
}

impl Limiter {
    /// Limited slope from the backward and forward differences; zero at an extremum.
    #[inline]
    pub fn slope(self, backward: f64, forward: f64) -> f64 {
        self.slopes([backward], [forward])[0]
    }

    /// [`Limiter::slope`] of N variables at once. The choice of limiter is made once for all
    /// of them and the extremum test selects a value instead of branching around its
    /// computation, so the variables share SIMD registers (and the sign of b·f, which flips
    /// from cell to cell where a velocity component is near zero, costs no misprediction).
    // Always inlined: called once per cell and direction, where an out-of-line call (with its
    // arrays through memory) cost more than the limiter itself.
    #[inline(always)]
    pub fn slopes<const N: usize>(self, backward: [f64; N], forward: [f64; N]) -> [f64; N] {
        let limited: [f64; N] = match self {
            Limiter::Minmod => std::array::from_fn(|k| {
                if backward[k].abs() < forward[k].abs() {
                    backward[k]
                } else {
                    forward[k]
                }
            }),
            Limiter::VanLeer => {
                std::array::from_fn(|k| 2.0 * backward[k] * forward[k] / (backward[k] + forward[k]))
            }
            Limiter::VanAlbada => std::array::from_fn(|k| {
                let (b, f) = (backward[k], forward[k]);
                b * f * (b + f) / (b * b + f * f)
            }),
            Limiter::Mc => std::array::from_fn(|k| {
                let (b, f) = (backward[k], forward[k]);
                let c = 0.5 * (b + f);
                let m = (2.0 * b).abs().min((2.0 * f).abs()).min(c.abs());
                m * c.signum()
            }),
            Limiter::Superbee => std::array::from_fn(|k| {
                let (b, f) = (backward[k].abs(), forward[k].abs());
                (2.0 * b).min(f).max(b.min(2.0 * f)) * backward[k].signum()
            }),
        };
        std::array::from_fn(|k| {
            if backward[k] * forward[k] <= 0.0 {
                0.0
            } else {
                limited[k]
            }
        })
    }
}

/// One side of a face after reconstruction: depth, free surface, velocities.
#[derive(Clone, Copy, Debug, Default)]
pub struct FaceSide {
    pub h: f64,
    pub eta: f64,
    pub u: f64,
    pub v: f64,
}

impl FaceSide {
    /// The side of a cell with centre state `self` towards +direction (`positive`) or
    /// −direction, `half_slope` being half its limited slopes [h, η, u, v] in that direction.
    #[inline(always)]
    pub(crate) fn towards(&self, half_slope: &[f64; 4], positive: bool) -> FaceSide {
        let (c, d) = (self, half_slope);
        if positive {
            FaceSide {
                h: c.h + d[0],
                eta: c.eta + d[1],
                u: c.u + d[2],
                v: c.v + d[3],
            }
        } else {
            FaceSide {
                h: c.h - d[0],
                eta: c.eta - d[1],
                u: c.u - d[2],
                v: c.v - d[3],
            }
        }
    }
}

/// Whether a standing hydraulic jump lies between the cell states `a` and `b`, neighbours in
/// the grid direction `dir` (unit vector, from `a` towards `b`): the flow crosses from
/// supercritical to subcritical in its own direction (|u·dir| > √(g h) on the upstream side
/// only, both sides wet), and the Rankine–Hugoniot speed of a jump between the two,
/// s = Δ(h u·dir) / Δh, is less than half the larger normal flow speed. The second test is what
/// tells a jump from a smooth unsteady transition, such as the film at Thacker's receding
/// shoreline, which is supercritical next to subcritical water but moves with the flow
/// (s ≈ u); a moving bore (s of the order of the flow speed or more) is not standing either.
#[inline(always)]
pub(crate) fn standing_jump(a: &FaceSide, b: &FaceSide, dir: [f64; 2], g: f64, dry: f64) -> bool {
    let ua = a.u * dir[0] + a.v * dir[1];
    let ub = b.u * dir[0] + b.v * dir[1];
    let (ca2, cb2) = (g * a.h, g * b.h);
    let super_plus = |u: f64, c2: f64| u > 0.0 && u * u > c2;
    let super_minus = |u: f64, c2: f64| u < 0.0 && u * u > c2;
    let crosses = (super_plus(ua, ca2) && !super_plus(ub, cb2))
        || (super_minus(ub, cb2) && !super_minus(ua, ca2));
    let (dh, dq) = (b.h - a.h, b.h * ub - a.h * ua);
    let hydrostatic = 0.5 * g * (b.h * b.h - a.h * a.h);
    let dm = b.h * ub * ub - a.h * ua * ua + hydrostatic;
    crosses
        && a.h > dry
        && b.h > dry
        && dq.abs() < 0.5 * dh.abs() * ua.abs().max(ub.abs())
        && dm.abs() < 0.5 * hydrostatic.abs()
}

/// Limited slopes [h, η, u, v] of cell `q` between its neighbours `a` (backward) and `b`, the
/// grid direction being `dir` (unit vector from `a` towards `b`); zero across a standing jump
/// when `jumps` ([`standing_jump`], see the module docs; `flow.first_order_at_jumps`).
///
/// A dry neighbour's velocity is no velocity (it is set to zero), so next to one the velocity
/// slopes are the one-sided differences towards the wet neighbour, or zero if both are dry.
/// Limited against the zero, the velocity at a flooding front would be a false extremum,
/// reconstructed flat: the water wetting the next cell would run at the cell's mean velocity
/// instead of the higher one towards the front (measured: the Ritter front moved from 2.56 to
/// 2.25 cells behind at 100 cells).
#[inline(always)]
pub(crate) fn limited(
    lim: Limiter,
    a: &FaceSide,
    q: &FaceSide,
    b: &FaceSide,
    dir: [f64; 2],
    g: f64,
    dry: f64,
    jumps: bool,
) -> [f64; 4] {
    if jumps && standing_jump(a, b, dir, g, dry) {
        return [0.0; 4];
    }
    let mut s = lim.slopes(
        [q.h - a.h, q.eta - a.eta, q.u - a.u, q.v - a.v],
        [b.h - q.h, b.eta - q.eta, b.u - q.u, b.v - q.v],
    );
    let (a_dry, b_dry) = (a.h <= dry, b.h <= dry);
    if (a_dry || b_dry) && q.h > dry {
        [s[2], s[3]] = match (a_dry, b_dry) {
            (true, true) => [0.0, 0.0],
            (true, false) => [b.u - q.u, b.v - q.v],
            _ => [q.u - a.u, q.v - a.v],
        };
    }
    s
}

/// Hydrostatic reconstruction: depths h*_L, h*_R at the face.
#[inline(always)]
pub fn hydrostatic(left: &FaceSide, right: &FaceSide) -> (f64, f64) {
    let zl = left.eta - left.h;
    let zr = right.eta - right.h;
    let z_star = zl.max(zr);
    (
        (left.eta - z_star).max(0.0).min(left.h),
        (right.eta - z_star).max(0.0).min(right.h),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limiters_are_zero_at_extrema_and_bounded() {
        for l in [
            Limiter::Minmod,
            Limiter::VanLeer,
            Limiter::Mc,
            Limiter::VanAlbada,
            Limiter::Superbee,
        ] {
            assert_eq!(l.slope(1.0, -1.0), 0.0);
            let s = l.slope(1.0, 3.0);
            assert!(s > 0.0 && s <= 2.0, "{l:?} {s}");
        }
        assert_eq!(Limiter::Minmod.slope(1.0, 3.0), 1.0);
        // Superbee: max(min(2b, f), min(b, 2f)).
        assert_eq!(Limiter::Superbee.slope(1.0, 3.0), 2.0);
        assert_eq!(Limiter::Superbee.slope(1.0, 1.5), 1.5);
        assert_eq!(Limiter::Superbee.slope(-1.0, -0.25), -0.5);
    }

    #[test]
    fn standing_jump_is_told_from_smooth_and_moving_transitions() {
        let (g, dry, east) = (9.81, 1e-6, [1.0, 0.0]);
        let state = |h: f64, u: f64| FaceSide {
            h,
            eta: h,
            u,
            v: 0.0,
        };
        // The transcritical bump's jump: q = 0.18 m²/s from 0.084 m to 0.30 m.
        let (a, b) = (state(0.0842, 0.18 / 0.0842), state(0.301, 0.18 / 0.301));
        assert!(standing_jump(&a, &b, east, g, dry));
        // The same jump seen in the grid direction −x (flow towards −dir from b to a).
        let flip = |p: FaceSide| FaceSide { u: -p.u, ..p };
        assert!(standing_jump(&flip(b), &flip(a), east, g, dry));
        // Smooth sub-to-super transition (over a crest): expansive, not a jump.
        assert!(!standing_jump(&b, &a, east, g, dry));
        // A thin film moving with the deeper water (Thacker's shoreline): s = u.
        assert!(!standing_jump(
            &state(0.001, 0.5),
            &state(0.05, 0.5),
            east,
            g,
            dry
        ));
        // Both supercritical, or both subcritical: no crossing.
        assert!(!standing_jump(
            &state(0.05, 2.0),
            &state(0.06, 1.8),
            east,
            g,
            dry
        ));
        assert!(!standing_jump(
            &state(0.3, 0.6),
            &state(0.33, 0.55),
            east,
            g,
            dry
        ));
        // A dry downstream side is a front, not a jump.
        assert!(!standing_jump(&a, &state(0.0, 0.0), east, g, dry));
        // Across a standing jump the slopes are zero, elsewhere the limiter's.
        let mid = state(0.144, 0.18 / 0.144);
        assert_eq!(
            limited(Limiter::VanLeer, &a, &mid, &b, east, g, dry, true),
            [0.0; 4]
        );
        let s = limited(Limiter::VanLeer, &b, &mid, &a, east, g, dry, true);
        assert!(s[0] != 0.0);
        // switched off, the limiter's slopes across the jump too
        assert!(limited(Limiter::VanLeer, &a, &mid, &b, east, g, dry, false)[0] != 0.0);
    }

    /// A side of depth `h` [m] and level `eta` [m] at rest.
    fn at_rest(h: f64, eta: f64) -> FaceSide {
        FaceSide {
            h,
            eta,
            u: 0.0,
            v: 0.0,
        }
    }

    #[test]
    fn lake_at_rest_gives_equal_star_depths() {
        let l = at_rest(0.7, 1.0);
        let r = at_rest(0.4, 1.0);
        let (a, b) = hydrostatic(&l, &r);
        assert_eq!(a, b);
        assert_eq!(a, 0.4);
        // Emerged step: right side dry and higher.
        let dry = at_rest(0.0, 1.2);
        let (a, b) = hydrostatic(&l, &dry);
        assert_eq!((a, b), (0.0, 0.0));
    }
}
