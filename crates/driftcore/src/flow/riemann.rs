//! HLLC approximate Riemann solver for the shallow-water equations, in the face-normal frame.
//!
//! Pure function: left and right states (depth h, normal velocity u_n, tangential velocity
//! u_t), gravity → numerical flux (mass, normal momentum, tangential momentum) per unit face
//! length. Wave speeds after Einfeldt (HLLE): s_L = min(u_L − c_L, û − ĉ), s_R = max(u_R + c_R,
//! û + ĉ) with Roe averages. For shallow water the HLLC mass and normal-momentum fluxes are the
//! HLL ones; the contact wave s_* only upwinds the tangential (passively advected) momentum,
//! which is what keeps shear layers sharp.
//!
//! Against a dry side the flux is the exact (Godunov) one: the dry-bed Riemann problem has a
//! single rarefaction, solved in closed form (Toro 2001, §10.5); for a wet left side, at
//! x/t = 0 the state is c* = (u_L + 2 c_L)/3 = u* inside the fan, the left state if u_L ≥ c_L,
//! and dry if u_L + 2 c_L ≤ 0 (mirrored for a wet right side). HLL's two-wave average there
//! gives the water that wets a cell the speed u + c/2 instead of the fan's (measured: the
//! Ritter front moved from 2.25 to 2.15 cells behind at 100 cells, from 2.13 to 1.92 at 200).
//! The flux is positivity preserving for the depth under the CFL condition of the solver.

/// Faces the solver evaluates side by side. The face kernels are written lane by lane without
/// branches (every case is computed and the valid one selected), so the compiler keeps the
/// lanes in SIMD registers; each lane's arithmetic is exactly that of a lone face, so the
/// result does not depend on which faces share a call. Four lanes fill an AVX2 register (or
/// two SSE2 ones; see [`crate::simd`]): 2000 × 100 meander, 2nd order, one core, 4.7e6 → 5.3e6
/// cell updates/s with eddy viscosity and 5.6e6 → 6.7e6 without, against two lanes.
pub(crate) const LANES: usize = 4;
/// One value per lane.
pub(crate) type Lanes = [f64; LANES];

/// Indices of a group of [`LANES`] consecutive items from `start` among `n`, the last repeated
/// past the end (its result is then computed twice and stored once).
#[inline]
pub(crate) fn lane_group(start: usize, n: usize) -> [usize; LANES] {
    std::array::from_fn(|k| (start + k).min(n - 1))
}

/// Numerical flux through a face: [mass, normal momentum, tangential momentum] [m²/s, m³/s²].
#[inline]
#[cfg(test)]
pub(crate) fn hllc(hl: f64, unl: f64, utl: f64, hr: f64, unr: f64, utr: f64, g: f64) -> [f64; 3] {
    let f = hllc_lanes(
        [hl; LANES],
        [unl; LANES],
        [utl; LANES],
        [hr; LANES],
        [unr; LANES],
        [utr; LANES],
        g,
    );
    [f[0][0], f[1][0], f[2][0]]
}

/// [`hllc`] for [`LANES`] faces at once: fluxes [mass, normal momentum, tangential momentum],
/// one value per lane.
///
/// Three square roots and two divisions per face: the Roe average (√h_L u_L + √h_R u_R)/(√h_L +
/// √h_R) is formed with c = √(g h) in place of √h (the factor √g cancels), and only the sign of
/// the contact speed s_* is needed, so it is not divided out. Where a case does not apply its
/// values may be NaN (e.g. both sides dry); they are never selected.
#[inline(always)]
pub(crate) fn hllc_lanes(
    hl: Lanes,
    unl: Lanes,
    utl: Lanes,
    hr: Lanes,
    unr: Lanes,
    utr: Lanes,
    g: f64,
) -> [Lanes; 3] {
    let mut out = [[0.0; LANES]; 3];
    for k in 0..LANES {
        let (hl, unl, utl, hr, unr, utr) = (hl[k], unl[k], utl[k], hr[k], unr[k], utr[k]);
        let cl = (g * hl).sqrt();
        let cr = (g * hr).sqrt();
        let u_roe = (cl * unl + cr * unr) / (cl + cr);
        let c_roe = (0.5 * g * (hl + hr)).sqrt();
        // Wet/wet speeds; a dry side takes its own branch below (these may then be NaN).
        let (sl, sr) = ((unl - cl).min(u_roe - c_roe), (unr + cr).max(u_roe + c_roe));
        let fl = [hl * unl, hl * unl * unl + 0.5 * g * hl * hl, hl * unl * utl];
        let fr = [hr * unr, hr * unr * unr + 0.5 * g * hr * hr, hr * unr * utr];
        let inv = 1.0 / (sr - sl);
        let mass = (sr * fl[0] - sl * fr[0] + sl * sr * (hr - hl)) * inv;
        let mom = (sr * fl[1] - sl * fr[1] + sl * sr * (hr * unr - hl * unl)) * inv;
        // Contact speed s_* = num / denom (Toro 2001, eq. 10.71); the tangential momentum is
        // upwinded by its sign.
        let denom = hr * (unr - sr) - hl * (unl - sl);
        let num = sl * hr * (unr - sr) - sr * hl * (unl - sl);
        let star_right_going = if denom.abs() > 1e-300 {
            (denom > 0.0 && num >= 0.0) || (denom <= 0.0 && num <= 0.0)
        } else {
            sl + sr >= 0.0
        };
        let tang = mass * if star_right_going { utl } else { utr };
        let f = if hl <= 0.0 && hr <= 0.0 {
            [0.0; 3]
        } else if hr <= 0.0 {
            dry_bed_flux(hl, unl, utl, cl, g)
        } else if hl <= 0.0 {
            // The mirror image of a wet left side: normal velocity and mass flux change sign.
            let [m, p, t] = dry_bed_flux(hr, -unr, utr, cr, g);
            [-m, p, -t]
        } else if sl >= 0.0 {
            fl
        } else if sr <= 0.0 {
            fr
        } else {
            [mass, mom, tang]
        };
        for (o, v) in out.iter_mut().zip(f) {
            o[k] = v;
        }
    }
    out
}

/// Exact flux at x/t = 0 of the Riemann problem between a wet left state (depth h, normal and
/// tangential velocities un, ut, celerity c = √(g h)) and a dry right side.
#[inline(always)]
fn dry_bed_flux(h: f64, un: f64, ut: f64, c: f64, g: f64) -> [f64; 3] {
    if un >= c {
        // The whole fan moves right: the left state sits at the face.
        let mass = h * un;
        [mass, mass * un + 0.5 * g * h * h, mass * ut]
    } else {
        // Inside the fan (dry if u + 2c ≤ 0): c* = u* = (u + 2c)/3, h* = c*²/g.
        let cs = ((un + 2.0 * c) * (1.0 / 3.0)).max(0.0);
        let hs = cs * cs / g;
        let mass = hs * cs;
        [mass, 1.5 * mass * cs, mass * ut]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    const G: f64 = 9.81;

    #[test]
    fn consistent_with_physical_flux() {
        let f = hllc(2.0, 0.5, 0.3, 2.0, 0.5, 0.3, G);
        assert!((f[0] - 1.0).abs() < 1e-14);
        assert!((f[1] - (2.0 * 0.25 + 0.5 * G * 4.0)).abs() < 1e-12);
        assert!((f[2] - 0.3).abs() < 1e-14);
    }

    #[test]
    fn rest_state_gives_pure_pressure() {
        let f = hllc(1.5, 0.0, 0.0, 1.5, 0.0, 0.0, G);
        assert_eq!(f[0], 0.0);
        assert!((f[1] - 0.5 * G * 1.5 * 1.5).abs() < 1e-13);
    }

    #[test]
    fn dry_right_state_spreads_into_it() {
        let f = hllc(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, G);
        assert!(f[0] > 0.0, "water must flow onto the dry side");
        let both_dry = hllc(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, G);
        assert_eq!(both_dry, [0.0; 3]);
    }

    #[test]
    fn dry_side_gives_the_exact_fan_flux() {
        // Water at rest, h = 1: at the face c* = u* = 2c/3, h* = 4h/9 (Ritter at x = x0).
        let c = G.sqrt();
        let f = hllc(1.0, 0.0, 0.3, 0.0, 0.0, 0.0, G);
        let (cs, hs) = (2.0 * c / 3.0, 4.0 / 9.0);
        let exact = [hs * cs, hs * cs * cs + 0.5 * G * hs * hs, hs * cs * 0.3];
        for k in 0..3 {
            assert!(
                (f[k] - exact[k]).abs() < 1e-14,
                "{k}: {} vs {}",
                f[k],
                exact[k]
            );
        }
        // Mirrored: the dry side on the left gives the mass and tangential fluxes negated.
        let m = hllc(0.0, 0.0, 0.0, 1.0, 0.0, 0.3, G);
        assert_eq!([m[0], m[1], m[2]], [-f[0], f[1], -f[2]]);
        // Supercritical towards the dry side: the left state's own flux.
        let f = hllc(0.5, 3.0 * (G * 0.5).sqrt(), 0.0, 0.0, 0.0, 0.0, G);
        let u = 3.0 * (G * 0.5).sqrt();
        assert_eq!(f[0], 0.5 * u);
        // Moving away faster than the fan spreads (u + 2c ≤ 0): the face stays dry.
        assert_eq!(
            hllc(0.5, -3.0 * (G * 0.5).sqrt(), 0.1, 0.0, 0.0, 0.0, G),
            [0.0; 3]
        );
    }

    #[test]
    fn mirror_symmetry() {
        let a = hllc(1.0, 0.3, 0.1, 0.5, -0.2, 0.4, G);
        let b = hllc(0.5, 0.2, 0.4, 1.0, -0.3, 0.1, G);
        assert!((a[0] + b[0]).abs() < 1e-14 && (a[1] - b[1]).abs() < 1e-13);
    }

    #[test]
    fn contact_sign_matches_the_divided_contact_speed() {
        // Seeded LCG over wet/wet states with both signs of the velocities.
        let mut next = crate::test_util::lcg(12345);
        for _ in 0..10_000 {
            let (hl, hr) = (0.01 + 3.0 * next(), 0.01 + 3.0 * next());
            let (ul, ur, tl, tr) = (4.0 * next() - 2.0, 4.0 * next() - 2.0, 0.5, -0.5);
            let f = hllc(hl, ul, tl, hr, ur, tr, G);
            let (cl, cr) = ((G * hl).sqrt(), (G * hr).sqrt());
            let u_roe = (hl.sqrt() * ul + hr.sqrt() * ur) / (hl.sqrt() + hr.sqrt());
            let c_roe = (0.5 * G * (hl + hr)).sqrt();
            let (sl, sr) = ((ul - cl).min(u_roe - c_roe), (ur + cr).max(u_roe + c_roe));
            if sl >= 0.0 || sr <= 0.0 {
                continue;
            }
            let s_star =
                (sl * hr * (ur - sr) - sr * hl * (ul - sl)) / (hr * (ur - sr) - hl * (ul - sl));
            let expected = if s_star >= 0.0 { f[0] * tl } else { f[0] * tr };
            assert_eq!(f[2], expected, "hl {hl} ul {ul} hr {hr} ur {ur}");
        }
    }

    #[test]
    fn each_lane_is_a_lone_face() {
        // Wet/wet both ways, supercritical both ways, a dry side, both dry: paired in every
        // combination, a lane's flux is bit for bit that of the face alone (no NaN of an
        // unselected case leaks across lanes).
        let states = [
            (1.0, 0.3, 0.1, 0.5, -0.2, 0.4),
            (1.0, 8.0, 0.1, 0.9, 7.5, -0.3),
            (1.0, -8.0, 0.1, 0.9, -7.5, -0.3),
            (1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            (0.0, 0.0, 0.0, 0.7, -0.1, 0.2),
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        ];
        for a in states {
            for b in states {
                let pair = [a, b];
                let lane = |f: fn(&(f64, f64, f64, f64, f64, f64)) -> f64| -> Lanes {
                    std::array::from_fn(|k| f(&pair[k % 2]))
                };
                let f = hllc_lanes(
                    lane(|s| s.0),
                    lane(|s| s.1),
                    lane(|s| s.2),
                    lane(|s| s.3),
                    lane(|s| s.4),
                    lane(|s| s.5),
                    G,
                );
                for (k, s) in pair.iter().enumerate().take(LANES) {
                    let alone = hllc(s.0, s.1, s.2, s.3, s.4, s.5, G);
                    for v in 0..3 {
                        assert_eq!(
                            f[v][k].to_bits(),
                            alone[v].to_bits(),
                            "{s:?} next to {:?}",
                            pair[1 - k]
                        );
                    }
                }
            }
        }
    }
}
