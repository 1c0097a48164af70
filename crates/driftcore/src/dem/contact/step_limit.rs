//! The sub-step's limit from the contacts in force: the automatic `dt_dem` resolves one
//! contact, but a log pressed by a jam along its length carries dozens at once, and the
//! explicit step of a body sees the sum of their springs and dashpots.
//!
//! Symplectic Euler on `ẍ = −ω² x − c ẋ` (force and damping at the start of the step, then
//! the position from the new velocity) is stable while `ω² dt² + 2 c dt < 4`
//! ([`damped_step_limit`]). For the logs in contact, the modes are those of
//! `M q̈ = −K q − C q̇` with q = (v_x, v_y, ω) per awake log: a contact between an element at
//! offset r_a of log a and one at r_b of log b adds `Jᵀ D J`, where `J q` is the relative
//! velocity of the two elements (`v + ω × r` each; a pier, a tree, a bank or a sleeping log
//! is fixed) and D is `c_n n nᵀ + c_s t tᵀ` for a pair (n along the centres), with
//! `c = η = 2ζ√k √m*` for C and `c = k` for K (`ContactMass::Body`: m* the two bodies'
//! reduced mass, `M` against a fixed partner; `ContactMass::Element`: the elements'), and
//! `c_n I` for a contact with a pier, a tree or a bank (its normal is not kept; `c_n I`
//! bounds `c_n n nᵀ + c_s t tᵀ`). The largest eigenvalues of `M⁻¹C` and `M⁻¹K`
//! ([`largest_eigenvalue`]: power iteration on `M^-1/2 C M^-1/2` to a relative change of
//! 1e-4, then divided by [`EIGEN_MARGIN`]) give `c` and `ω²`; taking both at their largest
//! in one mode errs on the safe side. Translation and rotation are one matrix: a push at
//! the end of a stem moves its element by `1/M + r²/I` per unit impulse, more than either
//! term alone.
//!
//! Seen in the paper's meander jam (the lightest log pair's sub-step 1.947e-4 s): a log with
//! 70–81 element contacts reversed its velocity (±0.025 m/s, ±0.007 rad/s) at every
//! sub-step and stayed put; at 0.7 × 1.947e-4 s it still rattled at ±0.010 m/s, at 0.5 × it
//! came to rest within 0.2 s.
//!
//! It is the dashpots that limit: in six of the paper's logs pressed side by side against
//! two piers (`dem::tests::jams`) `c` = 2.4e4 1/s (2/c = 8.3e-5 s) while `ω²` = 1.2e7 1/s²
//! (2/ω = 5.7e-4 s). With `dem.bounded_damping` (the default) the dashpots between pressed
//! logs take about their whole relative velocity in a sub-step and no more (`c dt ≲ 1`,
//! `pipeline`), so the springs are left to bound the step: for `u' = g u − β x` (u = v dt,
//! g = 1 − c dt ∈ [0, 1], β = ω² dt²) symplectic Euler is stable while β < 2 (1 + g), which
//! `ω² dt² < 2` keeps for any g: the limit is `√(2/ω²)` (3.9e-4 s in that raft, above the
//! 1.947e-4 s of `dt_dem`; the raft comes to rest at 1.946e-4 s, 1.5e-13 m/s).
use crate::dem::broad_phase::TOUCHING;
use crate::dem::params::ContactMass;
use crate::dem::state::LogState;
use crate::dem::system::DemSystem;

/// Largest stable step of symplectic Euler on `ẍ = −w2 x − c ẋ`: the positive root of
/// `w2 dt² + 2 c dt = 4` (`2/c` without a spring, `2/√w2` without a dashpot). One contact
/// (`c = 2ζω₀`, `w2 = ω₀²`) gives [`super::stability_limit`], which keeps its own arithmetic
/// because the automatic `dt_dem` is derived from it.
pub(crate) fn damped_step_limit(c: f64, w2: f64) -> f64 {
    if w2 > 0.0 {
        (-c + (c * c + 4.0 * w2).sqrt()) / w2
    } else if c > 0.0 {
        2.0 / c
    } else {
        f64::INFINITY
    }
}

/// The power iteration's estimate is a Rayleigh quotient, never above the largest
/// eigenvalue: it is divided by this (checked against the dense eigenvalues in the tests).
pub(crate) const EIGEN_MARGIN: f64 = 0.95;

/// End of a contact that is not an awake log's (a pier, a tree, a bank, a sleeping log).
const FIXED: u32 = u32::MAX;

/// One contact of the network (module docs).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Link {
    /// First degree of freedom (3 per awake log) of each end, or [`FIXED`].
    pub(crate) a: u32,
    pub(crate) b: u32,
    /// The element's offset from its log's centre of mass, each end \[m\].
    pub(crate) ra: [f64; 2],
    pub(crate) rb: [f64; 2],
    /// Unit normal; `[0, 0]`: isotropic (`c_n I`).
    pub(crate) n: [f64; 2],
    /// `√m*` of the contact's damping.
    pub(crate) sqrt_m: f64,
    /// Contacts this link stands for (an element's contacts with piers, trees and banks).
    pub(crate) count: f64,
}

/// The contact network of the awake logs: links, and `M^-1/2` per degree of freedom.
#[derive(Debug, Default)]
pub(crate) struct Network {
    pub(crate) links: Vec<Link>,
    pub(crate) inv_sqrt_m: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
}

impl Network {
    /// `y = M^-1/2 A M^-1/2 x` with A the network's C (`damping`: `c_n`, `c_s` per √m*) or
    /// K (`c_n = k_n`, `c_s = k_s`).
    fn apply(&mut self, cn: f64, cs: f64, damping: bool) {
        let (x, y, s) = (&self.x, &mut self.y, &self.inv_sqrt_m);
        y.iter_mut().for_each(|v| *v = 0.0);
        let vel = |d: u32, r: [f64; 2]| -> [f64; 2] {
            if d == FIXED {
                return [0.0, 0.0];
            }
            let d = d as usize;
            let (vx, vy, w) = (x[d] * s[d], x[d + 1] * s[d + 1], x[d + 2] * s[d + 2]);
            [vx - w * r[1], vy + w * r[0]]
        };
        for l in &self.links {
            let (va, vb) = (vel(l.a, l.ra), vel(l.b, l.rb));
            let w = [va[0] - vb[0], va[1] - vb[1]];
            let scale = l.count * if damping { l.sqrt_m } else { 1.0 };
            let (fn_, fs) = (cn * scale, cs * scale);
            let f = if l.n == [0.0, 0.0] {
                [fn_ * w[0], fn_ * w[1]]
            } else {
                let n = l.n;
                let (wn, wt) = (w[0] * n[0] + w[1] * n[1], -w[0] * n[1] + w[1] * n[0]);
                [
                    fn_ * wn * n[0] - fs * wt * n[1],
                    fn_ * wn * n[1] + fs * wt * n[0],
                ]
            };
            for (d, r, sign) in [(l.a, l.ra, 1.0), (l.b, l.rb, -1.0)] {
                if d == FIXED {
                    continue;
                }
                let d = d as usize;
                y[d] += sign * f[0] * s[d];
                y[d + 1] += sign * f[1] * s[d + 1];
                y[d + 2] += sign * (r[0] * f[1] - r[1] * f[0]) * s[d + 2];
            }
        }
    }

    /// The largest eigenvalue of `M⁻¹A` (A: C with `damping`, else K; module docs) by power
    /// iteration from a fixed start, divided by [`EIGEN_MARGIN`]; 0 without links.
    pub(crate) fn largest_eigenvalue(&mut self, cn: f64, cs: f64, damping: bool) -> f64 {
        let n = self.inv_sqrt_m.len();
        if self.links.is_empty() || n == 0 {
            return 0.0;
        }
        // a fixed start that excites every mode: a xorshift sequence, the same every call
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        self.x.clear();
        self.x.extend((0..n).map(|_| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }));
        self.y.resize(n, 0.0);
        let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
        let mut lambda = 0.0f64;
        for it in 0..200 {
            let nx = norm(&self.x);
            if !(nx > 0.0) {
                return 0.0;
            }
            self.x.iter_mut().for_each(|v| *v /= nx);
            self.apply(cn, cs, damping);
            let rq: f64 = self.x.iter().zip(&self.y).map(|(a, b)| a * b).sum();
            std::mem::swap(&mut self.x, &mut self.y);
            let done = it >= 10 && rq - lambda <= 1e-4 * rq;
            lambda = lambda.max(rq);
            if done {
                break;
            }
        }
        lambda / EIGEN_MARGIN
    }
}

#[cfg(test)]
impl Network {
    /// The largest eigenvalue of `M⁻¹A` from the dense matrix (nalgebra), for the tests.
    pub(crate) fn dense_largest_eigenvalue(&mut self, cn: f64, cs: f64, damping: bool) -> f64 {
        let n = self.inv_sqrt_m.len();
        let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
        self.y.resize(n, 0.0);
        for j in 0..n {
            self.x.clear();
            self.x.resize(n, 0.0);
            self.x[j] = 1.0;
            self.apply(cn, cs, damping);
            for i in 0..n {
                a[(i, j)] = self.y[i];
            }
        }
        let asym = (&a - a.transpose()).abs().max();
        assert!(asym <= 1e-9 * a.abs().max(), "not symmetric: {asym}");
        a.symmetric_eigen().eigenvalues.max()
    }
}

impl DemSystem {
    /// The stability limit of the sub-step from the contacts in force (module docs);
    /// infinite without contacts.
    pub(crate) fn contact_step_limit(&mut self) -> f64 {
        let body = self.setup.params.damping_mass == ContactMass::Body;
        let net = &mut self.scratch.network;
        net.links.clear();
        net.inv_sqrt_m.clear();
        // degrees of freedom of the awake logs
        let mut dof = vec![FIXED; self.logs.bodies.len()];
        for (l, (b, sc)) in self.logs.bodies.iter().zip(&self.logs.bscratch).enumerate() {
            if !sc.asleep && b.state != LogState::Passed {
                dof[l] = net.inv_sqrt_m.len() as u32;
                let p = &self.logs.partner[l];
                net.inv_sqrt_m
                    .extend([p.inv_mb.sqrt(), p.inv_mb.sqrt(), p.inv_ib.sqrt()]);
            }
        }
        let partner = &self.logs.partner;
        let kin = &self.elements.kin;
        let stat = &self.elements.stat;
        let nbr = &self.contacts.nbr;
        for e in 0..stat.len() {
            let li = stat[e].log as usize;
            let pi = &partner[li];
            let hist = self.contacts.hist_n[e] as f64;
            let ra = [kin[e].ox, kin[e].oy];
            if hist > 0.0 && dof[li] != FIXED {
                let m_star = if body { 1.0 / pi.inv_mb } else { pi.m_el };
                net.links.push(Link {
                    a: dof[li],
                    b: FIXED,
                    ra,
                    rb: [0.0, 0.0],
                    n: [0.0, 0.0],
                    sqrt_m: m_star.sqrt(),
                    count: hist,
                });
            }
            if e + 1 >= nbr.own_start.len() {
                continue;
            }
            for p in nbr.own_of(e) {
                if p.log & TOUCHING == 0 {
                    continue;
                }
                let lj = (p.log & !TOUCHING) as usize;
                if dof[li] == FIXED && dof[lj] == FIXED {
                    continue;
                }
                let pj = &partner[lj];
                let m_star = if body {
                    1.0 / (pi.inv_mb + pj.inv_mb)
                } else {
                    pi.m_el * pj.m_el / (pi.m_el + pj.m_el)
                };
                let f = p.j as usize;
                let (dx, dy) = (kin[e].x - kin[f].x, kin[e].y - kin[f].y);
                let len = dx.hypot(dy);
                net.links.push(Link {
                    a: dof[li],
                    b: dof[lj],
                    ra,
                    rb: [kin[f].ox, kin[f].oy],
                    n: if len > 0.0 {
                        [dx / len, dy / len]
                    } else {
                        [0.0, 0.0]
                    },
                    sqrt_m: m_star.sqrt(),
                    count: 1.0,
                });
            }
        }
        let w2 = self.network_eigenvalue(false);
        if self.setup.params.bounded_damping {
            // the dashpots between pressed logs take about their whole relative velocity per
            // sub-step and no more (c dt ≲ 1, `pipeline`): the springs then keep symplectic
            // Euler stable while w2 dt² < 2 (module docs)
            return if w2 > 0.0 {
                (2.0 / w2).sqrt()
            } else {
                f64::INFINITY
            };
        }
        damped_step_limit(self.network_eigenvalue(true), w2)
    }

    /// The coefficients `(c_n, c_s)` of the network's C (`damping`: per √m*) or K.
    pub(crate) fn network_coefficients(&self, damping: bool) -> (f64, f64) {
        let law = self.setup.law;
        if damping {
            (law.eta_n_per_sqrt_m, law.eta_s_per_sqrt_m)
        } else {
            (law.k_n, law.k_s)
        }
    }

    /// The largest eigenvalue of `M⁻¹C` (`damping`) or `M⁻¹K` of the network last built by
    /// [`Self::contact_step_limit`] (module docs).
    pub(crate) fn network_eigenvalue(&mut self, damping: bool) -> f64 {
        let (cn, cs) = self.network_coefficients(damping);
        self.scratch.network.largest_eigenvalue(cn, cs, damping)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damped_step_limit_is_the_edge_of_stability() {
        // iterate symplectic Euler just inside and just outside the limit
        for &(c, w2) in &[(0.0, 4.0e6), (1.0e4, 0.0), (1.4e4, 9.0e6), (300.0, 1.0e8)] {
            let dt = damped_step_limit(c, w2);
            let grows = |dt: f64| {
                let (mut x, mut v) = (1.0f64, 1.0f64);
                for _ in 0..20_000 {
                    v -= dt * (w2 * x + c * v);
                    x += dt * v;
                }
                // NaN (overflowed) counts as grown
                !(x.abs() + v.abs() * dt <= 1.0e6)
            };
            assert!(!grows(0.99 * dt), "c {c} w2 {w2}: unstable below {dt}");
            assert!(grows(1.01 * dt), "c {c} w2 {w2}: stable above {dt}");
        }
        assert_eq!(damped_step_limit(0.0, 0.0), f64::INFINITY);
        // one contact: the single-contact limit of `contact`
        let (k, m, zeta) = (1.0e7f64, 12.9f64, 0.2f64);
        let w0 = (k / m).sqrt();
        let one = damped_step_limit(2.0 * zeta * w0, w0 * w0);
        let want = super::super::stability_limit(k, m, zeta);
        assert!((one - want).abs() < 1e-12 * want, "{one} against {want}");
    }

    /// A stem (mass M, inertia I) held at an element at offset r by a fixed contact.
    fn held_stem(m: f64, i: f64, r: [f64; 2]) -> Network {
        Network {
            links: vec![Link {
                a: 0,
                b: FIXED,
                ra: r,
                rb: [0.0, 0.0],
                n: [0.0, 0.0],
                sqrt_m: m.sqrt(),
                count: 1.0,
            }],
            inv_sqrt_m: vec![1.0 / m.sqrt(), 1.0 / m.sqrt(), 1.0 / i.sqrt()],
            ..Default::default()
        }
    }

    #[test]
    fn a_push_at_the_end_of_a_stem_sees_its_translation_and_rotation_together() {
        // isotropic contact at r = (5, 0) on a 10 m stem of 50 kg: the element moves by
        // 1/M + r²/I per unit impulse across the stem, 1/M along it
        let (m, i, c) = (50.0, 50.0 * 100.0 / 12.0, 3.0e3);
        let mut net = held_stem(m, i, [5.0, 0.0]);
        let want = c * (1.0 / m + 25.0 / i) * m.sqrt();
        let got = net.largest_eigenvalue(c, 0.0, true) * EIGEN_MARGIN;
        assert!((got - want).abs() < 1e-6 * want, "{got} against {want}");
        // more than either part alone (a bound of translation and rotation apart misses it)
        let rotation_alone = c * m.sqrt() * (25.0 / i);
        assert!(got > 1.3 * rotation_alone, "{got} against {rotation_alone}");
        let dense = net.dense_largest_eigenvalue(c, 0.0, true);
        assert!((dense - want).abs() < 1e-9 * want, "{dense} against {want}");
    }

    #[test]
    fn two_free_bodies_in_contact_have_the_relative_mode() {
        // equal bodies touching at their centres along x: c_n (1/M_a + 1/M_b) √m*
        let m = 40.0f64;
        let m_star = m / 2.0;
        let mut net = Network {
            links: vec![Link {
                a: 0,
                b: 3,
                ra: [0.0, 0.0],
                rb: [0.0, 0.0],
                n: [1.0, 0.0],
                sqrt_m: m_star.sqrt(),
                count: 1.0,
            }],
            inv_sqrt_m: vec![
                1.0 / m.sqrt(),
                1.0 / m.sqrt(),
                0.0,
                1.0 / m.sqrt(),
                1.0 / m.sqrt(),
                0.0,
            ],
            ..Default::default()
        };
        let (cn, cs) = (100.0, 30.0);
        let want = cn * m_star.sqrt() * 2.0 / m;
        let got = net.largest_eigenvalue(cn, cs, true) * EIGEN_MARGIN;
        assert!((got - want).abs() < 1e-6 * want, "{got} against {want}");
        // K: no √m*
        let got = net.largest_eigenvalue(cn, cs, false) * EIGEN_MARGIN;
        assert!((got - cn * 2.0 / m).abs() < 1e-6 * cn * 2.0 / m);
    }
}
