//! Solid cells: resolved piers (and any other body the grid resolves) cut out of the water.
//!
//! A solid cell holds no water and takes no part in the update. A face between a solid cell
//! and a water cell is a slip wall for the water cell (`super::boundary::solid_wall`) — the
//! same mirror-state flux as the banks: the water side's reconstructed state against its
//! mirror over the same bed, so the flux is the pressure ½ g h² n alone at rest and the
//! hydrostatic correction cancels it exactly (lake at rest to round-off around a pier). A face
//! between two solid cells carries nothing. Its mass flux is zero exactly.
//!
//! Reconstruction next to a wall: a water cell with a solid neighbour in a grid direction has
//! no slope in that direction (first order towards the wall, as the solid cell has no state to
//! difference with), which keeps the face values bounded by the cell's own state.
//!
//! The solver looks up the faces and cells of one row at a time, so the lists are kept per row
//! and a scene without solid cells carries none (`FlowSolver::solid` is `None`).

/// Which side of a face holds the water.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallSide {
    /// The water cell is on the −normal side (lower index: row i − 1 of a ξ-face, column
    /// j − 1 of an η-face), the solid one on the +normal side.
    WaterLow,
    /// The water cell is on the +normal side.
    WaterHigh,
    /// Both cells are solid.
    Closed,
}

/// The solid cells of a grid and the faces and slopes they change, per row.
#[derive(Clone, Debug, PartialEq)]
pub struct SolidCells {
    /// Per cell (`i * nj + j`): solid.
    pub solid: Vec<bool>,
    /// Per ξ-face row f (0 ..= ni; face row f lies between cell rows f − 1 and f): the faces
    /// (column j) that touch a solid cell.
    pub(crate) xi_faces: Vec<Vec<(usize, WallSide)>>,
    /// Per cell row r: the interior η-faces (j in 1..nj, between columns j − 1 and j) that
    /// touch a solid cell.
    pub(crate) eta_faces: Vec<Vec<(usize, WallSide)>>,
    /// Per cell row r: water cells with a solid neighbour in row r ± 1 (no ξ-slope).
    pub(crate) flat_xi: Vec<Vec<usize>>,
    /// Per cell row r: water cells with a solid neighbour in column j ± 1 (no η-slope).
    pub(crate) flat_eta: Vec<Vec<usize>>,
    /// Per cell row r: its solid cells.
    pub(crate) solid_in_row: Vec<Vec<usize>>,
}

impl SolidCells {
    /// From a mask of `ni × nj` cells; `None` when no cell is solid.
    pub fn new(ni: usize, nj: usize, solid: Vec<bool>) -> Option<SolidCells> {
        assert_eq!(solid.len(), ni * nj, "one flag per cell");
        if !solid.iter().any(|&s| s) {
            return None;
        }
        let at = |i: usize, j: usize| solid[i * nj + j];
        let kind = |low: bool, high: bool| match (low, high) {
            (false, true) => Some(WallSide::WaterLow),
            (true, false) => Some(WallSide::WaterHigh),
            (true, true) => Some(WallSide::Closed),
            (false, false) => None,
        };
        let xi_faces = (0..=ni)
            .map(|f| {
                if f == 0 || f == ni {
                    return vec![];
                }
                (0..nj)
                    .filter_map(|j| kind(at(f - 1, j), at(f, j)).map(|k| (j, k)))
                    .collect()
            })
            .collect();
        let eta_faces = (0..ni)
            .map(|r| {
                (1..nj)
                    .filter_map(|j| kind(at(r, j - 1), at(r, j)).map(|k| (j, k)))
                    .collect()
            })
            .collect();
        // Water cells of each row with a solid neighbour one step (dr, dj) before or after.
        let beside_solid = |(dr, dj): (usize, usize)| -> Vec<Vec<usize>> {
            let solid_at = |r: usize, j: usize| r < ni && j < nj && at(r, j);
            (0..ni)
                .map(|r| {
                    (0..nj)
                        .filter(|&j| {
                            !at(r, j)
                                && ((r >= dr && j >= dj && at(r - dr, j - dj))
                                    || solid_at(r + dr, j + dj))
                        })
                        .collect()
                })
                .collect()
        };
        let flat_xi = beside_solid((1, 0));
        let flat_eta = beside_solid((0, 1));
        let solid_in_row = (0..ni)
            .map(|r| (0..nj).filter(|&j| at(r, j)).collect())
            .collect();
        Some(SolidCells {
            solid,
            xi_faces,
            eta_faces,
            flat_xi,
            flat_eta,
            solid_in_row,
        })
    }

    /// Number of solid cells.
    pub fn count(&self) -> usize {
        self.solid.iter().filter(|&&s| s).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Scene, Simulation};

    /// A sloping, bumpy channel at rest with two resolved piers (rectangular and round-nosed)
    /// on a grid clustered around them, closed at both ends.
    const LAKE: &str = r#"
[grid]
kind = "straight"
length_m = 40.0
width_m = 10.0
cells_along = 80
cells_across = 60
[grid.cluster_along]
stations_m = [20.0]
cell_m = 0.25
uniform_m = 1.6
[grid.cluster_across]
stations_m = [2.0, -2.5]
cell_m = 0.125
uniform_m = 0.6
[bed]
slope = 0.01
[[bed.features]]
kind = "gaussian_hill"
s_m = 20.0
n_m = 0.0
radius_m = 3.0
height_m = 0.3
[flow]
manning_n = 0.03
[initial]
kind = "level"
level_m = 1.0
[boundaries.upstream]
kind = "wall"
[boundaries.downstream]
kind = "wall"
[time]
end_s = 10.0
[[piers]]
s_m = 20.0
n_m = 2.0
length_m = 2.0
model = "resolved"
[[piers]]
s_m = 20.0
n_m = -2.5
length_m = 3.0
model = "resolved"
shape = "round_nosed"
"#;

    #[test]
    fn lake_at_rest_around_resolved_piers_stays_at_rest_to_round_off() {
        for order in [1, 2] {
            let text = LAKE.replace("[initial]", &format!("order = {order}\n[initial]"));
            let scene = Scene::from_toml(&text, "<lake piers>", std::path::Path::new(".")).unwrap();
            let mut sim = Simulation::new(scene).unwrap();
            let m = &mut sim.model;
            let solid = m
                .solver
                .solid
                .clone()
                .expect("resolved piers make solid cells");
            // 1 m × 2 m over cells of 0.125 m × 0.25 m: about 8 × 8 cells; the round one less.
            assert!(
                solid.count() > 80 && solid.count() < 200,
                "{}",
                solid.count()
            );
            for _ in 0..300 {
                let dt = m.stable_dt();
                m.step(dt).unwrap();
            }
            let mut worst: f64 = 0.0;
            for c in 0..m.grid.n_cells() {
                if solid.solid[c] {
                    assert_eq!(
                        (m.state.h[c], m.state.hu[c], m.state.hv[c]),
                        (0.0, 0.0, 0.0)
                    );
                    continue;
                }
                worst = worst.max((m.state.h[c] + m.grid.z_bed[c] - 1.0).abs());
                worst = worst.max(m.state.hu[c].abs()).max(m.state.hv[c].abs());
            }
            assert!(
                worst < 1e-13,
                "order {order}: largest departure from rest {worst:e}"
            );
        }
    }

    #[test]
    fn check_says_which_model_each_pier_uses() {
        let text = LAKE.replacen("model = \"resolved\"", "model = \"drag\"", 1);
        let scene = Scene::from_toml(&text, "<lake piers>", std::path::Path::new(".")).unwrap();
        let sim = Simulation::new(scene).unwrap();
        let d = crate::simulation::describe(&sim);
        let pier_lines: Vec<&str> = d.lines().filter(|l| l.contains("m × ")).collect();
        assert_eq!(pier_lines.len(), 2, "{d}");
        assert!(
            pier_lines[0].contains("Rectangular, drag model (C_Db = 1.2)"),
            "{d}"
        );
        assert!(pier_lines[1].contains("RoundNosed, resolved model"), "{d}");
        assert!(
            d.contains("resolved piers: ") && d.contains("pier drag"),
            "{d}"
        );
    }

    #[test]
    fn a_resolved_pier_narrower_than_two_cells_is_an_error_saying_how_many_it_spans() {
        let text = LAKE.replace("n_m = 2.0\n", "n_m = 2.0\nwidth_m = 0.2\n");
        let scene = Scene::from_toml(&text, "<lake piers>", std::path::Path::new(".")).unwrap();
        let e = Simulation::new(scene).unwrap_err().to_string();
        assert!(
            e.contains("piers[0].width_m") && e.contains("spans 1.60 cells"),
            "{e}"
        );
        // The same piers on the drag model are fine on that grid.
        let text = text.replace("model = \"resolved\"", "model = \"drag\"");
        let scene = Scene::from_toml(&text, "<lake piers>", std::path::Path::new(".")).unwrap();
        let sim = Simulation::new(scene).unwrap();
        assert!(sim.model.solver.solid.is_none());
    }

    #[test]
    fn a_block_of_two_by_two_cells_has_its_walls_and_flat_neighbours() {
        // 5 × 4 cells, solid (2, 1), (2, 2), (3, 1), (3, 2).
        let (ni, nj) = (5, 4);
        let mut mask = vec![false; ni * nj];
        for (i, j) in [(2, 1), (2, 2), (3, 1), (3, 2)] {
            mask[i * nj + j] = true;
        }
        let s = SolidCells::new(ni, nj, mask).unwrap();
        assert_eq!(s.count(), 4);
        assert_eq!(
            s.xi_faces[2],
            vec![(1, WallSide::WaterLow), (2, WallSide::WaterLow)]
        );
        assert_eq!(
            s.xi_faces[3],
            vec![(1, WallSide::Closed), (2, WallSide::Closed)]
        );
        assert_eq!(
            s.xi_faces[4],
            vec![(1, WallSide::WaterHigh), (2, WallSide::WaterHigh)]
        );
        assert!(s.xi_faces[0].is_empty() && s.xi_faces[1].is_empty() && s.xi_faces[5].is_empty());
        assert_eq!(
            s.eta_faces[2],
            vec![
                (1, WallSide::WaterLow),
                (2, WallSide::Closed),
                (3, WallSide::WaterHigh)
            ]
        );
        assert_eq!(s.flat_xi[1], vec![1, 2]);
        assert_eq!(s.flat_xi[4], vec![1, 2]);
        assert!(s.flat_xi[2].is_empty());
        assert_eq!(s.flat_eta[3], vec![0, 3]);
        assert_eq!(s.solid_in_row[3], vec![1, 2]);
        assert!(SolidCells::new(2, 2, vec![false; 4]).is_none());
    }
}
