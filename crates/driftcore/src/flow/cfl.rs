//! The time step: dt = C min over cells A / Σ_f L_f (|u·n_f| + √(g h)) (the CFL limit, per
//! [`CflRule`]), the diffusion limit of the eddy viscosity and the gravity limit below, all for
//! the state the step starts from, computed row by row (`CellRates`) so that the solver can
//! spread the rows over its blocks. The cells counted are those holding water (u = 0 below the
//! dry depth) and the inflow ghosts of dry inlet cells (`super::boundary::dry_inlet_rate`).
use super::sources::EddyViscosity;
use super::state::FlowState;
use crate::grid::Grid;
use std::ops::Range;

/// How the wave speeds of a cell's faces make its step limit (`flow.cfl_rule`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CflRule {
    /// dt = C A / Σ_d max_{f ∈ d} L_f (|u·n_f| + √(g h)): per grid direction d (ξ, η) the
    /// faster of its two faces. The second-order update of a cell is a convex combination of
    /// one-dimensional updates, one per direction, each positive for a Courant number ≤ ½ of
    /// its faster face (Audusse et al. 2004 in 1-D), so C ≤ ½ keeps the depth positive; in a
    /// channel one cell across C is the Courant number of the flow direction itself.
    Directions,
    /// dt = C A / Σ_f L_f (|u·n_f| + √(g h)) over all four faces: about twice as strict (in a
    /// channel one cell across of square cells, four times), the rule before `directions`.
    Faces,
}

/// What the step limits of the cells are computed from.
pub(crate) struct CellRates<'a> {
    pub grid: &'a Grid,
    pub state: &'a FlowState,
    /// 1 / cell area [1/m²].
    pub inv_area: &'a [f64],
    /// √(g |∇z_b| / ℓ) per cell [1/s] ([`inverse_gravity_times`]).
    pub inv_dt_gravity: &'a [f64],
    pub rule: CflRule,
    /// Gravity [m/s²].
    pub g: f64,
    /// Dry depth [m].
    pub dry: f64,
    /// The eddy viscosity, for its diffusion limit (None: no such limit).
    pub eddy: Option<&'a EddyViscosity>,
}

/// The inverse step limits [1/s] of a set of cells: the largest of each.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Rates {
    /// Σ_f L_f (|u·n_f| + √(g h)) / A, combined per [`CflRule`].
    pub wave: f64,
    /// √(g |∇z_b| / ℓ) of the cells holding water ([`time_step`]).
    pub gravity: f64,
    /// 2 ν Σ_f L_f² / A² of the eddy viscosity ([`EddyViscosity::diffusion_rate`]).
    pub diffusion: f64,
}

impl Rates {
    /// The larger of each (exact in any order).
    pub(crate) fn max(self, o: Rates) -> Rates {
        Rates {
            wave: self.wave.max(o.wave),
            gravity: self.gravity.max(o.gravity),
            diffusion: self.diffusion.max(o.diffusion),
        }
    }
}

impl CellRates<'_> {
    /// The [`Rates`] of the cells of `rows`. The maxima are exact in any order, so how the rows
    /// are split does not change them.
    pub(crate) fn of_rows(&self, rows: Range<usize>) -> Rates {
        rows.map(|i| self.of_row(i))
            .fold(Rates::default(), Rates::max)
    }

    /// [`CellRates::of_rows`] of row `i`: a division-free pass; every array is sliced to the
    /// row first, so the loop has no bounds checks.
    fn of_row(&self, i: usize) -> Rates {
        let CellRates {
            grid,
            state,
            inv_area,
            inv_dt_gravity,
            rule,
            g,
            dry,
            eddy,
        } = *self;
        let nj = grid.nj;
        let per_direction = rule == CflRule::Directions;
        let m = &grid.metrics;
        let (c, w, e, s) = (i * nj, i * nj, (i + 1) * nj, i * (nj + 1));
        let (h, hu, hv, inv_a) = (
            &state.h[c..c + nj],
            &state.hu[c..c + nj],
            &state.hv[c..c + nj],
            &inv_area[c..c + nj],
        );
        let xi = |f: usize| {
            (
                &m.xi_nx[f..f + nj],
                &m.xi_ny[f..f + nj],
                &m.xi_len[f..f + nj],
            )
        };
        let eta = |f: usize| {
            (
                &m.eta_nx[f..f + nj],
                &m.eta_ny[f..f + nj],
                &m.eta_len[f..f + nj],
            )
        };
        let faces = [xi(w), xi(e), eta(s), eta(s + 1)];
        let inv_g = &inv_dt_gravity[c..c + nj];
        let (mut max, mut max_g): (f64, f64) = (0.0, 0.0);
        for j in 0..nj {
            // A cell at or below the dry depth keeps its water and sends it downhill
            // through the hydrostatic reconstruction at the celerity √(g h), with u = v = 0
            // as in the stages: it counts too (negligible next to any wet cell, but a
            // domain of thin films left on a slope must not get an unbounded step).
            let inv_h = if h[j] > dry { 1.0 / h[j] } else { 0.0 };
            let (u, v) = (hu[j] * inv_h, hv[j] * inv_h);
            let cw = (g * h[j]).sqrt();
            let rate = faces.map(|(nx, ny, len)| len[j] * ((u * nx[j] + v * ny[j]).abs() + cw));
            let sum = if per_direction {
                rate[0].max(rate[1]) + rate[2].max(rate[3])
            } else {
                rate[0] + rate[1] + rate[2] + rate[3]
            };
            max = max.max(sum * inv_a[j]);
            if h[j] > 0.0 {
                max_g = max_g.max(inv_g[j]);
            }
        }
        // The diffusion limit, with the velocities as above (u = v = 0 in a dry cell).
        let mut max_d: f64 = 0.0;
        if let Some(eddy) = eddy {
            for j in 0..nj {
                let inv_h = if h[j] > dry { 1.0 / h[j] } else { 0.0 };
                let (u, v) = (hu[j] * inv_h, hv[j] * inv_h);
                max_d = max_d.max(eddy.diffusion_rate(c + j, h[j], u, v, dry));
            }
        }
        Rates {
            wave: max,
            gravity: max_g,
            diffusion: max_d,
        }
    }
}

/// The step [s] from the [`Rates`] of the cells (the dry inlet included in `wave`) with the
/// Courant number `cfl` (∞ for a domain without water and without inflow).
pub(crate) fn time_step(cfl: f64, rates: Rates) -> f64 {
    let inverse = |rate: f64| {
        if rate > 0.0 {
            1.0 / rate
        } else {
            f64::INFINITY
        }
    };
    let (dt_wave, dt_diffusion) = (inverse(rates.wave), inverse(rates.diffusion));
    // The bed slope accelerates water by g |∇z_b| within the step, which the wave speeds
    // of the state at its start do not see: a film at rest (u = 0, c ≈ 0) on a steep bed
    // gets a step of minutes, leaves the predictor at u* = g |∇z_b| dt and the corrector
    // then moves u* dt ≫ ℓ of water out of its cell (a negative depth; found by the
    // stability suite with films of ~1e-6 m left on a 1/10 slope). So also
    // g |∇z_b| dt² ≤ C ℓ in every cell holding water; in a flowing river this is far
    // above the CFL step (metres of water: c dt ≈ C ℓ with g |∇z_b| dt ≪ c).
    let dt_gravity = if rates.gravity > 0.0 {
        cfl.sqrt() / rates.gravity
    } else {
        f64::INFINITY
    };
    (cfl * dt_wave).min(dt_diffusion).min(dt_gravity)
}

/// √(g |∇z_b| / ℓ) of every cell [1/s]: |∇z_b| the steepest bed difference to a neighbour over
/// the distance between the centres, ℓ = A / Σ_f L_f the cell's CFL length.
pub(crate) fn inverse_gravity_times(grid: &Grid, g: f64) -> Vec<f64> {
    let (ni, nj) = (grid.ni, grid.nj);
    let m = &grid.metrics;
    let z = &grid.z_bed;
    (0..ni * nj)
        .map(|c| {
            let (i, j) = (c / nj, c % nj);
            let mut nb = Vec::with_capacity(4);
            if i > 0 {
                nb.push(c - nj);
            }
            if i + 1 < ni {
                nb.push(c + nj);
            }
            if j > 0 {
                nb.push(c - 1);
            }
            if j + 1 < nj {
                nb.push(c + 1);
            }
            let slope = nb
                .iter()
                .map(|&k| {
                    let d = (m.xc[k] - m.xc[c]).hypot(m.yc[k] - m.yc[c]);
                    (z[k] - z[c]).abs() / d
                })
                .fold(0.0, f64::max);
            let perimeter = m.xi_len[c]
                + m.xi_len[c + nj]
                + m.eta_len[i * (nj + 1) + j]
                + m.eta_len[i * (nj + 1) + j + 1];
            let ell = m.area[c] / perimeter;
            (g * slope / ell).sqrt()
        })
        .collect()
}
