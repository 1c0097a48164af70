//! Grids fitted to a real reach: between two bank lines (`kind = "banks"`) or around a
//! centreline with a width (`kind = "centreline"`).
//!
//! 1. **Bank pair.** The two banks are resampled at `SAMPLES + 1` points that correspond:
//!    for bank lines, equal fractions of each bank's arc length (a bend's inner bank is
//!    shorter, and the fractions pair its points with the outer bank's across the bend); for
//!    a centreline C(s) with width w(s) and left normal N(s) (the tangent averaged over half
//!    a width, so that a polyline's corners are rounded), L = C + w/2 N and R = C − w/2 N.
//! 2. **Stations.** The channel's s is the arc length of the midline (L + R)/2. Node rows sit
//!    at s_i, uniform or clustered around stations ([`super::stretching`]); node columns at
//!    fractions f_j of the way from the left bank to the right, uniform or clustered around
//!    offsets n of the mean width W̄ (f = (W̄/2 − n)/W̄).
//! 3. **Transfinite interpolation.** The four boundaries are the banks (j = 0, nj) and the two
//!    straight end sections (i = 0, ni) through the same fractions f_j; with straight ends the
//!    transfinite interpolation is P(i, j) = (1 − f_j) L(s_i) + f_j R(s_i).
//! 4. **Elliptic smoothing** (Thompson, Thames & Mastin 1974): Gauss–Seidel sweeps of
//!    α (r_ξξ + φ r_ξ) − 2β r_ξη + γ (r_ηη + ψ r_η) = 0, α = |r_η|², β = r_ξ·r_η, γ = |r_ξ|²,
//!    with the control functions of Thomas & Middlecoff (1980): φ = −r_ξ·r_ξξ / |r_ξ|² from
//!    the node spacing of each bank, blended across, and ψ likewise from the end sections, so
//!    that the smoothed grid keeps the clustering of its boundaries. The banks and end
//!    sections stay; the node inside each bank node (i, 1) or (i, nj − 1) is kept on the
//!    bank's normal there, so that the grid lines meet the banks at right angles. The sweeps
//!    stop when no node moves more than 10⁻⁶ of the smallest cell side, or after
//!    `smoothing_iterations`.
//!
//! Before 2., the bank points are re-paired along the normals of their midline (tangent over
//! half a width), so that the cross lines are radial in a bend: pairing by arc-length
//! fractions alone skews them where one bank is longer than the other. Within one width of
//! each end the pairing blends smoothly back to the end sections the bank lines give. Keeping the bank
//! nodes fixed (rather than sliding them) keeps the cells where the scene asks for them: a
//! Winslow grid with free bank nodes drifts towards the narrow end of a widening reach.
//!
//! The result is a node array like a node file's; `Grid` computes the metrics and rejects a
//! folded cell. Bank lines that cross, run in opposite directions, or are swapped are errors
//! that name the files.
use super::generators::{nodes_from_arrays, Clustering, GeneratedNodes};
use super::polyline::{arc_length, first_crossing, resample, Polyline};
use crate::error::{Error, Result};

/// Points each bank is resampled to (the bank nodes slide along this fine polyline).
const SAMPLES: usize = 4096;
/// Sweeps stop when no node moves more than this fraction of the smallest cell side.
const TOLERANCE: f64 = 1e-6;

/// The width of a centreline channel.
#[derive(Clone, Debug, PartialEq)]
pub enum Width {
    /// The same width everywhere [m].
    Constant(f64),
    /// `[station_m, width_m]` rows, s along the centreline, linear in between, constant
    /// beyond the first and last.
    PerStation(Vec<[f64; 2]>),
}

/// Where the banks come from.
#[derive(Clone, Debug, PartialEq)]
pub enum BankLines {
    Banks { left: Polyline, right: Polyline },
    Centreline { line: Polyline, width: Width },
}

/// How many cells.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CellCount {
    Counts {
        along: usize,
        across: usize,
    },
    /// A target cell side [m]: cells along = ⌈length / size⌉, across = max(1, round(W̄ / size)).
    Size(f64),
}

/// A grid fitted to bank lines or a centreline (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct FittedSpec {
    pub lines: BankLines,
    pub cells: CellCount,
    pub clustering: Clustering,
    /// Most elliptic smoothing sweeps; 0 keeps the transfinite interpolation.
    pub smoothing_iterations: usize,
}

fn file_error(source: &str, message: String) -> Error {
    Error::SceneSyntax {
        file: source.to_string(),
        line: 0,
        message,
    }
}

/// The two banks resampled to corresponding points, left first.
pub(crate) fn bank_pair(lines: &BankLines) -> Result<(Vec<[f64; 2]>, Vec<[f64; 2]>)> {
    match lines {
        BankLines::Banks { left, right } => {
            if let Some((a, b, p)) = first_crossing(&left.points, &right.points) {
                return Err(file_error(
                    &left.source,
                    format!(
                        "the left bank crosses the right bank ({}): left segment {} crosses right segment {} at ({:.3}, {:.3})",
                        right.source,
                        a + 1,
                        b + 1,
                        p[0],
                        p[1]
                    ),
                ));
            }
            let (l, r) = (&left.points, &right.points);
            let d = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
            let (l0, ln, r0, rn) = (l[0], l[l.len() - 1], r[0], r[r.len() - 1]);
            if d(l0, r0) + d(ln, rn) > d(l0, rn) + d(ln, r0) {
                return Err(file_error(
                    &left.source,
                    format!(
                        "the left bank runs from ({:.1}, {:.1}) to ({:.1}, {:.1}) and the right bank ({}) the other way: give both from upstream to downstream",
                        l0[0], l0[1], ln[0], ln[1], right.source
                    ),
                ));
            }
            // Left bank downstream, then the right bank upstream: clockwise when the left
            // bank is on the left looking downstream.
            let ring: Vec<[f64; 2]> = l.iter().chain(r.iter().rev()).copied().collect();
            let mut area2 = 0.0;
            for k in 0..ring.len() {
                let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
                area2 += a[0] * b[1] - b[0] * a[1];
            }
            if area2 > 0.0 {
                return Err(file_error(
                    &left.source,
                    format!(
                        "the left bank lies to the right of the right bank ({}) looking downstream (from the first vertex to the last): swap the two files",
                        right.source
                    ),
                ));
            }
            if let Some((_, _, p)) = outline_crossing(l, r) {
                return Err(file_error(
                    &left.source,
                    format!(
                        "the channel's outline (the left bank, the downstream section, the right bank ({}) and the upstream section) crosses itself at ({:.3}, {:.3}): the reach comes back onto itself",
                        right.source, p[0], p[1]
                    ),
                ));
            }
            Ok((resample(l, SAMPLES), resample(r, SAMPLES)))
        }
        BankLines::Centreline { line, width } => {
            let c = resample(&line.points, SAMPLES);
            let s = arc_length(&c);
            let total = s[SAMPLES];
            let width_at = |t: f64| match width {
                Width::Constant(w) => *w,
                Width::PerStation(rows) => {
                    let k = rows.partition_point(|r| r[0] <= t);
                    if k == 0 {
                        rows[0][1]
                    } else if k == rows.len() {
                        rows[k - 1][1]
                    } else {
                        let (a, b) = (rows[k - 1], rows[k]);
                        a[1] + (b[1] - a[1]) * (t - a[0]) / (b[0] - a[0])
                    }
                }
            };
            let ds = total / SAMPLES as f64;
            let mut left = Vec::with_capacity(SAMPLES + 1);
            let mut right = Vec::with_capacity(SAMPLES + 1);
            for k in 0..=SAMPLES {
                let w = width_at(s[k]);
                // The tangent over half a width either side: rounds the polyline's corners.
                let half = ((0.5 * w / ds).ceil() as usize).max(1);
                let (a, b) = (k.saturating_sub(half), (k + half).min(SAMPLES));
                let (tx, ty) = (c[b][0] - c[a][0], c[b][1] - c[a][1]);
                let l = tx.hypot(ty);
                let nrm = [-ty / l, tx / l];
                left.push([c[k][0] + 0.5 * w * nrm[0], c[k][1] + 0.5 * w * nrm[1]]);
                right.push([c[k][0] - 0.5 * w * nrm[0], c[k][1] - 0.5 * w * nrm[1]]);
            }
            if let Some((a, b, p)) = outline_crossing(&left, &right) {
                let station = |k: usize| {
                    s[if k < SAMPLES {
                        k
                    } else {
                        (2 * SAMPLES + 1).saturating_sub(k).min(SAMPLES)
                    }]
                };
                return Err(file_error(
                    &line.source,
                    format!(
                        "the channel's outline, half a width either side of the centreline, crosses itself near s = {:.1} m and s = {:.1} m at ({:.3}, {:.3}): a bend there is tighter than half the width, or the reach comes back onto itself; smooth the centreline or narrow the channel",
                        station(a), station(b), p[0], p[1]
                    ),
                ));
            }
            Ok((left, right))
        }
    }
}

/// A crossing of the closed outline: the left bank downstream, the downstream section, the
/// right bank upstream and the upstream section (segment indices in that ring).
fn outline_crossing(left: &[[f64; 2]], right: &[[f64; 2]]) -> Option<(usize, usize, [f64; 2])> {
    let mut ring: Vec<[f64; 2]> = left.iter().chain(right.iter().rev()).copied().collect();
    ring.push(left[0]);
    first_crossing(&ring, &ring)
}

/// Fractional index of `v` in the increasing table `t`.
fn fractional(t: &[f64], v: f64) -> f64 {
    let n = t.len() - 1;
    let k = t.partition_point(|&x| x <= v).clamp(1, n) - 1;
    let d = t[k + 1] - t[k];
    k as f64
        + if d > 0.0 {
            ((v - t[k]) / d).clamp(0.0, 1.0)
        } else {
            0.0
        }
}

fn at(p: &[[f64; 2]], u: f64) -> [f64; 2] {
    let n = p.len() - 1;
    let k = (u.floor() as usize).min(n - 1);
    let f = u - k as f64;
    [
        p[k][0] + f * (p[k + 1][0] - p[k][0]),
        p[k][1] + f * (p[k + 1][1] - p[k][1]),
    ]
}

impl FittedSpec {
    /// Cell counts (along, across) and the channel length and mean width [m].
    pub(crate) fn counts(&self) -> Result<(usize, usize, f64, f64)> {
        let (l, r) = bank_pair(&self.lines)?;
        let mid: Vec<[f64; 2]> = l
            .iter()
            .zip(&r)
            .map(|(a, b)| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])])
            .collect();
        let length = arc_length(&mid)[SAMPLES];
        let width = l
            .iter()
            .zip(&r)
            .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
            .sum::<f64>()
            / (SAMPLES + 1) as f64;
        let (ni, nj) = match self.cells {
            CellCount::Counts { along, across } => (along, across),
            CellCount::Size(h) => (
                (length / h).ceil().max(1.0) as usize,
                (width / h).round().max(1.0) as usize,
            ),
        };
        Ok((ni, nj, length, width))
    }

    /// The nodes of the fitted grid.
    pub(crate) fn generate(&self) -> Result<GeneratedNodes> {
        let (ni, nj, length, width) = self.counts()?;
        let (left, right) = bank_pair(&self.lines)?;
        let (left, right) = pair_along_normals(&left, &right);
        let mid: Vec<[f64; 2]> = left
            .iter()
            .zip(&right)
            .map(|(a, b)| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])])
            .collect();
        let s_mid = arc_length(&mid);
        let s_rows: Vec<f64> = match &self.clustering.along {
            None => (0..=ni).map(|i| length * i as f64 / ni as f64).collect(),
            Some(st) => st.nodes(0.0, length, ni, "grid.cluster_along")?,
        };
        let f_cols: Vec<f64> = match &self.clustering.across {
            None => (0..=nj).map(|j| j as f64 / nj as f64).collect(),
            Some(st) => {
                let p = st.nodes(-0.5 * width, 0.5 * width, nj, "grid.cluster_across")?;
                p.iter().rev().map(|n| (0.5 * width - n) / width).collect()
            }
        };
        let u_rows: Vec<f64> = s_rows.iter().map(|&s| fractional(&s_mid, s)).collect();
        let nn = nj + 1;
        let mut x = vec![0.0; (ni + 1) * nn];
        let mut y = vec![0.0; (ni + 1) * nn];
        for i in 0..=ni {
            let (a, b) = (at(&left, u_rows[i]), at(&right, u_rows[i]));
            for (j, &f) in f_cols.iter().enumerate() {
                x[i * nn + j] = (1.0 - f) * a[0] + f * b[0];
                y[i * nn + j] = (1.0 - f) * a[1] + f * b[1];
            }
        }
        smooth(ni, nj, &mut x, &mut y, self.smoothing_iterations);
        Ok(nodes_from_arrays(ni, nj, x, y, None))
    }
}

/// Where the line p + λ d (λ of sign `side`) first meets `line`, searched within `window`
/// segments of `hint`: the fractional index on `line`.
fn hit(
    line: &[[f64; 2]],
    p: [f64; 2],
    d: [f64; 2],
    side: f64,
    hint: usize,
    window: usize,
) -> Option<f64> {
    let lo = hint.saturating_sub(window);
    let hi = (hint + window).min(line.len() - 1);
    let mut best: Option<(f64, f64)> = None;
    for k in lo..hi {
        let (a, b) = (line[k], line[k + 1]);
        let e = [b[0] - a[0], b[1] - a[1]];
        let den = d[0] * e[1] - d[1] * e[0];
        if den == 0.0 {
            continue;
        }
        let ap = [a[0] - p[0], a[1] - p[1]];
        let lambda = (ap[0] * e[1] - ap[1] * e[0]) / den;
        let t = (ap[0] * d[1] - ap[1] * d[0]) / den;
        if (0.0..=1.0).contains(&t)
            && lambda * side > 0.0
            && best.is_none_or(|b| lambda.abs() < b.0)
        {
            best = Some((lambda.abs(), k as f64 + t));
        }
    }
    best.map(|b| b.1)
}

/// Re-pairs the bank points along the normals of their midline, so that the lines from one
/// bank to the other cross the channel at right angles (radially in a bend, where pairing by
/// arc-length fractions skews them). Within a width of each end the pairing blends back to
/// the given end sections; it stays monotone.
fn pair_along_normals(left: &[[f64; 2]], right: &[[f64; 2]]) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let m = left.len() - 1;
    let mid: Vec<[f64; 2]> = left
        .iter()
        .zip(right)
        .map(|(a, b)| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])])
        .collect();
    let s = arc_length(&mid);
    let ds = s[m] / m as f64;
    let (mut ul, mut ur) = (vec![0.0; m + 1], vec![0.0; m + 1]);
    let window = m / 8 + 2;
    for k in 0..=m {
        let w = (left[k][0] - right[k][0]).hypot(left[k][1] - right[k][1]);
        let half = ((0.5 * w / ds.max(1e-12)).ceil() as usize).max(1);
        let (a, b) = (k.saturating_sub(half), (k + half).min(m));
        let (tx, ty) = (mid[b][0] - mid[a][0], mid[b][1] - mid[a][1]);
        let l = tx.hypot(ty);
        let n = [-ty / l, tx / l];
        let found_l = hit(left, mid[k], n, 1.0, k, window).unwrap_or(k as f64);
        let found_r = hit(right, mid[k], n, -1.0, k, window).unwrap_or(k as f64);
        // Within a width of the ends, blend to the given end sections (smoothly: a cut
        // across one end would crowd the bank nodes there).
        let ramp = (s[k].min(s[m] - s[k]) / w).clamp(0.0, 1.0);
        let blend = ramp * ramp * (3.0 - 2.0 * ramp);
        let (found_l, found_r) = (
            k as f64 + blend * (found_l - k as f64),
            k as f64 + blend * (found_r - k as f64),
        );
        (ul[k], ur[k]) = if k == 0 {
            (0.0, 0.0)
        } else {
            (found_l.max(ul[k - 1]), found_r.max(ur[k - 1]))
        };
    }
    (ul[m], ur[m]) = (m as f64, m as f64);
    for k in (0..m).rev() {
        ul[k] = ul[k].min(ul[k + 1]);
        ur[k] = ur[k].min(ur[k + 1]);
    }
    (
        ul.iter().map(|&u| at(left, u)).collect(),
        ur.iter().map(|&u| at(right, u)).collect(),
    )
}

/// Elliptic smoothing of the interior nodes, banks and end sections fixed, the first row
/// inside each bank kept on the bank's normal; returns the sweeps done.
fn smooth(ni: usize, nj: usize, x: &mut [f64], y: &mut [f64], iterations: usize) -> usize {
    if ni < 2 || nj < 2 || iterations == 0 {
        return 0;
    }
    let nn = nj + 1;
    let id = |i: usize, j: usize| i * nn + j;
    // Control functions from the boundary spacing (Thomas & Middlecoff).
    let control = |pm: [f64; 2], p: [f64; 2], pp: [f64; 2]| {
        let d1 = [0.5 * (pp[0] - pm[0]), 0.5 * (pp[1] - pm[1])];
        let d2 = [pp[0] - 2.0 * p[0] + pm[0], pp[1] - 2.0 * p[1] + pm[1]];
        -(d1[0] * d2[0] + d1[1] * d2[1]) / (d1[0] * d1[0] + d1[1] * d1[1])
    };
    let node = |x: &[f64], y: &[f64], i: usize, j: usize| [x[id(i, j)], y[id(i, j)]];
    let mut phi_bank = [vec![0.0; ni + 1], vec![0.0; ni + 1]];
    // Unit normals of the banks at their nodes (into the channel).
    let mut normal = [vec![[0.0; 2]; ni + 1], vec![[0.0; 2]; ni + 1]];
    for i in 1..ni {
        for (b, j) in [(0, 0), (1, nj)] {
            let (pm, p, pp) = (node(x, y, i - 1, j), node(x, y, i, j), node(x, y, i + 1, j));
            phi_bank[b][i] = control(pm, p, pp);
            let (tx, ty) = (pp[0] - pm[0], pp[1] - pm[1]);
            let l = tx.hypot(ty);
            // Into the channel: to the right of the left bank, to the left of the right bank.
            let sign = if b == 0 { 1.0 } else { -1.0 };
            normal[b][i] = [sign * ty / l, -sign * tx / l];
        }
    }
    let mut psi_end = [vec![0.0; nn], vec![0.0; nn]];
    for j in 1..nj {
        for (e, i) in [(0, 0), (1, ni)] {
            psi_end[e][j] = control(node(x, y, i, j - 1), node(x, y, i, j), node(x, y, i, j + 1));
        }
    }
    let mut min_side = f64::INFINITY;
    for i in 0..ni {
        for j in 0..nj {
            let p = node(x, y, i, j);
            for q in [node(x, y, i + 1, j), node(x, y, i, j + 1)] {
                min_side = min_side.min((q[0] - p[0]).hypot(q[1] - p[1]));
            }
        }
    }
    let tol = TOLERANCE * min_side;
    for sweep in 1..=iterations {
        let mut moved: f64 = 0.0;
        for i in 1..ni {
            let fi = i as f64 / ni as f64;
            for j in 1..nj {
                let fj = j as f64 / nj as f64;
                let phi = (1.0 - fj) * phi_bank[0][i] + fj * phi_bank[1][i];
                let psi = (1.0 - fi) * psi_end[0][j] + fi * psi_end[1][j];
                let (e, w, n, s) = (id(i + 1, j), id(i - 1, j), id(i, j + 1), id(i, j - 1));
                let (xxi, yxi) = (0.5 * (x[e] - x[w]), 0.5 * (y[e] - y[w]));
                let (xeta, yeta) = (0.5 * (x[n] - x[s]), 0.5 * (y[n] - y[s]));
                let alpha = xeta * xeta + yeta * yeta;
                let beta = xxi * xeta + yxi * yeta;
                let gamma = xxi * xxi + yxi * yxi;
                let cross = |v: &[f64]| {
                    0.25 * (v[id(i + 1, j + 1)] - v[id(i + 1, j - 1)] - v[id(i - 1, j + 1)]
                        + v[id(i - 1, j - 1)])
                };
                let den = 2.0 * (alpha + gamma);
                let mut nx = (alpha * (x[e] + x[w] + phi * xxi)
                    + gamma * (x[n] + x[s] + psi * xeta)
                    - 2.0 * beta * cross(x))
                    / den;
                let mut ny = (alpha * (y[e] + y[w] + phi * yxi)
                    + gamma * (y[n] + y[s] + psi * yeta)
                    - 2.0 * beta * cross(y))
                    / den;
                // The first row inside a bank leaves it at right angles: onto the normal.
                for (b, jb) in [(0, 0), (1, nj)] {
                    if j.abs_diff(jb) == 1 {
                        let p = node(x, y, i, jb);
                        let nrm = normal[b][i];
                        let d = (nx - p[0]) * nrm[0] + (ny - p[1]) * nrm[1];
                        (nx, ny) = (p[0] + d * nrm[0], p[1] + d * nrm[1]);
                    }
                }
                let k = id(i, j);
                moved = moved.max((nx - x[k]).abs()).max((ny - y[k]).abs());
                x[k] = nx;
                y[k] = ny;
            }
        }
        if moved < tol {
            return sweep;
        }
    }
    iterations
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::quality::GridQuality;
    use crate::grid::stretching::Stretching;

    fn arc(r: f64, n: usize, straight: f64) -> Vec<[f64; 2]> {
        // Straight approach along +x at y = r − R0 ... a 90° left bend about (0, R0) after it.
        let mut p = vec![[-straight, -r]];
        for k in 0..=n {
            let t = std::f64::consts::FRAC_PI_2 * k as f64 / n as f64;
            p.push([r * t.sin(), -r * t.cos()]);
        }
        p.push([r, straight]);
        p
    }

    fn bend(along: usize, across: usize, clustering: Clustering, iterations: usize) -> FittedSpec {
        let line = |points, source: &str| Polyline {
            points,
            values: None,
            source: source.into(),
        };
        // The bend turns left: the left bank is the inner one (radius 40 m, 20 m wide).
        FittedSpec {
            lines: BankLines::Banks {
                left: line(arc(40.0, 90, 30.0), "left.csv"),
                right: line(arc(60.0, 90, 30.0), "right.csv"),
            },
            cells: CellCount::Counts { along, across },
            clustering,
            smoothing_iterations: iterations,
        }
    }

    #[test]
    fn a_bend_between_banks_is_nearly_orthogonal_and_on_its_banks() {
        let spec = bend(80, 10, Clustering::default(), 2000);
        let g = spec.generate().unwrap();
        let q = GridQuality::of(g.ni, g.nj, &g.x, &g.y);
        // A polar grid with this angular step deviates by Δθ/2 ≈ 0.6°; the smoothed grid
        // between the straight reaches and the bend stays within a few degrees (the worst
        // within a width of the inflow, where the pairing blends to the given end section).
        assert!(q.orthogonality_max_deg < 5.0, "{q:?}");
        assert!(q.orthogonality_mean_deg < 2.0, "{q:?}");
        let tfi = bend(80, 10, Clustering::default(), 0).generate().unwrap();
        let q0 = GridQuality::of(tfi.ni, tfi.nj, &tfi.x, &tfi.y);
        assert!(
            q.orthogonality_mean_deg < q0.orthogonality_mean_deg,
            "smoothing makes the grid more orthogonal: {q:?} vs {q0:?}"
        );
        // Bank nodes on the bend stay on the bank circles (to the chord error of 90 segments).
        let nn = g.nj + 1;
        for i in 0..=g.ni {
            for (j, r) in [(0, 40.0), (g.nj, 60.0)] {
                let (px, py) = (g.x[i * nn + j], g.y[i * nn + j]);
                if px > 0.0 && py < 0.0 {
                    let rr = px.hypot(py);
                    assert!((rr - r).abs() < 0.02, "node ({i},{j}) at radius {rr}");
                }
            }
        }
    }

    #[test]
    fn clustering_around_a_station_survives_the_smoothing() {
        let clustering = Clustering {
            along: Some(Stretching {
                stations_m: vec![70.0],
                cell_m: 0.5,
                growth: 1.1,
                uniform_m: 1.0,
            }),
            across: None,
        };
        let g = bend(120, 10, clustering, 2000).generate().unwrap();
        let nn = g.nj + 1;
        let mid = g.nj / 2;
        let k = g.s_rows.partition_point(|&s| s < 70.0);
        let (a, b) = ((k - 1) * nn + mid, k * nn + mid);
        let ds = (g.x[b] - g.x[a]).hypot(g.y[b] - g.y[a]);
        assert!((ds - 0.5).abs() < 0.05, "cell at the station {ds} m");
    }

    #[test]
    fn crossing_swapped_and_tight_banks_are_errors_naming_the_files() {
        let line = |points: Vec<[f64; 2]>, source: &str| Polyline {
            points,
            values: None,
            source: source.into(),
        };
        let spec = |left, right| FittedSpec {
            lines: BankLines::Banks { left, right },
            cells: CellCount::Counts {
                along: 10,
                across: 4,
            },
            clustering: Clustering::default(),
            smoothing_iterations: 10,
        };
        let crossing = spec(
            line(vec![[0.0, 5.0], [100.0, -5.0]], "l.geojson"),
            line(vec![[0.0, -5.0], [100.0, 5.0]], "r.geojson"),
        );
        let e = crossing.generate().unwrap_err().to_string();
        assert!(
            e.contains("l.geojson") && e.contains("r.geojson") && e.contains("crosses"),
            "{e}"
        );
        let swapped = spec(
            line(vec![[0.0, -5.0], [100.0, -5.0]], "l.csv"),
            line(vec![[0.0, 5.0], [100.0, 5.0]], "r.csv"),
        );
        let e = swapped.generate().unwrap_err().to_string();
        assert!(e.contains("l.csv") && e.contains("swap"), "{e}");
        let opposite = spec(
            line(vec![[0.0, 5.0], [100.0, 5.0]], "l.csv"),
            line(vec![[100.0, -5.0], [0.0, -5.0]], "r.csv"),
        );
        let e = opposite.generate().unwrap_err().to_string();
        assert!(e.contains("other way"), "{e}");
        // A hairpin: the two legs 10 m apart, 30 m wide.
        let mut hairpin = vec![[-40.0, 0.0]];
        for k in 0..=20 {
            let t = std::f64::consts::PI * k as f64 / 20.0;
            hairpin.push([5.0 * t.sin(), 5.0 - 5.0 * t.cos()]);
        }
        hairpin.push([-40.0, 10.0]);
        let tight = FittedSpec {
            lines: BankLines::Centreline {
                line: line(hairpin, "centre.csv"),
                width: Width::Constant(30.0),
            },
            ..crossing
        };
        let e = tight.generate().unwrap_err().to_string();
        assert!(
            e.contains("centre.csv") && e.contains("crosses itself"),
            "{e}"
        );
    }

    #[test]
    fn the_example_reach_is_smooth_and_orthogonal() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenes/reach/banks.geojson"
        );
        let read = |w| crate::grid::polyline::read_polyline(std::path::Path::new(path), w).unwrap();
        let spec = FittedSpec {
            lines: BankLines::Banks {
                left: read("left"),
                right: read("right"),
            },
            cells: CellCount::Size(3.0),
            clustering: Clustering {
                along: Some(Stretching {
                    stations_m: vec![420.0],
                    cell_m: 1.0,
                    growth: 1.1,
                    uniform_m: 4.0,
                }),
                across: None,
            },
            smoothing_iterations: 2000,
        };
        let g = spec.generate().unwrap();
        let q = GridQuality::of(g.ni, g.nj, &g.x, &g.y);
        // Measured: max 8.8° (near the inflow), mean 1.4°; growth 1.17 along (the clustering
        // at the bridge asks for 1.1 along the banks; the rows next to them are turned
        // to meet the banks at right angles), 1.04 across.
        assert!(q.orthogonality_mean_deg < 2.0, "{q}");
        assert!(q.orthogonality_max_deg < 12.0, "{q}");
        assert!(
            q.growth_along_max < 1.25 && q.growth_across_max < 1.1,
            "{q}"
        );
    }

    #[test]
    fn a_centreline_with_a_width_gives_that_width() {
        let line = Polyline {
            points: vec![[0.0, 0.0], [200.0, 0.0]],
            values: None,
            source: "c.csv".into(),
        };
        let spec = FittedSpec {
            lines: BankLines::Centreline {
                line,
                width: Width::PerStation(vec![[0.0, 20.0], [200.0, 40.0]]),
            },
            cells: CellCount::Size(5.0),
            clustering: Clustering::default(),
            smoothing_iterations: 200,
        };
        let g = spec.generate().unwrap();
        assert_eq!((g.ni, g.nj), (40, 6));
        let nn = g.nj + 1;
        let w = |i: usize| (g.y[i * nn] - g.y[i * nn + g.nj]).abs();
        assert!((w(0) - 20.0).abs() < 1e-9 && (w(g.ni) - 40.0).abs() < 1e-9);
        assert!((w(g.ni / 2) - 30.0).abs() < 0.1, "{}", w(g.ni / 2));
    }
}
