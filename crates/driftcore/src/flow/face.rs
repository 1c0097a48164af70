//! The numerical flux through one face of the finite-volume grid (clawpack's Riemann-solver
//! cut: a pure function of the two sides, the face normal and gravity, no grid and no state).
//!
//! A face between side `a` (the cell on the −normal side, "left") and side `b` ("right") gets:
//! 1. the hydrostatic reconstruction of the two sides ([`super::reconstruction::hydrostatic`];
//!    on a bed step the lower side is lifted along the stationary contact instead,
//!    [`super::step`]);
//! 2. rotation of the velocities into the face frame (normal n = (n_x, n_y) from a to b,
//!    tangential t = (−n_y, n_x)): u_n = u·n, u_t = u·t;
//! 3. the HLLC flux in that frame ([`super::riemann`]), rotated back to Cartesian (F_x, F_y);
//! 4. the bed term of each cell K at the face, the hydrostatic correction plus the centred
//!    second-order term, arranged per face as A dq_K/dt ∋ −(F*·L − ½ g h*_K² n L)
//!    − g h_K (η_{K,f} − η_K) n L, which equals the textbook form
//!    −(F* + ½ g (h_{K,f}² − h*_K²) n) L + S_c with
//!    S_c = Σ_f [½ g h_{K,f}² − g h_K η_{K,f}] n_f L_f up to the term −g h_K η_K Σ_f n_f L_f,
//!    which the metric identity Σ_f n_f L_f = 0 makes zero; leaving it out keeps a lake at
//!    rest at rest to round-off however high the water level (no cancellation of large
//!    numbers): at rest every face's momentum contributions are zero on their own.
//!
//! The result is a [`FaceRecord`]: the contributions of the face to A dq/dt of its two cells.
//! `faces` evaluates [`LANES`] faces at once, branch-free, each lane exactly the arithmetic
//! of a lone face (`face`), so that the stage loop keeps them in SIMD registers; boundary
//! faces take a ghost side from [`super::boundary`] and go through the same function.
use super::reconstruction::{hydrostatic, FaceSide};
use super::riemann::{hllc_lanes, Lanes, LANES};
use super::step::lifted_state;

/// Face result: [mass flux × L into the right cell, left-cell momentum (x, y), right-cell
/// momentum (x, y)] — contributions to A dq/dt [m³/s, m⁴/s²]. A side that is a ghost (`None`
/// for its cell) gets zeros.
pub(crate) type FaceRecord = [f64; 5];

/// [`LANES`] faces between sides `a` and `b` (normal (nx, ny) from a to b, length `len`);
/// `cl`/`cr` are the cell-centre states of the cells on each side, None for a ghost.
/// Contributions to A dq/dt as in the module docs ([`FaceRecord`]). At first order a side is
/// its cell's centre, so the centred bed term g h_K (η_{K,f} − η_K) is zero and skipped.
/// Always inlined, so that the sides stay in registers and the `Option`s are resolved where it
/// is called.
///
/// `STEP`: the faces are bed steps, whose lower side is lifted along the stationary contact
/// ([`super::step`]) instead of hydrostatically.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn faces<const SECOND: bool, const STEP: bool>(
    a: &[FaceSide; LANES],
    b: &[FaceSide; LANES],
    cl: Option<&[FaceSide; LANES]>,
    cr: Option<&[FaceSide; LANES]>,
    nx: &Lanes,
    ny: &Lanes,
    len: &Lanes,
    g: f64,
) -> [FaceRecord; LANES] {
    let (mut hl, mut hr) = ([0.0; LANES], [0.0; LANES]);
    let (mut unl, mut utl, mut unr, mut utr) =
        ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
    // Pressure terms ½ g h*² of each side (plus, at a step, the jump of h u² across the
    // contact).
    let (mut pl, mut pr) = ([0.0; LANES], [0.0; LANES]);
    for k in 0..LANES {
        (hl[k], hr[k]) = hydrostatic(&a[k], &b[k]);
        // Velocities in the face frame (normal, tangential).
        (unl[k], utl[k]) = (
            a[k].u * nx[k] + a[k].v * ny[k],
            -a[k].u * ny[k] + a[k].v * nx[k],
        );
        (unr[k], utr[k]) = (
            b[k].u * nx[k] + b[k].v * ny[k],
            -b[k].u * ny[k] + b[k].v * nx[k],
        );
        (pl[k], pr[k]) = (0.5 * g * hl[k] * hl[k], 0.5 * g * hr[k] * hr[k]);
        if STEP {
            let (zl, zr) = (a[k].eta - a[k].h, b[k].eta - b[k].h);
            // h' u' (u' − u) + ½ g h'²: the side's momentum flux minus that of its lifted state.
            let lift = |h: f64, un: f64, hs: f64, rise: f64| {
                let (h2, u2) = lifted_state(h, un, hs, rise, g);
                (h2, u2, 0.5 * g * h2 * h2 + h2 * u2 * (u2 - un))
            };
            if zl < zr {
                (hl[k], unl[k], pl[k]) = lift(a[k].h, unl[k], hl[k], zr - zl);
            } else if zr < zl {
                (hr[k], unr[k], pr[k]) = lift(b[k].h, unr[k], hr[k], zl - zr);
            }
        }
    }
    let f = hllc_lanes(hl, unl, utl, hr, unr, utr, g);
    let mut rec = [[0.0; 5]; LANES];
    for k in 0..LANES {
        let (nx, ny, len) = (nx[k], ny[k], len[k]);
        // Back to Cartesian components.
        let (fx, fy) = (f[1][k] * nx - f[2][k] * ny, f[1][k] * ny + f[2][k] * nx);
        rec[k][0] = f[0][k] * len;
        if let Some(l) = cl {
            let pl = pl[k];
            rec[k][1] = -(fx - pl * nx) * len;
            rec[k][2] = -(fy - pl * ny) * len;
            if SECOND {
                let cc = g * l[k].h * (a[k].eta - l[k].eta);
                rec[k][1] -= cc * nx * len;
                rec[k][2] -= cc * ny * len;
            }
        }
        if let Some(r) = cr {
            let pr = pr[k];
            rec[k][3] = (fx - pr * nx) * len;
            rec[k][4] = (fy - pr * ny) * len;
            if SECOND {
                let cc = g * r[k].h * (b[k].eta - r[k].eta);
                rec[k][3] += cc * nx * len;
                rec[k][4] += cc * ny * len;
            }
        }
    }
    rec
}

/// One face through [`faces`] (boundary, wall and step faces, a few per row): the same
/// arithmetic as a lane.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn face<const SECOND: bool, const STEP: bool>(
    a: &FaceSide,
    b: &FaceSide,
    cl: Option<&FaceSide>,
    cr: Option<&FaceSide>,
    nx: f64,
    ny: f64,
    len: f64,
    g: f64,
) -> FaceRecord {
    let lanes = |s: &FaceSide| [*s; LANES];
    let (cl, cr) = (cl.map(lanes), cr.map(lanes));
    faces::<SECOND, STEP>(
        &lanes(a),
        &lanes(b),
        cl.as_ref(),
        cr.as_ref(),
        &[nx; LANES],
        &[ny; LANES],
        &[len; LANES],
        g,
    )[0]
}

/// A supercritical inflow face: the physical flux of the ghost `gs` (normal velocity along
/// (nx, ny)) into the cell with side `a` and centre state `cell`, with the same hydrostatic
/// and centred bed terms as [`faces`].
#[inline(always)]
pub(crate) fn physical_inflow<const SECOND: bool>(
    gs: &FaceSide,
    a: &FaceSide,
    cell: &FaceSide,
    nx: f64,
    ny: f64,
    len: f64,
    g: f64,
) -> FaceRecord {
    let (_, hr) = hydrostatic(gs, a);
    let un = gs.u * nx + gs.v * ny;
    let ut = -gs.u * ny + gs.v * nx;
    let mass = gs.h * un;
    let (fn_, ft) = (mass * un + 0.5 * g * gs.h * gs.h, mass * ut);
    let (fx, fy) = (fn_ * nx - ft * ny, fn_ * ny + ft * nx);
    let pr = 0.5 * g * hr * hr;
    let mut rec = [
        mass * len,
        0.0,
        0.0,
        (fx - pr * nx) * len,
        (fy - pr * ny) * len,
    ];
    if SECOND {
        let cc = g * cell.h * (a.eta - cell.eta);
        rec[3] += cc * nx * len;
        rec[4] += cc * ny * len;
    }
    rec
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::lcg;
    const G: f64 = 9.81;

    fn side(h: f64, z: f64, u: f64, v: f64) -> FaceSide {
        FaceSide {
            h,
            eta: h + z,
            u,
            v,
        }
    }

    /// A face between `a` and `b`, each side its own cell's centre (so at second order the
    /// centred bed term is zero), normal at `angle` [rad], length 2 m.
    fn lone<const SECOND: bool>(a: &FaceSide, b: &FaceSide, angle: f64) -> FaceRecord {
        let (nx, ny) = (angle.cos(), angle.sin());
        face::<SECOND, false>(a, b, Some(a), Some(b), nx, ny, 2.0, G)
    }

    fn close(x: f64, y: f64, scale: f64) -> bool {
        (x - y).abs() <= 1e-13 * scale.max(1.0)
    }

    #[test]
    fn equal_sides_on_a_flat_bed_give_the_physical_flux() {
        let mut r = lcg(1);
        for _ in 0..1000 {
            let (h, u, v, angle) = (
                0.01 + 3.0 * r(),
                4.0 * r() - 2.0,
                4.0 * r() - 2.0,
                7.0 * r(),
            );
            let q = side(h, 0.3, u, v);
            let (nx, ny, len) = (angle.cos(), angle.sin(), 2.0);
            let un = u * nx + v * ny;
            // The pressure ½ g h² n of each side is taken out of the record (module docs), so
            // what remains of the physical flux is the advective part h u (u·n).
            let want = [h * un * len, -h * u * un * len, -h * v * un * len];
            for rec in [lone::<false>(&q, &q, angle), lone::<true>(&q, &q, angle)] {
                let scale = h * (u.abs() + v.abs() + 1.0).powi(2) * len;
                assert!(close(rec[0], want[0], scale), "{rec:?} vs {want:?}");
                assert!(close(rec[1], want[1], scale) && close(rec[2], want[2], scale));
                assert!(close(rec[3], -want[1], scale) && close(rec[4], -want[2], scale));
            }
        }
    }

    #[test]
    fn lake_at_rest_gives_no_flux_and_no_momentum_with_the_bed_term() {
        // One level over different beds, one side emerged or both wet, at both orders; at
        // second order the face sides are reconstructed from centres of other depths but the
        // same level, so the centred bed term enters and must vanish too.
        let mut r = lcg(2);
        let level = 100.0;
        for k in 0..1000 {
            let emerged = if k % 4 == 0 { 3.5 } else { 0.0 };
            let (za, zb) = (level - 3.0 * r(), level - 3.0 * r() + emerged);
            let (a, b) = (
                side((level - za).max(0.0), za, 0.0, 0.0),
                side((level - zb).max(0.0), zb, 0.0, 0.0),
            );
            let angle = 7.0 * r();
            let (nx, ny) = (angle.cos(), angle.sin());
            // Centres deeper than the face sides at the same level (a dry side's centre is dry
            // at its own level).
            let deeper = |p: &FaceSide, d: f64| FaceSide { h: p.h + d, ..*p };
            let (ca, cb) = (deeper(&a, 0.5), deeper(&b, 0.2));
            let first = face::<false, false>(&a, &b, Some(&a), Some(&b), nx, ny, 1.5, G);
            let second = face::<true, false>(&a, &b, Some(&ca), Some(&cb), nx, ny, 1.5, G);
            for rec in [first, second] {
                assert_eq!(rec[0], 0.0, "{a:?} {b:?}");
                // Pressure of metres of water against round-off: ½ g h² ~ 50 m³/s².
                for m in &rec[1..] {
                    assert!(m.abs() < 1e-12, "{a:?} {b:?}: {rec:?}");
                }
            }
        }
    }

    #[test]
    fn the_flux_turns_with_the_face() {
        // Rotating the velocities and the normal by φ turns the momentum records by φ and
        // leaves the mass flux.
        let mut r = lcg(3);
        for _ in 0..1000 {
            let a = side(
                0.01 + 2.0 * r(),
                0.5 * r(),
                4.0 * r() - 2.0,
                4.0 * r() - 2.0,
            );
            let b = side(
                0.01 + 2.0 * r(),
                0.5 * r(),
                4.0 * r() - 2.0,
                4.0 * r() - 2.0,
            );
            let (angle, phi) = (7.0 * r(), 7.0 * r());
            let (c, s) = (phi.cos(), phi.sin());
            let turn = |p: &FaceSide| FaceSide {
                u: c * p.u - s * p.v,
                v: s * p.u + c * p.v,
                ..*p
            };
            let f = lone::<true>(&a, &b, angle);
            let t = lone::<true>(&turn(&a), &turn(&b), angle + phi);
            let scale = f.iter().fold(1.0, |m: f64, x| m.max(x.abs()));
            assert!((f[0] - t[0]).abs() <= 1e-12 * scale, "{f:?} {t:?}");
            for k in [1, 3] {
                let (x, y) = (c * f[k] - s * f[k + 1], s * f[k] + c * f[k + 1]);
                assert!((x - t[k]).abs() <= 1e-12 * scale, "{f:?} {t:?}");
                assert!((y - t[k + 1]).abs() <= 1e-12 * scale, "{f:?} {t:?}");
            }
        }
    }

    #[test]
    fn swapping_the_sides_and_the_normal_mirrors_the_records() {
        // face(a, b, n) and face(b, a, −n) describe the same face: the mass flux changes sign
        // and the two cells swap their momentum records.
        let mut r = lcg(4);
        for k in 0..1000 {
            let dry = |h: f64| if k % 5 == 0 { 0.0 } else { h };
            let a = side(
                0.01 + 2.0 * r(),
                0.5 * r(),
                4.0 * r() - 2.0,
                4.0 * r() - 2.0,
            );
            let b = side(dry(0.01 + 2.0 * r()), 0.5 * r(), 0.0, 0.0);
            let b = if b.h > 0.0 {
                FaceSide {
                    u: 4.0 * r() - 2.0,
                    v: 4.0 * r() - 2.0,
                    ..b
                }
            } else {
                b
            };
            let angle = 7.0 * r();
            let f = lone::<true>(&a, &b, angle);
            let m = lone::<true>(&b, &a, angle + std::f64::consts::PI);
            let scale = f.iter().fold(1.0, |s: f64, x| s.max(x.abs()));
            let want = [-f[0], f[3], f[4], f[1], f[2]];
            for (x, y) in m.iter().zip(want) {
                assert!((x - y).abs() <= 1e-12 * scale, "{f:?} mirrored {m:?}");
            }
        }
    }

    #[test]
    fn each_lane_is_a_lone_face() {
        // Wet, dry and step faces side by side: every lane of `faces` is bit for bit `face`.
        let mut r = lcg(5);
        let pick = |r: &mut dyn FnMut() -> f64| {
            let h = if r() < 0.2 { 0.0 } else { 2.0 * r() };
            let (u, v) = if h > 0.0 {
                (6.0 * r() - 3.0, 6.0 * r() - 3.0)
            } else {
                (0.0, 0.0)
            };
            side(h, r() - 0.5, u, v)
        };
        for _ in 0..500 {
            let a: [FaceSide; LANES] = std::array::from_fn(|_| pick(&mut r));
            let b: [FaceSide; LANES] = std::array::from_fn(|_| pick(&mut r));
            let (ca, cb): ([FaceSide; LANES], [FaceSide; LANES]) = (
                std::array::from_fn(|_| pick(&mut r)),
                std::array::from_fn(|_| pick(&mut r)),
            );
            let angle: Lanes = std::array::from_fn(|_| 7.0 * r());
            let (nx, ny, len) = (angle.map(f64::cos), angle.map(f64::sin), [1.5; LANES]);
            let lanes = faces::<true, true>(&a, &b, Some(&ca), Some(&cb), &nx, &ny, &len, G);
            let plain = faces::<true, false>(&a, &b, Some(&ca), None, &nx, &ny, &len, G);
            for k in 0..LANES {
                let alone = face::<true, true>(
                    &a[k],
                    &b[k],
                    Some(&ca[k]),
                    Some(&cb[k]),
                    nx[k],
                    ny[k],
                    1.5,
                    G,
                );
                let alone_plain =
                    face::<true, false>(&a[k], &b[k], Some(&ca[k]), None, nx[k], ny[k], 1.5, G);
                assert_eq!(lanes[k].map(f64::to_bits), alone.map(f64::to_bits));
                assert_eq!(plain[k].map(f64::to_bits), alone_plain.map(f64::to_bits));
                assert_eq!(&plain[k][3..], &[0.0, 0.0], "no right cell, no record");
            }
        }
    }
}
