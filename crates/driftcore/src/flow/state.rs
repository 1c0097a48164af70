//! The flow state: plain data (STYLE §1). Depth h [m] and Cartesian discharges
//! (M, N) = (hu, hv) [m²/s] per cell, flattened `i * nj + j`.

#[derive(Clone, Debug, PartialEq)]
pub struct FlowState {
    pub h: Vec<f64>,
    pub hu: Vec<f64>,
    pub hv: Vec<f64>,
}

impl FlowState {
    pub fn zeros(n_cells: usize) -> Self {
        FlowState {
            h: vec![0.0; n_cells],
            hu: vec![0.0; n_cells],
            hv: vec![0.0; n_cells],
        }
    }

    /// Velocity of cell c [m/s]; zero where the depth is at or below `dry_depth`.
    #[inline]
    pub fn velocity(&self, c: usize, dry_depth: f64) -> (f64, f64) {
        let h = self.h[c];
        if h > dry_depth {
            (self.hu[c] / h, self.hv[c] / h)
        } else {
            (0.0, 0.0)
        }
    }

    /// Whether cell `c` holds a usable state: finite h ≥ 0 and finite discharges.
    #[inline]
    pub fn is_valid(&self, c: usize) -> bool {
        let h = self.h[c];
        h >= 0.0 && h < f64::INFINITY && self.hu[c].is_finite() && self.hv[c].is_finite()
    }

    /// The first cell with a NaN, an infinity or a negative depth, if any.
    pub fn first_invalid(&self) -> Option<usize> {
        (0..self.h.len()).find(|&c| !self.is_valid(c))
    }

    /// Water volume Σ h A [m³].
    pub fn volume(&self, area: &[f64]) -> f64 {
        // Fixed-order sum: the same on any number of threads.
        self.h.iter().zip(area).map(|(h, a)| h * a).sum()
    }

    /// Momentum Σ ρ q A [kg m/s].
    pub fn momentum(&self, area: &[f64], rho: f64) -> [f64; 2] {
        let mut p = [0.0, 0.0];
        for c in 0..self.h.len() {
            p[0] += rho * self.hu[c] * area[c];
            p[1] += rho * self.hv[c] * area[c];
        }
        p
    }
}
