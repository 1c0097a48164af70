//! The sub-step's limit from the contacts in force: the automatic `dt_dem` resolves one
//! contact, but a log pressed by a jam along its length carries dozens at once, and the
//! explicit step of a body sees the sum of their springs and dashpots.
//!
//! Symplectic Euler on `ẍ = −ω² x − c ẋ` (force and damping at the start of the step, then
//! the position from the new velocity) is stable while `ω² dt² + 2 c dt < 4`
//! ([`damped_step_limit`]). For a log, `c` and `ω²` are bounded per mode by Gershgorin's
//! theorem over the contact network: the translational row of log k is
//! `Σ_pairs 2 η / M_k + Σ_static η / M_k` (its own dashpots and, at most as large, those of
//! the partners moving against it), the same with k for `ω²`, and the rotational row has
//! `η r²` and `k r²` over `I_k`, r the element's offset from the centre of mass. A contact's
//! damping acts as `η_n n nᵀ + η_s t tᵀ`, whose largest eigenvalue is η_n (k_s < k_n, so
//! η_s < η_n), and its stiffness likewise k_n: each contact counts `η = 2ζ√k_n √m*` and k_n,
//! with the largest m* the damping can take (`ContactMass::Body`: the two bodies' reduced
//! mass, `M_k` against a pier, a tree or a bank; `ContactMass::Element`: the elements').
//! Translation and rotation are bounded apart; the bound over-estimates the damping of
//! the paper meander's jam by about 1.5× (below).
//!
//! Seen in the paper's meander jam (the lightest log pair's sub-step 1.947e-4 s): a log with
//! 70–81 element contacts reversed its velocity (±0.025 m/s, ±0.007 rad/s) at every
//! sub-step and stayed put; at 0.7 × 1.947e-4 s it still rattled at ±0.010 m/s, at 0.5 × it
//! came to rest within 0.2 s; this bound puts the jam's limit at about 8.5e-5 s.
use crate::dem::broad_phase::TOUCHING;
use crate::dem::params::ContactMass;
use crate::dem::state::LogState;
use crate::dem::system::DemSystem;

/// Largest stable step of symplectic Euler on `ẍ = −w2 x − c ẋ`: the positive root of
/// `w2 dt² + 2 c dt = 4` (`2/c` without a spring, `2/√w2` without a dashpot). One contact
/// (`c = 2ζω₀`, `w2 = ω₀²`) gives [`super::stability_limit`], which keeps its own arithmetic
/// because the automatic `dt_dem` is derived from it.
pub fn damped_step_limit(c: f64, w2: f64) -> f64 {
    if w2 > 0.0 {
        (-c + (c * c + 4.0 * w2).sqrt()) / w2
    } else if c > 0.0 {
        2.0 / c
    } else {
        f64::INFINITY
    }
}

impl DemSystem {
    /// The stability limit of the sub-step from the contacts in force (module docs): the
    /// smallest over the awake logs; infinite without contacts.
    pub(crate) fn contact_step_limit(&mut self) -> f64 {
        let n_logs = self.logs.bodies.len();
        let law = self.setup.law;
        let eta_per_sqrt_m = law.eta_n_per_sqrt_m;
        let k = law.k_n;
        let body = self.setup.params.damping_mass == ContactMass::Body;
        // per log: Σ w η, Σ w η r², number of weighted contacts Σ w (× k), Σ w r² (× k)
        let sums = &mut self.scratch.step_sums;
        sums.clear();
        sums.resize(n_logs, [0.0; 4]);
        let partner = &self.logs.partner;
        let kin = &self.elements.kin;
        let stat = &self.elements.stat;
        let awake = |l: usize| {
            let sc = &self.logs.bscratch[l];
            !sc.asleep && self.logs.bodies[l].state != LogState::Passed
        };
        let mut add = |l: usize, e: usize, w: f64, m_star: f64| {
            let r2 = kin[e].ox * kin[e].ox + kin[e].oy * kin[e].oy;
            let eta = w * eta_per_sqrt_m * m_star.sqrt();
            let s = &mut sums[l];
            s[0] += eta;
            s[1] += eta * r2;
            s[2] += w;
            s[3] += w * r2;
        };
        let nbr = &self.contacts.nbr;
        for e in 0..stat.len() {
            let li = stat[e].log as usize;
            let pi = &partner[li];
            let hist = self.contacts.hist_n[e] as f64;
            if hist > 0.0 && awake(li) {
                let m_star = if body { 1.0 / pi.inv_mb } else { pi.m_el };
                add(li, e, hist, m_star);
            }
            if e + 1 >= nbr.own_start.len() {
                continue;
            }
            for p in nbr.own_of(e) {
                if p.log & TOUCHING == 0 {
                    continue;
                }
                let lj = (p.log & !TOUCHING) as usize;
                let pj = &partner[lj];
                let m_star = if body {
                    1.0 / (pi.inv_mb + pj.inv_mb)
                } else {
                    pi.m_el * pj.m_el / (pi.m_el + pj.m_el)
                };
                if awake(li) {
                    add(li, e, 2.0, m_star);
                }
                if awake(lj) {
                    add(lj, p.j as usize, 2.0, m_star);
                }
            }
        }
        let mut limit = f64::INFINITY;
        for (l, s) in sums.iter().enumerate() {
            if s[2] == 0.0 {
                continue;
            }
            let p = &partner[l];
            limit = limit.min(damped_step_limit(s[0] * p.inv_mb, k * s[2] * p.inv_mb));
            if p.inv_ib > 0.0 {
                limit = limit.min(damped_step_limit(s[1] * p.inv_ib, k * s[3] * p.inv_ib));
            }
        }
        limit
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
}
