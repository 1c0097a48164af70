//! Steps in the bed: the faces where the bed is discontinuous, and the stationary contact that
//! the flux sees there.
//!
//! At a bottom discontinuity the shallow-water equations carry a non-conservative product
//! (g h ∂z_b/∂x on a jump of z_b), and the solution depends on the path across it. The exact
//! Riemann problem with a step (LeFloch & Thanh 2007; Alcrudo & Benkhaldoun 2001) has a
//! stationary contact at the step across which the discharge and the energy are continuous,
//!
//! ```text
//! h₁ u₁ = h₂ u₂,   u₁²/2 + g (h₁ + z₁) = u₂²/2 + g (h₂ + z₂).
//! ```
//!
//! The hydrostatic reconstruction (Audusse et al. 2004) keeps the level and the velocity of
//! the lower side when it lifts it to the higher bed (h* = η − z*, u* = u): exact at rest, but
//! in a flowing state it balances the momentum with the pressure of h* and loses discharge, so
//! a dam break over a step converges to a contact of the wrong strength (L1 order 0.9 overall,
//! the depth left of the step off by +5.6e-4 / +6.2e-4 / +6.6e-4 m at 100 / 200 / 400 cells).
//!
//! At a step face this module lifts the lower side's state to the higher bed along the
//! contact instead: the same discharge q = h u_n and the energy u_n²/2 + g (h + z) minus
//! g Δz, on the same branch (subcritical or supercritical) as the state itself, solved by
//! Newton from h (monotone: the specific energy is convex in h and the start lies on the
//! root's side). The Riemann problem is then solved on the flat higher bed between the lifted
//! state and the other side, and the lower side's cell takes the flux plus the jump of the
//! momentum flux h u² + ½ g h² across the contact. A cell pair that satisfies the contact
//! relations is therefore steady exactly, which the hydrostatic reconstruction's is not.
//!
//! - Water at rest (q = 0) gives the hydrostatic reconstruction bit for bit (the lake at rest
//!   with steps stays at rest to round-off).
//! - A state without the energy to climb the step (E − g Δz below the critical energy 3/2 g h_c
//!   of its discharge) is lifted to the critical state of the energy it has, h = 2 (E − g Δz) /
//!   3g, u = √(g h): the flow over the step is choked; this joins the lifted state continuously.
//! - A side whose level is below the higher bed is dry there, as in the hydrostatic
//!   reconstruction (a film does not climb a step).
//!
//! Which faces are steps is read from the bed: a face whose bed difference is more than twice
//! that of both neighbouring faces in the same grid direction (and above round-off). A smooth
//! bed, a uniform slope or the kink at the foot of a bump has neighbouring differences of the
//! same size and is never flagged, so only beds with steps pay for this (and only at their
//! step faces); `flow.bed_steps = "hydrostatic"` turns it off.

/// How a face on a bed step is treated (`flow.bed_steps`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BedSteps {
    /// The stationary contact that conserves discharge and energy (this module's).
    Energy,
    /// The hydrostatic reconstruction, as at every other face.
    Hydrostatic,
}

/// The step faces of a grid, per row, like [`super::SolidCells`].
#[derive(Clone, Debug, PartialEq)]
pub struct StepFaces {
    /// Per ξ-face row f (1 .. ni − 1, between cell rows f − 1 and f): the columns j of step faces.
    pub(crate) xi_faces: Vec<Vec<usize>>,
    /// Per cell row r: the interior η-faces j (between columns j − 1 and j) that are steps.
    pub(crate) eta_faces: Vec<Vec<usize>>,
}

/// A bed difference below this [m] is round-off, not a step.
const STEP_MIN_M: f64 = 1e-9;

/// Whether the bed differences `d[k]` (along one grid line) have a step at `k`.
fn is_step(d: &[f64], k: usize) -> bool {
    let around = |i: Option<usize>| i.and_then(|i| d.get(i)).map_or(0.0, |x: &f64| x.abs());
    let here = d[k].abs();
    here > STEP_MIN_M && here > 2.0 * around(k.checked_sub(1)).max(around(Some(k + 1)))
}

impl StepFaces {
    /// The step faces of the bed `z` of `ni × nj` cells; `None` when there is none.
    pub fn new(ni: usize, nj: usize, z: &[f64]) -> Option<StepFaces> {
        assert_eq!(z.len(), ni * nj, "one bed elevation per cell");
        let mut xi_faces = vec![vec![]; ni + 1];
        for j in 0..nj {
            // d[k] is the difference across ξ-face row k + 1.
            let d: Vec<f64> = (1..ni)
                .map(|i| z[i * nj + j] - z[(i - 1) * nj + j])
                .collect();
            for k in (0..d.len()).filter(|&k| is_step(&d, k)) {
                xi_faces[k + 1].push(j);
            }
        }
        let eta_faces: Vec<Vec<usize>> = (0..ni)
            .map(|r| {
                let d: Vec<f64> = (1..nj).map(|j| z[r * nj + j] - z[r * nj + j - 1]).collect();
                (0..d.len())
                    .filter(|&k| is_step(&d, k))
                    .map(|k| k + 1)
                    .collect()
            })
            .collect();
        let any = xi_faces.iter().chain(&eta_faces).any(|f| !f.is_empty());
        any.then_some(StepFaces {
            xi_faces,
            eta_faces,
        })
    }

    /// Number of step faces.
    pub fn count(&self) -> usize {
        self.xi_faces
            .iter()
            .chain(&self.eta_faces)
            .map(Vec::len)
            .sum()
    }
}

/// Newton iterations at most (near the critical energy the convergence becomes linear).
const NEWTON_MAX: usize = 60;

/// The state (depth, normal velocity) of a side with depth `h` and normal velocity `un`
/// lifted by `rise` ≥ 0 [m] onto the higher bed along the stationary contact (see the module
/// docs); `h_hydrostatic` is the hydrostatic reconstruction's depth there, taken at rest and
/// when it is dry.
#[inline]
pub(crate) fn lifted_state(h: f64, un: f64, h_hydrostatic: f64, rise: f64, g: f64) -> (f64, f64) {
    let q = h * un;
    if q == 0.0 || h_hydrostatic <= 0.0 {
        return (h_hydrostatic, un);
    }
    let energy = 0.5 * un * un + g * (h - rise);
    let q2 = q * q;
    let h_crit = (q2 / g).cbrt();
    if energy <= 1.5 * g * h_crit {
        // Choked: the critical state of the energy left.
        let hc = (2.0 * energy / (3.0 * g)).max(0.0);
        return (hc, (g * hc).sqrt().copysign(q));
    }
    // f(h) = q²/2h² + g h − E: convex, f(h) = g Δz ≥ 0 at the start, which lies on the
    // root's branch (subcritical: h > h_c, f increasing; supercritical: h < h_c, decreasing).
    let mut d = h;
    for _ in 0..NEWTON_MAX {
        let inv = 1.0 / d;
        let f = 0.5 * q2 * inv * inv + g * d - energy;
        let df = g - q2 * inv * inv * inv;
        let step = f / df;
        d -= step;
        if step.abs() <= 1e-14 * d {
            break;
        }
    }
    (d, q / d)
}

#[cfg(test)]
mod tests {
    use super::*;
    const G: f64 = 9.81;

    #[test]
    fn the_lifted_state_conserves_discharge_and_energy_on_its_branch() {
        for (h, u, rise) in [
            (0.7968, 0.6725, 0.1),
            (1.0, 0.5, 0.3),
            (0.3, 4.0, 0.2),
            (2.0, -1.0, 0.5),
        ] {
            let (h2, u2) = lifted_state(h, u, h - rise, rise, G);
            assert!((h2 * u2 - h * u).abs() < 1e-13, "discharge {h2} {u2}");
            let (e1, e2) = (0.5 * u * u + G * h, 0.5 * u2 * u2 + G * (h2 + rise));
            assert!((e1 - e2).abs() < 1e-11 * e1, "energy {e1} {e2}");
            let sub = |h: f64, u: f64| u * u < G * h;
            assert_eq!(sub(h, u), sub(h2, u2), "branch of {h} {u}: {h2} {u2}");
        }
        // The dam break over a step: state 1 lifted is state 2.
        let s = crate::analytic::StepDamBreak::new(1.0, 0.0, 0.5, 0.1, G);
        let (h2, u2) = lifted_state(s.h1, s.u1, s.h1 - 0.1, 0.1, G);
        assert!(
            (h2 - s.h2).abs() < 1e-9 && (u2 - s.u2).abs() < 1e-9,
            "{h2} {u2} {s:?}"
        );
    }

    #[test]
    fn at_rest_and_dry_it_is_the_hydrostatic_reconstruction_and_choked_it_is_critical() {
        assert_eq!(lifted_state(0.8, 0.0, 0.7, 0.1, G), (0.7, 0.0));
        assert_eq!(lifted_state(0.05, 0.3, 0.0, 0.1, G), (0.0, 0.3));
        // Slow flow against a step that takes almost all its energy: the critical state.
        let (h, u) = (0.5, 0.5);
        let rise = 0.45;
        let (h2, u2) = lifted_state(h, u, h - rise, rise, G);
        assert!((u2 * u2 - G * h2).abs() < 1e-12, "critical {h2} {u2}");
        let e = 0.5 * u * u + G * (h - rise);
        assert!((0.5 * u2 * u2 + G * h2 - e).abs() < 1e-12);
    }

    #[test]
    fn only_jumps_of_the_bed_are_steps() {
        // 6 × 2 cells on a slope of 0.01 per cell: a step of 0.1 between rows 2 and 3 in the
        // first column only; the second column is a plain slope.
        let (ni, nj) = (6, 2);
        let z: Vec<f64> = (0..ni * nj)
            .map(|c| {
                let (i, j) = (c / nj, c % nj);
                -0.01 * i as f64 + if i >= 3 && j == 0 { 0.1 } else { 0.0 }
            })
            .collect();
        let s = StepFaces::new(ni, nj, &z).unwrap();
        assert_eq!(s.xi_faces[3], vec![0]);
        assert_eq!(
            s.count(),
            1 + 3,
            "the ξ-step and the three η-faces beside it: {s:?}"
        );
        let slope: Vec<f64> = (0..ni * nj).map(|c| -0.01 * (c / nj) as f64).collect();
        assert_eq!(StepFaces::new(ni, nj, &slope), None);
        // A parabolic bump's foot (a kink) is not a step.
        let bump: Vec<f64> = (0..40)
            .map(|i| {
                let x = (i as f64 + 0.5) * 0.5 - 10.0;
                (0.2 * (1.0 - x * x / 4.0)).max(0.0)
            })
            .collect();
        assert_eq!(StepFaces::new(40, 1, &bump), None);
    }
}
