//! Geometric metrics of a curvilinear grid, computed once from the node coordinates.
//!
//! Finite volumes on the curvilinear cells are the strong-conservation form of the transformed
//! equations (11)–(13): the cell area is 1/J·ΔξΔη and the outward normal × length of a ξ-face
//! is (ξ_x, ξ_y)/J·Δη (of an η-face (η_x, η_y)/J·Δξ), with Δξ = Δη = 1 in index space.
//! Because every face normal is computed from the same two nodes for the two cells that share
//! it, Σ_f n_f L_f = 0 holds per cell to round-off (the discrete metric identity): a uniform
//! state has zero flux divergence on any grid, however distorted.
//!
//! Orientation: ξ-face normals point downstream (+ξ), η-face normals towards the right bank
//! (+η). With η running to the right bank the Jacobian x_ξ y_η − x_η y_ξ is negative for a
//! channel running in +x; `jacobian` keeps the sign of the formula J = 1/(x_ξ y_η − x_η y_ξ), so
//! U = ξ_x u + ξ_y v and V = η_x u + η_y v (eq. 14) come out in cells per second along +i, +j.

/// Metrics of a grid. Face arrays: ξ-faces `(ni+1) × nj`, index `i * nj + j` (face between
/// cells (i−1, j) and (i, j)); η-faces `ni × (nj+1)`, index `i * (nj+1) + j` (face between
/// cells (i, j−1) and (i, j)).
#[derive(Clone, Debug)]
pub struct Metrics {
    /// Cell area [m²].
    pub area: Vec<f64>,
    /// Cell centroid x, y [m].
    pub xc: Vec<f64>,
    pub yc: Vec<f64>,
    /// ξ-faces: unit normal (+ξ direction) and length [m].
    pub xi_nx: Vec<f64>,
    pub xi_ny: Vec<f64>,
    pub xi_len: Vec<f64>,
    /// η-faces: unit normal (+η direction) and length [m].
    pub eta_nx: Vec<f64>,
    pub eta_ny: Vec<f64>,
    pub eta_len: Vec<f64>,
    /// Cell-centre metrics ξ_x, ξ_y, η_x, η_y [1/m] and J [1/m²] (index units Δξ = Δη = 1).
    pub xi_x: Vec<f64>,
    pub xi_y: Vec<f64>,
    pub eta_x: Vec<f64>,
    pub eta_y: Vec<f64>,
    pub jacobian: Vec<f64>,
}

/// Signed area of the quadrilateral (a, b, c, d) taken in that order (shoelace).
fn quad_signed_area(p: [[f64; 2]; 4]) -> f64 {
    let mut s = 0.0;
    for k in 0..4 {
        let (a, b) = (p[k], p[(k + 1) % 4]);
        s += a[0] * b[1] - b[0] * a[1];
    }
    0.5 * s
}

/// Centroid of a quadrilateral from its two triangles (a, b, c) and (a, c, d).
fn quad_centroid(p: [[f64; 2]; 4]) -> [f64; 2] {
    let tri = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        let area = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
        (
            area,
            [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0],
        )
    };
    let (a1, c1) = tri(p[0], p[1], p[2]);
    let (a2, c2) = tri(p[0], p[2], p[3]);
    let a = a1 + a2;
    if a.abs() < f64::MIN_POSITIVE {
        return [(p[0][0] + p[2][0]) / 2.0, (p[0][1] + p[2][1]) / 2.0];
    }
    [(a1 * c1[0] + a2 * c2[0]) / a, (a1 * c1[1] + a2 * c2[1]) / a]
}

impl Metrics {
    /// Computes all metrics. Returns `Err((i, j, area))` for the first cell whose area is not
    /// positive (a folded grid).
    pub(crate) fn compute(
        ni: usize,
        nj: usize,
        x: &[f64],
        y: &[f64],
    ) -> Result<Metrics, (usize, usize, f64)> {
        let nn = nj + 1;
        let node = |i: usize, j: usize| [x[i * nn + j], y[i * nn + j]];
        let nc = ni * nj;
        let mut m = Metrics {
            area: vec![0.0; nc],
            xc: vec![0.0; nc],
            yc: vec![0.0; nc],
            xi_nx: vec![0.0; (ni + 1) * nj],
            xi_ny: vec![0.0; (ni + 1) * nj],
            xi_len: vec![0.0; (ni + 1) * nj],
            eta_nx: vec![0.0; ni * (nj + 1)],
            eta_ny: vec![0.0; ni * (nj + 1)],
            eta_len: vec![0.0; ni * (nj + 1)],
            xi_x: vec![0.0; nc],
            xi_y: vec![0.0; nc],
            eta_x: vec![0.0; nc],
            eta_y: vec![0.0; nc],
            jacobian: vec![0.0; nc],
        };
        for i in 0..ni {
            for j in 0..nj {
                // Counter-clockwise for a channel along +x with j towards −y.
                let p = [
                    node(i, j),
                    node(i, j + 1),
                    node(i + 1, j + 1),
                    node(i + 1, j),
                ];
                let area = quad_signed_area(p);
                if !(area > 0.0) {
                    return Err((i, j, area));
                }
                let c = i * nj + j;
                m.area[c] = area;
                let cen = quad_centroid(p);
                m.xc[c] = cen[0];
                m.yc[c] = cen[1];
                let (a, b, cc, d) = (
                    node(i, j),
                    node(i + 1, j),
                    node(i + 1, j + 1),
                    node(i, j + 1),
                );
                let x_xi = 0.5 * ((b[0] - a[0]) + (cc[0] - d[0]));
                let y_xi = 0.5 * ((b[1] - a[1]) + (cc[1] - d[1]));
                let x_eta = 0.5 * ((d[0] - a[0]) + (cc[0] - b[0]));
                let y_eta = 0.5 * ((d[1] - a[1]) + (cc[1] - b[1]));
                let det = x_xi * y_eta - x_eta * y_xi;
                let jac = 1.0 / det;
                m.jacobian[c] = jac;
                m.xi_x[c] = jac * y_eta;
                m.xi_y[c] = -jac * x_eta;
                m.eta_x[c] = -jac * y_xi;
                m.eta_y[c] = jac * x_xi;
            }
        }
        for i in 0..=ni {
            for j in 0..nj {
                let (a, b) = (node(i, j), node(i, j + 1));
                let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                let len = ex.hypot(ey);
                let f = i * nj + j;
                // Rotate the edge (towards the right bank) by +90°: points downstream.
                m.xi_nx[f] = -ey / len;
                m.xi_ny[f] = ex / len;
                m.xi_len[f] = len;
            }
        }
        for i in 0..ni {
            for j in 0..=nj {
                let (a, b) = (node(i, j), node(i + 1, j));
                let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                let len = ex.hypot(ey);
                let f = i * (nj + 1) + j;
                // Rotate the edge (downstream) by −90°: points towards the right bank.
                m.eta_nx[f] = ey / len;
                m.eta_ny[f] = -ex / len;
                m.eta_len[f] = len;
            }
        }
        Ok(m)
    }

    /// Σ_f n_f L_f for cell `c` of a grid with `nj` cells across (zero to round-off).
    #[cfg(test)]
    pub(crate) fn closure(&self, nj: usize, c: usize) -> [f64; 2] {
        let (i, j) = (c / nj, c % nj);
        let w = i * nj + j;
        let e = (i + 1) * nj + j;
        let s = i * (nj + 1) + j;
        let n = i * (nj + 1) + j + 1;
        [
            self.xi_nx[e] * self.xi_len[e] - self.xi_nx[w] * self.xi_len[w]
                + self.eta_nx[n] * self.eta_len[n]
                - self.eta_nx[s] * self.eta_len[s],
            self.xi_ny[e] * self.xi_len[e] - self.xi_ny[w] * self.xi_len[w]
                + self.eta_ny[n] * self.eta_len[n]
                - self.eta_ny[s] * self.eta_len[s],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_square_cells_have_unit_metrics() {
        // 2 × 1 cells, x downstream, j towards −y.
        let (ni, nj) = (2, 1);
        let mut x = vec![];
        let mut y = vec![];
        for i in 0..=ni {
            for j in 0..=nj {
                x.push(i as f64);
                y.push(-(j as f64));
            }
        }
        let m = Metrics::compute(ni, nj, &x, &y).unwrap();
        assert!((m.area[0] - 1.0).abs() < 1e-15);
        assert!((m.xi_nx[1] - 1.0).abs() < 1e-15 && m.xi_ny[1].abs() < 1e-15);
        assert!((m.eta_ny[1] + 1.0).abs() < 1e-15);
        assert!((m.xi_x[0] - 1.0).abs() < 1e-15);
        assert!((m.eta_y[0] + 1.0).abs() < 1e-15);
        let cl = m.closure(nj, 0);
        assert!(cl[0].abs() < 1e-15 && cl[1].abs() < 1e-15);
    }

    #[test]
    fn folded_cell_is_reported() {
        let x = vec![0.0, 0.0, 1.0, 1.0];
        let y = vec![0.0, 1.0, 0.0, -1.0]; // second column flipped
        assert!(Metrics::compute(1, 1, &x, &y).is_err());
    }
}
