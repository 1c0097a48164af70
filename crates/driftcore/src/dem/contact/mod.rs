//! The contact law: linear spring and dashpot in the normal and tangential directions
//! (Cundall & Strack 1979; paper eqs. 3–5).
//!
//! For a contact of overlap δ > 0 with unit normal `n` (from this element to the partner),
//! relative velocity `v = u_i − u_j`, approach rate `δ̇ = v·n` and tangential slip rate
//! `v_t = v·t`, `t = (−n_y, n_x)`:
//!
//! * normal (eqs. 3–4): `f_n = k_n δ + η_n δ̇`, clipped to `f_n ≥ 0` (no tension). The paper's
//!   incremental spring `e_n ← e_n + k_n ΔL_n` sums to `k_n δ` for a contact that starts at
//!   δ = 0; we evaluate it from δ directly, which is the same number without round-off drift
//!   and is also right when a contact is first seen already overlapping.
//! * tangential (eq. 5): incremental spring with history `e_s ← e_s + k_s v_t Δt`, dashpot
//!   `d_s = η_s v_t`, Coulomb cap `|e_s| ≤ μ f_n`: when the spring exceeds the cap it is reset to
//!   `μ f_n` (sliding) and the dashpot is off; the total is also capped, `|f_s| ≤ μ f_n`. In 2D
//!   the tangent is one-dimensional, so the history is one scalar per contact, attached to the
//!   tangent `t` that turns with the normal. It is seen identically from both elements of a
//!   pair (both `n` and `v` change sign), so the pair's forces are exact opposites.
//! * force on this element `F = −f_n n − f_s t`; the history is dropped when δ ≤ 0.
//!
//! **Damping from restitution.** DESIGN §3 gives `η = −2√(m* k) ln e / √(π² + ln² e)`, i.e.
//! damping ratio `ζ = −ln e / √(π² + ln² e)`. That is the restitution of the linear
//! oscillator *with* tension; with the no-tension clip the force vanishes before δ does and
//! the bodies leave faster: e = 0.5 gives 0.55, e = 0.3 gives 0.40 (Schwager & Pöschel 2007).
//! We keep the form `η = 2ζ√(m* k)` but choose ζ so that the clipped contact rebounds with
//! exactly `e`: the clip happens when `ẍ = 0`, at phase `φ = atan2(2ζ√(1−ζ²), 2ζ² − 1)`, and
//! `e(ζ) = exp(−ζφ/√(1−ζ²)) |cos φ − ζ/√(1−ζ²) sin φ|` (under-damped; the over-damped branch
//! is handled the same way); [`damping_ratio_for_restitution`] inverts it by bisection once at
//! construction. For e ≥ 0.9 the two choices differ by < 2 % in ζ. The same ζ is used for the
//! tangential dashpot with k_s.
//!
//! **Contact duration** (spring–dashpot half period): `t_c = π / √(k/m* − (η/2m*)²)`
//! ([`contact_duration`]); with the clip the overlap lasts 0.7 % less for e = 0.5 and 0.002 %
//! less for e = 0.9.
//!
//! **Stability of the explicit step** (symplectic Euler on the damped oscillator of angular
//! frequency ω₀ = √(k/m*)): `dt ≤ 2(√(1+ζ²) − ζ)/ω₀` ([`stability_limit`]); without damping this
//! is DESIGN's `2√(m/k)`, with m the reduced mass m* of the lightest pair.
//!
//! The law is applied per sub-step in `pairs` (element–element, once per listed pair) and
//! `boundary` (the sum on each element, obstacles and walls).
pub(crate) mod boundary;
pub(crate) mod pairs;
pub(crate) mod step_limit;

/// Restitution of the linear spring–dashpot contact *with* the no-tension clip, as a function
/// of the damping ratio ζ = η / (2√(m* k)).
pub(crate) fn restitution_no_tension(zeta: f64) -> f64 {
    if zeta <= 0.0 {
        return 1.0;
    }
    // Dimensionless: ω₀ = 1, x(0) = 0, ẋ(0) = 1. The force −(x + 2ζẋ) vanishes when ẍ = 0.
    if (zeta - 1.0).abs() < 1e-9 {
        // critical: x = t e^{−t}, ẍ = 0 at t = 2, ẋ(2) = −e^{−2}
        return (-2.0f64).exp();
    }
    if zeta < 1.0 {
        let s = (1.0 - zeta * zeta).sqrt();
        let phi = (2.0 * zeta * s).atan2(2.0 * zeta * zeta - 1.0);
        (-zeta * phi / s).exp() * (phi.cos() - zeta / s * phi.sin()).abs()
    } else {
        let q = (zeta * zeta - 1.0).sqrt();
        let l1 = -zeta + q; // slow root
        let l2 = -zeta - q; // fast root
        let t = 2.0 * (l2 / l1).abs().ln() / (l1 - l2);
        ((l1 * (l1 * t).exp() - l2 * (l2 * t).exp()) / (l1 - l2)).abs()
    }
}

/// Restitution of the linear spring–dashpot *without* the clip: `exp(−ζπ/√(1−ζ²))` (the
/// textbook relation behind DESIGN's formula; kept for comparison and tests).
#[cfg(test)]
pub(crate) fn restitution_with_tension(zeta: f64) -> f64 {
    if zeta >= 1.0 {
        return 0.0;
    }
    (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp()
}

/// Damping ratio ζ for which a no-tension spring–dashpot contact rebounds with restitution
/// `e` ∈ (0, 1] (bisection on the monotone [`restitution_no_tension`]).
pub(crate) fn damping_ratio_for_restitution(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while restitution_no_tension(hi) > e {
        hi *= 2.0;
        if hi > 1e8 {
            break;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if restitution_no_tension(mid) > e {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-16 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Contact duration `π / √(k/m* − (η/2m*)²)` \[s\] of a spring–dashpot contact of stiffness `k`
/// [N/m], reduced mass `m_star` \[kg\] and damping ratio ζ (η = 2ζ√(m* k)); for ζ ≥ 1 there is no
/// oscillation and the undamped half period `π√(m*/k)` is returned as the time scale.
pub(crate) fn contact_duration(k: f64, m_star: f64, zeta: f64) -> f64 {
    let w0 = (k / m_star).sqrt();
    if zeta < 1.0 {
        std::f64::consts::PI / (w0 * (1.0 - zeta * zeta).sqrt())
    } else {
        std::f64::consts::PI / w0
    }
}

/// Largest stable explicit time step \[s\] for a contact of stiffness `k`, reduced mass
/// `m_star` and damping ratio ζ: `2(√(1+ζ²) − ζ) √(m*/k)`.
pub(crate) fn stability_limit(k: f64, m_star: f64, zeta: f64) -> f64 {
    2.0 * ((1.0 + zeta * zeta).sqrt() - zeta) * (m_star / k).sqrt()
}

/// Number of contact-history slots per element. In 2D an element touches at most six
/// elements of equal size; with spacing < d, walls and obstacles a few more. Contacts beyond
/// this keep their normal force but lose their tangential history (counted in the report).
pub(crate) const HISTORY_CAP: usize = 12;

/// Partner ids ≥ this are obstacles (`OBSTACLE_ID + k`).
pub(crate) const OBSTACLE_ID: u32 = 0x8000_0000;
/// Partner ids ≥ this are walls (`WALL_ID + k`).
pub(crate) const WALL_ID: u32 = 0xC000_0000;

/// The contact history of one element: partner ids (element index, `OBSTACLE_ID + k` or
/// `WALL_ID + k`) and the tangential spring force e_s \[N\], in the order the contacts were
/// found in the last sub-step. The number of live entries is kept apart (one byte per
/// element), so an element without contacts does not touch its history at all.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub(crate) struct History {
    /// Partner ids.
    pub partner: [u32; HISTORY_CAP],
    /// Tangential spring e_s \[N\] along the tangent seen from this element.
    pub spring: [f64; HISTORY_CAP],
}

impl Default for History {
    fn default() -> Self {
        History {
            partner: [0; HISTORY_CAP],
            spring: [0.0; HISTORY_CAP],
        }
    }
}

impl History {
    /// Tangential spring of the contact with `partner` among the first `n` entries, 0 if new.
    #[inline]
    pub(crate) fn spring_of(&self, n: usize, partner: u32) -> f64 {
        for k in 0..n {
            if self.partner[k] == partner {
                return self.spring[k];
            }
        }
        0.0
    }
    /// The first `n` (live) contacts.
    pub fn iter(&self, n: usize) -> impl Iterator<Item = (u32, f64)> + '_ {
        (0..n).map(move |k| (self.partner[k], self.spring[k]))
    }
}

/// The contact law's constants, derived once from the parameters.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ContactLaw {
    /// k_n [N/m].
    pub k_n: f64,
    /// k_s [N/m].
    pub k_s: f64,
    /// Damping ratio ζ from the restitution.
    pub zeta: f64,
    /// Contact friction μ.
    pub mu: f64,
    /// 2ζ√k_n: η_n = this · √m*.
    pub eta_n_per_sqrt_m: f64,
    /// 2ζ√k_s: η_s = this · √m*.
    pub eta_s_per_sqrt_m: f64,
}

/// Result of one contact evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ContactForce {
    /// Normal force f_n ≥ 0 \[N\] (pushes the element away from the partner).
    pub f_n: f64,
    /// Tangential force f_s \[N\] along t (resists the slip v_t).
    pub f_s: f64,
    /// Updated tangential spring e_s \[N\] to store in the history.
    pub spring: f64,
}

impl ContactLaw {
    /// Derives the constants (k_s = ratio·k_n, ζ from e).
    pub fn new(k_n: f64, k_s_ratio: f64, restitution: f64, mu: f64) -> Self {
        let zeta = damping_ratio_for_restitution(restitution);
        let k_s = k_s_ratio * k_n;
        ContactLaw {
            k_n,
            k_s,
            zeta,
            mu,
            eta_n_per_sqrt_m: 2.0 * zeta * k_n.sqrt(),
            eta_s_per_sqrt_m: 2.0 * zeta * k_s.sqrt(),
        }
    }

    /// Eqs. (3)–(5) for one contact: overlap `delta` > 0 \[m\], approach rate `vn` [m/s],
    /// slip rate `vt` [m/s], reduced mass `m_star` \[kg\], previous tangential spring
    /// `spring` \[N\], time step `dt` \[s\]. A pure function of its arguments.
    #[inline]
    #[cfg(test)]
    pub fn force(
        &self,
        delta: f64,
        vn: f64,
        vt: f64,
        m_star: f64,
        spring: f64,
        dt: f64,
    ) -> ContactForce {
        self.force_sqrt_m(delta, vn, vt, m_star.sqrt(), spring, dt)
    }

    /// [`ContactLaw::force`] with `√m*` given (the sub-step computes it as `1/√(1/m*)`, one
    /// square root and one division instead of two divisions and a square root).
    #[inline]
    pub(crate) fn force_sqrt_m(
        &self,
        delta: f64,
        vn: f64,
        vt: f64,
        sqrt_m: f64,
        spring: f64,
        dt: f64,
    ) -> ContactForce {
        let f_n = (self.k_n * delta + self.eta_n_per_sqrt_m * sqrt_m * vn).max(0.0);
        let cap = self.mu * f_n;
        // written as selects, not branches: whether a contact slides is not predictable
        let e_trial = spring + self.k_s * vt * dt;
        let sliding = e_trial.abs() > cap;
        let e_s = if sliding {
            cap.copysign(e_trial)
        } else {
            e_trial
        };
        let f = e_trial + self.eta_s_per_sqrt_m * sqrt_m * vt;
        let f_capped = if f.abs() > cap { cap.copysign(f) } else { f };
        let f_s = if sliding { e_s } else { f_capped };
        ContactForce {
            f_n,
            f_s,
            spring: e_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_ratio_inverts_no_tension_restitution() {
        for &e in &[0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0] {
            let z = damping_ratio_for_restitution(e);
            assert!((restitution_no_tension(z) - e).abs() < 1e-12, "e={e} z={z}");
        }
        // the textbook ζ gives a too-large restitution once the force is clipped
        let z_text = -(0.5f64.ln()) / (std::f64::consts::PI.powi(2) + 0.5f64.ln().powi(2)).sqrt();
        assert!((restitution_with_tension(z_text) - 0.5).abs() < 1e-12);
        assert!(restitution_no_tension(z_text) > 0.54);
    }

    #[test]
    fn no_tension_restitution_matches_a_fine_integration() {
        // integrate ẍ = −max(0, x + 2ζẋ) from x = 0, ẋ = 1 with a tiny step
        for &z in &[0.1, 0.3, 0.6, 1.5] {
            let (mut x, mut v, dt) = (0.0f64, 1.0f64, 2e-6);
            loop {
                let f = (x + 2.0 * z * v).max(0.0);
                v -= f * dt;
                x += v * dt;
                if x < 0.0 {
                    break;
                }
            }
            let e = restitution_no_tension(z);
            assert!((-v - e).abs() < 1e-4, "z={z}: integrated {} vs {e}", -v);
        }
    }

    #[test]
    fn force_law_caps_and_clips() {
        let law = ContactLaw::new(1e6, 0.5, 0.5, 0.4);
        // separating fast at small overlap: tension is clipped to zero
        let f = law.force(1e-6, -10.0, 0.0, 1.0, 0.0, 1e-4);
        assert_eq!(f.f_n, 0.0);
        // a big slip saturates the spring at μ f_n
        let f = law.force(1e-3, 0.0, 5.0, 1.0, 0.0, 1e-2);
        assert!((f.f_n - 1e3).abs() < 1e-9);
        assert!((f.spring - 400.0).abs() < 1e-9 && (f.f_s - 400.0).abs() < 1e-9);
        // a small slip is elastic plus viscous
        let g = law.force(1e-3, 0.0, 1e-3, 1.0, 0.0, 1e-4);
        let want = law.k_s * 1e-3 * 1e-4 + law.eta_s_per_sqrt_m * 1e-3;
        assert!((g.f_s - want).abs() < 1e-12 && (g.spring - law.k_s * 1e-7).abs() < 1e-12);
        assert!(stability_limit(1.0, 1.0, 0.0) == 2.0);
        assert!((contact_duration(4.0, 1.0, 0.0) - std::f64::consts::PI / 2.0).abs() < 1e-15);
    }
}
