//! Eddy viscosity, eq. (21): −u'ᵢu'ⱼ = D (∂uᵢ/∂xⱼ + ∂uⱼ/∂xᵢ) − ⅔ k δᵢⱼ, D = α h u*,
//! k = 2.07 u*² (Nezu & Nakagawa 1993), u* = √(g n² |u|² / h^{1/3}) from Manning friction.
//!
//! Finite volumes: velocity gradients by Green–Gauss (face values = mean of the two cells), the
//! depth-integrated stress T = h (−u'ᵢu'ⱼ) per cell, and at each face the mean of the two
//! cells' T dotted with n L. The two cells of a face add equal and opposite fluxes, so the term
//! conserves momentum. At boundary faces T is that of the interior cell (zero gradient). The
//! explicit diffusion limits the step to dt ≤ A² / (2 ν Σ_f L_f²) (≈ Δx²/8ν on squares), for
//! the state the step starts from ([`EddyViscosity::diffusion_rate`], taken by the time step of
//! [`crate::flow::cfl`] with the CFL limit).
//!
//! Both face sums use the metric identity Σ_f n_f L_f = 0 of a closed cell: the cell's own half
//! of every face mean, ½ φ_K Σ_f n_f L_f, is zero, so Σ_f ½ (φ_K + φ_f) n_f L_f = ½ Σ_f φ_f
//! n_f L_f over the neighbours' values alone (equal up to round-off, half the arithmetic). The
//! face vectors n L and 2 Σ L²/A² are computed once from the grid (1/A is the solver's).
//!
//! The solver evaluates the term row by row inside its fused stage pass (see
//! [`crate::flow::solver`]): [`EddyViscosity::stress_row`] from the cell-centre states of three
//! rows, then [`EddyViscosity::add_divergence_row`] from the stresses of three rows. Nothing is
//! kept between stages.
use super::inv_cbrt;
use crate::flow::reconstruction::FaceSide;
use crate::flow::state::FlowState;
use crate::grid::Grid;

/// Depth-integrated turbulent stress of a cell, [T_xx, T_xy, T_yy] [m³/s²].
pub(crate) type Stress = [f64; 3];

#[derive(Clone, Debug)]
pub struct EddyViscosity {
    /// α [-] in D = α h u*; 0.07 is the usual depth-averaged value (Elder's κ/6 ≈ 0.068).
    pub alpha: f64,
    /// g n² per cell, for u*.
    g_n2: Vec<f64>,
    geometry: Geometry,
}

/// What the face sums need of the grid, computed once.
#[derive(Clone, Debug)]
struct Geometry {
    nj: usize,
    /// n L of the ξ-faces ((ni + 1) nj) and η-faces (ni (nj + 1)) [m], components apart.
    xi_sx: Vec<f64>,
    xi_sy: Vec<f64>,
    eta_sx: Vec<f64>,
    eta_sy: Vec<f64>,
    /// 2 Σ_f L_f² / A² per cell [1/m²]: the diffusion rate per unit ν.
    rate_per_nu: Vec<f64>,
}

impl Geometry {
    fn new(grid: &Grid) -> Self {
        let (ni, nj, m) = (grid.ni, grid.nj, &grid.metrics);
        let times = |n: &[f64], len: &[f64]| -> Vec<f64> {
            n.iter().zip(len).map(|(n, l)| n * l).collect()
        };
        let cells = (0..ni).flat_map(|i| (0..nj).map(move |j| (i, j)));
        Geometry {
            nj,
            xi_sx: times(&m.xi_nx, &m.xi_len),
            xi_sy: times(&m.xi_ny, &m.xi_len),
            eta_sx: times(&m.eta_nx, &m.eta_len),
            eta_sy: times(&m.eta_ny, &m.eta_len),
            rate_per_nu: cells
                .map(|(i, j)| {
                    let (c, s) = (i * nj + j, i * (nj + 1) + j);
                    let l2 = m.xi_len[c].powi(2)
                        + m.xi_len[c + nj].powi(2)
                        + m.eta_len[s].powi(2)
                        + m.eta_len[s + 1].powi(2);
                    2.0 * l2 / (m.area[c] * m.area[c])
                })
                .collect(),
        }
    }

    /// The face vectors around the cells of row `i`, sliced to their exact lengths so that the
    /// cell loops index them without bounds checks: the west and east ξ-faces of cell j are
    /// `w[j]`, `e[j]`, its south and north η-faces `s[j]`, `s[j + 1]`; each as (x, y).
    #[inline(always)]
    fn row(&self, i: usize) -> RowFaces<'_> {
        let nj = self.nj;
        let (w, e, s) = (i * nj, (i + 1) * nj, i * (nj + 1));
        RowFaces {
            w: (&self.xi_sx[w..][..nj], &self.xi_sy[w..][..nj]),
            e: (&self.xi_sx[e..][..nj], &self.xi_sy[e..][..nj]),
            s: (&self.eta_sx[s..][..nj + 1], &self.eta_sy[s..][..nj + 1]),
        }
    }
}

struct RowFaces<'a> {
    w: (&'a [f64], &'a [f64]),
    e: (&'a [f64], &'a [f64]),
    s: (&'a [f64], &'a [f64]),
}

impl<'a> RowFaces<'a> {
    /// Σ_f ± φ_f n_f L_f around cell j from the values west, east, south and north of it
    /// (outward normals: minus on the west and south faces).
    #[inline(always)]
    fn sum(&self, j: usize, [w, e, s, n]: [f64; 4]) -> [f64; 2] {
        [
            e * self.e.0[j] - w * self.w.0[j] + n * self.s.0[j + 1] - s * self.s.0[j],
            e * self.e.1[j] - w * self.w.1[j] + n * self.s.1[j + 1] - s * self.s.1[j],
        ]
    }
}

impl EddyViscosity {
    pub fn new(alpha: f64, manning_n: &[f64], g: f64, grid: &Grid) -> Self {
        EddyViscosity {
            alpha,
            g_n2: manning_n.iter().map(|m| g * m * m).collect(),
            geometry: Geometry::new(grid),
        }
    }

    /// D = α h u* [m²/s] and k = 2.07 u*² [m²/s²] of a cell with depth `h`, velocity (u, v)
    /// and g n² `g_n2`.
    #[inline(always)]
    fn viscosity(&self, g_n2: f64, h: f64, u: f64, v: f64) -> (f64, f64) {
        let ustar2 = g_n2 * (u * u + v * v) * inv_cbrt(h);
        (self.alpha * h * ustar2.sqrt(), 2.07 * ustar2)
    }

    /// The diffusion rate 2 D Σ_f L_f² / A² [1/s] of cell `c` with depth `h` [m] and velocity
    /// (u, v) [m/s] (0 for a dry cell, h ≤ `dry`): the explicit step is stable for
    /// dt ≤ 1 / rate.
    #[inline(always)]
    pub(crate) fn diffusion_rate(&self, c: usize, h: f64, u: f64, v: f64, dry: f64) -> f64 {
        let (d, _) = self.viscosity(self.g_n2[c], h, u, v);
        if h > dry {
            d * self.geometry.rate_per_nu[c]
        } else {
            0.0
        }
    }

    /// The largest stable explicit step for the diffusion in `state` [s] (∞ when ν = 0
    /// everywhere): 1 / the largest [`EddyViscosity::diffusion_rate`], with the velocities of the
    /// solver (zero at or below the dry depth `dry`).
    pub fn dt_limit(&self, state: &FlowState, dry: f64) -> f64 {
        let mut rate: f64 = 0.0;
        for c in 0..state.h.len() {
            let h = state.h[c];
            let inv_h = if h > dry { 1.0 / h } else { 0.0 };
            let (u, v) = (state.hu[c] * inv_h, state.hv[c] * inv_h);
            rate = rate.max(self.diffusion_rate(c, h, u, v, dry));
        }
        if rate > 0.0 {
            1.0 / rate
        } else {
            f64::INFINITY
        }
    }

    /// Stresses of the cells of row `i` into `stress` (nj values), from the cell-centre states
    /// of rows i−1 (`west`, None at the inflow end), i (`row`) and i+1 (`east`, None at the
    /// outflow end); dry cells (h ≤ `dry`) have none. `inv_area` is 1/A of the row's cells.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn stress_row(
        &self,
        i: usize,
        inv_area: &[f64],
        west: Option<&[FaceSide]>,
        row: &[FaceSide],
        east: Option<&[FaceSide]>,
        dry: f64,
        stress: &mut [Stress],
    ) {
        let geo = &self.geometry;
        let nj = geo.nj;
        let f = geo.row(i);
        // A missing neighbour is the cell itself: the face value ½ (φ + φ) is then φ exactly,
        // the zero-gradient boundary value.
        let (west, row, east) = (
            &west.unwrap_or(row)[..nj],
            &row[..nj],
            &east.unwrap_or(row)[..nj],
        );
        let (inv_a, g_n2, stress) = (
            &inv_area[..nj],
            &self.g_n2[i * nj..][..nj],
            &mut stress[..nj],
        );
        // In chunks of CHUNK cells: first D and k, which depend on the cell alone (an inverse
        // cube root and a square root: a long dependency chain), in a short loop that the
        // compiler vectorises and whose iterations the CPU overlaps; then the face sums.
        const CHUNK: usize = 32;
        for c0 in (0..nj).step_by(CHUNK) {
            let c1 = (c0 + CHUNK).min(nj);
            let (mut d_c, mut kt_c) = ([0.0; CHUNK], [0.0; CHUNK]);
            for (k, j) in (c0..c1).enumerate() {
                let c = &row[j];
                (d_c[k], kt_c[k]) = self.viscosity(g_n2[j], c.h, c.u, c.v);
            }
            for (k, j) in (c0..c1).enumerate() {
                let (d, kt, hc) = (d_c[k], kt_c[k], row[j].h);
                let (s, n) = (&row[j.saturating_sub(1)], &row[(j + 1).min(nj - 1)]);
                let (w, e) = (&west[j], &east[j]);
                let gu = f.sum(j, [w.u, e.u, s.u, n.u]);
                let gv = f.sum(j, [w.v, e.v, s.v, n.v]);
                // 2 h D ∂u/∂x = h D (Σ ± u_f n L) / A: the ½ of the face means and the 2 cancel.
                let (hd_a, hk) = (hc * d * inv_a[j], hc * 2.0 / 3.0 * kt);
                let t = [
                    hd_a * gu[0] - hk,
                    0.5 * hd_a * (gu[1] + gv[0]),
                    hd_a * gv[1] - hk,
                ];
                let wet = hc > dry;
                stress[j] = if wet { t } else { [0.0; 3] };
            }
        }
    }

    /// Adds the stress divergence Σ_f T_f n_f L_f of the cells of row `i` to their momentum
    /// residuals (A dq/dt, `res[j][1]` and `res[j][2]`), from the stresses of rows i−1, i, i+1.
    #[inline(always)]
    pub(crate) fn add_divergence_row(
        &self,
        i: usize,
        west: Option<&[Stress]>,
        row: &[Stress],
        east: Option<&[Stress]>,
        res: &mut [[f64; 3]],
    ) {
        let nj = self.geometry.nj;
        let f = self.geometry.row(i);
        // As in `stress_row`: a missing neighbour is the cell itself, ½ (T + T) = T exactly.
        let (west, row, east, res) = (
            &west.unwrap_or(row)[..nj],
            &row[..nj],
            &east.unwrap_or(row)[..nj],
            &mut res[..nj],
        );
        for j in 0..nj {
            let (s, n) = (&row[j.saturating_sub(1)], &row[(j + 1).min(nj - 1)]);
            let (w, e) = (&west[j], &east[j]);
            // (T_xx, T_xy) · n L and (T_xy, T_yy) · n L; the unused halves of the sums are
            // never computed once inlined.
            let (xx, xy, yy) = (
                f.sum(j, [w[0], e[0], s[0], n[0]]),
                f.sum(j, [w[1], e[1], s[1], n[1]]),
                f.sum(j, [w[2], e[2], s[2], n[2]]),
            );
            res[j][1] += 0.5 * (xx[0] + xy[1]);
            res[j][2] += 0.5 * (xy[0] + yy[1]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Scene, Simulation};

    /// The stress and its divergence on a distorted meander grid, for a velocity field with
    /// gradients in every direction and a few dry cells, against the literal finite-volume
    /// sums (face value the mean of the two cells, the cell's own half included, every
    /// metric from the grid's face normals and lengths): equal up to round-off.
    #[test]
    fn stress_and_divergence_match_the_literal_face_sums() {
        let text = crate::flow::solver::tests::MEANDER.replace("ORDER", "2");
        let scene = Scene::from_toml(&text, "<test meander>", std::path::Path::new(".")).unwrap();
        let grid = Simulation::new(scene).unwrap().model.grid;
        let (ni, nj, m) = (grid.ni, grid.nj, &grid.metrics);
        let n = ni * nj;
        let manning = vec![0.04; n];
        let (alpha, g, dry) = (0.07, 9.81, 1e-6);
        let eddy = EddyViscosity::new(alpha, &manning, g, &grid);
        let state: Vec<FaceSide> = (0..n)
            .map(|c| {
                let (x, y) = (m.xc[c], m.yc[c]);
                let h = if c % 37 == 5 {
                    0.0
                } else {
                    1.0 + 0.3 * (0.02 * x).sin()
                };
                FaceSide {
                    h,
                    eta: h,
                    u: if h > 0.0 {
                        1.5 + 0.4 * (0.03 * x + 0.1 * y).sin()
                    } else {
                        0.0
                    },
                    v: if h > 0.0 {
                        0.2 * (0.05 * y).cos() * (0.01 * x).sin()
                    } else {
                        0.0
                    },
                }
            })
            .collect();
        let row = |i: usize| &state[i * nj..(i + 1) * nj];
        let mut stress = vec![[0.0; 3]; n];
        let mut dt_min = f64::INFINITY;
        for i in 0..ni {
            let (w, e) = (
                (i > 0).then(|| row(i - 1)),
                (i + 1 < ni).then(|| row(i + 1)),
            );
            let inv_a: Vec<f64> = m.area[i * nj..(i + 1) * nj]
                .iter()
                .map(|a| 1.0 / a)
                .collect();
            eddy.stress_row(
                i,
                &inv_a,
                w,
                row(i),
                e,
                dry,
                &mut stress[i * nj..(i + 1) * nj],
            );
        }
        for (c, p) in state.iter().enumerate() {
            let rate = eddy.diffusion_rate(c, p.h, p.u, p.v, dry);
            if rate > 0.0 {
                dt_min = dt_min.min(1.0 / rate);
            }
        }
        let mut res = vec![[0.0; 3]; n];
        for i in 0..ni {
            let srow = |i: usize| &stress[i * nj..(i + 1) * nj];
            let (w, e) = (
                (i > 0).then(|| srow(i - 1)),
                (i + 1 < ni).then(|| srow(i + 1)),
            );
            eddy.add_divergence_row(i, w, srow(i), e, &mut res[i * nj..(i + 1) * nj]);
        }

        // The literal sums: (neighbour cell, face nx, ny, len, outward sign) of cell (i, j).
        let faces = |i: usize, j: usize| {
            let c = i * nj + j;
            let (w, e) = (i * nj + j, (i + 1) * nj + j);
            let (s, nn) = (i * (nj + 1) + j, i * (nj + 1) + j + 1);
            [
                (
                    if i > 0 { c - nj } else { c },
                    m.xi_nx[w],
                    m.xi_ny[w],
                    m.xi_len[w],
                    -1.0,
                ),
                (
                    if i + 1 < ni { c + nj } else { c },
                    m.xi_nx[e],
                    m.xi_ny[e],
                    m.xi_len[e],
                    1.0,
                ),
                (
                    if j > 0 { c - 1 } else { c },
                    m.eta_nx[s],
                    m.eta_ny[s],
                    m.eta_len[s],
                    -1.0,
                ),
                (
                    if j + 1 < nj { c + 1 } else { c },
                    m.eta_nx[nn],
                    m.eta_ny[nn],
                    m.eta_len[nn],
                    1.0,
                ),
            ]
        };
        let mut ref_stress = vec![[0.0; 3]; n];
        let mut ref_dt = f64::INFINITY;
        for i in 0..ni {
            for j in 0..nj {
                let c = i * nj + j;
                let p = &state[c];
                let mut grad = [0.0; 4];
                let mut l2 = 0.0;
                for (nb, nx, ny, len, sign) in faces(i, j) {
                    let (fu, fv) = (0.5 * (p.u + state[nb].u), 0.5 * (p.v + state[nb].v));
                    grad[0] += sign * fu * nx * len / m.area[c];
                    grad[1] += sign * fu * ny * len / m.area[c];
                    grad[2] += sign * fv * nx * len / m.area[c];
                    grad[3] += sign * fv * ny * len / m.area[c];
                    l2 += len * len;
                }
                if p.h <= dry {
                    continue;
                }
                let ustar = (g * 0.04 * 0.04 * (p.u * p.u + p.v * p.v) / p.h.cbrt()).sqrt();
                let (d, k) = (alpha * p.h * ustar, 2.07 * ustar * ustar);
                ref_stress[c] = [
                    p.h * (2.0 * d * grad[0] - 2.0 / 3.0 * k),
                    p.h * d * (grad[1] + grad[2]),
                    p.h * (2.0 * d * grad[3] - 2.0 / 3.0 * k),
                ];
                ref_dt = ref_dt.min(m.area[c] * m.area[c] / (2.0 * d * l2));
            }
        }
        let scale_t = ref_stress
            .iter()
            .flatten()
            .fold(0.0f64, |a, t| a.max(t.abs()));
        for c in 0..n {
            for k in 0..3 {
                let err = (stress[c][k] - ref_stress[c][k]).abs();
                assert!(
                    err <= 1e-9 * scale_t,
                    "cell {c} T[{k}]: {} vs {}",
                    stress[c][k],
                    ref_stress[c][k]
                );
            }
        }
        assert!(
            (dt_min - ref_dt).abs() <= 1e-12 * ref_dt,
            "{dt_min} vs {ref_dt}"
        );
        let mut scale_r: f64 = 0.0;
        for i in 0..ni {
            for j in 0..nj {
                let c = i * nj + j;
                let t = &ref_stress[c];
                let mut f = [0.0; 2];
                for (nb, nx, ny, len, sign) in faces(i, j) {
                    let u = &ref_stress[nb];
                    let (a, b, d) = (
                        0.5 * (t[0] + u[0]),
                        0.5 * (t[1] + u[1]),
                        0.5 * (t[2] + u[2]),
                    );
                    f[0] += sign * (a * nx + b * ny) * len;
                    f[1] += sign * (b * nx + d * ny) * len;
                }
                scale_r = scale_r.max(f[0].abs()).max(f[1].abs());
                for k in 0..2 {
                    let err = (res[c][k + 1] - f[k]).abs();
                    assert!(
                        err <= 1e-9 * scale_t * m.xi_len[c],
                        "cell {c} div[{k}]: {} vs {}",
                        res[c][k + 1],
                        f[k]
                    );
                }
            }
        }
        assert!(
            scale_r > 1e-6 * scale_t,
            "the divergence must not vanish: {scale_r:e}"
        );
    }
}
