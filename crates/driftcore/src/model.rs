//! The model: the physics and its state — flow, obstacles and (when the scene has them) the
//! driftwood — and one step of the whole of it. Run control lives in [`crate::simulation`].
use crate::coupling::Driftwood;
use crate::error::{Error, Result};
use crate::flow::{FlowSolver, FlowState};
use crate::grid::Grid;
use std::time::Instant;

/// A bridge pier (an oriented rectangle, or one with round ends) in world and channel
/// coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Pier {
    pub x: f64,
    pub y: f64,
    /// Direction of the pier's long axis (the local channel direction) [rad].
    pub angle_rad: f64,
    pub width_m: f64,
    pub length_m: f64,
    pub s_m: f64,
    pub n_m: f64,
    /// How the flow sees it: a drag term, or solid cells with wall faces.
    pub model: crate::scene::schema::PierModel,
    /// Plan shape (the resolved model's cells; the logs see the rectangle).
    pub shape: crate::scene::schema::PierShape,
}

/// A riparian tree zone and the cells it covers.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeZone {
    /// The zone as the scene gives it (`[[trees]]`), checked.
    pub section: crate::scene::schema::TreeSection,
    pub cells: Vec<usize>,
}

/// Flow fields derived from the state, for output and bindings.
#[derive(Clone, Debug, Default)]
pub struct DerivedFields {
    /// Velocity (u, v) = (hu, hv) / h [m/s], zero in dry cells.
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// Water level z_b + h [m].
    pub level: Vec<f64>,
    /// Contravariant velocities U = ξ_x u + ξ_y v, V = η_x u + η_y v (eq. 14) [cells/s].
    pub u_contra: Vec<f64>,
    pub v_contra: Vec<f64>,
}

/// Wall-clock seconds spent in each part of [`Model::step`] since the model was built, and
/// how often each part was entered (so that a test can tell a part that never ran from one
/// that ran fast, without timing anything). The flow solver's own terms are counted in
/// [`crate::flow::SourceWork`]; [`Model::term_work`] puts both together.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepTiming {
    /// The flow solver (all stages, sources, boundaries); with driftwood, the wall time its
    /// step adds to the logs' advance, beside which it runs (all of it on one thread).
    pub flow_s: f64,
    /// The DEM sub-steps of the driftwood, drag sampling included.
    pub dem_s: f64,
    /// Handing the drag impulses back to the flow.
    pub reaction_s: f64,
    /// Calls of the flow solver's step.
    pub flow_calls: u64,
    /// Calls of the driftwood's advance (one per coupled step).
    pub dem_calls: u64,
    /// Calls of the reaction hand-back.
    pub reaction_calls: u64,
}

/// The coupled model of a scene: the flow on its grid, the piers and trees in it and the
/// driftwood, stepped together by [`Model::step`].
#[derive(Debug)]
pub struct Model {
    pub grid: Grid,
    /// The conserved flow variables per cell (h, hu, hv).
    pub state: FlowState,
    pub solver: FlowSolver,
    /// Simulated time [s].
    pub time_s: f64,
    /// Water density ρ [kg/m³].
    pub rho: f64,
    /// Bridge piers (`[[piers]]`): drag on the flow and obstacles to the logs.
    pub piers: Vec<Pier>,
    /// Riparian tree zones (`[[trees]]`) and the cells they cover.
    pub trees: Vec<TreeZone>,
    /// Water volume at t = 0 [m³], for the mass budget.
    pub initial_volume_m3: f64,
    /// The driftwood, when the scene has logs (None: no DEM, no reaction term).
    pub dem: Option<Driftwood>,
    /// Where [`Model::step`] spent its time.
    pub timing: StepTiming,
}

impl Model {
    pub(crate) fn new(
        grid: Grid,
        state: FlowState,
        solver: FlowSolver,
        rho: f64,
        piers: Vec<Pier>,
        trees: Vec<TreeZone>,
        dem: Option<Driftwood>,
    ) -> Model {
        let initial_volume_m3 = state.volume(&grid.metrics.area);
        Model {
            grid,
            state,
            solver,
            time_s: 0.0,
            rho,
            piers,
            trees,
            initial_volume_m3,
            dem,
            timing: StepTiming::default(),
        }
    }

    /// Which build of the hot kernels the flow stages and the DEM sub-steps run
    /// ([`crate::simd`]; the same results): by default the widest the CPU has.
    #[cfg(test)]
    pub(crate) fn set_simd(&mut self, simd: crate::simd::Simd) {
        self.solver.simd = simd;
        if let Some(d) = self.dem.as_mut() {
            d.system.set_simd(simd);
        }
    }

    /// Largest stable flow step now [s].
    pub fn stable_dt(&self) -> f64 {
        self.solver.stable_dt(&self.grid, &self.state, self.time_s)
    }

    /// Advances the whole physics by `dt` [s].
    pub fn step(&mut self, dt: f64) -> Result<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::arg("dt", dt, "a finite step > 0 s"));
        }
        let dry = self.solver.params.dry_depth;
        if let Some(d) = self.dem.as_mut() {
            // The flow solver checks the state it starts from, but the logs sample it first:
            // a NaN or negative depth put into the state from outside is reported here, with
            // its cell, rather than as whatever it does to the logs.
            if let Some(c) = self.state.first_invalid() {
                return Err(crate::flow::state::invalid_state_error(
                    &self.state,
                    c,
                    self.grid.nj,
                    self.time_s,
                ));
            }
            // The logs sample the flow at t while the flow computes its step from the same
            // state into its own buffers (neither writes what the other reads; on one thread
            // one after the other): the same bits as one after the other.
            let (grid, state, solver, time_s) =
                (&self.grid, &self.state, &mut self.solver, self.time_s);
            let t0 = Instant::now();
            let ((logs, dem_s), flow) = rayon::join(
                || {
                    let t0 = Instant::now();
                    (d.advance(grid, state, dt, dry), t0.elapsed().as_secs_f64())
                },
                || solver.step_from(grid, state, dt, time_s),
            );
            let both_s = t0.elapsed().as_secs_f64();
            logs?;
            self.timing.dem_s += dem_s;
            self.timing.dem_calls += 1;
            flow?;
            self.solver.take_step(&mut self.state);
            self.timing.flow_s += (both_s - dem_s).max(0.0);
            self.timing.flow_calls += 1;
        } else {
            let t0 = Instant::now();
            self.solver
                .step(&self.grid, &mut self.state, dt, self.time_s)?;
            self.timing.flow_s += t0.elapsed().as_secs_f64();
            self.timing.flow_calls += 1;
        }
        if let Some(d) = self.dem.as_mut() {
            let t0 = Instant::now();
            d.apply_reaction(&self.grid, &mut self.state, self.rho, dry);
            self.timing.reaction_s += t0.elapsed().as_secs_f64();
            self.timing.reaction_calls += 1;
        }
        self.time_s += dt;
        Ok(())
    }

    /// Advances the flow alone (spin-up: the logs come after it).
    pub(crate) fn step_flow(&mut self, dt: f64) -> Result<()> {
        let t0 = Instant::now();
        self.solver
            .step(&self.grid, &mut self.state, dt, self.time_s)?;
        self.timing.flow_s += t0.elapsed().as_secs_f64();
        self.timing.flow_calls += 1;
        self.time_s += dt;
        Ok(())
    }

    /// Supplies the logs that come at once, into the current flow, and aligns the DEM clock.
    pub(crate) fn supply_initial_logs(&mut self) -> Result<()> {
        let dry = self.solver.params.dry_depth;
        if let Some(d) = self.dem.as_mut() {
            d.system.set_time(self.time_s);
            d.supply_initial(&self.grid, &self.state, dry)?;
        }
        Ok(())
    }

    /// Restarts the clock and the budgets (after a spin-up).
    pub(crate) fn reset_clock(&mut self) {
        self.time_s = 0.0;
        self.timing = StepTiming::default();
        self.solver.volumes = Default::default();
        self.initial_volume_m3 = self.state.volume(&self.grid.metrics.area);
    }

    /// Relative water-volume error: (V − V₀ − in + out) / max(V₀, in, tiny).
    pub fn mass_error(&self) -> f64 {
        let v = self.state.volume(&self.grid.metrics.area);
        let b = self.solver.volumes;
        let scale = self.initial_volume_m3.max(b.inflow_m3).max(1e-300);
        (v - self.initial_volume_m3 - b.inflow_m3 + b.outflow_m3) / scale
    }

    /// u, v, water level and contravariant U, V per cell.
    pub fn derived(&self, out: &mut DerivedFields) {
        let nc = self.grid.n_cells();
        let dry = self.solver.params.dry_depth;
        let m = &self.grid.metrics;
        for v in [
            &mut out.u,
            &mut out.v,
            &mut out.level,
            &mut out.u_contra,
            &mut out.v_contra,
        ] {
            v.resize(nc, 0.0);
        }
        for c in 0..nc {
            let (u, v) = self.state.velocity(c, dry);
            out.u[c] = u;
            out.v[c] = v;
            out.level[c] = self.state.h[c] + self.grid.z_bed[c];
            out.u_contra[c] = m.xi_x[c] * u + m.xi_y[c] * v;
            out.v_contra[c] = m.eta_x[c] * u + m.eta_y[c] * v;
        }
    }

    /// The work of every term this model evaluates, since it was built (the spin-up included:
    /// the solver's counters are not reset with the clock), as (name, count, unit): the
    /// shallow-water update and each term the solver holds in cell evaluations (cells ×
    /// stages), the driftwood in element sub-steps and the reaction in calls. A term that the
    /// scene does not have is not listed, because it is not built.
    pub(crate) fn term_work(&self) -> Vec<(String, u64, &'static str)> {
        let w = &self.solver.work;
        let cells = self.grid.n_cells() as u64;
        let mut out = vec![(
            "shallow water".to_string(),
            w.stages * cells,
            "cell evaluations",
        )];
        for (k, d) in self.solver.drag.iter().enumerate() {
            out.push((
                d.name().to_string(),
                w.drag_cells.get(k).copied().unwrap_or(0),
                "cell evaluations",
            ));
        }
        if self.solver.eddy.is_some() {
            out.push((
                "eddy viscosity".to_string(),
                w.eddy_cells,
                "cell evaluations",
            ));
        }
        if let Some(d) = &self.dem {
            out.push((
                "driftwood DEM".to_string(),
                d.timings().element_substeps,
                "element sub-steps",
            ));
            out.push((
                "driftwood DEM, free logs' long steps".to_string(),
                d.timings().free_element_steps,
                "element steps",
            ));
            out.push((
                "driftwood reaction".to_string(),
                self.timing.reaction_calls,
                "calls",
            ));
        }
        out
    }

    /// Names of the physics terms that this model evaluates each step.
    pub fn active_terms(&self) -> Vec<String> {
        let mut t = vec![format!(
            "shallow water ({} order, HLLC + hydrostatic reconstruction)",
            if self.solver.params.order == crate::flow::Order::Second {
                "second"
            } else {
                "first"
            }
        )];
        t.extend(self.solver.drag.iter().map(|d| d.name().to_string()));
        if let Some(solid) = &self.solver.solid {
            t.push(format!(
                "resolved piers: {} solid cells, slip walls on their faces",
                solid.count()
            ));
        }
        if let Some(steps) = &self.solver.steps {
            t.push(format!(
                "bed steps: {} faces with the energy-conserving stationary contact",
                steps.count()
            ));
        }
        if self.solver.eddy.is_some() {
            t.push("eddy viscosity (eq. 21)".into());
        }
        if let Some(d) = &self.dem {
            let sys = &d.system;
            t.push(format!(
                "driftwood DEM (eqs. 1-10): {} log classes, {} logs to supply, {} obstacles, {} wall segments, dt_dem {:.3e} s (limit {:.3e} s)",
                sys.classes().len(),
                d.slots.len(),
                sys.obstacles().len(),
                sys.walls().len(),
                sys.dt_dem(),
                sys.dt_limit()
            ));
            for (c, shape) in sys.classes().iter().zip(sys.shapes()) {
                t.push(format!(
                    "  log class \"{}\": L = {} m, d = {} m, {} elements, σ/ρ = {}, mass {:.1} kg, draft {:.3} m, C_D = {}",
                    c.name, c.length_m, c.diameter_m, shape.n_elements, c.density_ratio, shape.body_mass, shape.draft_m, c.drag_coefficient
                ));
            }
            let p = sys.params();
            let on = |b: bool| if b { "on" } else { "off" };
            t.push(format!(
                "  DEM savings: sub-step from the lightest {} pair (dem.step_mass), local time steps {} (long steps of at most {:.3} m, dem.local_steps; piers, trees and banks judged {}, dem.split_exact_static), sleeping islands {} (below {} m/s for {} s, dem.sleep; calm logs without their whole cluster {}, woken by logs faster than {} m/s, dem.sleep_calm_logs), samples kept {} (within {} cell, dem.resample_cells); element pair and all off = the uniform sub-step reference; cached cell velocity forms {} (dem.cell_forms); sub-step within {} of the contacts' stability limit (dem.contact_stability), dashpots of logs pressed along their length bounded to the sub-step {} (dem.bounded_damping)",
                match p.step_mass {
                    crate::dem::ContactMass::Body => "body",
                    crate::dem::ContactMass::Element => "element",
                },
                on(p.local_steps),
                p.free_step_m,
                if p.split_exact_static { "by distance" } else { "by box" },
                on(p.sleep),
                p.sleep_speed_ms,
                p.sleep_after_s,
                on(p.sleep_calm_logs),
                p.wake_speed_ms,
                on(p.resample_cells > 0.0),
                p.resample_cells,
                on(p.cell_forms),
                p.contact_stability,
                on(p.bounded_damping)
            ));
            let f = p.forces;
            t.push(format!(
                "  forces on logs: surface slope {} (dem.surface_slope_force), fluid acceleration {} (dem.fluid_acceleration_force), drag {} (dem.drag), floating elements see the {} velocity (dem.floating_velocity); the paper: off, off, isotropic, depth-averaged",
                on(f.surface_slope),
                on(f.fluid_acceleration),
                match f.drag {
                    crate::dem::DragModel::Isotropic => "isotropic".to_string(),
                    crate::dem::DragModel::NormalAxial { axial_ratio } =>
                        format!("normal/axial (axial ratio {axial_ratio})"),
                },
                if f.surface_velocity {
                    "surface (secondary flow of bends)"
                } else {
                    "depth-averaged"
                }
            ));
            t.push(format!(
                "  trapped: contact cluster on an obstacle, speed and spin below {} m/s for {} s (driftwood.trapped_speed_ms, driftwood.trapped_after_s)",
                d.trapping.rule.speed_ms, d.trapping.rule.after_s
            ));
            t.push("driftwood reaction on the flow (eqs. 18-20, first term)".into());
        }
        t
    }
}

#[cfg(test)]
mod tests {
    //! "Leave out what the scene does not need" (DESIGN §5): a scene without logs, trees, piers
    //! or eddy viscosity builds none of them and never enters them. Asserted on what was built
    //! and on call and work counters, never on time.
    use crate::{Scene, Simulation};

    /// The solver tests' meander with every flow term a scene can switch on (Manning
    /// friction, eddy viscosity, riparian trees, a pier), second order.
    fn full() -> String {
        crate::flow::solver::tests::MEANDER.replace("ORDER", "2")
    }

    /// The same channel with Manning friction alone: no eddy viscosity, no trees, no piers,
    /// no logs (the trees and piers are the last tables of [`full`]).
    fn lean() -> String {
        let full = full();
        let tables = full.find("[[trees]]").expect("the meander has trees");
        full[..tables].replace("[flow.eddy_viscosity]\nalpha = 0.07\n", "")
    }

    /// `steps` steps of the scene `text`, and its number of cells (the unit of the work
    /// counters).
    fn run(text: &str, steps: u64) -> (Simulation, u64) {
        let scene = Scene::from_toml(text, "<test>", std::path::Path::new(".")).expect("scene");
        let mut sim = Simulation::new(scene).expect("builds");
        for _ in 0..steps {
            sim.step().expect("step");
        }
        let cells = sim.model.grid.n_cells() as u64;
        (sim, cells)
    }

    fn drag_names(sim: &Simulation) -> Vec<&'static str> {
        sim.model.solver.drag.iter().map(|d| d.name()).collect()
    }

    #[test]
    fn a_flow_only_scene_builds_and_enters_nothing_else() {
        let steps = 25;
        let (sim, cells) = run(&lean(), steps);
        let m = &sim.model;
        // not built
        assert!(m.dem.is_none(), "no logs: no DEM");
        assert!(
            m.solver.eddy.is_none(),
            "eddy viscosity off: no diffusion pass"
        );
        assert_eq!(
            drag_names(&sim),
            ["bed friction (Manning)"],
            "no tree or pier term"
        );
        assert!(m.trees.is_empty() && m.piers.is_empty());
        let terms = m.active_terms().join("\n");
        for absent in ["eddy", "trees", "pier", "driftwood"] {
            assert!(!terms.contains(absent), "{absent} in {terms}");
        }
        // never entered: zero calls, zero work, and not a single clock reading
        let t = m.timing;
        assert_eq!((t.dem_calls, t.reaction_calls), (0, 0));
        assert_eq!((t.dem_s, t.reaction_s), (0.0, 0.0));
        assert_eq!(t.flow_calls, steps);
        let w = &m.solver.work;
        assert_eq!(w.stages, 2 * steps, "second order: two stages a step");
        assert_eq!(w.eddy_cells, 0);
        // friction sees every cell once per stage, nothing else is listed
        assert_eq!(w.drag_cells, [2 * steps * cells]);
        let summary = sim.summary();
        assert!(summary.dem.is_none());
        let names: Vec<&str> = summary.terms.iter().map(|t| t.0.as_str()).collect();
        assert_eq!(names, ["shallow water", "bed friction (Manning)"]);
        assert_eq!(summary.terms[0].1, 2 * steps * cells);
        let text = summary.to_string();
        assert!(
            !text.contains("driftwood") && !text.contains("eddy"),
            "{text}"
        );
    }

    #[test]
    fn the_same_channel_with_every_flow_term_counts_each() {
        // the counterpart: the counters above are zero because the terms are absent, not
        // because nothing is counted
        let steps = 10;
        let (sim, cells) = run(&full(), steps);
        let m = &sim.model;
        assert_eq!(
            drag_names(&sim),
            [
                "bed friction (Manning)",
                "riparian trees (vegetation drag)",
                "pier drag"
            ]
        );
        let w = &m.solver.work;
        assert_eq!(w.drag_cells, vec![2 * steps * cells; 3]);
        // every cell's stresses at least once per stage (a block recomputes one row upstream)
        assert!(w.eddy_cells >= 2 * steps * cells, "{}", w.eddy_cells);
        let names: Vec<String> = sim.summary().terms.into_iter().map(|t| t.0).collect();
        assert_eq!(names.len(), 5, "{names:?}");
        assert_eq!(names[4], "eddy viscosity");
        assert!(m.dem.is_none() && m.timing.dem_calls == 0);
    }
}
