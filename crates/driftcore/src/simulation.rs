//! Run control (STYLE §4): the clock, stop conditions, spin-up, output schedule, progress and
//! the run summary. The physics is in [`crate::model`].
use crate::coupling::Driftwood;
use crate::diagnostics::{self, Diagnostic};
use crate::error::{Error, Result};
use crate::flow::FlowState;
use crate::grid::Grid;
use crate::model::{DerivedFields, Model, Pier, StepTiming, TreeZone};
use crate::output::{CsvWriter, FlowFrame, GridData, OutputWriter};
use crate::output_layout;
use crate::scene::{build::build_model, Scene};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// What the progress callback sees after each step.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub time_s: f64,
    pub end_s: f64,
    pub steps: u64,
    pub dt_s: f64,
    pub wall_s: f64,
}

/// How a spin-up ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpinupReport {
    pub simulated_s: f64,
    pub steps: u64,
    pub converged: bool,
    /// max |∂h/∂t| at the end [m/s].
    pub max_dhdt_ms: f64,
    /// |Q_out − Q_in| / Q_in at the end.
    pub discharge_imbalance: f64,
    /// Wall-clock time of the spin-up [s].
    pub wall_s: f64,
}

/// Closing numbers of a run.
#[derive(Clone, Debug)]
pub struct RunSummary {
    pub cells: usize,
    pub steps: u64,
    pub simulated_s: f64,
    pub wall_s: f64,
    pub cell_updates_per_s: f64,
    pub mass_error: f64,
    pub saved_steps: usize,
    pub spinup: Option<SpinupReport>,
    /// Where the model's steps spent their wall time.
    pub timing: StepTiming,
    /// Wall time the reference run without driftwood (backwater) added to the steps, if
    /// any: it runs beside the coupled step, so this is the part the coupled step did not
    /// cover (all of it on one thread) [s].
    pub reference_wall_s: Option<f64>,
    /// The driftwood's own phases (sampling, neighbour list, contacts, bodies, ...), if any.
    pub dem: Option<crate::dem::DemTimings>,
    /// Work of every term the model evaluates, spin-up included (`Model::term_work`): terms
    /// the scene does not have are not built and not listed.
    pub terms: Vec<(String, u64, &'static str)>,
}

impl std::fmt::Display for RunSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(s) = self.spinup {
            writeln!(
                f,
                "spin-up: {:.1} s simulated in {} steps, {:.3} s wall, {} (max |dh/dt| = {:.2e} m/s, |Qout-Qin|/Qin = {:.2e})",
                s.simulated_s,
                s.steps,
                s.wall_s,
                if s.converged { "converged" } else { "NOT converged within initial.spinup_s" },
                s.max_dhdt_ms,
                s.discharge_imbalance
            )?;
        }
        write!(
            f,
            "cells {}  steps {}  simulated {:.3} s  wall {:.3} s  cell updates/s {:.3e}  mass error {:.2e}  saved steps {}",
            self.cells, self.steps, self.simulated_s, self.wall_s, self.cell_updates_per_s, self.mass_error, self.saved_steps
        )?;
        let t = &self.timing;
        let pct = |x: f64| 100.0 * x / self.wall_s.max(1e-300);
        // with driftwood the flow steps beside the logs: its share is what it adds
        let beside = if t.dem_calls > 0 {
            " (beside the driftwood) +"
        } else {
            " "
        };
        write!(
            f,
            "\nwall time: flow{beside}{:.3} s ({:.0} %)",
            t.flow_s,
            pct(t.flow_s)
        )?;
        if t.dem_s > 0.0 || t.reaction_s > 0.0 {
            write!(
                f,
                ", driftwood {:.3} s ({:.0} %), reaction {:.3} s ({:.0} %)",
                t.dem_s,
                pct(t.dem_s),
                t.reaction_s,
                pct(t.reaction_s)
            )?;
        }
        if let Some(r) = self.reference_wall_s {
            write!(
                f,
                ", reference run without logs (beside the coupled step) +{:.3} s ({:.0} %)",
                r,
                pct(r)
            )?;
        }
        let other =
            self.wall_s - t.flow_s - t.dem_s - t.reaction_s - self.reference_wall_s.unwrap_or(0.0);
        write!(
            f,
            ", output and the rest {:.3} s ({:.0} %)",
            other.max(0.0),
            pct(other.max(0.0))
        )?;
        if self.simulated_s > 0.0 {
            write!(
                f,
                "; {:.3} s wall per simulated second",
                self.wall_s / self.simulated_s
            )?;
        }
        if !self.terms.is_empty() {
            let parts: Vec<String> = self
                .terms
                .iter()
                .map(|(name, n, unit)| format!("{name} {:.3e} {unit}", *n as f64))
                .collect();
            write!(
                f,
                "\nterms evaluated (spin-up included): {}",
                parts.join(", ")
            )?;
        }
        Ok(())
    }
}

impl Scene {
    /// Runs every check [`Simulation::new`] makes that needs no flow: the keys and values of
    /// every section, the grid (built, with its metrics), the bed, the boundaries, the piers,
    /// trees and logs (built), the memory budget and the run control, with the same errors
    /// (key, line, what is allowed). Nothing is spun up or run. Left to `Simulation::new`:
    /// what depends on the flow after the spin-up (the supply regions wet, the initial logs
    /// placed, a fixed time step within the CFL limit).
    pub fn validate(&self) -> Result<()> {
        let model = build_model(self)?;
        Simulation::assemble(self.clone(), model).map(drop)
    }
}

pub struct Simulation {
    pub model: Model,
    pub scene: Scene,
    pub end_s: f64,
    pub output_interval_s: f64,
    max_dt_s: f64,
    fixed_dt_s: Option<f64>,
    pub(crate) next_output_s: f64,
    pub(crate) writer: Option<OutputWriter>,
    pub steps: u64,
    pub wall_s: f64,
    pub saved_steps: usize,
    pub spinup: Option<SpinupReport>,
    /// Wall time the reference run added to the steps ([`RunSummary::reference_wall_s`]) [s].
    pub reference_wall_s: f64,
    pub(crate) last_dt: f64,
    derived: DerivedFields,
    /// With driftwood and `output.backwater_reference`: the same scene without logs, flow only,
    /// kept at the same time as `model`; the backwater rise is measured against it.
    pub reference: Option<Model>,
    pub(crate) csv: Option<CsvWriter>,
    /// The diagnostics rows saved to the open output (time, then the values in the order of
    /// [`Simulation::diagnostics_series`]); those of the file a resumed run continues.
    pub(crate) saved_diagnostics: Vec<Vec<f64>>,
    /// `output.checkpoint_interval_min` in seconds ([`crate::checkpoint`]).
    pub(crate) checkpoint_interval_s: f64,
    /// When the last checkpoint was written (or the simulation built).
    pub(crate) last_checkpoint: Instant,
    /// Sequence number of the next checkpoint.
    pub(crate) checkpoint_sequence: u64,
}

/// The flow of a scene after its spin-up, shared by runs that differ only in their driftwood
/// (the seeds of an ensemble, a sweep over log length): each starts from it instead of
/// spinning up again.
#[derive(Clone, Debug)]
pub struct FlowStart {
    key: String,
    state: crate::flow::FlowState,
    pub spinup: Option<SpinupReport>,
}

impl FlowStart {
    /// Builds the scene's flow alone and spins it up.
    pub fn of(scene: &Scene) -> Result<FlowStart> {
        FlowStart::of_until(scene, &AtomicBool::new(false))
    }

    /// [`FlowStart::of`] whose spin-up stops when `stop` is set ([`Simulation::new_until`]).
    pub(crate) fn of_until(scene: &Scene, stop: &AtomicBool) -> Result<FlowStart> {
        let mut flow_only = scene.clone();
        flow_only.file.driftwood = None;
        let sim = Simulation::new_until(flow_only, stop)?;
        Ok(FlowStart {
            key: FlowStart::key(scene),
            state: sim.model.state,
            spinup: sim.spinup,
        })
    }

    /// Scenes with the same key have the same spin-up: the scene text without its
    /// `[driftwood]` and `[dem]` tables (and the directory its paths are read from). The
    /// spin-up is flow alone, and `[dem]` is read only to build the logs of `[driftwood]`, so
    /// a reference run with the DEM's savings off shares the spin-up of the run with them on.
    pub fn key(scene: &Scene) -> String {
        // A scene's text always parses (it was parsed to build the scene); if it did not, the
        // whole text is the key, so that it can share a spin-up only with itself.
        let flow = toml::from_str::<toml::Table>(&scene.text)
            .ok()
            .and_then(|mut doc| {
                doc.remove("driftwood");
                doc.remove("dem");
                toml::to_string(&doc).ok()
            })
            .unwrap_or_else(|| scene.text.clone());
        format!("{}\n{flow}", scene.base_dir.display())
    }
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Simulation({} × {} cells, t = {:.3} / {:.3} s)",
            self.model.grid.ni, self.model.grid.nj, self.model.time_s, self.end_s
        )
    }
}

impl Simulation {
    /// Builds the model of a scene (all validation happens here) and runs its spin-up.
    pub fn new(scene: Scene) -> Result<Simulation> {
        Simulation::new_until(scene, &AtomicBool::new(false))
    }

    /// [`Simulation::new`] whose spin-up stops when `stop` is set (e.g. on Ctrl-C, from another
    /// thread), checked every flow step: then `Error::Interrupted` with the spin-up time
    /// reached, and no simulation.
    pub fn new_until(scene: Scene, stop: &AtomicBool) -> Result<Simulation> {
        Simulation::start(scene, None, stop)
    }

    /// Like [`Simulation::new`], but starts from a spin-up already made for a scene that
    /// differs from this one only in its `[driftwood]` and `[dem]` tables (e.g. the seed): the result is
    /// bitwise the same as spinning up again, since the spin-up is flow only.
    pub fn from_flow_start(scene: Scene, start: &FlowStart) -> Result<Simulation> {
        if FlowStart::key(&scene) != start.key {
            return Err(Error::arg(
                "flow start",
                &scene.source,
                "a scene that differs from the spun-up one only in [driftwood] and [dem]",
            ));
        }
        Simulation::start(scene, Some(start), &AtomicBool::new(false))
    }

    fn start(
        scene: Scene,
        flow_start: Option<&FlowStart>,
        stop: &AtomicBool,
    ) -> Result<Simulation> {
        let model = build_model(&scene)?;
        let mut sim = Simulation::assemble(scene, model)?;
        let spin = sim.scene.file.initial.spinup_s;
        if let Some(start) = flow_start {
            sim.model.state.clone_from(&start.state);
            sim.model.reset_clock();
            sim.spinup = start.spinup;
        } else if spin > 0.0 {
            let tol = sim.scene.file.initial.spinup_tolerance_ms;
            sim.spinup = Some(sim.spin_up(spin, tol, stop)?);
        }
        if let Some(w) = &sim.scene.file.driftwood {
            let dry = sim.model.solver.params.dry_depth;
            crate::scene::driftwood::check_supply_regions_wet(
                w,
                &sim.model.grid,
                &sim.model.state.h,
                dry,
                sim.scene.file.boundaries.upstream.hydrograph.is_none(),
            )
            .and_then(|()| {
                sim.model
                    .supply_initial_logs()
                    .map_err(|e| crate::scene::driftwood::initial_supply_error(w, e))
            })
            .map_err(|e| sim.scene.locate_error(e))?;
        }
        if sim.model.dem.is_some() && sim.scene.file.output.backwater_reference {
            sim.reference = Some(sim.reference_model()?);
        }
        // A fixed step above the CFL limit of the initial state is a scene error, before any
        // output is opened; [`Simulation::step`] checks it again every step as the flow changes.
        sim.check_fixed_dt()?;
        Ok(sim)
    }

    /// The run control around a model just built from `scene`, at t = 0, before any spin-up.
    /// (Its checks are also those of [`Scene::validate`].)
    pub(crate) fn assemble(scene: Scene, model: Model) -> Result<Simulation> {
        let minutes = scene.file.output.checkpoint_interval_min;
        if !(minutes.is_finite() && minutes >= 0.0) {
            return Err(scene.locate_error(Error::arg(
                "output.checkpoint_interval_min",
                minutes,
                "a finite wall time >= 0 [min] (0: a checkpoint after every flow step)",
            )));
        }
        let t = &scene.file.time;
        Ok(Simulation {
            end_s: t.end_s,
            output_interval_s: scene.file.output.interval_s,
            max_dt_s: t.max_dt_s.unwrap_or(f64::INFINITY),
            fixed_dt_s: t.fixed_dt_s,
            next_output_s: 0.0,
            writer: None,
            steps: 0,
            wall_s: 0.0,
            saved_steps: 0,
            spinup: None,
            reference_wall_s: 0.0,
            last_dt: 0.0,
            derived: DerivedFields::default(),
            reference: None,
            csv: None,
            saved_diagnostics: Vec::new(),
            checkpoint_interval_s: 60.0 * minutes,
            last_checkpoint: Instant::now(),
            checkpoint_sequence: 0,
            model,
            scene,
        })
    }

    /// `time.fixed_dt_s`, if set, against the CFL limit of the state now.
    fn check_fixed_dt(&self) -> Result<()> {
        let Some(fixed) = self.fixed_dt_s else {
            return Ok(());
        };
        let stable = self.model.stable_dt();
        if fixed > stable * (1.0 + 1e-12) {
            let t = self.model.time_s;
            return Err(self.scene.locate_error(Error::arg(
                "time.fixed_dt_s",
                fixed,
                &format!("at most the CFL limit, {stable:.4e} s at t = {t:.3} s (or remove it for the adaptive step)"),
            )));
        }
        Ok(())
    }

    /// The scene without driftwood, in the flow state the model has now (after its spin-up,
    /// which is flow only and so the same for both).
    pub(crate) fn reference_model(&self) -> Result<Model> {
        let mut scene = self.scene.clone();
        scene.file.driftwood = None;
        let mut r = build_model(&scene)?;
        r.state.clone_from(&self.model.state);
        r.reset_clock();
        r.time_s = self.model.time_s;
        Ok(r)
    }

    /// Brings the reference run without driftwood to `target` \[s\] with its own stable
    /// steps (each no longer than `max_dt_s`).
    fn advance_reference(reference: Option<&mut Model>, target: f64, max_dt_s: f64) -> Result<()> {
        let Some(r) = reference else {
            return Ok(());
        };
        while r.time_s < target {
            let dt = r.stable_dt().min(max_dt_s).min(target - r.time_s);
            if !(dt > 0.0 && dt.is_finite()) {
                break;
            }
            r.step_flow(dt).map_err(|e| match e {
                Error::Numerical {
                    time_s,
                    i,
                    j,
                    message,
                } => Error::Numerical {
                    time_s,
                    i,
                    j,
                    message: format!("in the reference run without driftwood: {message}"),
                },
                e => e,
            })?;
            if target - r.time_s <= 1e-12 * target.max(1.0) {
                r.time_s = target;
            }
        }
        Ok(())
    }

    /// Names and units of the diagnostics this run records (its `/diagnostics` and CSV).
    pub fn diagnostics_series(&self) -> Vec<(&'static str, &'static str)> {
        diagnostics::series(&self.model, self.reference.as_ref())
    }

    /// The diagnostics now, as (name, unit, value) records in the order of
    /// [`Simulation::diagnostics_series`].
    pub fn diagnostics_now(&self) -> Vec<Diagnostic> {
        diagnostics::record(&self.model, self.reference.as_ref(), self.last_dt)
    }

    /// The value now of the diagnostic `name`; None if this run does not record it.
    pub fn diagnostic(&self, name: &str) -> Option<f64> {
        self.diagnostics_now()
            .iter()
            .find(|d| d.name == name)
            .map(|d| d.value)
    }

    /// The diagnostics rows saved to the output so far, one per output step (what
    /// `/diagnostics` and the CSV hold): the time [s], then the values in the order of
    /// [`Simulation::diagnostics_series`]. Empty until [`Simulation::open_output`].
    pub fn diagnostics_history(&self) -> &[Vec<f64>] {
        &self.saved_diagnostics
    }

    /// The last flow step taken [s] (0 before the first).
    pub fn last_dt(&self) -> f64 {
        self.last_dt
    }

    /// Simulated time [s] (0 at the end of the spin-up).
    pub fn time_s(&self) -> f64 {
        self.model.time_s
    }

    /// Whether the run has not reached its end time yet.
    pub fn is_running(&self) -> bool {
        self.model.time_s < self.end_s
    }

    /// The grid of the flow.
    pub fn grid(&self) -> &Grid {
        &self.model.grid
    }

    /// The conserved flow variables h, hu, hv now.
    pub fn flow_state(&self) -> &FlowState {
        &self.model.state
    }

    /// Writes the derived fields of the flow now (velocities, level, contravariant
    /// velocities) into `out` ([`Model::derived`]).
    pub fn derived_fields(&self, out: &mut DerivedFields) {
        self.model.derived(out)
    }

    /// The largest stable flow step now [s] (CFL limit).
    pub fn stable_dt(&self) -> f64 {
        self.model.stable_dt()
    }

    /// Relative water-volume error ([`Model::mass_error`]) [-].
    pub fn mass_error(&self) -> f64 {
        self.model.mass_error()
    }

    /// The physics terms evaluated each step.
    pub fn active_terms(&self) -> Vec<String> {
        self.model.active_terms()
    }

    /// Water volume Σ h A [m³].
    pub fn volume_m3(&self) -> f64 {
        self.model.state.volume(&self.model.grid.metrics.area)
    }

    /// The bridge piers of the scene.
    pub fn piers(&self) -> &[Pier] {
        &self.model.piers
    }

    /// The riparian tree zones of the scene.
    pub fn trees(&self) -> &[TreeZone] {
        &self.model.trees
    }

    /// The driftwood, when the scene has logs.
    pub fn driftwood(&self) -> Option<&Driftwood> {
        self.model.dem.as_ref()
    }

    /// See [`Simulation::driftwood`].
    pub fn driftwood_mut(&mut self) -> Option<&mut Driftwood> {
        self.model.dem.as_mut()
    }

    /// Logs of the scene: all the output slots it will ever fill (0 without driftwood).
    pub fn n_log_slots(&self) -> usize {
        self.driftwood().map_or(0, |d| d.slots.len())
    }

    /// Water level along the centreline ([`diagnostics::centreline_profile`]) of this run,
    /// or with `reference` of its reference run without driftwood (None when it has none).
    pub fn centreline_profile(&self, reference: bool) -> Option<(Vec<f64>, Vec<f64>)> {
        let model = if reference {
            self.reference.as_ref()?
        } else {
            &self.model
        };
        Some(diagnostics::centreline_profile(model))
    }

    /// Runs the flow alone until max |∂h/∂t| < `tol` and |Q_out − Q_in| < 0.1 % Q_in, or for
    /// `max_s`; then restarts the clock at 0. Stops with `Error::Interrupted` when `stop` is set.
    fn spin_up(&mut self, max_s: f64, tol: f64, stop: &AtomicBool) -> Result<SpinupReport> {
        let mut t = 0.0;
        let mut steps = 0;
        let mut prev = self.model.state.h.clone();
        let (mut dhdt, mut imbalance) = (f64::INFINITY, f64::INFINITY);
        let mut converged = false;
        let started = Instant::now();
        while t < max_s {
            if stop.load(Ordering::Relaxed) {
                return Err(Error::Interrupted { time_s: t });
            }
            let dt = self.model.stable_dt().min(self.max_dt_s).min(max_s - t);
            let (vin, vout) = (
                self.model.solver.volumes.inflow_m3,
                self.model.solver.volumes.outflow_m3,
            );
            self.model.step_flow(dt)?;
            t += dt;
            steps += 1;
            dhdt = self
                .model
                .state
                .h
                .iter()
                .zip(&prev)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / dt;
            let qin = (self.model.solver.volumes.inflow_m3 - vin) / dt;
            let qout = (self.model.solver.volumes.outflow_m3 - vout) / dt;
            imbalance = if qin > 0.0 {
                (qout - qin).abs() / qin
            } else {
                0.0
            };
            prev.copy_from_slice(&self.model.state.h);
            if dhdt < tol && imbalance < 1e-3 {
                converged = true;
                break;
            }
        }
        self.model.reset_clock();
        Ok(SpinupReport {
            simulated_s: t,
            steps,
            converged,
            max_dhdt_ms: dhdt,
            discharge_imbalance: imbalance,
            wall_s: started.elapsed().as_secs_f64(),
        })
    }

    /// Opens the HDF5 output (and its XDMF sidecar) and the diagnostics CSV beside it
    /// (`OUT.csv`), writes the state at the current time and the first checkpoint
    /// ([`crate::checkpoint`]). Call after construction, so a bad scene never creates a file.
    pub fn open_output(&mut self, path: &Path) -> Result<()> {
        let writer = self.create_writer(path)?;
        self.csv = Some(CsvWriter::create(
            &path.with_extension("csv"),
            &self.diagnostics_series(),
        )?);
        self.writer = Some(writer);
        self.saved_diagnostics.clear();
        self.next_output_s = self.model.time_s;
        self.save()?;
        self.write_checkpoint()
    }

    /// Writes the state now to a new HDF5 file at `path` (one saved step, the same layout,
    /// sidecar beside it) and closes it; the run's own output, if any, is not touched.
    pub fn write_snapshot(&mut self, path: &Path) -> Result<()> {
        let mut w = self.create_writer(path)?;
        self.write_frame(&mut w)?;
        w.close()
    }

    fn create_writer(&self, path: &Path) -> Result<OutputWriter> {
        let g = &self.model.grid;
        let grid = GridData {
            ni: g.ni,
            nj: g.nj,
            x_nodes: &g.x,
            y_nodes: &g.y,
            z_bed: &g.z_bed,
            area: &g.metrics.area,
            x_cells: &g.metrics.xc,
            y_cells: &g.metrics.yc,
        };
        let layout = self
            .model
            .dem
            .as_ref()
            .map(output_layout::LogLayoutData::new);
        let w = OutputWriter::create(
            path,
            &grid,
            layout.as_ref().map(|l| l.layout()).as_ref(),
            &self.scene.text,
            env!("CARGO_PKG_VERSION"),
            &self.diagnostics_series(),
        )?;
        w.write_scene_dir(&self.scene.base_dir)?;
        Ok(w)
    }

    /// Appends the flow, logs and diagnostics now to `w`; returns the diagnostics.
    fn write_frame(&mut self, w: &mut OutputWriter) -> Result<Vec<Diagnostic>> {
        self.model.derived(&mut self.derived);
        let d = &self.derived;
        w.write_flow(&FlowFrame {
            time_s: self.model.time_s,
            depth: &self.model.state.h,
            u: &d.u,
            v: &d.v,
            level: &d.level,
            u_contra: &d.u_contra,
            v_contra: &d.v_contra,
        })?;
        if let Some(dw) = &self.model.dem {
            let f = output_layout::LogFrameData::new(dw);
            w.write_logs(&f.frame(self.model.time_s))?;
        }
        let now = self.diagnostics_now();
        w.write_diagnostics(self.model.time_s, &now)?;
        Ok(now)
    }

    fn save(&mut self) -> Result<()> {
        let Some(mut w) = self.writer.take() else {
            return Ok(());
        };
        let written = self.write_frame(&mut w);
        self.writer = Some(w);
        // The writer checked the names against its `/diagnostics` (and so against the CSV
        // header, made from the same series); from here on the values are a table row.
        let now = written?;
        let mut row = Vec::with_capacity(now.len() + 1);
        row.push(self.model.time_s);
        row.extend(now.iter().map(|d| d.value));
        if let Some(c) = self.csv.as_mut() {
            c.append(row[0], &row[1..])?;
        }
        self.saved_diagnostics.push(row);
        self.saved_steps += 1;
        self.next_output_s += self.output_interval_s;
        Ok(())
    }

    /// One flow step, clipped so that output times and the end time are hit exactly.
    pub fn step(&mut self) -> Result<f64> {
        let t = self.model.time_s;
        let stable = self.model.stable_dt();
        let mut dt = match self.fixed_dt_s {
            Some(fixed) => {
                self.check_fixed_dt()?;
                fixed
            }
            None => stable.min(self.max_dt_s),
        };
        if !dt.is_finite() {
            // A dry domain with no inflow: nothing moves; jump to the next event.
            dt = (self.end_s - t).max(1e-9);
        }
        if self.writer.is_some()
            && t + dt > self.next_output_s - 1e-9 * dt.max(1.0)
            && self.next_output_s > t
        {
            dt = self.next_output_s - t;
        }
        if t + dt > self.end_s {
            dt = self.end_s - t;
        }
        let started = Instant::now();
        // The reference run without driftwood does not depend on the coupled step: it takes
        // its steps to the same time beside it (on one thread after it), on the cores the
        // DEM's fork-join leaves idle. Either takes the same steps as one after the other.
        let target = t + dt;
        let max_dt_s = self.max_dt_s;
        let ((stepped, coupled_s), reference) = rayon::join(
            || {
                let started = Instant::now();
                (self.model.step(dt), started.elapsed().as_secs_f64())
            },
            || Self::advance_reference(self.reference.as_mut(), target, max_dt_s),
        );
        stepped?;
        reference?;
        let wall = started.elapsed().as_secs_f64();
        // what the reference added to the step's wall time (all of it on one thread)
        self.reference_wall_s += (wall - coupled_s).max(0.0);
        self.wall_s += wall;
        self.steps += 1;
        self.last_dt = dt;
        if self.writer.is_some() && self.model.time_s >= self.next_output_s - 1e-9 {
            self.save()?;
        }
        self.checkpoint_if_due()?;
        Ok(dt)
    }

    /// Runs to the end time. `progress` is called after every step and may return false to stop
    /// (an interrupt); then `Error::Interrupted` is returned and the simulation stays usable.
    pub fn run(&mut self, mut progress: impl FnMut(&Progress) -> bool) -> Result<RunSummary> {
        self.run_until(self.end_s, &mut progress)
    }

    /// Runs to simulated time `t_end` (≤ the scene's end time).
    pub fn run_until(
        &mut self,
        t_end: f64,
        mut progress: impl FnMut(&Progress) -> bool,
    ) -> Result<RunSummary> {
        let target = t_end.min(self.end_s);
        let saved_end = self.end_s;
        self.end_s = target;
        let result = (|| {
            while self.model.time_s < target - 1e-12 * target.max(1.0) {
                let dt = self.step()?;
                let p = Progress {
                    time_s: self.model.time_s,
                    end_s: target,
                    steps: self.steps,
                    dt_s: dt,
                    wall_s: self.wall_s,
                };
                if !progress(&p) {
                    return Err(Error::Interrupted {
                        time_s: self.model.time_s,
                    });
                }
            }
            Ok(())
        })();
        self.end_s = saved_end;
        result?;
        if let Some(w) = self.writer.as_mut() {
            w.flush()?;
        }
        Ok(self.summary())
    }

    /// Closes the output file (releasing HDF5's lock so other readers can open it) and the CSV.
    pub fn close_output(&mut self) -> Result<()> {
        self.csv = None;
        match self.writer.take() {
            Some(w) => w.close(),
            None => Ok(()),
        }
    }

    pub fn summary(&self) -> RunSummary {
        let cells = self.model.grid.n_cells();
        RunSummary {
            cells,
            steps: self.steps,
            simulated_s: self.model.time_s,
            wall_s: self.wall_s,
            cell_updates_per_s: if self.wall_s > 0.0 {
                cells as f64 * self.steps as f64 / self.wall_s
            } else {
                0.0
            },
            mass_error: self.model.mass_error(),
            saved_steps: self.saved_steps,
            spinup: self.spinup,
            timing: self.model.timing,
            reference_wall_s: self.reference.as_ref().map(|_| self.reference_wall_s),
            dem: self.model.dem.as_ref().map(|d| d.timings()),
            terms: self.model.term_work(),
        }
    }

    /// Writes a checkpoint, the run summary as a root attribute and the centreline profiles,
    /// and flushes the output.
    pub fn finish_output(&mut self) -> Result<()> {
        self.write_checkpoint()?;
        let s = self.summary().to_string();
        if let Some(w) = self.writer.as_mut() {
            w.set_attribute("run_summary", &s)?;
            let (s_m, level) = diagnostics::centreline_profile(&self.model);
            w.write_series("diagnostics", "centreline_s", "m", &s_m)?;
            w.write_series_along(
                "diagnostics",
                "centreline_level",
                "m",
                &level,
                "centreline_s",
            )?;
            if let Some(r) = &self.reference {
                let (_, level_ref) = diagnostics::centreline_profile(r);
                w.write_series_along(
                    "diagnostics",
                    "centreline_level_reference",
                    "m",
                    &level_ref,
                    "centreline_s",
                )?;
            }
            w.flush()?;
        }
        Ok(())
    }
}

/// What `driftwood check` prints: the scene's contents and the active physics terms.
pub fn describe(sim: &Simulation) -> String {
    use std::fmt::Write;
    let m = &sim.model;
    let g = &m.grid;
    let f = &sim.scene.file;
    let mut s = String::new();
    let _ = writeln!(s, "scene: {}", sim.scene.source);
    if !f.title.is_empty() {
        let _ = writeln!(s, "title: {}", f.title);
    }
    let area: f64 = g.metrics.area.iter().sum();
    let amin = g.metrics.area.iter().copied().fold(f64::MAX, f64::min);
    let _ = writeln!(s, "grid: {:?}, {} × {} = {} cells, centreline length {:.1} m, area {:.1} m², smallest cell {:.3} m²", f.grid.kind, g.ni, g.nj, g.n_cells(), g.length(), area, amin);
    let _ = writeln!(
        s,
        "grid quality: {}",
        crate::grid::GridQuality::of(g.ni, g.nj, &g.x, &g.y)
    );
    let zmin = g.z_bed.iter().copied().fold(f64::MAX, f64::min);
    let zmax = g.z_bed.iter().copied().fold(f64::MIN, f64::max);
    let _ = writeln!(
        s,
        "bed: {}, elevation {:.3} .. {:.3} m{}",
        match (&f.bed.cross_sections, &f.bed.raster) {
            (Some(c), _) => format!("cross-sections {}", c.path),
            (_, Some(r)) => format!("raster {} ({})", r.path, r.crs),
            _ => format!("slope {}", f.bed.slope),
        },
        zmin,
        zmax,
        if f.bed.point_bar.is_some() {
            ", point bars"
        } else {
            ""
        }
    );
    if let Some(n) = &g.manning_n_cells {
        let (lo, hi) = n
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let _ = writeln!(
            s,
            "roughness: Manning n {lo:.4} .. {hi:.4} s m^-1/3 from the grid file"
        );
    }
    let _ = writeln!(
        s,
        "boundaries: upstream {:?}; downstream {:?}",
        m.solver.upstream, m.solver.downstream
    );
    let (ru, rd) = crate::scene::build::boundary_regimes(
        g,
        &m.state,
        &m.solver.upstream,
        &m.solver.downstream,
        f.bed.slope,
        f.flow.manning_n,
        m.solver.params.g,
        m.solver.params.dry_depth,
    );
    for (name, r) in [("upstream", ru), ("downstream", rd)] {
        if let Some(r) = r {
            let _ = writeln!(s, "regime {name}: {} {}", r.regime, r.basis);
        }
    }
    let _ = writeln!(
        s,
        "initial: {:?}, water volume {:.3} m³{}",
        f.initial.kind,
        m.initial_volume_m3,
        match sim.spinup {
            Some(sp) => format!(
                ", spun up for {:.1} s ({})",
                sp.simulated_s,
                if sp.converged {
                    "converged"
                } else {
                    "not converged"
                }
            ),
            None => String::new(),
        }
    );
    let _ = writeln!(s, "physics terms evaluated each step:");
    for t in m.active_terms() {
        let _ = writeln!(s, "  - {t}");
    }
    let _ = writeln!(s, "piers: {}", m.piers.len());
    for (p, f) in m.piers.iter().zip(&f.piers) {
        let model = match p.model {
            crate::scene::schema::PierModel::Drag => {
                format!("drag model (C_Db = {})", f.drag_coefficient)
            }
            crate::scene::schema::PierModel::Resolved => {
                "resolved model (solid cells, wall faces)".into()
            }
        };
        let _ = writeln!(
            s,
            "  - at s = {:.1} m, n = {:.1} m (x = {:.2}, y = {:.2}), {} m × {} m, {:?}, {model}",
            p.s_m, p.n_m, p.x, p.y, p.width_m, p.length_m, p.shape
        );
    }
    if let Some(solid) = &m.solver.solid {
        let _ = writeln!(s, "  solid cells of resolved piers: {}", solid.count());
    }
    let _ = writeln!(s, "tree zones: {}", m.trees.len());
    for zone in &m.trees {
        let t = &zone.section;
        let _ = writeln!(
            s,
            "  - s {:.1}..{:.1} m, n {:.1}..{:.1} m: {} cells, {} stems/m² of {} m",
            t.s_from_m,
            t.s_to_m,
            t.n_from_m,
            t.n_to_m,
            zone.cells.len(),
            t.density_per_m2,
            t.stem_diameter_m
        );
    }
    let _ = writeln!(
        s,
        "time: end {} s, first flow step {:.4e} s (CFL {}), output every {} s",
        sim.end_s,
        m.stable_dt(),
        m.solver.params.cfl,
        sim.output_interval_s
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The meander channel with a spin-up that would take hours (a tolerance it never meets).
    fn endless_spinup() -> Scene {
        Scene::from_path(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenes/meander_channel.toml"
        )))
        .and_then(|s| s.with_override("initial.spinup_s", "1e7"))
        .and_then(|s| s.with_override("initial.spinup_tolerance_ms", "1e-300"))
        .unwrap()
    }

    #[test]
    fn a_spin_up_stops_when_asked() {
        // Set before: nothing is stepped.
        let stop = AtomicBool::new(true);
        match Simulation::new_until(endless_spinup(), &stop) {
            Err(Error::Interrupted { time_s }) => assert_eq!(time_s, 0.0),
            other => panic!("expected an interrupt, got {:?}", other.map(|_| ())),
        }
        // Set from another thread while it runs; the shared spin-up of an ensemble the same.
        for shared in [false, true] {
            let stop = AtomicBool::new(false);
            let result = std::thread::scope(|scope| {
                scope.spawn(|| {
                    std::thread::sleep(std::time::Duration::from_millis(300));
                    stop.store(true, Ordering::Relaxed);
                });
                if shared {
                    FlowStart::of_until(&endless_spinup(), &stop).map(|_| ())
                } else {
                    Simulation::new_until(endless_spinup(), &stop).map(|_| ())
                }
            });
            match result {
                Err(Error::Interrupted { time_s }) => {
                    assert!(time_s > 0.0 && time_s < 1e7, "stopped at {time_s} s")
                }
                other => panic!("expected an interrupt, got {other:?}"),
            }
        }
    }
}
