//! Grounding (bed friction on logs resting on the bed) and the dry-cell rule; the paper has
//! neither (see the `dem` module docs).
//!
//! An element whose sampled depth `h` is below the draft rests on the bed
//! with its submerged weight `N_i = g A₃d³ (σ − ρ f(h/d)) ≥ 0` (weight minus the buoyancy of
//! the part below the surface; the full weight on a dry cell). A log with any such element is
//! Grounded. Bed friction opposes the motion with at most `μ_b N_i` per element (Coulomb):
//! with the friction direction of every element taken from the trial velocity, the largest
//! fraction `λ ≤ 1` of the full friction impulse that does not *increase* the kinetic energy
//! is applied, and the remaining capacity is spent again in the new directions (up to 32
//! times). When the motion is brought to rest within the capacity (kinetic energy ≤ 10⁻¹²
//! of the trial), the log is stopped exactly: the static regime, so a grounded log that the
//! current cannot push stays put instead of jittering. Drag keeps acting on the wet
//! elements; a log floats off when every element's depth exceeds the draft again.
//!
//! **Dry cells.** No element may step from a wet cell (depth ≥ `dry_depth`) onto a dry one.
//! After the pose update the new positions are sampled anyway; if an element of a log went
//! from wet to dry, the log is put back to its old pose and the velocity component of that
//! element towards the dry side is removed by an impulse at the element (normal from the
//! depth gradient estimated from 16 samples on a circle of radius d/2, falling back to the
//! element's direction of motion), so the
//! log slides and pivots along the shoreline; repeated up to four times, and if an element
//! still goes dry the log is stopped for this sub-step. Elements already on a dry cell
//! (stranded when the water left) may move, subject to bed friction with their full weight.
use super::drag::wet;
use super::log::LogShape;
use super::rigid_body::element_on_body;
use super::state::{ElemFluid, ElemKin, Pose, Twist};
use super::system::DemSystem;
use super::FluidField;

/// (cos, sin) of 16 directions, for the depth-gradient estimate of the dry-cell rule.
static DIRECTIONS_16: [(f64, f64); 16] = {
    // cos and sin of k·π/8, k = 0..16
    const C: [f64; 5] = [
        1.0,
        0.923_879_532_511_286_7,
        std::f64::consts::FRAC_1_SQRT_2,
        0.382_683_432_365_089_8,
        0.0,
    ];
    let mut out = [(0.0, 0.0); 16];
    let mut k = 0;
    while k < 16 {
        // quadrant folding of cos(kπ/8), sin(kπ/8)
        let q = k / 4;
        let r = k % 4;
        let (c, s) = (C[r], C[4 - r]);
        out[k] = match q {
            0 => (c, s),
            1 => (-s, c),
            2 => (-c, -s),
            _ => (s, -c),
        };
        k += 1;
    }
    out
};

/// Bed friction on one body (Coulomb with a static regime, see the module docs).
/// `elems(i)` gives the offset r_i and the bed normal force N_i of element i < n.
/// Returns the new velocity.
#[inline(always)]
pub(crate) fn bed_friction_update(
    q: [f64; 3],
    mass: f64,
    inertia: f64,
    n: usize,
    elems: impl Fn(usize) -> ([f64; 2], f64),
    mu_b: f64,
    dt: f64,
) -> [f64; 3] {
    let ke = |q: &[f64; 3]| 0.5 * (mass * (q[0] * q[0] + q[1] * q[1]) + inertia * q[2] * q[2]);
    let ke0 = ke(&q);
    if ke0 == 0.0 || mu_b == 0.0 {
        return q;
    }
    let inv_i = if inertia > 0.0 { 1.0 / inertia } else { 0.0 };
    let mut q = q;
    let mut capacity = 1.0;
    for _ in 0..32 {
        // full friction impulse a (generalized) along the current element velocities
        let mut a = [0.0f64; 3];
        for i in 0..n {
            let (r, nf) = elems(i);
            if nf <= 0.0 {
                continue;
            }
            let ux = q[0] - q[2] * r[1];
            let uy = q[1] + q[2] * r[0];
            let s = (ux * ux + uy * uy).sqrt();
            if s == 0.0 {
                continue;
            }
            let j = mu_b * nf * dt / s;
            let fx = -j * ux;
            let fy = -j * uy;
            a[0] += fx;
            a[1] += fy;
            a[2] += r[0] * fy - r[1] * fx;
        }
        let q_dot_a = q[0] * a[0] + q[1] * a[1] + q[2] * a[2];
        let a_minv_a = (a[0] * a[0] + a[1] * a[1]) / mass + a[2] * a[2] * inv_i;
        if a_minv_a == 0.0 || q_dot_a >= 0.0 {
            break;
        }
        let lambda_opt = -q_dot_a / a_minv_a;
        let lambda = lambda_opt.min(capacity);
        q[0] += lambda * a[0] / mass;
        q[1] += lambda * a[1] / mass;
        q[2] += lambda * a[2] * inv_i;
        capacity -= lambda;
        if ke(&q) <= 1e-12 * ke0 {
            return [0.0, 0.0, 0.0];
        }
        if capacity <= 0.0 {
            break;
        }
    }
    q
}

#[inline(always)]
pub(crate) fn went_dry(cur: &ElemFluid, next: &ElemFluid, dry: f64) -> bool {
    // inside but not wet: a NaN depth counts as dry (the comparison in `wet` is false)
    wet(cur, dry) && next.inside && !wet(next, dry)
}

/// Bed friction on a grounded log (module docs) whose elements `kin` see `fluid`: the
/// velocity after friction from the trial velocity `q_star`; the impulse it took is added to
/// `bed_impulse` [N s].
#[inline(always)]
pub(crate) fn bed_friction_on_log(
    shape: &LogShape,
    kin: &[ElemKin],
    fluid: &[ElemFluid],
    q_star: [f64; 3],
    mu_b: f64,
    dt: f64,
    bed_impulse: &mut [f64; 2],
) -> [f64; 3] {
    let (kin, fl) = (kin, fluid);
    let q = bed_friction_update(
        q_star,
        shape.body_mass,
        shape.inertia,
        kin.len(),
        |i| {
            let f = &fl[i];
            (
                [kin[i].ox, kin[i].oy],
                if f.inside {
                    shape.bed_normal_force(f.h)
                } else {
                    0.0
                },
            )
        },
        mu_b,
        dt,
    );
    bed_impulse[0] += shape.body_mass * (q[0] - q_star[0]);
    bed_impulse[1] += shape.body_mass * (q[1] - q_star[1]);
    q
}

impl DemSystem {
    /// Rebuilds the elements of log `k` from its pose and twist and samples them.
    fn rebuild_log(&mut self, k: usize, fluid: &impl FluidField) {
        let b = self.logs.bodies[k];
        let (s, c) = b.pose.theta.sin_cos();
        self.logs.bscratch[k].sin = s;
        self.logs.bscratch[k].cos = c;
        for e in b.first as usize..(b.first + b.n) as usize {
            let st = &self.elements.stat[e];
            self.elements.kin[e] = element_on_body(&b.pose, &b.twist, [st.bx, st.by], c, s);
            self.samples.fluid_next[e] = self.samples.fluid_cur[e].resample(
                fluid,
                self.elements.kin[e].x,
                self.elements.kin[e].y,
            );
        }
    }

    /// The dry-cell rule for log `k` (module docs). Returns false if the log had to be stopped.
    pub(crate) fn fix_dry(&mut self, k: usize, dt: f64, fluid: &impl FluidField) -> bool {
        let dry = self.setup.params.dry_depth;
        let b0 = self.logs.bodies[k];
        let old: Pose = self.logs.bscratch[k].old;
        let shape = &self.setup.shapes[b0.class as usize];
        let (mass, inertia) = (shape.body_mass, shape.inertia);
        let inv_i = if inertia > 0.0 { 1.0 / inertia } else { 0.0 };
        let half_d = 0.5 * shape.diameter_m;
        let range = b0.first as usize..(b0.first + b0.n) as usize;
        let (so, co) = old.theta.sin_cos();
        let mut q = [b0.twist.vx, b0.twist.vy, b0.twist.omega];
        let q_in = q;
        let mut normals = std::mem::take(&mut self.scratch.dry_scratch);
        for _attempt in 0..4 {
            normals.clear();
            for e in range.clone() {
                if !went_dry(&self.samples.fluid_cur[e], &self.samples.fluid_next[e], dry) {
                    continue;
                }
                let st = &self.elements.stat[e];
                let r = [co * st.bx - so * st.by, so * st.bx + co * st.by];
                let p = [old.x + r[0], old.y + r[1]];
                let disp = [self.elements.kin[e].x - p[0], self.elements.kin[e].y - p[1]];
                let hint = self.samples.fluid_cur[e].hint();
                // depth gradient direction from 16 samples on a circle of radius d/2
                let mut g = [0.0f64; 2];
                for (c, s) in DIRECTIONS_16.iter() {
                    let h = fluid
                        .sample(p[0] + half_d * c, p[1] + half_d * s, hint)
                        .map_or(0.0, |f| f.depth.max(0.0));
                    g[0] += h * c;
                    g[1] += h * s;
                }
                let gl = (g[0] * g[0] + g[1] * g[1]).sqrt();
                let dl = (disp[0] * disp[0] + disp[1] * disp[1]).sqrt();
                let mut n = if gl > 0.0 {
                    [-g[0] / gl, -g[1] / gl]
                } else {
                    [0.0, 0.0]
                };
                if gl == 0.0 || n[0] * disp[0] + n[1] * disp[1] <= 0.0 {
                    if dl == 0.0 {
                        continue;
                    }
                    n = [disp[0] / dl, disp[1] / dl];
                }
                normals.push((e, r, n));
            }
            if normals.is_empty() {
                break;
            }
            for _sweep in 0..4 {
                for &(_, r, n) in &normals {
                    let ux = q[0] - q[2] * r[1];
                    let uy = q[1] + q[2] * r[0];
                    let un = ux * n[0] + uy * n[1];
                    if un <= 0.0 {
                        continue;
                    }
                    let c = r[0] * n[1] - r[1] * n[0];
                    let p = un / (1.0 / mass + c * c * inv_i);
                    q[0] -= p * n[0] / mass;
                    q[1] -= p * n[1] / mass;
                    q[2] -= p * c * inv_i;
                }
            }
            let b = &mut self.logs.bodies[k];
            b.twist = Twist {
                vx: q[0],
                vy: q[1],
                omega: q[2],
            };
            b.pose = Pose {
                x: old.x + dt * q[0],
                y: old.y + dt * q[1],
                theta: old.theta + dt * q[2],
            };
            self.rebuild_log(k, fluid);
        }
        let still_dry = range
            .clone()
            .any(|e| went_dry(&self.samples.fluid_cur[e], &self.samples.fluid_next[e], dry));
        let stopped = still_dry;
        if still_dry {
            q = [0.0, 0.0, 0.0];
            let b = &mut self.logs.bodies[k];
            b.twist = Twist::default();
            b.pose = old;
            self.rebuild_log(k, fluid);
        }
        let sc = &mut self.logs.bscratch[k];
        sc.bed_impulse[0] += mass * (q[0] - q_in[0]);
        sc.bed_impulse[1] += mass * (q[1] - q_in[1]);
        self.scratch.dry_scratch = normals;
        !stopped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bed_friction_stops_or_slows_and_never_reverses() {
        let offs: Vec<[f64; 2]> = (0..5).map(|i| [i as f64 * 0.2 - 0.4, 0.0]).collect();
        let (m, inertia) = (25.0, 5.0 * 0.04 * 2.5);
        // five elements, each with a normal force of 20 N, μ = 0.5, dt = 1 ms
        let uniform = |q| bed_friction_update(q, m, inertia, 5, |i| (offs[i], 20.0), 0.5, 1e-3);
        // capacity μ N dt per element = 0.5·20·1e-3 = 0.01 N s; 5 elements → 0.05 N s vs p = 25·0.001
        let q = uniform([0.001, 0.0, 0.0]);
        assert_eq!(q, [0.0, 0.0, 0.0]);
        // fast: slowed by exactly the capacity
        let q = uniform([1.0, 0.0, 0.0]);
        assert!(
            (q[0] - (1.0 - 0.05 / 25.0)).abs() < 1e-14 && q[1] == 0.0,
            "{q:?}"
        );
        // a spinning and sliding log that friction can hold stops exactly
        let q = uniform([0.0005, 0.0002, 0.004]);
        assert_eq!(q, [0.0, 0.0, 0.0]);
        // unequal support: the motion is reduced and energy never grows
        let q0 = [0.3, -0.2, 1.5];
        let q = bed_friction_update(
            q0,
            m,
            inertia,
            5,
            |i| (offs[i], if i == 0 { 200.0 } else { 1.0 }),
            0.5,
            1e-3,
        );
        let ke = |q: [f64; 3]| m * (q[0] * q[0] + q[1] * q[1]) + inertia * q[2] * q[2];
        assert!(ke(q) < ke(q0));
    }
}
