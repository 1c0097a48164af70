//! What the frozen flow tells the logs beyond its velocity ([`crate::dem::LogForces`]): per
//! cell and once per flow step, the water-level gradient ∇η, the water's acceleration Du/Dt
//! and the surface velocity's departure from the depth-averaged one in bends. The DEM reads
//! them through [`crate::dem::FluidField::forcing`]; nothing is computed when every switch
//! is off.
//!
//! * **Gradients** (∇η, and ∇u, ∇v for Du/Dt and the streamline curvature): least squares
//!   over the wet face neighbours of a wet cell (i ± 1, j ± 1; dry and solid cells are left
//!   out, so a shoreline or a pier face does not put the bed into η), from the cell
//!   centroids. Exact for a linear field on any grid; zero where fewer than two independent
//!   neighbours are wet. Lake at rest: ∇η = 0 to round-off.
//! * **Du/Dt = ∂u/∂t + (u·∇)u**: ∂u/∂t from the two flow states the DEM saw at consecutive
//!   flow steps, `(u^n − u^{n−1}) / (t^n − t^{n−1})` (everything the solver does to the water
//!   is in it: pressure, friction, piers, trees, the logs' own reaction), the advective part
//!   from the gradients. At the first coupled step (no earlier state) ∂u/∂t = 0; the earlier
//!   state is in the checkpoint.
//! * **Helical flow of bends** (Rozovskii 1957 profile; intensity and adaptation as in the
//!   spiral-flow model of de Vriend 1977 and Kalkwijk & Booij 1986 used by Delft3D-FLOW).
//!   The streamline curvature `κ_s = (u × (u·∇)u) / |u|³` (positive turning left) gives the
//!   equilibrium helical intensity `I_e = h |u| κ_s`; the intensity adapts to it along the
//!   flow over `L_a = (1 − 2α) h / (2 κ² α)`, `α = √g / (κ C)`, Chézy `C = h^{1/6} / n`
//!   (Manning), κ = 0.4: `dI/ds = (I_e − I) / L_a`, integrated downstream along each grid
//!   line j exactly for I_e constant over a cell (`I ← I_e + (I − I_e) e^{−Δs/L_a}`),
//!   starting from `I_e` at the inflow and wherever the flow runs against ξ or a cell is
//!   dry. The transverse velocity of Rozovskii's logarithmic profile, with the constants
//!   that make its depth integral zero, is at the surface
//!   `v_s = I (π²/3 − 2 + (2ζ(3) − 2) α) / κ²` (≈ 8.4 I for α = 0.15), towards the outer
//!   bank (to the right of a flow turning left). The offset is capped at 0.3 |u| (the
//!   profile is the small-h/R theory), and is zero without bed friction (n = 0: no vertical
//!   profile).
use crate::coupling::CellFlow;
use crate::dem::{CellForcing, LogForces};
use crate::grid::Grid;
use rayon::prelude::*;

/// von Kármán's constant.
const KAPPA: f64 = 0.4;
/// Apéry's constant ζ(3).
const ZETA3: f64 = 1.202_056_903_159_594_3;
/// Largest surface offset over the speed.
const MAX_OFFSET_RATIO: f64 = 0.3;
/// Speed below which a cell has no streamline (no curvature, no helical flow) [m/s].
const MIN_SPEED: f64 = 1e-3;
/// Fewest cells one task of the parallel per-cell loops takes (a cell costs some 100 ns of
/// gradients, exponentials and powers, a task some µs).
const MIN_CELLS_PER_TASK: usize = 512;

/// The forcing of the frozen flow and what it needs from one flow step to the next.
#[derive(Debug)]
pub struct WaterForcing {
    pub(crate) forces: LogForces,
    /// Manning n of the bed [s m^-1/3] (Chézy C of the helical flow's adaptation).
    pub(crate) manning_n: f64,
    /// g [m/s²].
    pub(crate) gravity: f64,
    /// The forcing of each cell in the current flow step (empty when no switch needs it).
    pub cells: Vec<CellForcing>,
    /// The velocity of each cell the last time the forcing was computed, and that time (NaN:
    /// never), for ∂u/∂t.
    pub(crate) prev_velocity: Vec<[f64; 2]>,
    pub(crate) prev_time_s: f64,
    /// Scratch: (u·∇)u per cell.
    pub(crate) adv: Vec<[f64; 2]>,
    /// Scratch: the surface offsets grid line by grid line ([`WaterForcing::helical_offsets`]).
    pub(crate) columns: Vec<[f64; 2]>,
    /// The least-squares gradient weights of each cell ([`lsq_weights`]), a function of the
    /// grid and of which cells are wet: kept from one flow step to the next and made again
    /// only around cells whose wetness changed (`weights_wet`: the wetness they were made
    /// for; empty: none made yet).
    pub(crate) weights: Vec<Weights>,
    pub(crate) weights_wet: Vec<bool>,
}

/// [`lsq_weights`] of a cell: (neighbour, wx, wy) and how many of them count.
pub(crate) type Weights = ([(usize, f64, f64); 4], usize);

impl WaterForcing {
    pub(crate) fn new(forces: LogForces, manning_n: f64, gravity: f64) -> Self {
        WaterForcing {
            forces,
            manning_n,
            gravity,
            cells: Vec::new(),
            prev_velocity: Vec::new(),
            prev_time_s: f64::NAN,
            adv: Vec::new(),
            columns: Vec::new(),
            weights: Vec::new(),
            weights_wet: Vec::new(),
        }
    }

    /// The forcing of every cell of the flow `table` ([`crate::coupling::pack_flow`]) at time
    /// `time_s` (nothing when no switch needs it).
    pub(crate) fn refresh(&mut self, grid: &Grid, table: &[CellFlow], time_s: f64) {
        if !self.forces.needs_forcing() {
            return;
        }
        let n = table.len();
        self.cells.clear();
        self.cells.resize(n, CellForcing::ZERO);
        let dt_prev = time_s - self.prev_time_s;
        let has_prev = self.prev_velocity.len() == n && dt_prev > 0.0;
        let wet = |k: usize| table[k][2] != 0.0;
        self.update_weights(grid, table);
        // per cell: ∇η, (u·∇)u
        let mut adv = std::mem::take(&mut self.adv);
        adv.clear();
        adv.resize(n, [0.0; 2]);
        let (weights, prev) = (&self.weights, &self.prev_velocity);
        self.cells
            .par_iter_mut()
            .zip(adv.par_iter_mut())
            .with_min_len(MIN_CELLS_PER_TASK)
            .enumerate()
            .for_each(|(c, (f, adv_c))| {
                if !wet(c) {
                    return;
                }
                let (w, nw) = &weights[c];
                let w = &w[..*nw];
                let level = |k: usize| table[k][3] + grid.z_bed[k];
                // ∇u, ∇v, ∇η in one pass over the neighbours (each sum in neighbour order)
                let (u, v, eta) = (table[c][0], table[c][1], level(c));
                let (mut gu, mut gv, mut ge) = ([0.0f64; 2], [0.0f64; 2], [0.0f64; 2]);
                for &(k, wx, wy) in w {
                    let (du, dv, de) = (table[k][0] - u, table[k][1] - v, level(k) - eta);
                    gu = [gu[0] + wx * du, gu[1] + wy * du];
                    gv = [gv[0] + wx * dv, gv[1] + wy * dv];
                    ge = [ge[0] + wx * de, ge[1] + wy * de];
                }
                *adv_c = [u * gu[0] + v * gu[1], u * gv[0] + v * gv[1]];
                f.grad_level = ge;
                f.accel = *adv_c;
                if has_prev {
                    let p = prev[c];
                    f.accel[0] += (u - p[0]) / dt_prev;
                    f.accel[1] += (v - p[1]) / dt_prev;
                }
            });
        if self.forces.surface_velocity && self.manning_n > 0.0 {
            self.helical_offsets(grid, table, &adv);
        }
        self.adv = adv;
        self.prev_velocity.clear();
        self.prev_velocity
            .extend(table.iter().map(|t| [t[0], t[1]]));
        self.prev_time_s = time_s;
    }

    /// Makes the gradient weights of every cell whose stencil (itself and its face
    /// neighbours) changed wetness since they were made: all of them the first time, none in
    /// a flow step where no cell wetted or dried.
    fn update_weights(&mut self, grid: &Grid, table: &[CellFlow]) {
        let n = table.len();
        let nj = grid.nj;
        let wet = |k: usize| table[k][2] != 0.0;
        if self.weights_wet.len() != n {
            self.weights = (0..n).map(|c| lsq_weights(grid, c, wet)).collect();
            self.weights_wet = (0..n).map(wet).collect();
            return;
        }
        for c in 0..n {
            if wet(c) == self.weights_wet[c] {
                continue;
            }
            // c changed: its own weights and those of its face neighbours
            let (i, j) = (c / nj, c % nj);
            let stencil = [
                Some(c),
                (i > 0).then(|| c - nj),
                (i + 1 < grid.ni).then(|| c + nj),
                (j > 0).then(|| c - 1),
                (j + 1 < nj).then(|| c + 1),
            ];
            for k in stencil.into_iter().flatten() {
                self.weights[k] = lsq_weights(grid, k, wet);
            }
        }
        for (c, w) in self.weights_wet.iter_mut().enumerate() {
            *w = wet(c);
        }
    }

    /// The surface offsets of the helical flow (module docs), given (u·∇)u per cell: each
    /// grid line j on its own (the intensity is carried downstream along it), the lines in
    /// parallel into `columns` (line by line), then into the cells.
    fn helical_offsets(&mut self, grid: &Grid, table: &[CellFlow], adv: &[[f64; 2]]) {
        let (ni, nj) = (grid.ni, grid.nj);
        let m = &grid.metrics;
        let (g, manning_n) = (self.gravity, self.manning_n);
        let mut columns = std::mem::take(&mut self.columns);
        columns.clear();
        columns.resize(ni * nj, [0.0; 2]);
        columns
            .par_chunks_mut(ni)
            .with_min_len(MIN_CELLS_PER_TASK.div_ceil(ni.max(1)))
            .enumerate()
            .for_each(|(j, line)| {
                let mut intensity = f64::NAN;
                for (i, offset) in line.iter_mut().enumerate() {
                    let c = i * nj + j;
                    let [u, v, wet, h] = table[c];
                    let speed = u.hypot(v);
                    if wet == 0.0 || speed < MIN_SPEED {
                        intensity = f64::NAN;
                        continue;
                    }
                    let curvature = (u * adv[c][1] - v * adv[c][0]) / (speed * speed * speed);
                    let i_eq = h * speed * curvature;
                    let chezy = h.powf(1.0 / 6.0) / manning_n;
                    let alpha = (g.sqrt() / (KAPPA * chezy)).min(0.45);
                    let l_adapt = (1.0 - 2.0 * alpha) * h / (2.0 * KAPPA * KAPPA * alpha);
                    let along = if i > 0 {
                        let p = c - nj;
                        [m.xc[c] - m.xc[p], m.yc[c] - m.yc[p]]
                    } else {
                        [0.0, 0.0]
                    };
                    let downstream = along[0] * u + along[1] * v > 0.0;
                    intensity = if intensity.is_nan() || !downstream {
                        i_eq
                    } else {
                        let ds = along[0].hypot(along[1]);
                        i_eq + (intensity - i_eq) * (-ds / l_adapt).exp()
                    };
                    let a_s = (std::f64::consts::PI.powi(2) / 3.0 - 2.0
                        + (2.0 * ZETA3 - 2.0) * alpha)
                        / (KAPPA * KAPPA);
                    let v_s = (a_s * intensity)
                        .clamp(-MAX_OFFSET_RATIO * speed, MAX_OFFSET_RATIO * speed);
                    // towards the right of the flow for a left turn (I > 0)
                    *offset = [v_s * v / speed, -v_s * u / speed];
                }
            });
        for (j, line) in columns.chunks(ni).enumerate() {
            for (i, offset) in line.iter().enumerate() {
                self.cells[i * nj + j].surface_offset = *offset;
            }
        }
        self.columns = columns;
    }
}

/// Least-squares gradient weights of wet cell `c` over its wet face neighbours: `∇φ ≈ Σ
/// (wx, wy)_k (φ_k − φ_c)` over the first `n` entries; none when they do not span the
/// plane.
fn lsq_weights(grid: &Grid, c: usize, wet: impl Fn(usize) -> bool) -> Weights {
    let (ni, nj) = (grid.ni, grid.nj);
    let (i, j) = (c / nj, c % nj);
    let m = &grid.metrics;
    let mut d = [(0usize, 0.0f64, 0.0f64); 4];
    let mut n = 0;
    let candidates = [
        (i > 0).then(|| c - nj),
        (i + 1 < ni).then(|| c + nj),
        (j > 0).then(|| c - 1),
        (j + 1 < nj).then(|| c + 1),
    ];
    for k in candidates.into_iter().flatten() {
        if wet(k) {
            d[n] = (k, m.xc[k] - m.xc[c], m.yc[k] - m.yc[c]);
            n += 1;
        }
    }
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for &(_, dx, dy) in &d[..n] {
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    let det = sxx * syy - sxy * sxy;
    if !(det > 1e-12 * (sxx + syy) * (sxx + syy)) {
        return (d, 0);
    }
    for e in d[..n].iter_mut() {
        let (dx, dy) = (e.1, e.2);
        *e = (
            e.0,
            (syy * dx - sxy * dy) / det,
            (sxx * dy - sxy * dx) / det,
        );
    }
    (d, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{BedSpec, GridSpec};

    fn straight(ni: usize, nj: usize) -> Grid {
        let spec = GridSpec::Channel {
            planform: crate::grid::generators::Planform::Straight,
            straight_in_m: 100.0,
            straight_out_m: 0.0,
            width_m: 20.0,
            cells_along: ni,
            cells_across: nj,
            distortion: 0.25,
            clustering: Default::default(),
            origin_m: [0.0, 0.0],
        };
        Grid::build(&spec, &BedSpec::default(), 9.81).unwrap()
    }

    /// A linear water level and velocity on a distorted grid: ∇η and the advective
    /// acceleration exactly, ∂u/∂t from two states, and nothing at rest.
    #[test]
    fn gradients_and_acceleration_of_linear_fields_are_exact() {
        let g = straight(40, 8);
        let n = g.n_cells();
        let (x, y) = (&g.metrics.xc, &g.metrics.yc);
        let table = |t: f64| -> Vec<CellFlow> {
            (0..n)
                .map(|c| {
                    let u = 1.0 + 0.01 * x[c] + 0.02 * y[c] + 0.1 * t;
                    let v = 0.2 - 0.03 * x[c];
                    let level = 3.0 - 0.004 * x[c] + 0.001 * y[c];
                    [u, v, 1.0, level - g.z_bed[c]]
                })
                .collect()
        };
        let mut f = WaterForcing::new(LogForces::PHYSICAL, 0.0, 9.81);
        f.refresh(&g, &table(0.0), 0.0);
        f.refresh(&g, &table(0.5), 0.5);
        for c in 0..n {
            let cf = f.cells[c];
            assert!((cf.grad_level[0] + 0.004).abs() < 1e-12, "{cf:?}");
            assert!((cf.grad_level[1] - 0.001).abs() < 1e-12, "{cf:?}");
            let (u, v) = (1.0 + 0.01 * x[c] + 0.02 * y[c] + 0.05, 0.2 - 0.03 * x[c]);
            let ax = 0.1 + u * 0.01 + v * 0.02;
            let ay = u * -0.03;
            assert!(
                (cf.accel[0] - ax).abs() < 1e-9 && (cf.accel[1] - ay).abs() < 1e-9,
                "cell {c}: {cf:?} vs {ax}, {ay}"
            );
        }
        // a lake at rest: nothing
        let rest: Vec<CellFlow> = (0..n).map(|c| [0.0, 0.0, 1.0, 2.0 - g.z_bed[c]]).collect();
        let mut f = WaterForcing::new(LogForces::PHYSICAL, 0.03, 9.81);
        f.refresh(&g, &rest, 0.0);
        f.refresh(&g, &rest, 1.0);
        for cf in &f.cells {
            assert!(cf.grad_level[0].abs() < 1e-14 && cf.grad_level[1].abs() < 1e-14);
            assert_eq!((cf.accel, cf.surface_offset), ([0.0; 2], [0.0; 2]));
        }
    }

    /// The weights kept from one flow step to the next give bitwise the forcing of weights
    /// made afresh, as cells dry and wet again (a patch drying, then a shoreline moving).
    #[test]
    fn kept_gradient_weights_follow_cells_that_dry_and_wet() {
        let g = straight(30, 6);
        let n = g.n_cells();
        let (x, y) = (&g.metrics.xc, &g.metrics.yc);
        let table = |t: f64, dry: &dyn Fn(usize) -> bool| -> Vec<CellFlow> {
            (0..n)
                .map(|c| {
                    let (u, v) = (1.0 + 0.01 * x[c] * y[c] + t, 0.2 - 0.03 * x[c]);
                    let wet = if dry(c) { 0.0 } else { 1.0 };
                    [u, v, wet, 1.0 + 0.001 * x[c] * x[c] - 0.01 * t]
                })
                .collect()
        };
        let patches: [&dyn Fn(usize) -> bool; 4] = [
            &|_| false,
            &|c| (40..46).contains(&c) || c == 100,
            &|c| (41..47).contains(&c) || c % 6 == 0,
            &|_| false,
        ];
        let mut kept = WaterForcing::new(LogForces::PHYSICAL, 0.03, 9.81);
        for (k, dry) in patches.iter().enumerate() {
            let t = k as f64;
            let tab = table(t, dry);
            kept.refresh(&g, &tab, t);
            // the same earlier state (for ∂u/∂t), the weights made anew for this one
            let mut fresh = WaterForcing::new(LogForces::PHYSICAL, 0.03, 9.81);
            if k > 0 {
                fresh.refresh(&g, &table(t - 1.0, patches[k - 1]), t - 1.0);
                fresh.weights_wet.clear();
            }
            fresh.refresh(&g, &tab, t);
            for c in 0..n {
                let (a, b) = (kept.cells[c], fresh.cells[c]);
                assert_eq!(
                    (a.grad_level, a.accel, a.surface_offset),
                    (b.grad_level, b.accel, b.surface_offset),
                    "flow step {k}, cell {c}"
                );
            }
        }
    }
}
