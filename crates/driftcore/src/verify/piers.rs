//! Pier afflux: both pier models against the bridge-hydraulics methods ([`crate::analytic`]'s
//! Yarnell and momentum afflux).
//!
//! The set-up is one pier of a row: by symmetry, a row of piers at spacing b is one pier in the
//! middle of a channel of width b between slip walls (the planes half-way between piers). The
//! channel is flat, b = 4 m, the downstream depth y₃ = 1 m held by a stage at the outlet; the
//! discharge gives the downstream Froude number Fr₃ = V₃/√(g y₃) and the pier width w = α b the
//! blockage α. The pier is 4 w long (Yarnell's piers had a length of four widths), its nose 3 b
//! below the inlet.
//!
//! Two channels ([`Channel`]):
//! - [`Channel::Frictionless`] (the methods leave friction out): the outlet 6 b below the
//!   pier's tail; afflux y₁ − y₃, with y₁ the mean depth (weighted by cell width) of the cell
//!   row one spacing b upstream of the nose and y₃ that of the row one spacing above the
//!   outlet.
//! - [`Channel::Mixing`]: bed friction (Manning n = [`MIXING_MANNING_N`]) and the eddy
//!   viscosity of eq. (21), so that the wake mixes, and the outlet 20 b below the tail; afflux
//!   y₁ − y₁⁰, against the same run without the pier (its y₁⁰ at the same row): the rise of the
//!   level the pier causes, as bridge hydraulics defines it once the channel has friction. The
//!   references take V₃ and y₃ of the run without the pier.
//!
//! Both averaged over the last [`AVERAGE_SPANS`] transit times of the run (see there).
//!
//! Grids: the drag model on the paper's cell shape (4 cells across a spacing, cells twice as
//! long as wide, so the pier sits inside one cell as in the paper); the resolved model on a
//! grid clustered around the pier with `cells_across_pier` cells across its width and cells
//! 1.5 times as long as wide around it, growing by 1.1 away from it.
use crate::analytic::{momentum_cd, momentum_upstream_depth, yarnell_afflux, yarnell_k};
use crate::error::Result;
use crate::grid::stretching::Stretching;
use crate::scene::schema::{PierModel, PierShape};
use crate::{Scene, Simulation};

/// Downstream depth y₃ [m] and pier spacing b [m] of every case.
pub(crate) const DEPTH_M: f64 = 1.0;
pub(crate) const SPACING_M: f64 = 4.0;
const G: f64 = 9.81;
/// Time of the spin-up and of the averaging window, in transit times L / √(g y₃). The
/// frictionless channel keeps a slow seiche between the discharge inlet (a node of velocity)
/// and the stage outlet (a node of level): a quarter-wave mode of period about 4 L / √(g y₃),
/// which the window of four transits averages out.
const SPINUP_SPANS: f64 = 8.0;
const AVERAGE_SPANS: f64 = 4.0;
/// Manning n of [`Channel::Mixing`] [s m^-1/3]: a concrete or smooth gravel channel.
pub(crate) const MIXING_MANNING_N: f64 = 0.02;

/// The channel around the pier.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// Flat, frictionless, outlet 6 b below the tail; afflux y₁ − y₃.
    Frictionless,
    /// Bed friction and eddy viscosity, outlet 20 b below the tail; afflux against the run
    /// without the pier.
    Mixing,
}

/// One afflux case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AffluxCase {
    /// Downstream Froude number Fr₃ [-].
    pub froude: f64,
    /// Pier width over spacing α [-].
    pub blockage: f64,
    pub shape: PierShape,
    pub model: PierModel,
    /// Resolved model: cells across the pier width.
    pub cells_across_pier: usize,
    pub channel: Channel,
}

/// What a case measured, with the two references.
#[derive(Clone, Debug, PartialEq)]
pub struct AffluxResult {
    pub case: AffluxCase,
    pub cells: usize,
    pub steps: u64,
    /// Largest |∂h/∂t| at the end of the spin-up [m/s] (how steady the flow was).
    pub spinup_dhdt_ms: f64,
    /// Blockage of the solid cells of the resolved pier (their width in the pier's middle row
    /// over b); the nominal α for the drag model.
    pub blockage_cells: f64,
    pub y1_m: f64,
    pub y3_m: f64,
    /// [`Channel::Mixing`]: y₁ and y₃ of the run without the pier (NaN for the frictionless
    /// channel).
    pub y1_without_m: f64,
    pub y3_without_m: f64,
    /// Measured afflux [m]: y₁ − y₃ (frictionless), y₁ − y₁⁰ (mixing).
    pub afflux_m: f64,
    /// Yarnell's afflux [m] for the nominal α and V₃, y₃ (of the run without the pier for the
    /// mixing channel).
    pub yarnell_m: f64,
    /// Momentum-method afflux [m] for the nominal α and the HEC-RAS C_D of the shape.
    pub momentum_m: f64,
}

impl AffluxCase {
    fn width_m(&self) -> f64 {
        self.blockage * SPACING_M
    }
    fn length_m(&self) -> f64 {
        4.0 * self.width_m()
    }
    /// (pier centre s, channel length) [m].
    fn layout(&self) -> (f64, f64) {
        let up = 3.0 * SPACING_M;
        let centre = up + 0.5 * self.length_m();
        let down = match self.channel {
            Channel::Frictionless => 6.0,
            Channel::Mixing => 20.0,
        };
        (centre, up + self.length_m() + down * SPACING_M)
    }
    /// Unit discharge q = V₃ y₃ [m²/s].
    pub(crate) fn unit_discharge(&self) -> f64 {
        self.froude * (G * DEPTH_M).sqrt() * DEPTH_M
    }

    /// The case's scene.
    pub fn scene_text(&self) -> String {
        self.scene_text_with(true)
    }

    /// The case's scene, with or without its pier (the grid is the same either way).
    fn scene_text_with(&self, pier: bool) -> String {
        let (s_p, length) = self.layout();
        let (w, lp) = (self.width_m(), self.length_m());
        let q = self.unit_discharge();
        let transit = length / (G * DEPTH_M).sqrt();
        let shape = match self.shape {
            PierShape::Rectangular => "rectangular",
            PierShape::RoundNosed => "round_nosed",
        };
        let (model, cd) = match self.model {
            PierModel::Drag => ("drag", momentum_cd(self.shape)),
            PierModel::Resolved => ("resolved", momentum_cd(self.shape)),
        };
        let grid = match self.model {
            PierModel::Drag => {
                let across = 4;
                let cell = SPACING_M / across as f64;
                format!(
                    "cells_along = {}\ncells_across = {across}\n",
                    (length / (2.0 * cell)).round() as usize
                )
            }
            PierModel::Resolved => {
                let dn = w / self.cells_across_pier as f64;
                let ds = 1.5 * dn;
                let across = Stretching {
                    stations_m: vec![0.0],
                    cell_m: dn,
                    growth: 1.1,
                    // The fine zone is the pier: its sides fall on nodes.
                    uniform_m: 0.5 * w,
                };
                let along = Stretching {
                    stations_m: vec![s_p],
                    cell_m: ds,
                    growth: 1.1,
                    uniform_m: 0.5 * lp + w,
                };
                // Enough cells for the fine zones and their growth and a quarter more, but
                // fewer than a uniform grid of fine cells would have (which a stretching needs);
                // across, an even count: a node on the pier's axis, so that its sides (the edges
                // of the uniform zone) fall on nodes too.
                let count = |st: &Stretching, lo: f64, hi: f64, even: bool| {
                    let least = (1.25 * st.least_cells(lo, hi)).ceil() as usize + 4;
                    let below_uniform = ((hi - lo) / st.cell_m).ceil() as usize - 1;
                    let n = least.min(below_uniform);
                    n - (n % 2) * usize::from(even)
                };
                let table = |key: &str, st: &Stretching| {
                    format!(
                        "[grid.{key}]\nstations_m = [{}]\ncell_m = {}\nuniform_m = {}\n",
                        st.stations_m[0], st.cell_m, st.uniform_m
                    )
                };
                let nj = count(&across, -0.5 * SPACING_M, 0.5 * SPACING_M, true);
                let ni = count(&along, 0.0, length, false);
                format!(
                    "cells_along = {ni}\ncells_across = {nj}\n{}{}",
                    table("cluster_along", &along),
                    table("cluster_across", &across)
                )
            }
        };
        let flow = match self.channel {
            Channel::Frictionless => "manning_n = 0.0\n".to_string(),
            Channel::Mixing => {
                format!("manning_n = {MIXING_MANNING_N}\n[flow.eddy_viscosity]\n")
            }
        };
        let pier = if pier {
            format!(
                r#"[[piers]]
s_m = {s_p}
n_m = 0.0
width_m = {w}
length_m = {lp}
drag_coefficient = {cd}
model = "{model}"
shape = "{shape}"
"#
            )
        } else {
            String::new()
        };
        format!(
            r#"title = "pier afflux: Fr3 = {fr}, blockage {alpha}, {shape}, {model}, {channel:?}"
[grid]
kind = "straight"
length_m = {length}
width_m = {SPACING_M}
{grid}
[flow]
{flow}[initial]
kind = "depth"
depth_m = {DEPTH_M}
velocity_ms = [{v3}, 0.0]
spinup_s = {spin}
spinup_tolerance_ms = 1e-7
[boundaries.upstream]
kind = "discharge"
discharge_m3s = {qq}
[boundaries.downstream]
kind = "stage"
level_m = {DEPTH_M}
[time]
end_s = {avg}
[output]
backwater_reference = false
{pier}"#,
            channel = self.channel,
            fr = self.froude,
            alpha = self.blockage,
            v3 = q / DEPTH_M,
            spin = SPINUP_SPANS * transit,
            qq = q * SPACING_M,
            avg = AVERAGE_SPANS * transit,
        )
    }

    /// Runs the case: spin-up, then the averaging window (and the same for the channel
    /// without the pier, for [`Channel::Mixing`]).
    pub fn run(&self) -> Result<AffluxResult> {
        let with = self.measure(true)?;
        let without = match self.channel {
            Channel::Frictionless => None,
            Channel::Mixing => Some(self.measure(false)?),
        };
        let q = self.unit_discharge();
        let (afflux, y3_ref) = match &without {
            None => (with.y1 - with.y3, DEPTH_M),
            Some(w) => (with.y1 - w.y1, w.y3),
        };
        let v3 = q / y3_ref;
        Ok(AffluxResult {
            case: *self,
            cells: with.cells,
            steps: with.steps,
            spinup_dhdt_ms: with.spinup_dhdt_ms,
            blockage_cells: with.blockage_cells,
            y1_m: with.y1,
            y3_m: with.y3,
            y1_without_m: without.as_ref().map_or(f64::NAN, |w| w.y1),
            y3_without_m: without.as_ref().map_or(f64::NAN, |w| w.y3),
            afflux_m: afflux,
            yarnell_m: yarnell_afflux(yarnell_k(self.shape), self.blockage, v3, y3_ref, G),
            momentum_m: momentum_upstream_depth(
                q,
                y3_ref,
                self.blockage,
                momentum_cd(self.shape),
                G,
            ) - y3_ref,
        })
    }

    /// One run, with or without the pier: the time-mean depths of sections 1 and 3.
    fn measure(&self, pier: bool) -> Result<Measured> {
        let text = self.scene_text_with(pier);
        let scene = Scene::from_toml(&text, "<pier afflux>", std::path::Path::new("."))?;
        let mut sim = Simulation::new(scene)?;
        let spinup = sim.spinup;
        let (s_p, length) = self.layout();
        let m = &mut sim.model;
        let g = &m.grid;
        let row_of = |s: f64| g.s_rows.partition_point(|&x| x <= s).clamp(1, g.ni) - 1;
        let (r1, r3) = (
            row_of(s_p - 0.5 * self.length_m() - SPACING_M),
            row_of(length - SPACING_M),
        );
        let nj = g.nj;
        let widths: Vec<f64> = (0..nj).map(|j| g.n_cols[j] - g.n_cols[j + 1]).collect();
        let blockage_cells = match &m.solver.solid {
            None => self.blockage,
            Some(solid) => {
                let r = row_of(s_p);
                (0..nj)
                    .filter(|&j| solid.solid[r * nj + j])
                    .map(|j| widths[j])
                    .sum::<f64>()
                    / SPACING_M
            }
        };
        let mean_depth = |h: &[f64], r: usize| {
            (0..nj).map(|j| h[r * nj + j] * widths[j]).sum::<f64>() / SPACING_M
        };
        let end = sim.end_s;
        let (mut t, mut y1, mut y3) = (0.0, 0.0, 0.0);
        let mut steps = sim.spinup.map_or(0, |s| s.steps as u64);
        while t < end {
            let dt = m.stable_dt().min(end - t);
            m.step_flow(dt)?;
            t += dt;
            steps += 1;
            y1 += dt * mean_depth(&m.state.h, r1);
            y3 += dt * mean_depth(&m.state.h, r3);
        }
        Ok(Measured {
            cells: m.grid.n_cells(),
            steps,
            spinup_dhdt_ms: spinup.map_or(f64::NAN, |s| s.max_dhdt_ms),
            blockage_cells,
            y1: y1 / t,
            y3: y3 / t,
        })
    }
}

/// What one run of a case measured.
struct Measured {
    cells: usize,
    steps: u64,
    spinup_dhdt_ms: f64,
    blockage_cells: f64,
    y1: f64,
    y3: f64,
}

/// The CSV header of [`AffluxResult::csv_row`].
#[cfg(test)]
pub(crate) const CSV_HEADER: &str = "froude,blockage,shape,model,channel,cells_across_pier,cells,steps,spinup_dhdt_ms,blockage_cells,y1_m,y3_m,y1_without_m,y3_without_m,afflux_m,yarnell_m,momentum_m,afflux_over_momentum,afflux_over_yarnell";

impl AffluxResult {
    #[cfg(test)]
    pub(crate) fn csv_row(&self) -> String {
        let c = &self.case;
        format!(
            "{},{},{:?},{:?},{:?},{},{},{},{:.1e},{:.4},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.3},{:.3}",
            c.froude,
            c.blockage,
            c.shape,
            c.model,
            c.channel,
            c.cells_across_pier,
            self.cells,
            self.steps,
            self.spinup_dhdt_ms,
            self.blockage_cells,
            self.y1_m,
            self.y3_m,
            self.y1_without_m,
            self.y3_without_m,
            self.afflux_m,
            self.yarnell_m,
            self.momentum_m,
            self.afflux_m / self.momentum_m,
            self.afflux_m / self.yarnell_m
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn resolved(froude: f64, blockage: f64, channel: Channel) -> AffluxResult {
        AffluxCase {
            froude,
            blockage,
            shape: PierShape::Rectangular,
            model: PierModel::Resolved,
            cells_across_pier: 2,
            channel,
        }
        .run()
        .unwrap()
    }

    /// The resolved pier in the channel with friction and eddy viscosity, two cells across the
    /// pier (docs/piers.md: 2 to 8 cells give 40.9-42.3 mm at Fr₃ = 0.5), blockage 0.15 at
    /// Fr₃ = 0.2, 0.35 and 0.5: its afflux within 15 % of the momentum method's with the
    /// bridge-hydraulics C_D = 2.0 (measured 1.01, 0.97, 0.91). All three run before anything
    /// is asserted, so that a failure prints every ratio.
    #[test]
    fn resolved_pier_afflux_with_friction_is_the_momentum_methods_within_15_percent() {
        let runs: Vec<AffluxResult> = [0.2, 0.35, 0.5]
            .into_iter()
            .map(|froude| resolved(froude, 0.15, Channel::Mixing))
            .collect();
        let all: Vec<String> = runs.iter().map(AffluxResult::csv_row).collect();
        let all = format!("{CSV_HEADER}\n{}", all.join("\n"));
        for r in &runs {
            // The pier's sides on nodes: its cells block α (to the node placement's 1e-6).
            assert!((r.blockage_cells - r.case.blockage).abs() < 1e-6, "{all}");
            // Steady, and the wake mixed before section 3: its depth that of the channel
            // without the pier within 0.5 mm.
            assert!(r.spinup_dhdt_ms < 1e-3, "{all}");
            assert!((r.y3_m - r.y3_without_m).abs() < 5e-4, "{all}");
            assert!((r.afflux_m / r.momentum_m - 1.0).abs() < 0.15, "{all}");
        }
        // The afflux grows with the Froude number (the pier's drag with V₁²).
        assert!(runs[0].afflux_m < runs[1].afflux_m && runs[1].afflux_m < runs[2].afflux_m);
    }

    /// The tables of docs/piers.md (minutes each; it prints and asserts nothing, so it is not
    /// part of the suite): `DRIFTWOOD_PIER_TABLE=table cargo test --release -p driftcore --lib
    /// pier_afflux_table -- --ignored --nocapture`, or `=round`, `=convergence`, or one case
    /// `=froude,blockage,cells`; `mixing_` before any of them (`=mixing_table`) for the channel
    /// with friction and eddy viscosity.
    #[test]
    #[ignore = "prints the afflux tables of docs/piers.md; minutes"]
    fn pier_afflux_table() {
        let which = std::env::var("DRIFTWOOD_PIER_TABLE").unwrap_or_else(|_| "table".into());
        println!("{CSV_HEADER}");
        let (rect, round) = (PierShape::Rectangular, PierShape::RoundNosed);
        let (drag, resolved) = (PierModel::Drag, PierModel::Resolved);
        let mut channel = Channel::Frictionless;
        let which = match which.strip_prefix("mixing_") {
            Some(rest) => {
                channel = Channel::Mixing;
                rest.to_string()
            }
            None => which,
        };
        let case = |froude, blockage, shape, model, n| AffluxCase {
            froude,
            blockage,
            shape,
            model,
            cells_across_pier: n,
            channel,
        };
        // Four cells across the pier; two across the narrowest (0.2 m), whose four would take
        // minutes a case.
        let cells = |blockage: f64| if blockage < 0.1 { 2 } else { 4 };
        let mut cases = vec![];
        match which.as_str() {
            // Rectangular piers over the Froude numbers and blockages, both models.
            "table" => {
                for froude in [0.2, 0.35, 0.5, 0.7] {
                    for blockage in [0.05, 0.1, 0.15, 0.25] {
                        cases.push(case(froude, blockage, rect, drag, 0));
                        cases.push(case(froude, blockage, rect, resolved, cells(blockage)));
                    }
                }
            }
            // Round-nosed piers at Fr₃ = 0.5.
            "round" => {
                for blockage in [0.05, 0.1, 0.15, 0.25] {
                    cases.push(case(0.5, blockage, round, drag, 0));
                    cases.push(case(0.5, blockage, round, resolved, cells(blockage)));
                }
            }
            // Grid convergence of the resolved model at Fr₃ = 0.5, α = 0.15.
            "convergence" => {
                for n in [2, 4, 6, 8] {
                    cases.push(case(0.5, 0.15, rect, resolved, n));
                }
            }
            // One case: froude,blockage,cells across the pier (0: the drag model).
            other => {
                let v: Vec<f64> = other.split(',').map(|x| x.parse().unwrap()).collect();
                let model = if v[2] == 0.0 { drag } else { resolved };
                cases.push(case(v[0], v[1], rect, model, v[2] as usize));
            }
        }
        for c in cases {
            let t = std::time::Instant::now();
            match c.run() {
                Ok(r) => println!("{},{:.1}", r.csv_row(), t.elapsed().as_secs_f64()),
                Err(e) => println!("{c:?}: {e}"),
            }
        }
    }
}
