//! The curvilinear grid: nodes, cells, channel coordinates (s, n), bed elevation, metrics.
use super::bed::{BedPoint, BedSpec};
use super::generators::{nodes_from_arrays, Centreline, GeneratedNodes, GridSpec};
use super::locate::Locator;
use super::metrics::Metrics;
use crate::error::{Error, Result};

/// A boundary-fitted structured grid (see the [module docs](super)).
#[derive(Clone, Debug)]
pub struct Grid {
    pub ni: usize,
    pub nj: usize,
    /// Node coordinates [m], `(ni+1)(nj+1)`, index `i * (nj+1) + j`.
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Bed elevation at cells [m], `ni * nj`.
    pub z_bed: Vec<f64>,
    pub metrics: Metrics,
    /// Centreline distance of node rows [m] and offset of node columns [m] (+ = left bank).
    pub s_rows: Vec<f64>,
    pub n_cols: Vec<f64>,
    /// The generating centreline, for generated channels.
    pub centreline: Option<Centreline>,
    /// Manning n [s m^-1/3] per cell when the grid's file gives it (a CGNS roughness);
    /// otherwise `flow.manning_n` everywhere.
    pub manning_n_cells: Option<Vec<f64>>,
    pub(crate) locator: Locator,
}

impl Grid {
    /// Builds a grid from a spec and a bed. `g` [m/s²] is needed by beds defined through a
    /// flow solution (MacDonald).
    pub fn build(spec: &GridSpec, bed: &BedSpec, g: f64) -> Result<Grid> {
        let nodes = spec.generate()?;
        let grid = Grid::from_generated(nodes, bed, g);
        match spec {
            // A file's grid errors name the file.
            GridSpec::File { path } | GridSpec::Cgns { path } => grid.map_err(|e| match e {
                Error::Grid { i, j, message }
                    if !message.starts_with(&path.display().to_string()) =>
                {
                    Error::Grid {
                        i,
                        j,
                        message: format!("{}: {message}", path.display()),
                    }
                }
                other => other,
            }),
            GridSpec::Fitted(_) | GridSpec::Channel { .. } => grid,
        }
    }

    /// Builds a grid from user node arrays (a surveyed reach): `x`, `y`, `z_nodes` of length
    /// (ni+1)(nj+1), i-major, i downstream, j from left to right bank.
    pub fn from_node_arrays(
        ni: usize,
        nj: usize,
        x: Vec<f64>,
        y: Vec<f64>,
        z_nodes: Vec<f64>,
    ) -> Result<Grid> {
        let nn = (ni + 1) * (nj + 1);
        if ni == 0 || nj == 0 {
            return Err(Error::arg(
                "ni, nj",
                format!("{ni}, {nj}"),
                "at least 1 cell in each direction",
            ));
        }
        for (name, len) in [("x", x.len()), ("y", y.len()), ("z_b", z_nodes.len())] {
            if len != nn {
                return Err(Error::arg(
                    name,
                    format!("{len} values"),
                    &format!("(ni+1)(nj+1) = {nn} node values"),
                ));
            }
        }
        for (name, a) in [("x", &x), ("y", &y), ("z_b", &z_nodes)] {
            if let Some(k) = a.iter().position(|v| !v.is_finite()) {
                return Err(Error::arg(
                    name,
                    format!("{} at node (i={}, j={})", a[k], k / (nj + 1), k % (nj + 1)),
                    "finite coordinates and elevations [m]",
                ));
            }
        }
        // Uniformly inverted cells are a mistake of axes, not a fold: say which. (This
        // computes the metrics once more, at construction only.)
        if let Err((i, j, _)) = Metrics::compute(ni, nj, &x, &y) {
            if let Some(hint) = orientation_hint(ni, nj, &x, &y) {
                return Err(Error::Grid {
                    i,
                    j,
                    message: hint.to_string(),
                });
            }
        }
        Grid::from_generated(
            nodes_from_arrays(ni, nj, x, y, Some(z_nodes)),
            &BedSpec::default(),
            9.81,
        )
    }

    fn from_generated(nodes: GeneratedNodes, bed: &BedSpec, g: f64) -> Result<Grid> {
        let GeneratedNodes {
            ni,
            nj,
            x,
            y,
            z_nodes,
            manning_n_cells,
            s_rows,
            n_cols,
            centreline,
        } = nodes;
        let metrics = Metrics::compute(ni, nj, &x, &y).map_err(|(i, j, area)| Error::Grid {
            i,
            j,
            message: format!("cell area {area:.3e} m² is not positive: the grid folds (a bend radius smaller than the half width, or crossed nodes)"),
        })?;
        let s_end = s_rows[ni];
        let half_width = n_cols[0].abs().max(n_cols[nj].abs());
        let kappa_max = centreline.as_ref().map_or(0.0, |cl| {
            (0..=400)
                .map(|k| cl.curvature(cl.length() * k as f64 / 400.0).abs())
                .fold(0.0, f64::max)
        });
        let points: Vec<BedPoint> = (0..ni * nj)
            .map(|c| {
                let (i, j) = (c / nj, c % nj);
                let s = 0.5 * (s_rows[i] + s_rows[i + 1]);
                let n = 0.5 * (n_cols[j] + n_cols[j + 1]);
                let curvature = centreline.as_ref().map_or(0.0, |cl| cl.curvature(s));
                BedPoint {
                    x: metrics.xc[c],
                    y: metrics.yc[c],
                    s,
                    n,
                    curvature,
                }
            })
            .collect();
        let mut z_bed = bed.evaluate(&points, s_end, half_width, kappa_max, g);
        if let Some(surface) = &bed.surface {
            if z_nodes.is_some() {
                return Err(Error::Grid {
                    i: 0,
                    j: 0,
                    message: format!(
                        "the grid's file gives node elevations and the scene a surveyed bed ({}): keep one (remove [bed.cross_sections] / [bed.raster], or use a grid without elevations)",
                        surface.source()
                    ),
                });
            }
            let z = surface.elevations(ni, nj, &x, &y, &s_rows, (&metrics.xc, &metrics.yc))?;
            for (a, b) in z_bed.iter_mut().zip(z) {
                *a += b;
            }
        }
        if let Some(zn) = &z_nodes {
            let nn = nj + 1;
            for (c, z) in z_bed.iter_mut().enumerate() {
                let (i, j) = (c / nj, c % nj);
                *z += 0.25
                    * (zn[i * nn + j]
                        + zn[i * nn + j + 1]
                        + zn[(i + 1) * nn + j]
                        + zn[(i + 1) * nn + j + 1]);
            }
        }
        if let Some(c) = z_bed.iter().position(|z| !z.is_finite()) {
            return Err(Error::Grid {
                i: c / nj,
                j: c % nj,
                message: "bed elevation is not finite".into(),
            });
        }
        let locator = Locator::new(ni, nj, &x, &y);
        Ok(Grid {
            ni,
            nj,
            x,
            y,
            z_bed,
            metrics,
            s_rows,
            n_cols,
            centreline,
            manning_n_cells,
            locator,
        })
    }

    pub fn n_cells(&self) -> usize {
        self.ni * self.nj
    }

    #[inline]
    pub fn cell(&self, i: usize, j: usize) -> usize {
        i * self.nj + j
    }

    #[inline]
    pub(crate) fn node(&self, i: usize, j: usize) -> [f64; 2] {
        let k = i * (self.nj + 1) + j;
        [self.x[k], self.y[k]]
    }

    /// Centreline length [m].
    pub fn length(&self) -> f64 {
        self.s_rows[self.ni]
    }

    /// Channel coordinates (s, n) of a cell centre.
    pub fn cell_sn(&self, c: usize) -> (f64, f64) {
        let (i, j) = (c / self.nj, c % self.nj);
        (
            0.5 * (self.s_rows[i] + self.s_rows[i + 1]),
            0.5 * (self.n_cols[j] + self.n_cols[j + 1]),
        )
    }

    /// World position of channel coordinates (s along the centreline, n offset, + = left), by
    /// bilinear interpolation of the nodes in index space. Points outside are clamped.
    pub fn channel_to_world(&self, s: f64, n: f64) -> [f64; 2] {
        let fi = fractional_index(&self.s_rows, s);
        let fj = fractional_index(&self.n_cols, n);
        let (i0, j0) = (
            (fi.floor() as usize).min(self.ni - 1),
            (fj.floor() as usize).min(self.nj - 1),
        );
        let (a, b) = (fi - i0 as f64, fj - j0 as f64);
        let p00 = self.node(i0, j0);
        let p10 = self.node(i0 + 1, j0);
        let p01 = self.node(i0, j0 + 1);
        let p11 = self.node(i0 + 1, j0 + 1);
        let mix = |k: usize| {
            (1.0 - a) * (1.0 - b) * p00[k]
                + a * (1.0 - b) * p10[k]
                + (1.0 - a) * b * p01[k]
                + a * b * p11[k]
        };
        [mix(0), mix(1)]
    }

    /// Local channel direction (unit tangent along +i) at channel coordinate s.
    pub fn tangent_at(&self, s: f64) -> [f64; 2] {
        let fi = fractional_index(&self.s_rows, s);
        let i0 = (fi.floor() as usize).min(self.ni - 1);
        let j = self.nj / 2;
        let (a, b) = (self.node(i0, j), self.node(i0 + 1, j));
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l = dx.hypot(dy);
        [dx / l, dy / l]
    }

    /// Bank polylines (left: j = 0, right: j = nj) as node lists from upstream to downstream.
    pub(crate) fn banks(&self) -> [Vec<[f64; 2]>; 2] {
        let left = (0..=self.ni).map(|i| self.node(i, 0)).collect();
        let right = (0..=self.ni).map(|i| self.node(i, self.nj)).collect();
        [left, right]
    }

    /// Section polylines (upstream: i = 0, downstream: i = ni) from left to right bank.
    pub(crate) fn sections(&self) -> [Vec<[f64; 2]>; 2] {
        let up = (0..=self.nj).map(|j| self.node(0, j)).collect();
        let down = (0..=self.nj).map(|j| self.node(self.ni, j)).collect();
        [up, down]
    }

    /// Locates a point: the cell index and local coordinates (a, b) ∈ [0, 1]² in it, starting
    /// the search at `hint` (a cell index, or `usize::MAX`). None if outside the grid.
    pub fn locate(&self, x: f64, y: f64, hint: usize) -> Option<(usize, f64, f64)> {
        self.locator.locate(self, x, y, hint)
    }
}

/// Fractional index of `v` in a monotone (increasing or decreasing) table.
fn fractional_index(table: &[f64], v: f64) -> f64 {
    let n = table.len() - 1;
    let increasing = table[n] >= table[0];
    let key = |t: f64| if increasing { t } else { -t };
    let kv = key(v);
    if kv <= key(table[0]) {
        return 0.0;
    }
    if kv >= key(table[n]) {
        return n as f64;
    }
    let k = table
        .partition_point(|&t| key(t) <= kv)
        .saturating_sub(1)
        .min(n - 1);
    k as f64 + (v - table[k]) / (table[k + 1] - table[k])
}

/// Why every cell of user node arrays is inverted, when it is: the same nodes with `j`
/// reversed make a valid grid. A grid wider than long had its axes swapped (arrays
/// (nj+1, ni+1), as numpy.meshgrid's default indexing = "xy" gives); otherwise `j` runs from
/// the right bank to the left. None when reversing `j` does not help (a fold).
fn orientation_hint(ni: usize, nj: usize, x: &[f64], y: &[f64]) -> Option<&'static str> {
    let flip = |a: &[f64]| -> Vec<f64> {
        a.chunks(nj + 1)
            .flat_map(|row| row.iter().rev().copied())
            .collect()
    };
    Metrics::compute(ni, nj, &flip(x), &flip(y)).ok()?;
    let nodes = nodes_from_arrays(ni, nj, x.to_vec(), y.to_vec(), None);
    let length = nodes.s_rows[ni];
    let width = (nodes.n_cols[0] - nodes.n_cols[nj]).abs();
    Some(if width > length {
        "every cell is inverted and the grid is wider than long: the arrays look transposed; \
         they must be (ni+1, nj+1) with i downstream (numpy.meshgrid(s, n, indexing=\"ij\"), \
         or x.T, y.T, z_b.T)"
    } else {
        "every cell is inverted: j runs from the right bank to the left (or i upstream); j must start at the \
         left bank looking downstream (reverse it: x[:, ::-1], y[:, ::-1], z_b[:, ::-1])"
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::generators::Planform;

    fn meander(distortion: f64) -> GridSpec {
        let planform = Planform::Meander {
            theta0_rad: 30f64.to_radians(),
            wavelength_m: 500.0,
            bends: 4,
        };
        channel(planform, 100.0, 50.0, (240, 20), distortion)
    }

    /// A channel of `planform` with straight reaches of `straight_m` at both ends, `cells`
    /// (along, across), no clustering.
    fn channel(
        planform: Planform,
        straight_m: f64,
        width_m: f64,
        cells: (usize, usize),
        distortion: f64,
    ) -> GridSpec {
        GridSpec::Channel {
            planform,
            straight_in_m: straight_m,
            straight_out_m: straight_m,
            width_m,
            cells_along: cells.0,
            cells_across: cells.1,
            distortion,
            clustering: Default::default(),
            origin_m: [0.0, 0.0],
        }
    }

    #[test]
    fn meander_metrics_close_per_cell() {
        let g = Grid::build(&meander(0.2), &BedSpec::default(), 9.81).unwrap();
        let area: f64 = g.metrics.area.iter().sum();
        // Area of a channel of constant width is width × centreline length.
        assert!(
            (area - 50.0 * g.length()).abs() / area < 1e-3,
            "area {area}"
        );
        for c in 0..g.n_cells() {
            let cl = g.metrics.closure(g.nj, c);
            assert!(cl[0].abs() < 1e-12 && cl[1].abs() < 1e-12);
        }
    }

    /// Nodes of a straight 100 m × 10 m channel along x, `ni` × `nj` cells, as
    /// `node(i, j)` gives them, flattened row-major over an `rows` × `cols` array.
    fn nodes(
        rows: usize,
        cols: usize,
        node: impl Fn(usize, usize) -> (f64, f64),
    ) -> (Vec<f64>, Vec<f64>) {
        (0..rows * cols).map(|k| node(k / cols, k % cols)).unzip()
    }

    #[test]
    fn user_arrays_name_the_array_node_and_axis_mistakes() {
        let (ni, nj) = (20, 4);
        // i downstream along +x, j from the left bank (y = 5) to the right (y = -5)
        let good = |i: usize, j: usize| (5.0 * i as f64, 5.0 - 2.5 * j as f64);
        let (x, y) = nodes(ni + 1, nj + 1, good);
        let z = vec![0.0; x.len()];
        assert!(Grid::from_node_arrays(ni, nj, x.clone(), y.clone(), z.clone()).is_ok());
        let mut zn = z.clone();
        zn[2 * (nj + 1) + 3] = f64::NAN;
        let e = Grid::from_node_arrays(ni, nj, x.clone(), y.clone(), zn).unwrap_err();
        assert!(
            matches!(&e, Error::InvalidArgument { name, value, .. } if name == "z_b" && value == "NaN at node (i=2, j=3)"),
            "{e}"
        );
        // j from the right bank
        let (xf, yf) = nodes(ni + 1, nj + 1, |i, j| good(i, nj - j));
        let e = Grid::from_node_arrays(ni, nj, xf, yf, z.clone()).unwrap_err();
        assert!(e.to_string().contains("j runs from the right bank"), "{e}");
        // numpy.meshgrid(x, y) with indexing="xy": rows along y, columns along x
        let (xt, yt) = nodes(nj + 1, ni + 1, |r, c| good(c, r));
        let e = Grid::from_node_arrays(nj, ni, xt, yt, z.clone()).unwrap_err();
        assert!(
            e.to_string().contains("transposed") && e.to_string().contains("indexing=\"ij\""),
            "{e}"
        );
        // a real fold is still a fold
        let (mut xk, yk) = (x.clone(), y.clone());
        xk[5 * (nj + 1) + 2] += 20.0;
        let e = Grid::from_node_arrays(ni, nj, xk, yk, z).unwrap_err();
        assert!(e.to_string().contains("folds"), "{e}");
    }

    #[test]
    fn tight_meander_folds_and_is_reported() {
        let planform = Planform::Meander {
            theta0_rad: 110f64.to_radians(),
            wavelength_m: 60.0,
            bends: 2,
        };
        let spec = channel(planform, 0.0, 50.0, (60, 10), 0.0);
        let err = Grid::build(&spec, &BedSpec::default(), 9.81).unwrap_err();
        assert!(err.to_string().contains("folds"), "{err}");
    }

    #[test]
    fn locate_finds_cell_centroids() {
        let g = Grid::build(&meander(0.1), &BedSpec::default(), 9.81).unwrap();
        for c in (0..g.n_cells()).step_by(37) {
            let (found, a, b) = g
                .locate(g.metrics.xc[c], g.metrics.yc[c], usize::MAX)
                .unwrap();
            assert_eq!(found, c);
            assert!((0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b));
        }
        assert!(g.locate(-1e4, 0.0, 0).is_none());
    }

    #[test]
    fn channel_to_world_hits_centreline_nodes() {
        let g = Grid::build(&meander(0.0), &BedSpec::default(), 9.81).unwrap();
        let p = g.channel_to_world(g.s_rows[10], 25.0);
        let q = g.node(10, 0);
        assert!((p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9);
    }

    #[test]
    fn kinoshita_curve_is_skewed_and_valid() {
        let planform = Planform::Kinoshita {
            theta0_rad: 110f64.to_radians(),
            wavelength_m: 1000.0,
            bends: 2,
            skewness: 0.03125,
            flatness: 0.00520833,
        };
        let spec = channel(planform, 0.0, 20.0, (200, 8), 0.0);
        let g = Grid::build(&spec, &BedSpec::default(), 9.81).unwrap();
        let cl = g.centreline.as_ref().unwrap();
        // Skewness makes θ(s) asymmetric about the bend apex: θ(λ/4 − a) ≠ θ(λ/4 + a).
        let (a, b) = (cl.theta(250.0 - 100.0), cl.theta(250.0 + 100.0));
        assert!((a - b).abs() > 1e-3, "skewed: {a} vs {b}");
        // Sinuosity of a θ₀ = 110° Kinoshita bend is large: the end is much closer than L.
        let end = g.node(g.ni, g.nj / 2);
        let chord = end[0].hypot(end[1]);
        assert!(
            chord < 0.6 * g.length(),
            "chord {chord} vs length {}",
            g.length()
        );
        assert!(g.metrics.area.iter().all(|&a| a > 0.0));
    }

    #[test]
    fn node_file_round_trip() {
        let dir = std::env::temp_dir().join(format!("driftwood_grid_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("reach.txt");
        let (ni, nj) = (3, 2);
        let mut text = String::from("# a surveyed reach\n3 2\n");
        for i in 0..=ni {
            for j in 0..=nj {
                text += &format!(
                    "{} {} {}\n",
                    10.0 * i as f64,
                    -5.0 * j as f64,
                    1.0 - 0.01 * i as f64
                );
            }
        }
        std::fs::write(&path, &text).unwrap();
        let g = Grid::build(
            &GridSpec::File { path: path.clone() },
            &BedSpec::default(),
            9.81,
        )
        .unwrap();
        assert_eq!((g.ni, g.nj), (3, 2));
        assert!((g.metrics.area[0] - 50.0).abs() < 1e-12);
        // Cell bed = mean of its four nodes: rows 0 and 1 → 0.995.
        assert!((g.z_bed[0] - 0.995).abs() < 1e-12);
        assert!((g.length() - 30.0).abs() < 1e-12);
        // A short file names its problem.
        std::fs::write(&path, "3 2\n0 0 0\n").unwrap();
        let e = Grid::build(
            &GridSpec::File { path: path.clone() },
            &BedSpec::default(),
            9.81,
        )
        .unwrap_err();
        assert!(e.to_string().contains("expected (ni+1)(nj+1) = 12"), "{e}");
        std::fs::write(&path, "3 2\n0 zero 0\n").unwrap();
        let e = Grid::build(&GridSpec::File { path }, &BedSpec::default(), 9.81).unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
    }
}
