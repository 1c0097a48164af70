//! MUSCL reconstruction and the hydrostatic reconstruction of Audusse et al. (2004).
//!
//! Second order reconstructs the free surface η = h + z_b, the depth h and the velocities
//! (u, v) linearly inside each cell, dimension by dimension in index space, with a slope
//! limiter; the bed at a face side is z = η − h, so a lake at rest (η constant) is
//! reconstructed exactly whatever h does. Limited h stays between the neighbouring means, so
//! it is never negative.
//!
//! On a sloping bed where the depth varies little against the bed, the depth's slope is
//! instead the surface's limited slope minus the bed's centred slope (z_{k+1} − z_{k−1})/2,
//! clipped to ±2h so that both face depths stay ≥ 0: then the two sides of a face see the
//! same bed to second order (exactly on a quadratic bed). Limited on its own, the depth there
//! clips at any small extremum (its slope zero) while the surface keeps the bed's slope, the
//! face beds of the two sides differ by O(Δx S₀), and the hydrostatic reconstruction below
//! cuts the depth of the side that looks lower, a false step in the bed. Near critical flow,
//! where the steady balance (1 − Fr²) ∂h/∂x = S₀ − S_f barely restores the depth, that kept a
//! limit cycle: MacDonald's long channel with both ends at Froude 0.987 (a stage outlet) had
//! a sawtooth of ±1.5 mm with a period of 3 cells and max |∂h/∂t| 4.7e-5 / 1.4e-4 m/s at 200 /
//! 400 cells in the last tenth before the outlet (Froude 0.95–0.98) after 8000 s, under every
//! limiter, at cfl 0.2, with `cfl_rule = "faces"`, with zero or one-sided velocity slopes at
//! the outlet and with a discharge-keeping or a physical-flux outlet; first order and the
//! `critical` outlet settle. With this rule it settles to 1e-11 m/s at 50–400 cells.
//!
//! The ratio ρ = |h_{k+1} − h_{k−1}| / |z_{k+1} − z_{k−1}| decides ([`SURFACE_RHO`]): the
//! surface's rule up to ρ = 0.1, the depth's own slope from ρ = 0.3, linear in between, so the
//! reconstruction stays continuous in the state (a switch on the depth's extremum alone, or on
//! the Froude number, left limit cycles of its own: measured, the MacDonald case at 50–400
//! cells did not settle with the former, the transcritical bump over the crest with the
//! latter). Where the depth changes as fast as the bed or faster (bumps, jumps, fronts, flat
//! beds) and next to a bed step (one bed difference more than twice the other, whose contact
//! [`super::step`] treats) the depth keeps its own slope, as next to a dry cell. Applied
//! everywhere, the surface's rule put the transcritical bump into a limit cycle at its jump
//! (max |∂h/∂t| 2.1e-2 m/s at 50 cells).
//!
//! The depth's change against itself decides too (`flow.surface_slope_depth_change` = δ₀,
//! 0.03): where δ = |h_{k+1} − h_{k−1}| / h_k ≤ δ₀ and ρ ≤ 1 the surface's rule holds, linear
//! to none at δ = 2δ₀ or ρ = 2 (the larger of this weight and ρ's). By ρ alone, the SWASHES
//! supercritical profile (both ends at Froude 1.00004) spun up from its uniform inflow state
//! froze a weak bore of the start into two cells 1.3 and 1.5 cm too deep at ρ ≈ 0.5 (each an
//! extremum of h and η, so zero slopes and a staircase bed, whose O(S₀ Δx) error near Froude 1
//! kept them too deep): L1 order 0.5 from 200 to 400 cells; with δ₀ = 0.03, 1.92
//! (docs/validation.md). Raising [`SURFACE_RHO`] to 0.3 instead mends that case too but keeps
//! the transcritical bump in a limit cycle at 50 cells (2.6e-4 to 8.4e-4 m/s), whose cells on
//! the lee before the jump (ρ ≈ 0.7) change their depth by 46 % across a cell. Without the
//! bound ρ ≤ 1 the rule reached the crest at 400 cells, where the bed is flat and the depth
//! falls by 6 % across a cell (ρ ≈ 4), and the bump chattered there (1.5e-7 m/s after the
//! 1500 s spin-up; 9.4e-10 with the bound, 9.6e-10 without the rule).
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
    pub(crate) fn slopes<const N: usize>(self, backward: [f64; N], forward: [f64; N]) -> [f64; N] {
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
/// when `jumps` ([`standing_jump`], see the module docs; `flow.first_order_at_jumps`);
/// `depth_change` is `flow.surface_slope_depth_change` ([`depth_slope_on_a_slope`]).
///
/// A dry neighbour's velocity is no velocity (it is set to zero), so next to one the velocity
/// slopes are the one-sided differences towards the wet neighbour, or zero if both are dry.
/// Limited against the zero, the velocity at a flooding front would be a false extremum,
/// reconstructed flat: the water wetting the next cell would run at the cell's mean velocity
/// instead of the higher one towards the front (measured: the Ritter front moved from 2.56 to
/// 2.25 cells behind at 100 cells).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn limited(
    lim: Limiter,
    a: &FaceSide,
    q: &FaceSide,
    b: &FaceSide,
    dir: [f64; 2],
    g: f64,
    dry: f64,
    jumps: bool,
    depth_change: f64,
) -> [f64; 4] {
    if jumps && standing_jump(a, b, dir, g, dry) {
        return [0.0; 4];
    }
    let mut s = lim.slopes(
        [q.h - a.h, q.eta - a.eta, q.u - a.u, q.v - a.v],
        [b.h - q.h, b.eta - q.eta, b.u - q.u, b.v - q.v],
    );
    let (a_dry, b_dry) = (a.h <= dry, b.h <= dry);
    if !(a_dry || b_dry) && q.h > dry {
        s[0] = depth_slope_on_a_slope(s[0], s[1], a, q, b, depth_change);
    }
    if (a_dry || b_dry) && q.h > dry {
        [s[2], s[3]] = match (a_dry, b_dry) {
            (true, true) => [0.0, 0.0],
            (true, false) => [b.u - q.u, b.v - q.v],
            _ => [q.u - a.u, q.v - a.v],
        };
    }
    s
}

/// The depth's slope of cell `q` between its wet neighbours `a` and `b`, from its own limited
/// slope `s_h` and the surface's `s_eta` (module docs): on a smooth sloping bed where the
/// depth varies little against the bed, ρ = |h_b − h_a| / |z_b − z_a| ≤ [`SURFACE_RHO`], or
/// no faster than the bed (ρ ≤ 1) and little against itself, δ = |h_b − h_a| / h_q ≤
/// `depth_change` (> 0), the surface's slope minus the bed's centred slope (clipped to ±2h);
/// where ρ ≥ 3 × [`SURFACE_RHO`] and (δ ≥ 2 × `depth_change` or ρ ≥ 2), or next to a bed step
/// (one bed difference more than twice the other), `s_h`; in between the larger of the two
/// weights, each linear in its ratios.
#[inline(always)]
fn depth_slope_on_a_slope(
    s_h: f64,
    s_eta: f64,
    a: &FaceSide,
    q: &FaceSide,
    b: &FaceSide,
    depth_change: f64,
) -> f64 {
    let zq = q.eta - q.h;
    let (dzb, dzf) = (zq - (a.eta - a.h), (b.eta - b.h) - zq);
    if dzb.abs() > 2.0 * dzf.abs() || dzf.abs() > 2.0 * dzb.abs() {
        return s_h;
    }
    let dz = dzb + dzf;
    let rho = (b.h - a.h).abs() / dz.abs().max(f64::MIN_POSITIVE);
    let mut w = ((3.0 * SURFACE_RHO - rho) / (2.0 * SURFACE_RHO)).clamp(0.0, 1.0);
    if depth_change > 0.0 {
        let delta = (b.h - a.h).abs() / q.h;
        let w_delta = ((2.0 * depth_change - delta) / depth_change).min(2.0 - rho);
        w = w.max(w_delta.clamp(0.0, 1.0));
    }
    if w == 0.0 {
        return s_h;
    }
    let from_surface = (s_eta - 0.5 * dz).clamp(-2.0 * q.h, 2.0 * q.h);
    w * from_surface + (1.0 - w) * s_h
}

/// Below this ratio of the depth's to the bed's centred difference the depth's slope is the
/// surface's minus the bed's ([`depth_slope_on_a_slope`]).
pub(crate) const SURFACE_RHO: f64 = 0.1;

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
            limited(Limiter::VanLeer, &a, &mid, &b, east, g, dry, true, 0.0),
            [0.0; 4]
        );
        let s = limited(Limiter::VanLeer, &b, &mid, &a, east, g, dry, true, 0.0);
        assert!(s[0] != 0.0);
        // switched off, the limiter's slopes across the jump too
        assert!(limited(Limiter::VanLeer, &a, &mid, &b, east, g, dry, false, 0.0)[0] != 0.0);
    }

    #[test]
    fn on_a_slope_the_two_sides_of_a_face_see_one_bed_where_the_depth_has_an_extremum() {
        // A quadratic bed falling 5 cm per cell, a depth with a maximum at cell 1 and a
        // minimum at cell 2 (the near-critical sawtooth); the surface falls monotonically.
        let (g, dry, east) = (9.81, 1e-6, [1.0, 0.0]);
        let z = |x: f64| -0.05 * x + 1e-3 * x * x;
        let cells = |h: [f64; 4]| -> Vec<FaceSide> {
            (0..4)
                .map(|k| FaceSide {
                    h: h[k],
                    eta: h[k] + z(k as f64),
                    u: 1.0 / h[k],
                    v: 0.0,
                })
                .collect()
        };
        let c = cells([0.750, 0.752, 0.749, 0.751]);
        let half = |s: [f64; 4]| s.map(|x| 0.5 * x);
        for lim in [Limiter::Minmod, Limiter::VanLeer, Limiter::Superbee] {
            let s1 = limited(lim, &c[0], &c[1], &c[2], east, g, dry, true, 0.0);
            let s2 = limited(lim, &c[1], &c[2], &c[3], east, g, dry, true, 0.0);
            assert!(s1[1] < 0.0 && s2[1] < 0.0, "{lim:?}: the surface's slopes");
            let l = c[1].towards(&half(s1), true);
            let r = c[2].towards(&half(s2), false);
            let (zl, zr) = (l.eta - l.h, r.eta - r.h);
            assert!((zl - zr).abs() < 1e-15, "{lim:?}: face beds {zl} and {zr}");
            // so the hydrostatic reconstruction keeps both depths
            assert_eq!(hydrostatic(&l, &r), (l.h, r.h), "{lim:?}");
            // The depth's own limited slope is zero at its extrema, and the face beds differ.
            assert_eq!(lim.slope(c[1].h - c[0].h, c[2].h - c[1].h), 0.0);
        }
        // Where the depth varies as much as the bed (ρ ≥ 0.3), its own limited slope.
        let steep = cells([0.70, 0.75, 0.80, 0.86]);
        let s = limited(
            Limiter::VanLeer,
            &steep[0],
            &steep[1],
            &steep[2],
            east,
            g,
            dry,
            true,
            0.0,
        );
        let own = Limiter::VanLeer.slope(steep[1].h - steep[0].h, steep[2].h - steep[1].h);
        assert_eq!(s[0], own);
        // Next to a dry cell too.
        let dry_side = FaceSide {
            h: 0.0,
            eta: z(0.0),
            u: 0.0,
            v: 0.0,
        };
        let s = limited(
            Limiter::VanLeer,
            &dry_side,
            &c[1],
            &c[2],
            east,
            g,
            dry,
            true,
            0.0,
        );
        assert_eq!(s[0], Limiter::VanLeer.slope(c[1].h, c[2].h - c[1].h));
    }

    #[test]
    fn where_the_depth_changes_little_against_itself_the_faces_see_one_bed() {
        // A bed falling 1.4 cm per cell, a depth maximum at cell 1 whose neighbours differ by
        // 0.5 |Δz| (ρ = 0.5) and 2 % of its depth; the surface has its maximum there too (the
        // SWASHES supercritical profile's frozen bore at 200 cells).
        let (g, dry, east) = (9.81, 1e-6, [1.0, 0.0]);
        let z = |k: usize| -0.014 * k as f64;
        let c: Vec<FaceSide> = [0.674, 0.695, 0.688, 0.700]
            .iter()
            .enumerate()
            .map(|(k, &h)| FaceSide {
                h,
                eta: h + z(k),
                u: 2.0 / h,
                v: 0.0,
            })
            .collect();
        let half = |s: [f64; 4]| s.map(|x| 0.5 * x);
        let face_beds = |depth_change: f64| {
            let s1 = limited(
                VAN_LEER,
                &c[0],
                &c[1],
                &c[2],
                east,
                g,
                dry,
                true,
                depth_change,
            );
            let s2 = limited(
                VAN_LEER,
                &c[1],
                &c[2],
                &c[3],
                east,
                g,
                dry,
                true,
                depth_change,
            );
            let (l, r) = (
                c[1].towards(&half(s1), true),
                c[2].towards(&half(s2), false),
            );
            (l.eta - l.h, r.eta - r.h)
        };
        // ρ alone: the extremum's zero slopes, a staircase (the face bed of cell 1 is its own).
        let (zl, zr) = face_beds(0.0);
        assert!((zl - z(1)).abs() < 1e-15, "face bed {zl}");
        assert!(zl - zr > 5e-3, "face beds {zl} and {zr}");
        // δ = 2 % ≤ 3 %: the bed's centred slope on both sides, one bed at the face.
        let (zl, zr) = face_beds(0.03);
        assert!((zl - zr).abs() < 1e-15, "face beds {zl} and {zr}");
        // δ ≥ 2 δ₀: as without it.
        assert_eq!(face_beds(0.003), face_beds(0.0));
    }

    const VAN_LEER: Limiter = Limiter::VanLeer;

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
