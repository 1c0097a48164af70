//! Checkpoint and resume: a run's output file carries the run's whole state, so that a run
//! that was killed, or that finished, continues from its last checkpoint and writes bitwise
//! the same datasets as a run that was never stopped.
//!
//! # What is saved
//!
//! Everything that carries from one flow step to the next and is not rebuilt from the scene:
//! - the run control ([`Simulation`]): steps, next output time, last flow step (the `dt`
//!   diagnostic), saved steps, the spin-up report, wall times, and the numbers of flow, log
//!   and diagnostics steps in the file at that moment;
//! - the model, and the backwater reference model when the run has one: the flow state, the
//!   clock, the initial volume and the boundary volumes (the mass budget), the work counters,
//!   the eddy-viscosity step limit of the last stress evaluation (it bounds the next step);
//! - the driftwood: the reaction of the last step, the drag-impulse totals, the last step
//!   report (diagnostics read it), the output slot of every log, and the DEM state
//!   (`dem/checkpoint.rs`: bodies, elements, contact history, the neighbour list with its
//!   springs, sleeping islands and free-step state, the rate supplies' random generators).
//!
//! The grid, the solver's terms, obstacles and everything else a scene defines are built
//! again from the scene. Hence the scene a run resumes with must be the one it was made with
//! (the `scene` attribute, overrides applied): [`Simulation::resume`] compares the two key by
//! key and names the first that differs. Only `time.end_s` (a run may go on past its old end)
//! and `output.checkpoint_interval_min` (it changes no result) may differ.
//!
//! # When it is saved
//!
//! With the output open: when it is opened (t = 0, after the spin-up and the supply), after
//! the first flow step that ends `output.checkpoint_interval_min` minutes of wall time after
//! the last checkpoint (0: after every flow step), and when the run finishes
//! ([`Simulation::finish_output`]). Where it lives in the file, and why a killed write never
//! spoils the checkpoint before it, is in [`crate::output`]'s `checkpoint` module: two slots
//! written in turn, each framed with its length and a checksum.
//!
//! # Resuming
//!
//! [`Simulation::resume`] reads the latest complete checkpoint (read-only), checks the scene,
//! builds the model from the scene without a spin-up, loads the state, and only then opens
//! the file for writing: the datasets are cut back to the steps of the checkpoint (steps saved
//! after it are computed again, to the same bits), the one-off series of a finished run are
//! removed (the run writes them again at its end), the CSV is rewritten from
//! `/diagnostics`. Any error before that point leaves the file as it was.
//!
//! A resumed run that extends `time.end_s` is bitwise the run made with the later end time
//! when the old end time is a time at which the output is saved (a multiple of
//! `output.interval_s`): otherwise the first run's last step was shortened to end exactly at
//! its end time, which the longer run does not do.
pub(crate) mod pack;

use crate::coupling::{Driftwood, WaterForcing};
use crate::dem::StepReport;
use crate::diagnostics::Trapping;
use crate::error::{Error, Result};
use crate::model::{Model, StepTiming};
use crate::output::{CsvWriter, KeptSteps, OutputWriter};
use crate::scene::build::build_model;
use crate::scene::Scene;
use crate::simulation::{Simulation, SpinupReport};
use pack::{Pack, Unpack};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// Scene keys that may differ between a run and its resumption.
pub(crate) const MAY_CHANGE_ON_RESUME: [&str; 2] = ["time.end_s", "output.checkpoint_interval_min"];

impl Simulation {
    /// Writes the state now into the open output's `/checkpoint` (nothing without an open
    /// output). The run does this by itself (module docs); call it to save the state at a
    /// moment of your choosing.
    pub fn write_checkpoint(&mut self) -> Result<()> {
        if self.writer.is_none() {
            return Ok(());
        }
        let payload = self.checkpoint_payload();
        let sequence = self.checkpoint_sequence;
        if let Some(w) = self.writer.as_mut() {
            w.write_checkpoint(sequence, &payload)?;
        }
        self.checkpoint_sequence += 1;
        self.last_checkpoint = Instant::now();
        Ok(())
    }

    /// Writes a checkpoint when `output.checkpoint_interval_min` of wall time has passed
    /// since the last one.
    pub(crate) fn checkpoint_if_due(&mut self) -> Result<()> {
        if self.writer.is_some()
            && self.last_checkpoint.elapsed().as_secs_f64() >= self.checkpoint_interval_s
        {
            self.write_checkpoint()?;
        }
        Ok(())
    }

    fn checkpoint_payload(&self) -> Vec<u8> {
        let mut p = Pack::default();
        p.tag("driftwood run");
        let (flow, logs, diagnostics) = self.writer.as_ref().map_or((0, 0, 0), |w| {
            (w.flow_steps(), w.log_steps(), w.diagnostic_rows())
        });
        p.usize(flow);
        p.usize(logs);
        p.usize(diagnostics);
        p.u64(self.steps);
        p.f64(self.wall_s);
        p.usize(self.saved_steps);
        p.f64(self.reference_wall_s);
        p.f64(self.last_dt);
        p.f64(self.next_output_s);
        p.bool(self.spinup.is_some());
        if let Some(s) = &self.spinup {
            save_spinup(&mut p, s);
        }
        save_model(&mut p, &self.model);
        p.bool(self.reference.is_some());
        if let Some(r) = &self.reference {
            save_model(&mut p, r);
        }
        p.tag("end");
        p.buf
    }

    /// Loads a payload of [`Simulation::checkpoint_payload`] into a simulation built from the
    /// same scene; returns the steps the file keeps.
    fn load_checkpoint(&mut self, payload: &[u8], path: &Path) -> Result<KeptSteps> {
        let mut u = Unpack::new(payload, path);
        u.tag("driftwood run")?;
        let kept = KeptSteps {
            flow: u.usize()?,
            logs: u.usize()?,
            diagnostics: u.usize()?,
        };
        self.steps = u.u64()?;
        self.wall_s = u.f64()?;
        self.saved_steps = u.usize()?;
        self.reference_wall_s = u.f64()?;
        self.last_dt = u.f64()?;
        self.next_output_s = u.f64()?;
        self.spinup = if u.bool()? {
            Some(load_spinup(&mut u)?)
        } else {
            None
        };
        load_model(&mut u, &mut self.model)?;
        let has_reference = u.bool()?;
        match (&mut self.reference, has_reference) {
            (Some(r), true) => load_model(&mut u, r)?,
            (None, false) => {}
            (r, _) => {
                return Err(u.error(format!(
                    "the checkpoint {} a backwater reference run, the scene {}",
                    if has_reference { "has" } else { "has no" },
                    if r.is_some() { "has" } else { "has none" }
                )))
            }
        }
        u.tag("end")?;
        u.done()?;
        Ok(kept)
    }

    /// Continues the run whose output is `path` from its latest checkpoint, with `scene` (the
    /// scene it was made with; `time.end_s` may be later, to run longer). The output is open
    /// for appending when this returns: call [`Simulation::run`] and
    /// [`Simulation::finish_output`] as for a new run. No spin-up is run.
    ///
    /// Errors, all before the file is changed: `path` missing, a directory, not HDF5, not a
    /// driftwood output, of another layout or checkpoint format, without a complete
    /// checkpoint (`Error::Output`); a scene that differs from the file's in another key than
    /// those of [`MAY_CHANGE_ON_RESUME`], or an end time before the checkpoint
    /// (`Error::SceneValue` naming the key).
    pub fn resume(scene: Scene, path: &Path) -> Result<Simulation> {
        let found = crate::output::checkpoint::read_latest(path)?;
        check_same_scene(&found.scene_text, &scene, path)?;
        let model = build_model(&scene)?;
        let mut sim = Simulation::assemble(scene, model)?;
        if sim.model.dem.is_some() && sim.scene.file.output.backwater_reference {
            sim.reference = Some(sim.reference_model()?);
        }
        let kept = sim.load_checkpoint(&found.payload, path)?;
        let t = sim.model.time_s;
        if sim.end_s < t {
            return Err(sim.scene.locate_error(Error::arg(
                "time.end_s",
                sim.end_s,
                &format!(
                    "a time at or after {t} s, where the checkpoint of {} stands",
                    path.display()
                ),
            )));
        }
        let series = sim.diagnostics_series();
        let (writer, rows) = OutputWriter::reopen(path, &sim.scene.text, &series, kept)?;
        writer.write_scene_dir(&sim.scene.base_dir)?;
        let mut csv = CsvWriter::create(&path.with_extension("csv"), &series)?;
        for row in &rows {
            csv.append(row[0], &row[1..])?;
        }
        sim.writer = Some(writer);
        sim.csv = Some(csv);
        sim.saved_diagnostics = rows;
        sim.checkpoint_sequence = found.sequence + 1;
        sim.last_checkpoint = Instant::now();
        Ok(sim)
    }
}

fn save_model(p: &mut Pack, m: &Model) {
    p.tag("model");
    p.f64(m.time_s);
    p.f64(m.initial_volume_m3);
    save_timing(p, &m.timing);
    p.f64s(&m.state.h);
    p.f64s(&m.state.hu);
    p.f64s(&m.state.hv);
    p.f64(m.solver.volumes.inflow_m3);
    p.f64(m.solver.volumes.outflow_m3);
    let w = &m.solver.work;
    p.u64(w.stages);
    p.seq(&w.drag_cells, |p, &x| p.u64(x));
    p.u64(w.eddy_cells);
    p.bool(m.solver.eddy.is_some());
    if let Some(e) = &m.solver.eddy {
        // The diffusion limit of the state: a checkpoint held the solver's (lagged) limit
        // here; it is now computed from the state at every step and this value is not read.
        p.f64(e.dt_limit(&m.state, m.solver.params.dry_depth));
    }
    p.bool(m.dem.is_some());
    if let Some(d) = &m.dem {
        save_driftwood(p, d);
    }
}

fn load_model(u: &mut Unpack, m: &mut Model) -> Result<()> {
    u.tag("model")?;
    m.time_s = u.f64()?;
    m.initial_volume_m3 = u.f64()?;
    m.timing = load_timing(u)?;
    u.f64s_into("the depth", &mut m.state.h)?;
    u.f64s_into("the discharge hu", &mut m.state.hu)?;
    u.f64s_into("the discharge hv", &mut m.state.hv)?;
    m.solver.volumes.inflow_m3 = u.f64()?;
    m.solver.volumes.outflow_m3 = u.f64()?;
    m.solver.work.stages = u.u64()?;
    // one count per drag term, from the first step on
    m.solver.work.drag_cells = u.seq(8, |u| u.u64())?;
    m.solver.work.eddy_cells = u.u64()?;
    let has_eddy = u.bool()?;
    match (&mut m.solver.eddy, has_eddy) {
        (Some(_), true) => {
            u.f64()?;
        }
        (None, false) => {}
        _ => {
            return Err(
                u.error("the eddy viscosity is on in one of the checkpoint and the scene only")
            )
        }
    }
    let has_dem = u.bool()?;
    match (&mut m.dem, has_dem) {
        (Some(d), true) => load_driftwood(u, d)?,
        (None, false) => {}
        _ => return Err(u.error("the driftwood is in one of the checkpoint and the scene only")),
    }
    Ok(())
}

fn save_driftwood(p: &mut Pack, d: &Driftwood) {
    let Driftwood {
        system,
        reaction,
        table: _,
        forms: _,
        pack_s,
        apply_s,
        last_report,
        drag_impulse_total,
        rejected_impulse,
        trapping: Trapping { rule: _, held_s },
        water:
            WaterForcing {
                forces: _,
                manning_n: _,
                gravity: _,
                cells: _,
                prev_velocity,
                prev_time_s,
                adv: _,
                columns: _,
                weights: _,
                weights_wet: _,
            },
        slots,
        initial_supply: _,
    } = d;
    p.tag("driftwood");
    p.seq(reaction, |p, &r| p.f64x2(r));
    p.f64(*pack_s);
    p.f64(*apply_s);
    save_report(p, last_report);
    p.f64x2(*drag_impulse_total);
    p.f64x2(*rejected_impulse);
    // The slot of each DEM log (usize::MAX: none), then whether each slot is taken: the
    // layout of the checkpoints before `LogSlots`, kept so that they resume.
    p.seq(slots.slot_of_logs(), |p, s| {
        p.usize(s.unwrap_or(usize::MAX))
    });
    let taken: Vec<bool> = (0..slots.len())
        .map(|s| slots.log_in(s).is_some())
        .collect();
    p.seq(&taken, |p, &t| p.bool(t));
    p.seq(held_s, |p, &h| p.f64(h));
    p.seq(prev_velocity, |p, &v| p.f64x2(v));
    p.f64(*prev_time_s);
    system.save_state(p);
}

fn load_driftwood(u: &mut Unpack, d: &mut Driftwood) -> Result<()> {
    u.tag("driftwood")?;
    let reaction = u.seq(16, |u| u.f64x2())?;
    let cells = d.reaction.len();
    u.same_count("its reaction has", reaction.len(), cells, "cells")?;
    d.reaction = reaction;
    d.pack_s = u.f64()?;
    d.apply_s = u.f64()?;
    d.last_report = load_report(u)?;
    d.drag_impulse_total = u.f64x2()?;
    d.rejected_impulse = u.f64x2()?;
    let slot_of_log = u.seq(8, |u| u.usize())?;
    let taken = u.seq(1, |u| u.bool())?;
    u.same_count("it has", taken.len(), d.slots.len(), "log slots")?;
    d.trapping.held_s = u.seq(8, |u| u.f64())?;
    let prev = u.seq(16, |u| u.f64x2())?;
    if !prev.is_empty() {
        u.same_count("its last flow velocity has", prev.len(), cells, "cells")?;
    }
    d.water.prev_velocity = prev;
    d.water.prev_time_s = u.f64()?;
    d.system.load_state(u)?;
    if d.trapping.held_s.len() > d.system.n_logs() {
        return Err(u.error("its held times do not match its logs"));
    }
    let slots: Vec<Option<usize>> = slot_of_log
        .iter()
        .map(|&s| (s != usize::MAX).then_some(s))
        .collect();
    let restored = (slots.len() == d.system.n_logs())
        .then(|| d.restore_slots(slots))
        .flatten();
    let consistent = (0..taken.len()).all(|s| taken[s] == d.slots.log_in(s).is_some());
    if restored.is_none() || !consistent {
        return Err(u.error("its log slots do not match its logs"));
    }
    Ok(())
}

/// A save and a load function (`$save`, `$load`) of a plain record from one list of its
/// fields, in the order of the bytes, each with the [`Pack`] / [`Unpack`] method of its type.
/// The save side destructures every field without `..`, so a field added to the record does
/// not compile until it is listed here.
macro_rules! record_packing {
    ($save:ident, $load:ident, $record:ident { $($f:ident: $kind:ident),* $(,)? }) => {
        fn $save(p: &mut Pack, r: &$record) {
            let $record { $($f,)* } = *r;
            $(p.$kind($f);)*
        }

        fn $load(u: &mut Unpack) -> Result<$record> {
            $(let $f = u.$kind()?;)*
            Ok($record { $($f,)* })
        }
    };
}

record_packing!(
    save_spinup,
    load_spinup,
    SpinupReport {
        simulated_s: f64,
        steps: u64,
        converged: bool,
        max_dhdt_ms: f64,
        discharge_imbalance: f64,
        wall_s: f64,
    }
);

record_packing!(
    save_timing,
    load_timing,
    StepTiming {
        flow_s: f64,
        dem_s: f64,
        reaction_s: f64,
        flow_calls: u64,
        dem_calls: u64,
        reaction_calls: u64,
    }
);

record_packing!(
    save_report,
    load_report,
    StepReport {
        dt_sub: f64,
        max_overlap_ratio: f64,
        max_boundary_overlap_ratio: f64,
        drag_impulse: f64x2,
        boundary_impulse: f64x2,
        bed_impulse: f64x2,
        substeps: usize,
        contacts: usize,
        boundary_contacts: usize,
        floating: usize,
        grounded: usize,
        passed: usize,
        newly_passed: usize,
        supplied: usize,
        history_overflow: usize,
        reaction_overflow: usize,
        dry_stops: usize,
        neighbour_rebuilds: usize,
        free_logs: usize,
        free_steps: usize,
        asleep_logs: usize,
    }
);

/// Every leaf of a TOML document by dotted key (`grid.cells_along`, `piers[1].s_m`), with its
/// value as TOML text.
fn flatten(prefix: &str, v: &toml::Value, out: &mut BTreeMap<String, String>) {
    let key = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                flatten(&key(k), v, out);
            }
        }
        toml::Value::Array(a) if !a.is_empty() && a.iter().all(toml::Value::is_table) => {
            for (i, v) in a.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), v, out);
            }
        }
        _ => {
            out.insert(prefix.to_string(), v.to_string());
        }
    }
}

/// The first key (in sorted order) at which two scene texts differ, apart from
/// [`MAY_CHANGE_ON_RESUME`]: (key, value in `old`, value in `new`), "absent" where a text
/// does not have it.
pub(crate) fn first_difference(old: &str, new: &str) -> Option<(String, String, String)> {
    let leaves = |text: &str| {
        let mut out = BTreeMap::new();
        match toml::from_str::<toml::Table>(text) {
            Ok(t) => flatten("", &toml::Value::Table(t), &mut out),
            Err(_) => {
                out.insert("(the whole scene text)".to_string(), text.to_string());
            }
        }
        out
    };
    let (a, b) = (leaves(old), leaves(new));
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    let key = keys
        .into_iter()
        .filter(|k| !MAY_CHANGE_ON_RESUME.contains(&k.as_str()))
        .find(|k| !same_value(a.get(*k), b.get(*k)))?
        .clone();
    let show =
        |m: &BTreeMap<String, String>| m.get(&key).cloned().unwrap_or_else(|| "absent".to_string());
    let (old, new) = (show(&a), show(&b));
    Some((key, old, new))
}

/// Two leaf values alike, a number written as an integer or as a float (`2` and `2.0`)
/// counting as the same.
fn same_value(a: Option<&String>, b: Option<&String>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => {
            a == b || matches!((a.parse::<f64>(), b.parse::<f64>()), (Ok(x), Ok(y)) if x == y)
        }
        (a, b) => a == b,
    }
}

fn check_same_scene(stored: &str, scene: &Scene, path: &Path) -> Result<()> {
    match first_difference(stored, &scene.text) {
        None => Ok(()),
        Some((key, old, new)) => Err(scene.locate_error(Error::arg(
            &key,
            new,
            &format!(
                "{old}, as in the scene {} was made with: a run resumes with its own scene \
                 (only {} may change)",
                path.display(),
                MAY_CHANGE_ON_RESUME.join(" and ")
            ),
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_differing_key_is_named_and_the_end_time_may_change() {
        let old = "[time]\nend_s = 10.0\n[grid]\ncells_along = 4\n[[piers]]\ns_m = 1.0\n[[piers]]\ns_m = 2.0\n";
        assert_eq!(first_difference(old, old), None);
        let longer = old.replace("end_s = 10.0", "end_s = 20.0");
        assert_eq!(first_difference(old, &longer), None);
        let moved = old.replace("s_m = 2.0", "s_m = 3.0");
        assert_eq!(
            first_difference(old, &moved),
            Some(("piers[1].s_m".into(), "2.0".into(), "3.0".into()))
        );
        let integer = old.replace("s_m = 2.0", "s_m = 2");
        assert_eq!(first_difference(old, &integer), None);
        let added = format!("{old}[output]\ninterval_s = 5.0\ncheckpoint_interval_min = 1.0\n");
        assert_eq!(
            first_difference(old, &added),
            Some(("output.interval_s".into(), "absent".into(), "5.0".into()))
        );
    }
}
