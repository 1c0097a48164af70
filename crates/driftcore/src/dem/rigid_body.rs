//! The rigid-body update of a log (eqs. 6–10).
//!
//! With equal element masses m, the paper's correction of the
//! freely moved elements (Koshizuka et al. 1998) is rigid-body dynamics of point masses. If
//! every element is first advanced by its own force, `u_i' = u_i + dt F_i/m` with
//! `u_i = T + ω × r_i` (r_i = r_ki − r_gk), then eq. (6) gives `T' = T + dt ΣF_i/(N m)`, and the
//! angular velocity that eq. (10) needs is `ω' = Σ r_i × u_i' / Σ|r_i|² = ω + dt Σ r_i × F_i / I`
//! with `I = m Σ|r_i|²`. The exact correspondence with the printed equations: eq. (9)
//! defines `I_k` as the *mean* of |r − r_g|², so eq. (7) must read as a mean too,
//! `R_k = (1/I_k)(1/N_k) Σ u_ki × (r_ki − r_gk)`; as printed (a sum over a mean) R is N times
//! too large. Both cross products of eqs. (7) and (10) are in the reversed order
//! (`u × r`, `r × R`), so `R_k = −ω ẑ` and eq. (10) `u = T + r × R` is `u = T + ω ẑ × r`: the
//! reversals cancel. This closed form is what we integrate; a test keeps the literal
//! element-by-element form and checks they agree to round-off. Positions are then rebuilt
//! from the pose (`x_i = x_g + R(θ) b_i`), so element distances stay exact; the literal
//! form moves each element by `u_i dt` and drifts the shape by O((ω dt)²) per step.
use super::state::{Body, BodyScratch, ElemKin, Pose, Twist};

/// Sums for the velocity update of one log: generalized force `f = Σ G_iᵀ F_i` (Fx, Fy, torque)
/// and the implicit-drag moments Σβ, Σβ r, Σβ|r|².
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct BodyAccum {
    /// Σ F_x, Σ F_y, Σ r × F (explicit forces plus β u_fluid).
    pub f: [f64; 3],
    /// Σ β_i [kg/s].
    pub sb: f64,
    /// Σ β_i r_i [kg m/s].
    pub sbr: [f64; 2],
    /// Σ β_i |r_i|² [kg m²/s].
    pub sbrr: f64,
}

impl BodyAccum {
    /// Adds an explicit force `F` \[N\] at offset `r` \[m\] from the centre of mass.
    #[inline]
    pub(crate) fn add_force(&mut self, r: [f64; 2], f: [f64; 2]) {
        self.f[0] += f[0];
        self.f[1] += f[1];
        self.f[2] += r[0] * f[1] - r[1] * f[0];
    }
    /// Adds an implicit drag `β (u_fluid − u_element')` at offset `r`.
    #[inline]
    pub(crate) fn add_drag(&mut self, r: [f64; 2], beta: f64, u_fluid: [f64; 2]) {
        self.add_force(r, [beta * u_fluid[0], beta * u_fluid[1]]);
        self.sb += beta;
        self.sbr[0] += beta * r[0];
        self.sbr[1] += beta * r[1];
        self.sbrr += beta * (r[0] * r[0] + r[1] * r[1]);
    }
}

/// The rigid-body velocity update of eqs. (6)–(10) in closed form, with the implicit drag:
/// solves `(diag(M, M, I) + dt Σβ GᵀG) q' = diag(M, M, I) q + dt f`. With no drag (Σβ = 0) it
/// is `T' = T + dt ΣF/M`, `ω' = ω + dt Σ r×F / I`. A single-element body (`I = 0`) does not
/// rotate. Pure function.
#[inline(always)]
pub(crate) fn rigid_velocity_update(
    q: [f64; 3],
    mass: f64,
    inertia: f64,
    acc: &BodyAccum,
    dt: f64,
) -> [f64; 3] {
    let a = mass + dt * acc.sb;
    let b1 = mass * q[0] + dt * acc.f[0];
    let b2 = mass * q[1] + dt * acc.f[1];
    if inertia <= 0.0 {
        return [b1 / a, b2 / a, 0.0];
    }
    let a13 = -dt * acc.sbr[1];
    let a23 = dt * acc.sbr[0];
    let a33 = inertia + dt * acc.sbrr;
    let b3 = inertia * q[2] + dt * acc.f[2];
    // eliminate T: (a33 − (a13² + a23²)/a) ω = b3 − (a13 b1 + a23 b2)/a
    let w = (b3 - (a13 * b1 + a23 * b2) / a) / (a33 - (a13 * a13 + a23 * a23) / a);
    [(b1 - a13 * w) / a, (b2 - a23 * w) / a, w]
}

/// Symplectic Euler step of the pose of `b` with its new velocity `q` = (T_x, T_y, ω): the
/// twist is set to `q`, the pose moved by `dt q`; `sc` keeps the old pose and the cosine and
/// sine of the new angle.
#[inline(always)]
pub(crate) fn advance_pose(b: &mut Body, sc: &mut BodyScratch, q: [f64; 3], dt: f64) {
    b.twist = Twist {
        vx: q[0],
        vy: q[1],
        omega: q[2],
    };
    sc.old = b.pose;
    b.pose.x += dt * q[0];
    b.pose.y += dt * q[1];
    b.pose.theta += dt * q[2];
    let (s, c) = b.pose.theta.sin_cos();
    sc.sin = s;
    sc.cos = c;
}

/// The element at body-frame offset `off` of a body at `pose` moving with `twist` (eq. 10):
/// world offset `r = R(θ) off` (from `cos`, `sin` of θ), position `x_g + r`, velocity
/// `T + ω × r`.
#[inline(always)]
pub(crate) fn element_on_body(
    pose: &Pose,
    twist: &Twist,
    off: [f64; 2],
    cos: f64,
    sin: f64,
) -> ElemKin {
    let (c, s) = (cos, sin);
    let ox = c * off[0] - s * off[1];
    let oy = s * off[0] + c * off[1];
    ElemKin {
        x: pose.x + ox,
        y: pose.y + oy,
        ux: twist.vx - twist.omega * oy,
        uy: twist.vy + twist.omega * ox,
        ox,
        oy,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded numbers in [−0.5, 0.5).
    fn rnd(s: &mut u64) -> f64 {
        crate::test_util::xorshift_next(s) - 0.5
    }

    /// Eqs. (6)–(10) applied literally: every element advanced by its own force, then the
    /// translational velocity (6), rotational velocity (7) with I_k of eq. (9), and the rigid
    /// velocities (10), with the paper's cross-product order and means.
    fn literal_eqs_6_to_10(
        pos: &[[f64; 2]],
        vel: &[[f64; 2]],
        force: &[[f64; 2]],
        m: f64,
        dt: f64,
    ) -> (Vec<[f64; 2]>, [f64; 2], f64) {
        let n = pos.len() as f64;
        let u1: Vec<[f64; 2]> = vel
            .iter()
            .zip(force)
            .map(|(u, f)| [u[0] + dt * f[0] / m, u[1] + dt * f[1] / m])
            .collect();
        // eq. 8
        let rg = pos
            .iter()
            .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
        // eq. 9 (mean)
        let ik = pos
            .iter()
            .map(|p| (p[0] - rg[0]).powi(2) + (p[1] - rg[1]).powi(2))
            .sum::<f64>()
            / n;
        // eq. 6
        let t = u1
            .iter()
            .fold([0.0, 0.0], |a, u| [a[0] + u[0] / n, a[1] + u[1] / n]);
        // eq. 7 read as a mean: R_z = (1/I_k)(1/N) Σ (u × r)_z
        let rz = u1
            .iter()
            .zip(pos)
            .map(|(u, p)| u[0] * (p[1] - rg[1]) - u[1] * (p[0] - rg[0]))
            .sum::<f64>()
            / n
            / ik;
        // eq. 10: u = T + r × R, (r × R ẑ) = R (r_y, −r_x)
        let out = pos
            .iter()
            .map(|p| [t[0] + rz * (p[1] - rg[1]), t[1] - rz * (p[0] - rg[0])])
            .collect();
        (out, t, -rz)
    }

    #[test]
    fn closed_form_matches_literal_eqs_6_to_10() {
        let mut s = 0x1234_5678_9abc_def1u64;
        for case in 0..50 {
            let n = 2 + (case % 13);
            let mut offs: Vec<[f64; 2]> = (0..n)
                .map(|_| [3.0 * rnd(&mut s), 1.0 * rnd(&mut s)])
                .collect();
            let c = offs.iter().fold([0.0, 0.0], |a, p| {
                [a[0] + p[0] / n as f64, a[1] + p[1] / n as f64]
            });
            for o in offs.iter_mut() {
                o[0] -= c[0];
                o[1] -= c[1];
            }
            let m = 3.7;
            let mass = m * n as f64;
            let inertia = m * offs.iter().map(|r| r[0] * r[0] + r[1] * r[1]).sum::<f64>();
            let q = [rnd(&mut s), rnd(&mut s), 2.0 * rnd(&mut s)];
            let centre = [10.0 * rnd(&mut s), 10.0 * rnd(&mut s)];
            let pos: Vec<[f64; 2]> = offs
                .iter()
                .map(|r| [centre[0] + r[0], centre[1] + r[1]])
                .collect();
            let vel: Vec<[f64; 2]> = offs
                .iter()
                .map(|r| [q[0] - q[2] * r[1], q[1] + q[2] * r[0]])
                .collect();
            let force: Vec<[f64; 2]> = (0..n)
                .map(|_| [100.0 * rnd(&mut s), 100.0 * rnd(&mut s)])
                .collect();
            let dt = 1e-3;
            let (u_lit, t_lit, w_lit) = literal_eqs_6_to_10(&pos, &vel, &force, m, dt);
            let mut acc = BodyAccum::default();
            for (r, f) in offs.iter().zip(&force) {
                acc.add_force(*r, *f);
            }
            let q1 = rigid_velocity_update(q, mass, inertia, &acc, dt);
            let scale = 1.0 + q1.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert!(
                (q1[0] - t_lit[0]).abs() < 1e-12 * scale,
                "case {case}: Tx {} vs {}",
                q1[0],
                t_lit[0]
            );
            assert!((q1[1] - t_lit[1]).abs() < 1e-12 * scale);
            assert!(
                (q1[2] - w_lit).abs() < 1e-12 * scale,
                "case {case}: ω {} vs {}",
                q1[2],
                w_lit
            );
            for (r, u) in offs.iter().zip(&u_lit) {
                let ux = q1[0] - q1[2] * r[1];
                let uy = q1[1] + q1[2] * r[0];
                assert!((ux - u[0]).abs() < 1e-12 * scale && (uy - u[1]).abs() < 1e-12 * scale);
            }
        }
    }

    #[test]
    fn printed_eq_7_without_the_mean_is_n_times_too_fast() {
        // documents the correspondence: Σ (not mean) over I_k of eq. 9 overestimates ω by N
        let offs = [[-1.0, 0.0], [0.0, 0.0], [1.0, 0.0]];
        let omega = 0.3;
        let vel: Vec<[f64; 2]> = offs.iter().map(|r| [-omega * r[1], omega * r[0]]).collect();
        let ik = offs.iter().map(|r| r[0] * r[0] + r[1] * r[1]).sum::<f64>() / 3.0;
        let r_printed: f64 = vel
            .iter()
            .zip(offs)
            .map(|(u, r)| u[0] * r[1] - u[1] * r[0])
            .sum::<f64>()
            / ik;
        assert!((-r_printed - 3.0 * omega).abs() < 1e-15);
    }

    #[test]
    fn implicit_drag_relaxes_without_overshoot_for_huge_steps() {
        let mut acc = BodyAccum::default();
        let offs = [[-0.5, 0.0], [0.5, 0.0]];
        for r in offs {
            acc.add_drag(r, 50.0, [2.0, 1.0]);
        }
        let q = rigid_velocity_update([0.0, 0.0, 0.0], 1.0, 0.5, &acc, 1e6);
        assert!(
            (q[0] - 2.0).abs() < 1e-6 && (q[1] - 1.0).abs() < 1e-6 && q[2].abs() < 1e-9,
            "{q:?}"
        );
        // rotation is damped, not reversed
        let mut acc = BodyAccum::default();
        for r in offs {
            acc.add_drag(r, 50.0, [0.0, 0.0]);
        }
        let q = rigid_velocity_update([0.0, 0.0, 3.0], 1.0, 0.5, &acc, 10.0);
        // backward Euler: ω' = I ω / (I + dt Σβ r²)
        assert!(
            (q[2] - 0.5 * 3.0 / (0.5 + 10.0 * 25.0)).abs() < 1e-15,
            "{q:?}"
        );
    }
}
