//! Node clustering: node positions along one grid direction (s along the channel, or n across
//! it) that are fine around given stations and grow smoothly away from them, so that a
//! resolved pier spans several cells on a grid of the same total cell count.
//!
//! The target spacing is h(x) = min(H, c + (r − 1) max(0, d(x) − u)), d(x) the distance to the
//! nearest station, c the cell size at the stations, u the half-width of the uniform zone
//! around each, r the growth ratio. A spacing that grows linearly with distance at slope r − 1
//! makes each cell r times its neighbour (h_{k+1} = h_k + (r − 1) h_k). The far spacing H is
//! chosen so that the nodes that equidistribute 1/h, Φ(x) = ∫ dx / h, give exactly the cell
//! count of the scene: Φ(L) = N, solved by bisection (Φ(L) falls as H grows). Node k sits
//! where Φ = k.
use crate::error::{Error, Result};
use crate::scene::limits::positive_below;

/// Clustering of the nodes of one direction around stations: the `[grid.cluster_along]` /
/// `[grid.cluster_across]` of the scene as parsed (one type, documented in the schema).
pub use crate::scene::schema::ClusterSection as Stretching;

/// Samples of Φ per cell of the finest spacing (and at least this many in all): the node
/// positions are exact to a small fraction of the finest cell.
const SAMPLES_PER_FINE_CELL: f64 = 16.0;
const MIN_SAMPLES: usize = 4096;
/// Most samples of Φ (2²⁴): a fine cell below 16/2²⁴ of the length is refused rather than
/// integrated for minutes.
const MAX_SAMPLES: f64 = 16_777_216.0;
/// Far spacing H: bisection steps (relative precision 2^-60 of the range).
const BISECTIONS: usize = 60;

impl Stretching {
    /// The target spacing at x for far spacing `far`.
    fn spacing(&self, x: f64, far: f64) -> f64 {
        let d = self
            .stations_m
            .iter()
            .map(|s| (x - s).abs())
            .fold(f64::INFINITY, f64::min);
        (self.cell_m + (self.growth - 1.0) * (d - self.uniform_m).max(0.0)).min(far)
    }

    /// Φ at `m + 1` equidistant samples of [lo, hi] for far spacing `far` (trapezoidal rule).
    fn phi(&self, lo: f64, hi: f64, m: usize, far: f64) -> Vec<f64> {
        let dx = (hi - lo) / m as f64;
        let mut phi = Vec::with_capacity(m + 1);
        let mut acc = 0.0;
        let mut prev = 1.0 / self.spacing(lo, far);
        phi.push(0.0);
        for k in 1..=m {
            let next = 1.0 / self.spacing(lo + k as f64 * dx, far);
            acc += 0.5 * dx * (prev + next);
            prev = next;
            phi.push(acc);
        }
        phi
    }

    fn samples(&self, lo: f64, hi: f64) -> usize {
        ((SAMPLES_PER_FINE_CELL * (hi - lo) / self.cell_m).ceil() as usize).max(MIN_SAMPLES)
    }

    /// The fewest cells over [lo, hi] that hold the fine zones and their growth: Φ with no
    /// cap on the far spacing (the widest that can matter is the whole length).
    pub(crate) fn least_cells(&self, lo: f64, hi: f64) -> f64 {
        let m = self.samples(lo, hi);
        *self.phi(lo, hi, m, hi - lo).last().expect("m ≥ 1 samples")
    }

    /// `cells + 1` node positions from `lo` to `hi`, increasing. `key` names the scene table in
    /// errors (`grid.cluster_along`).
    pub(crate) fn nodes(&self, lo: f64, hi: f64, cells: usize, key: &str) -> Result<Vec<f64>> {
        let length = hi - lo;
        let k = |n: &str| format!("{key}.{n}");
        if self.stations_m.is_empty() {
            return Err(Error::arg(
                &k("stations_m"),
                "[]",
                "at least one station [m]",
            ));
        }
        for &s in &self.stations_m {
            if !(s.is_finite() && s >= lo && s <= hi) {
                return Err(Error::arg(
                    &k("stations_m"),
                    s,
                    &format!("stations inside the channel, within [{lo:.3}, {hi:.3}] m"),
                ));
            }
        }
        let uniform = length / cells as f64;
        positive_below(
            &k("cell_m"),
            self.cell_m,
            uniform,
            &format!(
                "a cell size [m] > 0 and below the uniform spacing {uniform:.4} m of {cells} cells over {length:.3} m"
            ),
        )?;
        let finest = SAMPLES_PER_FINE_CELL * length / MAX_SAMPLES;
        if self.cell_m < finest {
            return Err(Error::arg(
                &k("cell_m"),
                self.cell_m,
                &format!(
                    "a cell size of at least {finest:.4e} m over {length:.3} m (the spacing is integrated on {SAMPLES_PER_FINE_CELL} samples per fine cell, at most 2^24)"
                ),
            ));
        }
        if !(self.growth.is_finite() && self.growth > 1.0 && self.growth <= 1.5) {
            return Err(Error::arg(
                &k("growth"),
                self.growth,
                "a growth ratio of neighbouring cells in (1, 1.5]",
            ));
        }
        if !(self.uniform_m.is_finite() && self.uniform_m >= 0.0 && self.uniform_m <= length) {
            return Err(Error::arg(
                &k("uniform_m"),
                self.uniform_m,
                &format!("a half-width [m] ≥ 0 of the fine zone, at most {length:.3} m"),
            ));
        }
        let m = self.samples(lo, hi);
        let total = |far: f64| *self.phi(lo, hi, m, far).last().expect("m ≥ 1 samples");
        let n = cells as f64;
        let least = self.least_cells(lo, hi);
        if least > n {
            return Err(Error::arg(
                &k("cell_m"),
                self.cell_m,
                &format!(
                    "fine zones that fit in {cells} cells: with growth {} and uniform_m {} they need {} cells; raise the cell count, cell_m or growth, or lower uniform_m",
                    self.growth, self.uniform_m, least.ceil()
                ),
            ));
        }
        let (mut a, mut b) = (self.cell_m, length);
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (a + b);
            if total(mid) > n {
                a = mid;
            } else {
                b = mid;
            }
        }
        let phi = self.phi(lo, hi, m, b);
        let scale = n / phi[m];
        let dx = length / m as f64;
        let mut out = Vec::with_capacity(cells + 1);
        out.push(lo);
        let mut s = 0;
        for node in 1..cells {
            let target = node as f64 / scale;
            while phi[s + 1] < target {
                s += 1;
            }
            let f = (target - phi[s]) / (phi[s + 1] - phi[s]);
            out.push(lo + (s as f64 + f) * dx);
        }
        out.push(hi);
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sizes(nodes: &[f64]) -> Vec<f64> {
        nodes.windows(2).map(|w| w[1] - w[0]).collect()
    }

    #[test]
    fn cells_are_fine_at_the_stations_and_grow_by_about_the_ratio() {
        let st = Stretching {
            stations_m: vec![30.0, 70.0],
            cell_m: 0.1,
            growth: 1.1,
            uniform_m: 0.5,
        };
        let nodes = st.nodes(0.0, 100.0, 200, "grid.cluster_along").unwrap();
        assert_eq!(nodes.len(), 201);
        assert_eq!((nodes[0], nodes[200]), (0.0, 100.0));
        let ds = sizes(&nodes);
        assert!(ds.iter().all(|&d| d > 0.0));
        for station in [30.0, 70.0] {
            let k = nodes.partition_point(|&x| x < station).min(199);
            assert!((ds[k] - 0.1).abs() < 2e-3, "cell at {station}: {}", ds[k]);
        }
        let ratio = ds
            .windows(2)
            .map(|w| (w[1] / w[0]).max(w[0] / w[1]))
            .fold(0.0, f64::max);
        // Spacing linear in distance gives each cell r times its neighbour to O((r − 1)²).
        assert!(ratio < 1.1 * 1.01, "largest ratio {ratio}");
        let far = ds.iter().copied().fold(0.0, f64::max);
        assert!(
            far > 0.6,
            "the far cells coarser than uniform (0.5 m): {far}"
        );
    }

    #[test]
    fn a_vanishing_fine_cell_is_refused_at_once() {
        // 1e-300 m would ask for ~1e303 samples of Φ (a hang in the scene fuzzer).
        let st = Stretching {
            stations_m: vec![50.0],
            cell_m: 1e-300,
            growth: 1.1,
            uniform_m: 0.0,
        };
        let e = st.nodes(0.0, 600.0, 200, "grid.cluster_along").unwrap_err();
        assert!(
            e.to_string().contains("grid.cluster_along.cell_m")
                && e.to_string().contains("at least"),
            "{e}"
        );
    }

    #[test]
    fn too_few_cells_for_the_fine_zones_is_an_error_naming_the_key() {
        let st = Stretching {
            stations_m: vec![50.0],
            cell_m: 0.01,
            growth: 1.05,
            uniform_m: 5.0,
        };
        let e = st.nodes(0.0, 100.0, 100, "grid.cluster_along").unwrap_err();
        assert!(e.to_string().contains("grid.cluster_along.cell_m"), "{e}");
        let outside = Stretching {
            stations_m: vec![150.0],
            ..st
        };
        let e = outside
            .nodes(0.0, 100.0, 100, "grid.cluster_along")
            .unwrap_err();
        assert!(
            e.to_string().contains("stations_m") && e.to_string().contains("150"),
            "{e}"
        );
    }
}
