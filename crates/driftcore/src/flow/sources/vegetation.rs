//! Riparian trees, eq. (19–20) middle term: F/ρ = ½ C_Dv λ h |u| u, i.e. K = ½ C_Dv λ h, in the
//! cells of each vegetation zone. λ [1/m] is the projected area of trees per unit volume of
//! water: for stems of diameter D at a density N [stems/m²], λ = N D.
use super::DragTerm;
use crate::simd::Simd;

/// One vegetated zone, resolved to cells.
#[derive(Clone, Debug)]
pub(crate) struct VegetationZone {
    /// Cells of the zone, in any order (the solver sorts them once, [`DragTerm::prepare`]).
    pub cells: Vec<usize>,
    /// ½ C_Dv λ [1/m] in each cell of the zone.
    pub half_cd_lambda: f64,
}

#[derive(Clone, Debug)]
pub(crate) struct VegetationDrag {
    pub zones: Vec<VegetationZone>,
}

impl DragTerm for VegetationDrag {
    fn name(&self) -> &'static str {
        "riparian trees (vegetation drag)"
    }
    fn add_coefficient(&self, first_cell: usize, depth: &[f64], k: &mut [f64], _: Simd) {
        let end = first_cell + depth.len();
        for z in &self.zones {
            // Cells ascending (see `prepare`): the run's cells are one slice of the zone's.
            let from = z.cells.partition_point(|&c| c < first_cell);
            let to = z.cells.partition_point(|&c| c < end);
            for &c in &z.cells[from..to] {
                k[c - first_cell] += z.half_cd_lambda * depth[c - first_cell];
            }
        }
    }
    fn prepare(&mut self) {
        for z in &mut self.zones {
            z.cells.sort_unstable();
        }
    }
}
