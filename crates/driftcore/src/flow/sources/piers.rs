//! Piers, eq. (19–20) last term: F/ρ = ½ C_Db (A_b / A_f) |u| u with A_b = pier width × h the
//! projected area and A_f the cell area, i.e. K = ½ C_Db w h / A_f. A pier that straddles
//! several cells is split among them by the share of its footprint in each.
use super::DragTerm;
use crate::simd::Simd;

/// The part of one pier in one cell.
#[derive(Clone, Debug)]
pub(crate) struct PierFootprint {
    pub cell: usize,
    /// ½ C_Db × (share of the pier width) / A_f [1/m].
    pub half_cd_width_over_area: f64,
}

#[derive(Clone, Debug)]
pub(crate) struct PierDrag {
    pub footprints: Vec<PierFootprint>,
}

impl DragTerm for PierDrag {
    fn name(&self) -> &'static str {
        "pier drag"
    }
    fn add_coefficient(&self, first_cell: usize, depth: &[f64], k: &mut [f64], _: Simd) {
        // A few footprints per pier: scanning them all for each run is cheaper than any index.
        for f in &self.footprints {
            if let Some(i) = f.cell.checked_sub(first_cell).filter(|&i| i < depth.len()) {
                k[i] += f.half_cd_width_over_area * depth[i];
            }
        }
    }
}
