//! The flow state: plain data (STYLE §1). Depth h [m] and Cartesian discharges
//! (M, N) = (hu, hv) [m²/s] per cell, flattened `i * nj + j`.
use crate::error::Error;

#[derive(Clone, Debug, PartialEq)]
pub struct FlowState {
    pub h: Vec<f64>,
    pub hu: Vec<f64>,
    pub hv: Vec<f64>,
}

impl FlowState {
    pub fn zeros(n_cells: usize) -> Self {
        FlowState {
            h: vec![0.0; n_cells],
            hu: vec![0.0; n_cells],
            hv: vec![0.0; n_cells],
        }
    }

    /// Velocity of cell c [m/s]; zero where the depth is at or below `dry_depth`.
    #[inline]
    pub fn velocity(&self, c: usize, dry_depth: f64) -> (f64, f64) {
        let h = self.h[c];
        if h > dry_depth {
            (self.hu[c] / h, self.hv[c] / h)
        } else {
            (0.0, 0.0)
        }
    }

    /// Whether cell `c` holds a usable state: finite h ≥ 0 and finite discharges.
    #[inline]
    pub(crate) fn is_valid(&self, c: usize) -> bool {
        let h = self.h[c];
        h >= 0.0 && h < f64::INFINITY && self.hu[c].is_finite() && self.hv[c].is_finite()
    }

    /// The first cell with a NaN, an infinity or a negative depth, if any.
    pub(crate) fn first_invalid(&self) -> Option<usize> {
        (0..self.h.len()).find(|&c| !self.is_valid(c))
    }

    /// Water volume Σ h A [m³].
    pub fn volume(&self, area: &[f64]) -> f64 {
        // Fixed-order sum: the same on any number of threads.
        self.h.iter().zip(area).map(|(h, a)| h * a).sum()
    }

    /// Momentum Σ ρ q A [kg m/s].
    pub fn momentum(&self, area: &[f64], rho: f64) -> [f64; 2] {
        let mut p = [0.0, 0.0];
        for c in 0..self.h.len() {
            p[0] += rho * self.hu[c] * area[c];
            p[1] += rho * self.hv[c] * area[c];
        }
        p
    }
}

/// What is wrong with cell `c` of `state`: a NaN or an infinity, a negative depth, or else a
/// velocity above `max_speed` [m/s].
fn fault(state: &FlowState, c: usize, max_speed: f64) -> String {
    let (h, qx, qy) = (state.h[c], state.hu[c], state.hv[c]);
    if !(h.is_finite() && qx.is_finite() && qy.is_finite()) {
        format!("NaN or infinite state (h = {h}, hu = {qx}, hv = {qy})")
    } else if h < 0.0 {
        format!("negative depth h = {h:.3e} m")
    } else {
        format!(
            "velocity {:.3e} m/s above the limit flow.max_speed_ms = {max_speed}",
            qx.hypot(qy) / h
        )
    }
}

/// The error for cell `c` of a step's result `state` (a NaN, a negative depth or a velocity
/// above `max_speed` [m/s]) at the end of the step, time `time_s`, on a grid `nj` cells across.
pub(crate) fn step_error(
    state: &FlowState,
    c: usize,
    nj: usize,
    time_s: f64,
    max_speed: f64,
) -> Error {
    Error::Numerical {
        time_s,
        i: c / nj,
        j: c % nj,
        message: fault(state, c, max_speed),
    }
}

/// The error for cell `c` of a state that holds a NaN or a negative depth at the start of a
/// step, at time `time_s` (see [`FlowState::first_invalid`]).
pub(crate) fn invalid_state_error(state: &FlowState, c: usize, nj: usize, time_s: f64) -> Error {
    let what = fault(state, c, f64::INFINITY);
    Error::Numerical {
        time_s,
        i: c / nj,
        j: c % nj,
        message: format!(
            "{what} in the state at the start of the step (not produced by the flow solver, \
             whose every step is checked: written into the state from outside, or by a source \
             applied after the step)"
        ),
    }
}
