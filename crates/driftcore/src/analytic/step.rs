//! Dam break over a step in the bed, frictionless (Alcrudo & Benkhaldoun 2001; the exact
//! Riemann problem with a bottom discontinuity, LeFloch & Thanh 2007).
//!
//! At t = 0 still water of depth h_L over the bed z_L (x < x0) and of depth h_R > 0 over z_R
//! (x > x0), the left level higher: h_L + z_L > h_R + z_R. The step at x0 is a stationary
//! contact wave across which the discharge and the energy are continuous,
//!
//! ```text
//! h₁ u₁ = h₂ u₂,   u₁²/2 + g (h₁ + z_L) = u₂²/2 + g (h₂ + z_R),
//! ```
//!
//! so the solution is: the still left state, a left rarefaction (u + 2c = 2 c_L) down to the
//! state 1 (h₁, u₁) left of the step, the state 2 (h₂, u₂) right of it, a right-going shock
//! (Rankine–Hugoniot, u₂ = (h₂ − h_R) √(g (h₂ + h_R) / (2 h₂ h_R))) into the still right state.
//! Solved for the configuration with both states 1 and 2 subcritical (the rarefaction ends
//! left of the step); otherwise [`StepDamBreak::new`] gives NaN states.
use super::{find_root_bracketed, ROOT_RELATIVE_TOLERANCE};

/// The solution's constant states and wave speeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepDamBreak {
    pub h_left: f64,
    pub z_left: f64,
    pub h_right: f64,
    pub z_right: f64,
    pub g: f64,
    /// Depth and velocity left of the step [m, m/s].
    pub h1: f64,
    pub u1: f64,
    /// Depth and velocity right of the step [m, m/s].
    pub h2: f64,
    pub u2: f64,
    /// Speed of the shock into the right state [m/s].
    pub shock_speed: f64,
}

impl StepDamBreak {
    /// The solution for still water `h_left` over `z_left` and `h_right` over `z_right`.
    pub fn new(h_left: f64, z_left: f64, h_right: f64, z_right: f64, g: f64) -> StepDamBreak {
        let c_l = (g * h_left).sqrt();
        let shock_velocity =
            |h2: f64| (h2 - h_right) * (g * (h2 + h_right) / (2.0 * h2 * h_right)).sqrt();
        // State 1 from the discharge q on the subcritical branch of the rarefaction:
        // q = 2 h₁ (c_L − c₁) decreases in h₁ from its maximum 8 h_L c_L / 27 at h₁ = 4 h_L / 9
        // to 0 at h₁ = h_L.
        let state1 = |q: f64| -> f64 {
            find_root_bracketed(
                |h1: f64| {
                    let c1 = (g * h1).sqrt();
                    (2.0 * h1 * (c_l - c1) - q, 2.0 * c_l - 3.0 * c1)
                },
                4.0 * h_left / 9.0,
                h_left,
                ROOT_RELATIVE_TOLERANCE * h_left,
            )
        };
        // Energy mismatch across the step for a given h₂: positive at h₂ = h_R (level left above
        // level right), falling as h₂ grows.
        let mismatch = |h2: f64| -> f64 {
            let u2 = shock_velocity(h2);
            let h1 = state1(h2 * u2);
            let u1 = 2.0 * (c_l - (g * h1).sqrt());
            0.5 * u1 * u1 + g * (h1 + z_left) - 0.5 * u2 * u2 - g * (h2 + z_right)
        };
        let q_max = 8.0 * h_left * c_l / 27.0;
        // The largest h₂ whose discharge the subcritical rarefaction can deliver.
        let mut h_hi = h_right;
        while h_hi * shock_velocity(h_hi) < q_max && h_hi < 1e3 * (h_left + h_right) {
            h_hi = h_right + 2.0 * (h_hi - h_right) + 1e-3 * h_left;
        }
        let h_hi = find_root_bracketed(
            |h| (h * shock_velocity(h) - q_max, f64::NAN),
            h_right,
            h_hi,
            ROOT_RELATIVE_TOLERANCE * h_hi,
        );
        let h2 = find_root_bracketed(
            |h| (mismatch(h), f64::NAN),
            h_right,
            h_hi,
            ROOT_RELATIVE_TOLERANCE * h_hi,
        );
        let u2 = shock_velocity(h2);
        let h1 = state1(h2 * u2);
        let u1 = 2.0 * (c_l - (g * h1).sqrt());
        let subcritical = u1 < (g * h1).sqrt() && u2 < (g * h2).sqrt();
        let nan = f64::NAN;
        let (h1, u1, h2, u2) = if subcritical {
            (h1, u1, h2, u2)
        } else {
            (nan, nan, nan, nan)
        };
        StepDamBreak {
            h_left,
            z_left,
            h_right,
            z_right,
            g,
            h1,
            u1,
            h2,
            u2,
            shock_speed: h2 * u2 / (h2 - h_right),
        }
    }

    /// (depth, velocity) at `x` [m] and time `t` [s] > 0, step and dam at `x0` [m].
    pub fn sample(&self, x: f64, t: f64, x0: f64) -> (f64, f64) {
        let g = self.g;
        let c_l = (g * self.h_left).sqrt();
        let xi = (x - x0) / t;
        if xi <= -c_l {
            (self.h_left, 0.0)
        } else if xi < self.u1 - (g * self.h1).sqrt() {
            let c = (2.0 * c_l - xi) / 3.0;
            (c * c / g, xi + c)
        } else if xi < 0.0 {
            (self.h1, self.u1)
        } else if xi < self.shock_speed {
            (self.h2, self.u2)
        } else {
            (self.h_right, 0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    const G: f64 = 9.81;

    #[test]
    fn states_satisfy_the_step_and_shock_conditions() {
        for (hl, zl, hr, zr) in [
            (1.0, 0.0, 0.5, 0.1),
            (1.0, 0.0, 0.6, 0.05),
            (2.0, 0.5, 1.2, 0.6),
        ] {
            let s = StepDamBreak::new(hl, zl, hr, zr, G);
            assert!(s.h1.is_finite(), "{s:?}");
            assert!((s.h1 * s.u1 - s.h2 * s.u2).abs() < 1e-12, "mass {s:?}");
            let e1 = 0.5 * s.u1 * s.u1 + G * (s.h1 + zl);
            let e2 = 0.5 * s.u2 * s.u2 + G * (s.h2 + zr);
            assert!((e1 - e2).abs() < 1e-10, "energy {s:?}");
            // Rankine–Hugoniot for mass and momentum across the shock.
            let sp = s.shock_speed;
            assert!((sp * (s.h2 - hr) - s.h2 * s.u2).abs() < 1e-12);
            let m2 = s.h2 * s.u2 * s.u2 + 0.5 * G * s.h2 * s.h2;
            let mr = 0.5 * G * hr * hr;
            assert!(
                (sp * s.h2 * s.u2 - (m2 - mr)).abs() < 1e-10,
                "momentum {s:?}"
            );
            // Riemann invariant of the rarefaction.
            assert!((s.u1 + 2.0 * (G * s.h1).sqrt() - 2.0 * (G * hl).sqrt()).abs() < 1e-12);
        }
    }

    #[test]
    fn without_a_step_it_is_stokers_solution() {
        let s = StepDamBreak::new(1.0, 0.0, 0.3, 0.0, G);
        let k = super::super::stoker_state(1.0, 0.3, G);
        assert!((s.h1 - k.h_m).abs() < 1e-10 && (s.h2 - k.h_m).abs() < 1e-10);
        assert!((s.shock_speed - k.shock_speed).abs() < 1e-9);
    }
}
