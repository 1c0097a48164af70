//! Grid generators: straight channel, sine-generated meander, Kinoshita curve, file.
//!
//! A generated channel is a centreline (x(s), y(s), θ(s)) with nodes placed at
//! P(s_i, n_j) = C(s_i) + n_j N(s_i), N = (−sin θ, cos θ) the left normal, s_i along the
//! centreline and n_j from +W/2 (left bank, j = 0) to −W/2 (right bank, j = nj), both uniform
//! unless the scene clusters them around stations ([`super::stretching`]).
//!
//! - sine-generated curve (Langbein & Leopold 1966): θ(s) = θ₀ sin(2πs/λ);
//! - Kinoshita curve (Kinoshita 1961; Parker et al. 1983):
//!   θ(s) = θ₀ sin(ks) + θ₀³ (J_s cos 3ks − J_f sin 3ks), k = 2π/λ, J_s skewness, J_f flatness.
//!
//! The curved part covers `bends` half-wavelengths; optional straight reaches before and after
//! it keep the inflow and outflow boundaries away from the bends.
//!
//! File format (`kind = "file"`): plain text, `#` starts a comment; the first data line is
//! `ni nj`; then (ni+1)(nj+1) lines `x y z_b` of the nodes, i-major (for i in 0..=ni, for j in
//! 0..=nj), i downstream and j from the left to the right bank, in metres. Cell bed elevations
//! are the mean of their four nodes.
use super::stretching::Stretching;
use crate::error::{Error, Result};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// The planform of the channel.
#[derive(Clone, Debug, PartialEq)]
pub enum Planform {
    Straight,
    /// θ(s) = θ₀ sin(2πs/λ) over `bends` half-wavelengths.
    Meander {
        theta0_rad: f64,
        wavelength_m: f64,
        bends: usize,
    },
    /// Kinoshita curve with skewness J_s and flatness J_f.
    Kinoshita {
        theta0_rad: f64,
        wavelength_m: f64,
        bends: usize,
        skewness: f64,
        flatness: f64,
    },
}

/// How to make a grid.
#[derive(Clone, Debug, PartialEq)]
pub enum GridSpec {
    Channel {
        planform: Planform,
        /// Centreline length of the straight reaches upstream and downstream of the bends [m];
        /// for `Straight`, `straight_in_m` is the whole length.
        straight_in_m: f64,
        straight_out_m: f64,
        width_m: f64,
        cells_along: usize,
        cells_across: usize,
        /// Interior-node distortion amplitude as a fraction of the cell size (0 = none); used to
        /// prove that uniform states and lakes at rest survive a distorted grid.
        distortion: f64,
        /// World position of the upstream end of the centreline [m].
        origin_m: [f64; 2],
        /// Node clustering along s and across n ([`Stretching`]); uniform nodes when absent.
        clustering: Clustering,
    },
    File {
        path: PathBuf,
    },
    /// Fitted to bank lines or a centreline ([`super::fitted`]).
    Fitted(super::fitted::FittedSpec),
    /// The grid of an iRIC / Nays2DH CGNS file ([`super::cgns`]).
    Cgns {
        path: PathBuf,
    },
}

/// Node clustering of a generated channel: along the centreline (s) and across it (n).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Clustering {
    pub along: Option<Stretching>,
    pub across: Option<Stretching>,
}

/// The centreline of a generated channel.
#[derive(Clone, Debug)]
pub struct Centreline {
    pub planform: Planform,
    pub straight_in_m: f64,
    pub curved_m: f64,
    pub straight_out_m: f64,
}

impl Centreline {
    pub(crate) fn length(&self) -> f64 {
        self.straight_in_m + self.curved_m + self.straight_out_m
    }

    /// Direction θ(s) [rad] of the centreline.
    pub(crate) fn theta(&self, s: f64) -> f64 {
        let sc = s - self.straight_in_m;
        if sc <= 0.0 || sc >= self.curved_m {
            return 0.0;
        }
        match self.planform {
            Planform::Straight => 0.0,
            Planform::Meander {
                theta0_rad,
                wavelength_m,
                ..
            } => theta0_rad * (2.0 * PI * sc / wavelength_m).sin(),
            Planform::Kinoshita {
                theta0_rad,
                wavelength_m,
                skewness,
                flatness,
                ..
            } => {
                let k = 2.0 * PI / wavelength_m;
                theta0_rad * (k * sc).sin()
                    + theta0_rad.powi(3)
                        * (skewness * (3.0 * k * sc).cos() - flatness * (3.0 * k * sc).sin())
            }
        }
    }

    /// Curvature dθ/ds [1/m] (central difference of θ; exact enough for the bar shape).
    pub(crate) fn curvature(&self, s: f64) -> f64 {
        let ds = 1e-3 * self.length().max(1.0) / 1000.0;
        (self.theta(s + ds) - self.theta(s - ds)) / (2.0 * ds)
    }

    /// Centreline points (x, y, θ) at `s` values, by Gauss–Legendre integration of
    /// (cos θ, sin θ) between consecutive stations (3 points each, 8 sub-intervals).
    pub(crate) fn trace(&self, stations: &[f64]) -> Vec<[f64; 3]> {
        let gl = [
            (-0.774_596_669_241_483_4, 5.0 / 9.0),
            (0.0, 8.0 / 9.0),
            (0.774_596_669_241_483_4, 5.0 / 9.0),
        ];
        let mut out = Vec::with_capacity(stations.len());
        let (mut x, mut y, mut s_prev) = (0.0, 0.0, stations.first().copied().unwrap_or(0.0));
        for &s in stations {
            let sub = 8;
            let h = (s - s_prev) / sub as f64;
            for k in 0..sub {
                let a = s_prev + k as f64 * h;
                for (xi, w) in gl {
                    let t = self.theta(a + 0.5 * h * (1.0 + xi));
                    x += 0.5 * h * w * t.cos();
                    y += 0.5 * h * w * t.sin();
                }
            }
            s_prev = s;
            out.push([x, y, self.theta(s)]);
        }
        out
    }
}

/// Nodes and channel coordinates produced by a generator.
#[derive(Debug)]
pub struct GeneratedNodes {
    pub ni: usize,
    pub nj: usize,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Node bed elevations when the source gives them (files).
    pub z_nodes: Option<Vec<f64>>,
    /// Manning n [s m^-1/3] of each cell when the source gives it (a CGNS file's roughness).
    pub manning_n_cells: Option<Vec<f64>>,
    /// Centreline distance of each node row i [m] ((ni+1) values).
    pub s_rows: Vec<f64>,
    /// Signed offset from the centreline of each node column j [m] ((nj+1) values, + = left).
    pub n_cols: Vec<f64>,
    pub centreline: Option<Centreline>,
}

fn positive(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::arg(key, v, "a finite number > 0"))
    }
}

impl GridSpec {
    /// Generates the node coordinates. Errors name the offending parameter.
    pub(crate) fn generate(&self) -> Result<GeneratedNodes> {
        match self {
            GridSpec::Channel {
                planform,
                straight_in_m,
                straight_out_m,
                width_m,
                cells_along,
                cells_across,
                distortion,
                origin_m,
                clustering,
            } => {
                positive("grid.width_m", *width_m)?;
                if *cells_along < 1 || *cells_across < 1 {
                    return Err(Error::arg(
                        "grid.cells_along/cells_across",
                        format!("{cells_along}/{cells_across}"),
                        "at least 1 cell each",
                    ));
                }
                if !(straight_in_m.is_finite() && *straight_in_m >= 0.0) {
                    return Err(Error::arg(
                        "grid.straight_in_m",
                        straight_in_m,
                        "a finite length ≥ 0",
                    ));
                }
                if !(straight_out_m.is_finite() && *straight_out_m >= 0.0) {
                    return Err(Error::arg(
                        "grid.straight_out_m",
                        straight_out_m,
                        "a finite length ≥ 0",
                    ));
                }
                if !(distortion.is_finite() && (0.0..0.4).contains(distortion)) {
                    return Err(Error::arg(
                        "grid.distortion",
                        distortion,
                        "a fraction of the cell size in [0, 0.4)",
                    ));
                }
                let curved_m = match *planform {
                    Planform::Straight => 0.0,
                    Planform::Meander {
                        theta0_rad,
                        wavelength_m,
                        bends,
                    }
                    | Planform::Kinoshita {
                        theta0_rad,
                        wavelength_m,
                        bends,
                        ..
                    } => {
                        positive("grid.wavelength_m", wavelength_m)?;
                        if !(theta0_rad.is_finite() && theta0_rad.abs() < PI / 2.0 + 0.6) {
                            return Err(Error::arg(
                                "grid.theta0_deg",
                                theta0_rad.to_degrees(),
                                "a finite angle below about 125°",
                            ));
                        }
                        if bends == 0 {
                            return Err(Error::arg("grid.bends", 0, "at least 1 bend"));
                        }
                        bends as f64 * wavelength_m / 2.0
                    }
                };
                let cl = Centreline {
                    planform: planform.clone(),
                    straight_in_m: *straight_in_m,
                    curved_m,
                    straight_out_m: *straight_out_m,
                };
                let length = cl.length();
                positive("grid.length_m", length)?;
                let (ni, nj) = (*cells_along, *cells_across);
                let s_rows: Vec<f64> = match &clustering.along {
                    None => (0..=ni).map(|i| length * i as f64 / ni as f64).collect(),
                    Some(st) => st.nodes(0.0, length, ni, "grid.cluster_along")?,
                };
                let n_cols: Vec<f64> = match &clustering.across {
                    None => (0..=nj)
                        .map(|j| width_m * (0.5 - j as f64 / nj as f64))
                        .collect(),
                    // Stretched positions increase from the right bank; n_cols runs from the
                    // left bank (j = 0) to the right.
                    Some(st) => {
                        let mut p =
                            st.nodes(-0.5 * width_m, 0.5 * width_m, nj, "grid.cluster_across")?;
                        p.reverse();
                        p
                    }
                };
                let line = cl.trace(&s_rows);
                let (mut x, mut y) = (
                    vec![0.0; (ni + 1) * (nj + 1)],
                    vec![0.0; (ni + 1) * (nj + 1)],
                );
                let (ds, dn) = (length / ni as f64, width_m / nj as f64);
                for i in 0..=ni {
                    let [cx, cy, th] = line[i];
                    for j in 0..=nj {
                        let (mut s_off, mut n) = (0.0, n_cols[j]);
                        if *distortion > 0.0 && i > 0 && i < ni && j > 0 && j < nj {
                            // Smooth but strongly non-orthogonal: a sheared, wavy grid.
                            let (fi, fj) = (i as f64 / ni as f64, j as f64 / nj as f64);
                            s_off = distortion
                                * ds
                                * (2.0 * PI * 3.0 * fj).sin()
                                * (PI * fi * 5.0).cos();
                            n += distortion
                                * dn
                                * (2.0 * PI * 4.0 * fi).sin()
                                * (PI * fj * 3.0).sin();
                        }
                        // Along-channel offset: move along the tangent (small, keeps cells convex).
                        let k = i * (nj + 1) + j;
                        x[k] = origin_m[0] + cx - n * th.sin() + s_off * th.cos();
                        y[k] = origin_m[1] + cy + n * th.cos() + s_off * th.sin();
                    }
                }
                Ok(GeneratedNodes {
                    ni,
                    nj,
                    x,
                    y,
                    z_nodes: None,
                    manning_n_cells: None,
                    s_rows,
                    n_cols,
                    centreline: Some(cl),
                })
            }
            GridSpec::File { path } => read_grid_file(path),
            GridSpec::Fitted(f) => f.generate(),
            GridSpec::Cgns { path } => super::cgns::read_cgns(path),
        }
    }
}

/// The `ni nj` header of a node file, read without reading the nodes (so that the size of
/// the grid is checked before anything of that size is allocated). Errors name the file and
/// line.
pub(crate) fn read_grid_header(path: &Path) -> Result<(usize, usize)> {
    use std::io::BufRead;
    let file = std::fs::File::open(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let reader = std::io::BufReader::new(file);
    for (k, line) in reader.lines().enumerate() {
        let line = line.map_err(|e| Error::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let l = line.split('#').next().unwrap_or("").trim();
        if !l.is_empty() {
            return parse_header(path, k + 1, l);
        }
        if k > 1_000_000 {
            break;
        }
    }
    Err(Error::SceneSyntax {
        file: path.display().to_string(),
        line: 1,
        message: "empty grid file; expected a first line `ni nj`".into(),
    })
}

fn parse_header(path: &Path, line: usize, header: &str) -> Result<(usize, usize)> {
    let bad = |message: String| Error::SceneSyntax {
        file: path.display().to_string(),
        line,
        message,
    };
    let dims: Vec<usize> = header
        .split_whitespace()
        .map(|t| t.parse::<usize>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| {
            bad(format!(
                "expected `ni nj` (two whole numbers), found `{header}`"
            ))
        })?;
    if dims.len() != 2 || dims[0] == 0 || dims[1] == 0 {
        return Err(bad(format!(
            "expected `ni nj` (two whole numbers ≥ 1), found `{header}`"
        )));
    }
    let max = crate::scene::limits::MAX_CELLS_PER_DIRECTION;
    if dims[0] > max
        || dims[1] > max
        || (dims[0] as f64) * (dims[1] as f64) > crate::scene::limits::MAX_CELLS as f64
    {
        return Err(bad(format!(
            "`ni nj` = `{header}`: at most {max} cells in either direction and {} in all",
            crate::scene::limits::MAX_CELLS
        )));
    }
    Ok((dims[0], dims[1]))
}

/// Reads the node file described in the module docs. Errors name the file, the line and,
/// for a node line, the node (i, j) and the quantity (x, y or z_b).
pub fn read_grid_file(path: &Path) -> Result<GeneratedNodes> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let bad = |line: usize, message: String| Error::SceneSyntax {
        file: path.display().to_string(),
        line,
        message,
    };
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty());
    let (hl, header) = rows
        .next()
        .ok_or_else(|| bad(1, "empty grid file; expected a first line `ni nj`".into()))?;
    let (ni, nj) = parse_header(path, hl, header)?;
    let nn = (ni + 1) * (nj + 1);
    // Never more than the file has lines: the header alone does not size an allocation.
    let cap = nn.min(text.len() / 6 + 1);
    let (mut x, mut y, mut z) = (
        Vec::with_capacity(cap),
        Vec::with_capacity(cap),
        Vec::with_capacity(cap),
    );
    let limit = crate::scene::limits::MAX_COORDINATE_M;
    for (ln, l) in rows {
        let k = x.len();
        let node = format!("node (i={}, j={})", k / (nj + 1), k % (nj + 1));
        if k >= nn {
            return Err(bad(
                ln,
                format!("more node lines than (ni+1)(nj+1) = {nn} for ni = {ni}, nj = {nj}"),
            ));
        }
        let fields: Vec<&str> = l.split_whitespace().collect();
        if fields.len() != 3 {
            return Err(bad(
                ln,
                format!("{node}: expected `x y z_b` (three numbers), found `{l}`"),
            ));
        }
        let mut v = [0.0; 3];
        for (q, (name, t)) in ["x", "y", "z_b"].iter().zip(&fields).enumerate() {
            v[q] = match t.parse::<f64>() {
                Ok(a) if a.is_finite() && a.abs() <= limit => a,
                _ => {
                    return Err(bad(
                        ln,
                        format!("{node}: {name} = `{t}`: a finite number within ±{limit:e} m"),
                    ))
                }
            };
        }
        x.push(v[0]);
        y.push(v[1]);
        z.push(v[2]);
    }
    if x.len() != nn {
        return Err(bad(
            hl,
            format!(
                "{} node lines for ni = {ni}, nj = {nj}; expected (ni+1)(nj+1) = {nn} (the first missing is node (i={}, j={}))",
                x.len(),
                x.len() / (nj + 1),
                x.len() % (nj + 1)
            ),
        ));
    }
    Ok(nodes_from_arrays(ni, nj, x, y, Some(z)))
}

/// Channel coordinates for user-supplied nodes: s along the middle node column, n from the
/// mean spacing across (exact for generated grids, an approximation for any other).
pub(crate) fn nodes_from_arrays(
    ni: usize,
    nj: usize,
    x: Vec<f64>,
    y: Vec<f64>,
    z_nodes: Option<Vec<f64>>,
) -> GeneratedNodes {
    let nn = nj + 1;
    let mid = nj / 2;
    let mut s_rows = vec![0.0; ni + 1];
    for i in 1..=ni {
        let (a, b) = ((i - 1) * nn + mid, i * nn + mid);
        s_rows[i] = s_rows[i - 1] + (x[b] - x[a]).hypot(y[b] - y[a]);
    }
    let mut width = 0.0;
    for i in 0..=ni {
        let (a, b) = (i * nn, i * nn + nj);
        width += (x[b] - x[a]).hypot(y[b] - y[a]);
    }
    width /= (ni + 1) as f64;
    let n_cols = (0..=nj)
        .map(|j| width * (0.5 - j as f64 / nj as f64))
        .collect();
    GeneratedNodes {
        ni,
        nj,
        x,
        y,
        z_nodes,
        manning_n_cells: None,
        s_rows,
        n_cols,
        centreline: None,
    }
}
