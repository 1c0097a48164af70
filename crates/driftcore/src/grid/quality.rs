//! Grid quality, as `driftwood check` reports it.
//!
//! Per cell (i, j), with straight edges between its four nodes:
//! - **orthogonality deviation**: the largest |corner angle − 90°| of its four corners [deg];
//! - **aspect ratio**: the longer of its mean side along (the two ξ-edges, between rows i and
//!   i + 1) and its mean side across (the two η-edges), over the shorter [-];
//! - **growth ratio** (smoothness): the ratio of the mean side along of neighbouring cells
//!   (i, j) and (i + 1, j), and of the mean side across of (i, j) and (i, j + 1), larger over
//!   smaller [-]; 1 is a uniform grid;
//! - **area** [m²] (shoelace).
//!
//! The report gives the worst cell of each, with its index, and the mean deviation.

/// The grid-quality numbers of a grid (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct GridQuality {
    pub orthogonality_max_deg: f64,
    pub orthogonality_mean_deg: f64,
    /// Cell (i, j) of the largest orthogonality deviation.
    pub orthogonality_worst: (usize, usize),
    pub aspect_max: f64,
    pub aspect_worst: (usize, usize),
    pub growth_along_max: f64,
    /// Cell (i, j) whose ratio to cell (i + 1, j) is the largest along.
    pub growth_along_worst: (usize, usize),
    pub growth_across_max: f64,
    pub area_min_m2: f64,
    pub area_max_m2: f64,
    pub area_min_cell: (usize, usize),
}

impl GridQuality {
    /// The quality of `ni × nj` cells with nodes `x`, `y` (index `i * (nj + 1) + j`).
    pub(crate) fn of(ni: usize, nj: usize, x: &[f64], y: &[f64]) -> GridQuality {
        let nn = nj + 1;
        let p = |i: usize, j: usize| [x[i * nn + j], y[i * nn + j]];
        let d = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]).hypot(b[1] - a[1]);
        let along =
            |i: usize, j: usize| 0.5 * (d(p(i, j), p(i + 1, j)) + d(p(i, j + 1), p(i + 1, j + 1)));
        let across =
            |i: usize, j: usize| 0.5 * (d(p(i, j), p(i, j + 1)) + d(p(i + 1, j), p(i + 1, j + 1)));
        let mut q = GridQuality {
            orthogonality_max_deg: 0.0,
            orthogonality_mean_deg: 0.0,
            orthogonality_worst: (0, 0),
            aspect_max: 0.0,
            aspect_worst: (0, 0),
            growth_along_max: 1.0,
            growth_along_worst: (0, 0),
            growth_across_max: 1.0,
            area_min_m2: f64::INFINITY,
            area_max_m2: 0.0,
            area_min_cell: (0, 0),
        };
        let mut sum = 0.0;
        for i in 0..ni {
            for j in 0..nj {
                let c = [p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)];
                let mut dev: f64 = 0.0;
                let mut area2 = 0.0;
                for k in 0..4 {
                    let (prev, here, next) = (c[(k + 3) % 4], c[k], c[(k + 1) % 4]);
                    let (u, v) = (
                        [prev[0] - here[0], prev[1] - here[1]],
                        [next[0] - here[0], next[1] - here[1]],
                    );
                    let cos = (u[0] * v[0] + u[1] * v[1]) / (u[0].hypot(u[1]) * v[0].hypot(v[1]));
                    dev = dev.max((cos.clamp(-1.0, 1.0).acos().to_degrees() - 90.0).abs());
                    area2 += here[0] * next[1] - next[0] * here[1];
                }
                sum += dev;
                if dev > q.orthogonality_max_deg {
                    q.orthogonality_max_deg = dev;
                    q.orthogonality_worst = (i, j);
                }
                let area = 0.5 * area2.abs();
                if area < q.area_min_m2 {
                    q.area_min_m2 = area;
                    q.area_min_cell = (i, j);
                }
                q.area_max_m2 = q.area_max_m2.max(area);
                let (a, b) = (along(i, j), across(i, j));
                let ar = a.max(b) / a.min(b);
                if ar > q.aspect_max {
                    q.aspect_max = ar;
                    q.aspect_worst = (i, j);
                }
                let ratio = |u: f64, v: f64| u.max(v) / u.min(v);
                if i + 1 < ni {
                    let r = ratio(a, along(i + 1, j));
                    if r > q.growth_along_max {
                        q.growth_along_max = r;
                        q.growth_along_worst = (i, j);
                    }
                }
                if j + 1 < nj {
                    q.growth_across_max = q.growth_across_max.max(ratio(b, across(i, j + 1)));
                }
            }
        }
        q.orthogonality_mean_deg = sum / (ni * nj).max(1) as f64;
        q
    }
}

impl std::fmt::Display for GridQuality {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "orthogonality deviation max {:.2}° (cell i={}, j={}), mean {:.2}°; aspect ratio max {:.2} (cell i={}, j={}); growth ratio max {:.3} along (cell i={}, j={}), {:.3} across; cell area {:.4} m² (cell i={}, j={}) .. {:.4} m²",
            self.orthogonality_max_deg,
            self.orthogonality_worst.0,
            self.orthogonality_worst.1,
            self.orthogonality_mean_deg,
            self.aspect_max,
            self.aspect_worst.0,
            self.aspect_worst.1,
            self.growth_along_max,
            self.growth_along_worst.0,
            self.growth_along_worst.1,
            self.growth_across_max,
            self.area_min_m2,
            self.area_min_cell.0,
            self.area_min_cell.1,
            self.area_max_m2
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A polar grid of a bend turning clockwise: rows at uniform angles, columns at radii
    /// growing by a ratio, j outwards (to the right of the flow, as the grid wants).
    #[test]
    fn quality_of_an_analytic_bend_is_exact() {
        let (ni, nj) = (30, 6);
        let dtheta = (90.0f64 / ni as f64).to_radians();
        let growth = 1.2;
        let mut r = vec![50.0];
        let mut dr = 2.0;
        for _ in 0..nj {
            r.push(r.last().unwrap() + dr);
            dr *= growth;
        }
        let (mut x, mut y) = (vec![], vec![]);
        for i in 0..=ni {
            // Clockwise bend: the angle falls downstream; j outwards is to the right.
            let t = std::f64::consts::FRAC_PI_2 - i as f64 * dtheta;
            for rj in &r {
                x.push(rj * t.cos());
                y.push(rj * t.sin());
            }
        }
        let q = GridQuality::of(ni, nj, &x, &y);
        // Straight chords meet the radial edges at 90° ± Δθ/2 at every corner.
        let half = 0.5 * dtheta.to_degrees();
        assert!((q.orthogonality_max_deg - half).abs() < 1e-9, "{q:?}");
        assert!((q.orthogonality_mean_deg - half).abs() < 1e-9);
        // Trapezoids: area ½ (r_{j+1}² − r_j²) sin Δθ; the smallest is the innermost.
        let area = |j: usize| 0.5 * (r[j + 1].powi(2) - r[j].powi(2)) * dtheta.sin();
        assert!((q.area_min_m2 - area(0)).abs() < 1e-9 * area(0), "{q:?}");
        assert!((q.area_max_m2 - area(nj - 1)).abs() < 1e-9 * area(nj - 1));
        // Across, each ring is `growth` times the one inside; along, all cells of a ring equal.
        assert!((q.growth_across_max - growth).abs() < 1e-9, "{q:?}");
        assert!((q.growth_along_max - 1.0).abs() < 1e-9);
        // Aspect: mean chord (r_j + r_{j+1}) sin(Δθ/2) against the ring width, worst at j = 0.
        let aspect = |j: usize| {
            let a = (r[j] + r[j + 1]) * (0.5 * dtheta).sin();
            let b = r[j + 1] - r[j];
            a.max(b) / a.min(b)
        };
        let worst = (0..nj).map(aspect).fold(0.0, f64::max);
        assert!((q.aspect_max - worst).abs() < 1e-9, "{q:?} vs {worst}");
    }
}
