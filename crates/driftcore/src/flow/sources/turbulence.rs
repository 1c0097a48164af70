//! Eddy viscosity, eq. (21): −u'ᵢu'ⱼ = D (∂uᵢ/∂xⱼ + ∂uⱼ/∂xᵢ) − ⅔ k δᵢⱼ, D = α h u*,
//! k = 2.07 u*² (Nezu & Nakagawa 1993), u* = √(g n² |u|² / h^{1/3}) from Manning friction.
//!
//! Finite volumes: velocity gradients by Green–Gauss (face values = mean of the two cells), the
//! depth-integrated stress T = h (−u'ᵢu'ⱼ) per cell, and at each face the mean of the two
//! cells' T dotted with n L. The two cells of a face add equal and opposite fluxes, so the term
//! conserves momentum. At boundary faces T is that of the interior cell (zero gradient). The
//! explicit diffusion limits the step to dt ≤ A² / (2 ν Σ_f L_f²) (≈ Δx²/8ν on squares).
//!
//! The solver evaluates the term row by row inside its fused stage pass (see
//! [`crate::flow::solver`]): [`EddyViscosity::stress_row`] from the cell-centre states of three
//! rows, then [`EddyViscosity::add_divergence_row`] from the stresses of three rows. Nothing is
//! kept per cell between stages except the diffusion limit of the last evaluation.
use super::inv_cbrt;
use crate::flow::reconstruction::FaceSide;
use crate::flow::riemann::{lane_group, LANES};
use crate::grid::Grid;

/// Depth-integrated turbulent stress of a cell, [T_xx, T_xy, T_yy] [m³/s²].
pub type Stress = [f64; 3];

#[derive(Clone, Debug)]
pub struct EddyViscosity {
    /// α [-] in D = α h u*; 0.07 is the usual depth-averaged value (Elder's κ/6 ≈ 0.068).
    pub alpha: f64,
    /// g n² per cell, for u*.
    g_n2: Vec<f64>,
    /// Diffusion limit of the state of the last stress evaluation [s]; ∞ before the first.
    dt_limit_s: f64,
}

impl EddyViscosity {
    pub fn new(alpha: f64, manning_n: &[f64], g: f64) -> Self {
        EddyViscosity {
            alpha,
            g_n2: manning_n.iter().map(|m| g * m * m).collect(),
            dt_limit_s: f64::INFINITY,
        }
    }

    /// Stresses of the cells of row `i` into `stress` (nj values), from the cell-centre states
    /// of rows i−1 (`west`, None at the inflow end), i (`row`) and i+1 (`east`, None at the
    /// outflow end); dry cells (h ≤ `dry`) have none. Returns the smallest diffusion limit
    /// A² / (2 ν Σ_f L_f²) of the row's cells [s] (∞ where ν = 0).
    #[allow(clippy::too_many_arguments)]
    pub fn stress_row(
        &self,
        grid: &Grid,
        i: usize,
        west: Option<&[FaceSide]>,
        row: &[FaceSide],
        east: Option<&[FaceSide]>,
        dry: f64,
        stress: &mut [Stress],
    ) -> f64 {
        let nj = grid.nj;
        let f = RowFaces::new(grid, i);
        // A missing neighbour is the cell itself: the face value ½ (φ + φ) is then φ exactly,
        // the zero-gradient boundary value.
        let (west, row, east) = (
            &west.unwrap_or(row)[..nj],
            &row[..nj],
            &east.unwrap_or(row)[..nj],
        );
        let (area, g_n2, stress) = (
            &grid.metrics.area[i * nj..][..nj],
            &self.g_n2[i * nj..][..nj],
            &mut stress[..nj],
        );
        let mut rate_max: f64 = 0.0;
        // In chunks of CHUNK cells: first the per-cell factors that depend on the cell alone
        // (1/A, D and k, whose inverse cube root and square root form a long dependency chain),
        // in a short loop whose iterations the CPU overlaps; then the face sums. The same
        // operations in the same order as one loop, so the same bits.
        const CHUNK: usize = 32;
        for c0 in (0..nj).step_by(CHUNK) {
            let c1 = (c0 + CHUNK).min(nj);
            let mut inv_a = [0.0; CHUNK];
            let mut d_c = [0.0; CHUNK];
            let mut kt_c = [0.0; CHUNK];
            for (k, j) in (c0..c1).enumerate() {
                let centre = &row[j];
                let hc = centre.h;
                inv_a[k] = 1.0 / area[j];
                let speed2 = centre.u * centre.u + centre.v * centre.v;
                let ustar2 = g_n2[j] * speed2 * inv_cbrt(hc);
                d_c[k] = self.alpha * hc * ustar2.sqrt();
                kt_c[k] = 2.07 * ustar2;
            }
            // Cells in lane groups, each lane the same branch-free arithmetic (see
            // `crate::flow::riemann::LANES`).
            for j0 in (c0..c1).step_by(LANES) {
                let mut out = [[0.0; 3]; LANES];
                let mut rate = [0.0; LANES];
                for (k, j) in lane_group(j0, c1).into_iter().enumerate() {
                    let centre = &row[j];
                    let hc = centre.h;
                    let (inv_area, d, kt) = (inv_a[j - c0], d_c[j - c0], kt_c[j - c0]);
                    // Green–Gauss gradients of u and v, the face value the mean of the two cells.
                    let (mut gux, mut guy, mut gvx, mut gvy) = (0.0, 0.0, 0.0, 0.0);
                    let mut add = |nb: &FaceSide, nx: f64, ny: f64, len: f64, sign: f64| {
                        let (fu, fv) = (0.5 * (centre.u + nb.u), 0.5 * (centre.v + nb.v));
                        gux += sign * fu * nx * len;
                        guy += sign * fu * ny * len;
                        gvx += sign * fv * nx * len;
                        gvy += sign * fv * ny * len;
                    };
                    add(&west[j], f.w_nx[j], f.w_ny[j], f.w_len[j], -1.0);
                    add(&east[j], f.e_nx[j], f.e_ny[j], f.e_len[j], 1.0);
                    add(
                        &row[j.saturating_sub(1)],
                        f.s_nx[j],
                        f.s_ny[j],
                        f.s_len[j],
                        -1.0,
                    );
                    add(
                        &row[(j + 1).min(nj - 1)],
                        f.s_nx[j + 1],
                        f.s_ny[j + 1],
                        f.s_len[j + 1],
                        1.0,
                    );
                    let (gu, gv) = (
                        [gux * inv_area, guy * inv_area],
                        [gvx * inv_area, gvy * inv_area],
                    );
                    let t = [
                        hc * (2.0 * d * gu[0] - 2.0 / 3.0 * kt),
                        hc * d * (gu[1] + gv[0]),
                        hc * (2.0 * d * gv[1] - 2.0 / 3.0 * kt),
                    ];
                    // The limit A² / (2 ν Σ L²) through its inverse: no division per cell.
                    let l2 = f.w_len[j].powi(2)
                        + f.e_len[j].powi(2)
                        + f.s_len[j].powi(2)
                        + f.s_len[j + 1].powi(2);
                    let wet = hc > dry;
                    out[k] = if wet { t } else { [0.0; 3] };
                    rate[k] = if wet {
                        2.0 * d * l2 * inv_area * inv_area
                    } else {
                        0.0
                    };
                }
                for k in 0..LANES.min(c1 - j0) {
                    stress[j0 + k] = out[k];
                    rate_max = rate_max.max(rate[k]);
                }
            }
        }
        if rate_max > 0.0 {
            1.0 / rate_max
        } else {
            f64::INFINITY
        }
    }

    /// Adds the stress divergence Σ_f T_f n_f L_f of the cells of row `i` to their momentum
    /// residuals (A dq/dt, `res[j][1]` and `res[j][2]`), from the stresses of rows i−1, i, i+1.
    pub fn add_divergence_row(
        &self,
        grid: &Grid,
        i: usize,
        west: Option<&[Stress]>,
        row: &[Stress],
        east: Option<&[Stress]>,
        res: &mut [[f64; 3]],
    ) {
        let nj = grid.nj;
        let f = RowFaces::new(grid, i);
        // As in `stress_row`: a missing neighbour is the cell itself, ½ (T + T) = T exactly.
        let (west, row, east, res) = (
            &west.unwrap_or(row)[..nj],
            &row[..nj],
            &east.unwrap_or(row)[..nj],
            &mut res[..nj],
        );
        for j0 in (0..nj).step_by(LANES) {
            let mut out = [[0.0; 2]; LANES];
            for (k, j) in lane_group(j0, nj).into_iter().enumerate() {
                let t = &row[j];
                let mut fx = 0.0;
                let mut fy = 0.0;
                let mut add = |n: &Stress, nx: f64, ny: f64, len: f64, sign: f64| {
                    let (a, b, d) = (
                        0.5 * (t[0] + n[0]),
                        0.5 * (t[1] + n[1]),
                        0.5 * (t[2] + n[2]),
                    );
                    fx += sign * (a * nx + b * ny) * len;
                    fy += sign * (b * nx + d * ny) * len;
                };
                add(&west[j], f.w_nx[j], f.w_ny[j], f.w_len[j], -1.0);
                add(&east[j], f.e_nx[j], f.e_ny[j], f.e_len[j], 1.0);
                add(
                    &row[j.saturating_sub(1)],
                    f.s_nx[j],
                    f.s_ny[j],
                    f.s_len[j],
                    -1.0,
                );
                add(
                    &row[(j + 1).min(nj - 1)],
                    f.s_nx[j + 1],
                    f.s_ny[j + 1],
                    f.s_len[j + 1],
                    1.0,
                );
                out[k] = [fx, fy];
            }
            for k in 0..LANES.min(nj - j0) {
                res[j0 + k][1] += out[k][0];
                res[j0 + k][2] += out[k][1];
            }
        }
    }

    /// Largest stable explicit step for the diffusion [s], for the state of the last stress
    /// evaluation (∞ when ν = 0 everywhere, or before the first step).
    pub fn dt_limit(&self) -> f64 {
        self.dt_limit_s
    }

    /// Records the diffusion limit of a whole stress evaluation (the minimum over its rows).
    pub(crate) fn set_dt_limit(&mut self, dt_s: f64) {
        self.dt_limit_s = dt_s;
    }
}

/// The face metrics around the cells of one row, sliced once to their exact lengths so that
/// the cell loops index them without bounds checks: the west and east ξ-faces of cell j are
/// `w_*[j]`, `e_*[j]`, its south and north η-faces `s_*[j]`, `s_*[j + 1]`.
struct RowFaces<'a> {
    w_nx: &'a [f64],
    w_ny: &'a [f64],
    w_len: &'a [f64],
    e_nx: &'a [f64],
    e_ny: &'a [f64],
    e_len: &'a [f64],
    s_nx: &'a [f64],
    s_ny: &'a [f64],
    s_len: &'a [f64],
}

impl<'a> RowFaces<'a> {
    #[inline(always)]
    fn new(grid: &'a Grid, i: usize) -> Self {
        let (nj, m) = (grid.nj, &grid.metrics);
        let (w, e, s) = (i * nj, (i + 1) * nj, i * (nj + 1));
        RowFaces {
            w_nx: &m.xi_nx[w..][..nj],
            w_ny: &m.xi_ny[w..][..nj],
            w_len: &m.xi_len[w..][..nj],
            e_nx: &m.xi_nx[e..][..nj],
            e_ny: &m.xi_ny[e..][..nj],
            e_len: &m.xi_len[e..][..nj],
            s_nx: &m.eta_nx[s..][..nj + 1],
            s_ny: &m.eta_ny[s..][..nj + 1],
            s_len: &m.eta_len[s..][..nj + 1],
        }
    }
}
