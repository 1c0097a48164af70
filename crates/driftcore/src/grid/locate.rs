//! Point location on the curvilinear grid, and interpolation of cell-centred fields.
//!
//! A point is located by inverting the bilinear map of a cell, (a, b) ∈ [0,1]² → x, with
//! Newton's method. The search tries the hint cell and its eight neighbours first (elements
//! move less than a cell per DEM sub-step), then the cells listed in a uniform bin grid laid
//! over the cells' bounding boxes, so a lookup without a hint is O(1) on average too.
//!
//! [`Locator::locate_from`] is the fast path of the DEM, which samples the flow at every
//! element and sub-step while an element moves ~10⁻⁴ m per sub-step on cells of metres: it
//! starts Newton from the element's last cell *and* local coordinates, with the cell's
//! bilinear map stored as coefficients (`p = p₀₀ + a e + b f + a b g`, one cache line per
//! cell), and stops once a Newton step is below 10⁻⁹ (the remaining error is then of the
//! order of the step squared, below round-off): two steps in the usual case instead of four
//! to six from the cell centre. A point that is not in the last cell goes through
//! [`Locator::locate`], so the cell chosen is the same as without the start coordinates.
use super::curvilinear::Grid;

/// Local coordinates within this margin outside [0, 1] still count as inside the cell.
const INSIDE_EPS: f64 = 1e-9;
/// The fast path stops when both components of a Newton step are below this.
const FAST_STEP_TOL: f64 = 1e-9;
/// Newton steps the fast path tries before handing over to the full search.
const FAST_MAX_STEPS: usize = 4;
/// Points [`Locator::locate_from_many`] takes at once.
pub(crate) const LOCATE_BATCH: usize = 8;

#[derive(Clone, Debug)]
pub(crate) struct Locator {
    x0: f64,
    y0: f64,
    bin: f64,
    nbx: usize,
    nby: usize,
    /// CSR lists of the cells whose bounding box overlaps each bin.
    start: Vec<u32>,
    cells: Vec<u32>,
    /// Bilinear map of each cell, `p(a, b) = p₀₀ + a e + b f + a b g`:
    /// [x₀₀, y₀₀, e_x, e_y, f_x, f_y, g_x, g_y].
    quads: Vec<[f64; 8]>,
    /// Corners of each cell as [`Locator::room`] measures them, p₀₀, p₁₀, p₁₁, p₀₁, and the
    /// lengths of its four edges between them (in that order, closing at p₀₀).
    edges: Vec<([[f64; 2]; 4], [f64; 4])>,
}

impl Locator {
    pub(crate) fn new(ni: usize, nj: usize, x: &[f64], y: &[f64]) -> Locator {
        let nn = nj + 1;
        let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for k in 0..x.len() {
            xmin = xmin.min(x[k]);
            xmax = xmax.max(x[k]);
            ymin = ymin.min(y[k]);
            ymax = ymax.max(y[k]);
        }
        let nc = ni * nj;
        let area = ((xmax - xmin) * (ymax - ymin)).max(1e-300);
        let mut bin = (area / nc as f64).sqrt().max(1e-9) * 1.5;
        // At most about 4 bins per cell (counted in f64): a long and thin, or a tiny, domain
        // coarsens its bins instead of allocating by its extent. Bounded: doubling from 1e-9
        // passes any finite extent in fewer than 1100 steps.
        let max_bins = 4.0 * nc as f64 + 64.0;
        for _ in 0..1100 {
            let bins =
                ((xmax - xmin) / bin).ceil().max(1.0) * ((ymax - ymin) / bin).ceil().max(1.0);
            if bins <= max_bins {
                break;
            }
            bin *= 2.0;
        }
        let nbx = (((xmax - xmin) / bin).ceil() as usize).max(1);
        let nby = (((ymax - ymin) / bin).ceil() as usize).max(1);
        let bbox = |c: usize| {
            let (i, j) = (c / nj, c % nj);
            let ks = [
                i * nn + j,
                i * nn + j + 1,
                (i + 1) * nn + j,
                (i + 1) * nn + j + 1,
            ];
            let bx0 = ks.iter().map(|&k| x[k]).fold(f64::MAX, f64::min);
            let bx1 = ks.iter().map(|&k| x[k]).fold(f64::MIN, f64::max);
            let by0 = ks.iter().map(|&k| y[k]).fold(f64::MAX, f64::min);
            let by1 = ks.iter().map(|&k| y[k]).fold(f64::MIN, f64::max);
            let cx = |v: f64| (((v - xmin) / bin) as usize).min(nbx - 1);
            let cy = |v: f64| (((v - ymin) / bin) as usize).min(nby - 1);
            (cx(bx0), cx(bx1), cy(by0), cy(by1))
        };
        let mut count = vec![0u32; nbx * nby + 1];
        for c in 0..nc {
            let (a, b, cc, d) = bbox(c);
            for bx in a..=b {
                for by in cc..=d {
                    count[bx * nby + by + 1] += 1;
                }
            }
        }
        for k in 1..count.len() {
            count[k] += count[k - 1];
        }
        let mut fill = count.clone();
        let mut cells = vec![0u32; count[nbx * nby] as usize];
        for c in 0..nc {
            let (a, b, cc, d) = bbox(c);
            for bx in a..=b {
                for by in cc..=d {
                    let slot = &mut fill[bx * nby + by];
                    cells[*slot as usize] = c as u32;
                    *slot += 1;
                }
            }
        }
        let quads = (0..nc)
            .map(|c| {
                let (i, j) = (c / nj, c % nj);
                let (k00, k01) = (i * nn + j, i * nn + j + 1);
                let (k10, k11) = ((i + 1) * nn + j, (i + 1) * nn + j + 1);
                [
                    x[k00],
                    y[k00],
                    x[k10] - x[k00],
                    y[k10] - y[k00],
                    x[k01] - x[k00],
                    y[k01] - y[k00],
                    (x[k11] - x[k10]) - (x[k01] - x[k00]),
                    (y[k11] - y[k10]) - (y[k01] - y[k00]),
                ]
            })
            .collect::<Vec<_>>();
        let edges = quads
            .iter()
            .map(|&[x00, y00, ex, ey, fx, fy, gx, gy]| {
                let p = [
                    [x00, y00],
                    [x00 + ex, y00 + ey],
                    [x00 + ex + fx + gx, y00 + ey + fy + gy],
                    [x00 + fx, y00 + fy],
                ];
                let len = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]).hypot(b[1] - a[1]);
                (
                    p,
                    [
                        len(p[0], p[1]),
                        len(p[1], p[2]),
                        len(p[2], p[3]),
                        len(p[3], p[0]),
                    ],
                )
            })
            .collect();
        Locator {
            x0: xmin,
            y0: ymin,
            bin,
            nbx,
            nby,
            start: count,
            cells,
            quads,
            edges,
        }
    }

    /// Locates (x, y) starting from cell `cell` and local coordinates (a0, b0) there (the
    /// point's last location): Newton from (a0, b0) on the stored bilinear map; if the point
    /// is not in that cell, or Newton does not settle within a few steps, the full search
    /// [`Locator::locate`] with `cell` as the hint. The result is the cell `locate` gives,
    /// with local coordinates equal to its up to round-off (the root of the same equations).
    #[inline]
    pub(crate) fn locate_from(
        &self,
        g: &Grid,
        x: f64,
        y: f64,
        cell: usize,
        a0: f64,
        b0: f64,
    ) -> Option<(usize, f64, f64)> {
        if let Some(q) = self.quads.get(cell) {
            let (a, b, ok) = newton_near(q, x, y, a0, b0);
            let ab = if ok {
                Some((a, b))
            } else {
                newton_from(q, x, y, a0, b0)
            };
            if let Some((a, b)) = ab {
                if inside(a) && inside(b) {
                    return Some((cell, a.clamp(0.0, 1.0), b.clamp(0.0, 1.0)));
                }
            }
        }
        self.locate(g, x, y, cell)
    }

    /// [`Locator::locate_from`] of up to [`LOCATE_BATCH`] points: `loc[k]` holds the start
    /// (cell, a, b) of point k on entry and its location on exit when `found[k]` (else it is
    /// left as it was). The common case, a point still in its cell, runs as one straight
    /// loop over the points, so their long dependent chains (a division, three Newton
    /// solves) overlap; the rest goes through `locate_from` point by point. Same results as
    /// `locate_from` point by point.
    #[inline]
    pub(crate) fn locate_from_many(
        &self,
        g: &Grid,
        pts: &[[f64; 2]],
        loc: &mut [(usize, f64, f64)],
        found: &mut [bool],
    ) {
        const B: usize = LOCATE_BATCH;
        let n = pts.len().min(B);
        assert!(loc.len() >= n && found.len() >= n);
        let mut res = [(0.0f64, 0.0f64, false); B];
        let dummy = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0];
        for k in 0..n {
            let (c, a0, b0) = loc[k];
            let (q, known) = match self.quads.get(c) {
                Some(q) => (q, true),
                None => (&dummy, false),
            };
            let (a, b, ok) = newton_near(q, pts[k][0], pts[k][1], a0, b0);
            res[k] = (a, b, ok & known & inside(a) & inside(b));
        }
        for k in 0..n {
            let (a, b, ok) = res[k];
            if ok {
                loc[k].1 = a.clamp(0.0, 1.0);
                loc[k].2 = b.clamp(0.0, 1.0);
                found[k] = true;
            } else {
                let (c, a0, b0) = loc[k];
                match self.locate_from(g, pts[k][0], pts[k][1], c, a0, b0) {
                    Some(l) => {
                        loc[k] = l;
                        found[k] = true;
                    }
                    None => found[k] = false,
                }
            }
        }
    }

    /// Distance from (x, y), a point in cell `c`, to the nearest of the lines through the
    /// cell's four edges \[m\]: every point closer to (x, y) than that is in the cell too (the
    /// disk crosses no edge). 0 for a cell out of range or a degenerate edge.
    #[inline]
    pub(crate) fn room(&self, c: usize, x: f64, y: f64) -> f64 {
        let Some((p, len)) = self.edges.get(c) else {
            return 0.0;
        };
        let line = |a: [f64; 2], b: [f64; 2], l: f64| {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let d = ((x - a[0]) * dy - (y - a[1]) * dx).abs() / l;
            if d.is_finite() {
                d
            } else {
                0.0
            }
        };
        line(p[0], p[1], len[0])
            .min(line(p[1], p[2], len[1]))
            .min(line(p[2], p[3], len[2]))
            .min(line(p[3], p[0], len[3]))
    }

    pub(crate) fn locate(
        &self,
        g: &Grid,
        x: f64,
        y: f64,
        hint: usize,
    ) -> Option<(usize, f64, f64)> {
        if !(x.is_finite() && y.is_finite()) {
            return None;
        }
        if hint < g.n_cells() {
            let (hi, hj) = ((hint / g.nj) as isize, (hint % g.nj) as isize);
            if let Some((a, b)) = local_coords(g, hint, x, y) {
                return Some((hint, a, b));
            }
            for di in -1..=1isize {
                for dj in -1..=1isize {
                    let (i, j) = (hi + di, hj + dj);
                    if (di, dj) == (0, 0)
                        || i < 0
                        || j < 0
                        || i >= g.ni as isize
                        || j >= g.nj as isize
                    {
                        continue;
                    }
                    let c = i as usize * g.nj + j as usize;
                    if let Some((a, b)) = local_coords(g, c, x, y) {
                        return Some((c, a, b));
                    }
                }
            }
        }
        let bx = (x - self.x0) / self.bin;
        let by = (y - self.y0) / self.bin;
        if bx < 0.0 || by < 0.0 || bx >= self.nbx as f64 || by >= self.nby as f64 {
            return None;
        }
        let b = bx as usize * self.nby + by as usize;
        for &c in &self.cells[self.start[b] as usize..self.start[b + 1] as usize] {
            if let Some((a, bb)) = local_coords(g, c as usize, x, y) {
                return Some((c as usize, a, bb));
            }
        }
        None
    }
}

/// The local coordinates of (x, y) on the bilinear map `q` of a cell, from a start (a, b)
/// close to them (the point's location a sub-step ago): one Newton step d₀ = J⁻¹r, then two
/// steps with the same J⁻¹ on the exact residuals left (for a bilinear map the residual after
/// a step d is `g d_a d_b` plus the cross terms, known without evaluating the map again).
/// The error left is of the order of |d₀| times the last step; the flag is false unless that
/// step is below 10⁻¹² and |d₀| below 10⁻² (the caller then runs the full Newton).
#[inline(always)]
fn newton_near(q: &[f64; 8], x: f64, y: f64, a: f64, b: f64) -> (f64, f64, bool) {
    let [x00, y00, ex, ey, fx, fy, gx, gy] = *q;
    let (jax, jay) = (ex + b * gx, ey + b * gy);
    let (jbx, jby) = (fx + a * gx, fy + a * gy);
    let rx = (x00 - x) + a * jax + b * fx;
    let ry = (y00 - y) + a * jay + b * fy;
    let det = jax * jby - jbx * jay;
    let inv = 1.0 / det;
    let solve = |rx: f64, ry: f64| ((rx * jby - ry * jbx) * inv, (jax * ry - jay * rx) * inv);
    let (d0a, d0b) = solve(rx, ry);
    // residual after d₀: p(a − d₀) − x = r − J d₀ + g d₀a d₀b = g d₀a d₀b
    let p0 = d0a * d0b;
    let (d1a, d1b) = solve(gx * p0, gy * p0);
    // after d₁ (with the J of the start, J' = J − g ⊗ d₀ at the new point):
    // r'' = g (d₀b d₁a + d₀a d₁b + d₁a d₁b)
    let p1 = d0b * d1a + d0a * d1b + d1a * d1b;
    let (d2a, d2b) = solve(gx * p1, gy * p1);
    let ok =
        (d2a.abs() <= 1e-12) & (d2b.abs() <= 1e-12) & (d0a.abs() <= 1e-2) & (d0b.abs() <= 1e-2);
    (a - d0a - d1a - d2a, b - d0b - d1b - d2b, ok)
}

/// Whether a local coordinate is in [0, 1] within the margin.
#[inline(always)]
fn inside(t: f64) -> bool {
    (t >= -INSIDE_EPS) & (t <= 1.0 + INSIDE_EPS)
}

/// Newton on the bilinear map `q` of a cell from (a, b) towards the point (x, y), stopping at
/// a step below `FAST_STEP_TOL`; None if it does not within `FAST_MAX_STEPS` steps, meets a
/// singular Jacobian or produces a non-finite value (the caller then searches afresh).
#[inline]
fn newton_from(q: &[f64; 8], x: f64, y: f64, a: f64, b: f64) -> Option<(f64, f64)> {
    let [x00, y00, ex, ey, fx, fy, gx, gy] = *q;
    let (mut a, mut b) = (a, b);
    for _ in 0..FAST_MAX_STEPS {
        // ∂p/∂a = e + b g, ∂p/∂b = f + a g; p = p₀₀ + a ∂p/∂a + b f
        let (jax, jay) = (ex + b * gx, ey + b * gy);
        let (jbx, jby) = (fx + a * gx, fy + a * gy);
        let rx = (x00 - x) + a * jax + b * fx;
        let ry = (y00 - y) + a * jay + b * fy;
        let det = jax * jby - jbx * jay;
        if !(det.abs() >= 1e-300) {
            return None;
        }
        let inv = 1.0 / det;
        let da = (rx * jby - ry * jbx) * inv;
        let db = (jax * ry - jay * rx) * inv;
        a -= da;
        b -= db;
        if da.abs() < FAST_STEP_TOL && db.abs() < FAST_STEP_TOL {
            return Some((a, b));
        }
    }
    None
}

/// Local coordinates (a along i, b along j) of (x, y) in cell c, if inside (with a 1e-9 margin).
pub(crate) fn local_coords(g: &Grid, c: usize, x: f64, y: f64) -> Option<(f64, f64)> {
    let (i, j) = (c / g.nj, c % g.nj);
    let p00 = g.node(i, j);
    let p10 = g.node(i + 1, j);
    let p01 = g.node(i, j + 1);
    let p11 = g.node(i + 1, j + 1);
    let (mut a, mut b) = (0.5, 0.5);
    for _ in 0..20 {
        let px = (1.0 - a) * (1.0 - b) * p00[0]
            + a * (1.0 - b) * p10[0]
            + (1.0 - a) * b * p01[0]
            + a * b * p11[0];
        let py = (1.0 - a) * (1.0 - b) * p00[1]
            + a * (1.0 - b) * p10[1]
            + (1.0 - a) * b * p01[1]
            + a * b * p11[1];
        let (rx, ry) = (px - x, py - y);
        let dxa = (1.0 - b) * (p10[0] - p00[0]) + b * (p11[0] - p01[0]);
        let dya = (1.0 - b) * (p10[1] - p00[1]) + b * (p11[1] - p01[1]);
        let dxb = (1.0 - a) * (p01[0] - p00[0]) + a * (p11[0] - p10[0]);
        let dyb = (1.0 - a) * (p01[1] - p00[1]) + a * (p11[1] - p10[1]);
        let det = dxa * dyb - dxb * dya;
        if det.abs() < 1e-300 {
            return None;
        }
        let da = (rx * dyb - ry * dxb) / det;
        let db = (dxa * ry - dya * rx) / det;
        a -= da;
        b -= db;
        if da.abs() < 1e-13 && db.abs() < 1e-13 {
            break;
        }
        if a.abs() > 10.0 || b.abs() > 10.0 {
            return None;
        }
    }
    let eps = INSIDE_EPS;
    if a >= -eps && a <= 1.0 + eps && b >= -eps && b <= 1.0 + eps {
        Some((a.clamp(0.0, 1.0), b.clamp(0.0, 1.0)))
    } else {
        None
    }
}

/// Bilinear interpolation of a cell-centred field at local coordinates (a, b) of cell c, over
/// the four cell centres around the point in index space (clamped at the boundaries). Cells
/// for which `weight_mask` is false are left out and the weights renormalised (so dry cells do
/// not drag a velocity towards zero); returns None when all four are masked. The literal
/// form, kept as the tests' reference for [`interpolate_masked_pair`].
#[cfg(test)]
pub(crate) fn interpolate_cells(
    g: &Grid,
    c: usize,
    a: f64,
    b: f64,
    field: &[f64],
    mask: impl Fn(usize) -> bool,
) -> Option<f64> {
    let corners = stencil(g, c, a, b);
    let (mut sum, mut wsum) = (0.0, 0.0);
    for (k, w) in corners {
        if mask(k) {
            sum += w * field[k];
            wsum += w;
        }
    }
    if wsum > 1e-12 {
        Some(sum / wsum)
    } else if mask(c) {
        Some(field[c])
    } else {
        None
    }
}

/// The four cell centres around local coordinates (a, b) of cell c in index space, with their
/// bilinear weights (clamped at the boundaries).
#[cfg(test)]
fn stencil(g: &Grid, c: usize, a: f64, b: f64) -> [(usize, f64); 4] {
    let (i, j) = (c / g.nj, c % g.nj);
    let fi = (i as f64 + a - 0.5).clamp(0.0, (g.ni - 1) as f64);
    let fj = (j as f64 + b - 0.5).clamp(0.0, (g.nj - 1) as f64);
    // fi, fj ≥ 0: truncation is floor (and NaN goes to 0 as floor's NaN would)
    let (i0, j0) = (fi as usize, fj as usize);
    let (i1, j1) = ((i0 + 1).min(g.ni - 1), (j0 + 1).min(g.nj - 1));
    let (ta, tb) = (fi - i0 as f64, fj - j0 as f64);
    [
        (i0 * g.nj + j0, (1.0 - ta) * (1.0 - tb)),
        (i1 * g.nj + j0, ta * (1.0 - tb)),
        (i0 * g.nj + j1, (1.0 - ta) * tb),
        (i1 * g.nj + j1, ta * tb),
    ]
}

/// Index offsets from cell c of the interpolation stencil in the quadrant of c where a ≥ ½
/// (`hi_a`) or not and b ≥ ½ (`hi_b`) or not: [lower i, upper i, lower j, upper j], so that
/// the four cells are c + (i offset) + (j offset); at the ends of the grid both offsets along
/// that direction are 0.
#[inline(always)]
fn quadrant_offsets(g: &Grid, c: usize, hi_a: bool, hi_b: bool) -> [isize; 4] {
    let (ni, nj) = (g.ni, g.nj);
    let (i, j) = (c / nj, c % nj);
    let nji = nj as isize;
    let down_i = if i > 0 { -nji } else { 0 };
    let up_i = if i + 1 < ni { nji } else { 0 };
    let down_j = if j > 0 { -1 } else { 0 };
    let up_j = if j + 1 < nj { 1 } else { 0 };
    let (oi0, oi1) = if hi_a { (0, up_i) } else { (down_i, 0) };
    let (oj0, oj1) = if hi_b { (0, up_j) } else { (down_j, 0) };
    [oi0, oi1, oj0, oj1]
}

/// The velocity of [`interpolate_masked_pair`] in each quadrant of cell c as a bilinear form
/// in the stencil fractions (t_a, t_b) (t = a − ½ on the upper half of the cell, a + ½ on
/// the lower): `[u₀₀, u_a, u_b, u_ab, v₀₀, v_a, v_b, v_ab]` with
/// `u = u₀₀ + t_a u_a + t_b (u_b + t_a u_ab)`, quadrants in the order (a < ½, b < ½),
/// (a ≥ ½, b < ½), (a < ½, b ≥ ½), (a ≥ ½, b ≥ ½). A quadrant whose stencil has a masked
/// (dry) cell has NaN in u₀₀ (the general path renormalises there).
pub(crate) fn quadrant_forms(g: &Grid, c: usize, cells: &[[f64; 4]]) -> [[f64; 8]; 4] {
    let mut out = [[0.0; 8]; 4];
    for (q, form) in out.iter_mut().enumerate() {
        let [oi0, oi1, oj0, oj1] = quadrant_offsets(g, c, q & 1 != 0, q & 2 != 0);
        let at = |o: isize| &cells[c.wrapping_add_signed(o)];
        let (t00, t10, t01, t11) = (at(oi0 + oj0), at(oi1 + oj0), at(oi0 + oj1), at(oi1 + oj1));
        if (t00[2] + t10[2]) + (t01[2] + t11[2]) != 4.0 {
            form[0] = f64::NAN;
            continue;
        }
        for k in 0..2 {
            let (p00, p10, p01, p11) = (t00[k], t10[k], t01[k], t11[k]);
            form[4 * k..4 * k + 4].copy_from_slice(&[
                p00,
                p10 - p00,
                p01 - p00,
                (p11 - p10) - (p01 - p00),
            ]);
        }
    }
    out
}

/// The velocity at local coordinates (a, b) ∈ [0, 1]² of a cell from its
/// [`quadrant_forms`]; None in a quadrant next to a dry cell.
#[inline(always)]
pub(crate) fn eval_quadrant_form(forms: &[[f64; 8]; 4], a: f64, b: f64) -> Option<(f64, f64)> {
    let (hi_a, hi_b) = (a >= 0.5, b >= 0.5);
    let f = &forms[usize::from(hi_a) | (usize::from(hi_b) << 1)];
    if f[0].is_nan() {
        return None;
    }
    let ta = if hi_a { a - 0.5 } else { a + 0.5 };
    let tb = if hi_b { b - 0.5 } else { b + 0.5 };
    Some((
        f[0] + ta * f[1] + tb * (f[2] + ta * f[3]),
        f[4] + ta * f[5] + tb * (f[6] + ta * f[7]),
    ))
}

/// [`interpolate_cells`] of two fields at once with the mask folded into a packed table:
/// `cells[k] = [m u, m v, m, …]` with m = 1 where the mask is true and 0 where it is false
/// (and then m u = m v = 0), for local coordinates (a, b) ∈ [0, 1]² as [`Locator`] gives
/// them. Gives the values of `interpolate_cells` for u and v with that mask up to
/// round-off; None when all four cells are masked and c too.
#[inline(always)]
pub(crate) fn interpolate_masked_pair(
    g: &Grid,
    c: usize,
    a: f64,
    b: f64,
    cells: &[[f64; 4]],
) -> Option<(f64, f64)> {
    // The stencil of `stencil` without the float-to-index conversions and without branches:
    // for (a, b) ∈ [0, 1]² the lower corner along i is this cell when a ≥ ½ and the previous
    // one otherwise, at the fraction a − ½ or a + ½; at the ends of the grid both corners are
    // this cell, so the fraction does not matter. (The fraction is exact where `stencil`
    // rounds i + a − ½, and a corner counted twice sums its weights: the values agree with
    // `interpolate_cells` to round-off.)
    let (hi_a, hi_b) = (a >= 0.5, b >= 0.5);
    let [oi0, oi1, oj0, oj1] = quadrant_offsets(g, c, hi_a, hi_b);
    let ta = if hi_a { a - 0.5 } else { a + 0.5 };
    let tb = if hi_b { b - 0.5 } else { b + 0.5 };
    let at = |o: isize| &cells[c.wrapping_add_signed(o)];
    let (t00, t10, t01, t11) = (at(oi0 + oj0), at(oi1 + oj0), at(oi0 + oj1), at(oi1 + oj1));
    let (w00, w10) = ((1.0 - ta) * (1.0 - tb), ta * (1.0 - tb));
    let (w01, w11) = ((1.0 - ta) * tb, ta * tb);
    // a masked cell adds exactly 0 (w ≥ 0, m u = m v = m = 0)
    let su = w00 * t00[0] + w10 * t10[0] + w01 * t01[0] + w11 * t11[0];
    let sv = w00 * t00[1] + w10 * t10[1] + w01 * t01[1] + w11 * t11[1];
    let wsum = w00 * t00[2] + w10 * t10[2] + w01 * t01[2] + w11 * t11[2];
    if (t00[2] + t10[2]) + (t01[2] + t11[2]) == 4.0 {
        // all four wet: Σw = 1 up to round-off, no renormalisation
        Some((su, sv))
    } else if wsum > 1e-12 {
        Some((su / wsum, sv / wsum))
    } else if cells[c][2] != 0.0 {
        Some((cells[c][0], cells[c][1]))
    } else {
        None
    }
}
