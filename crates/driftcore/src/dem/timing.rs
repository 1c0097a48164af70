//! Where the DEM spends its wall time, by phase, accumulated since the system was built.
//!
//! Measured with `std::time::Instant` around each phase of a sub-step (never per element).
//! The fluid sampling runs inside the parallel log pass, chunk by chunk after the chunk's
//! bodies are updated: each chunk times both parts, and the wall time of the whole pass is
//! split between `bodies_s` and `fluid_s` in proportion to the summed chunk times (the two
//! are exact when the pass runs on one thread). The phases add up to the wall time of
//! [`super::DemSystem::advance`] (up to the few `Instant` calls between them).

/// Accumulated wall seconds per DEM phase, and the work done (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DemTimings {
    /// Sampling the flow at the elements' new positions: point location in the flow grid and
    /// interpolation of u, v, h (the flow → logs coupling), plus, for the coupled model
    /// (`coupling::Driftwood`), packing the frozen flow into the per-cell table once per flow
    /// step \[s\].
    pub fluid_s: f64,
    /// Contact detection: rebuilding the cell list and the Verlet neighbour list \[s\].
    pub neighbours_s: f64,
    /// Element–element contact forces (the pair pass) \[s\].
    pub contacts_s: f64,
    /// The log pass apart from the sampling: summing each element's contact forces, the
    /// obstacle and wall contacts, drag, the rigid-body update with bed friction and the
    /// element rebuild (integration) \[s\].
    pub bodies_s: f64,
    /// The rest of the sub-steps: rate supplies, the dry-cell rule, exits, and the pool
    /// entry of each flow step \[s\].
    pub other_s: f64,
    /// Handing the reaction back: the per-cell sums of the drag impulses at the end of each
    /// flow step, plus, for the coupled model, taking them out of the water
    /// (`Driftwood::apply_reaction`) \[s\].
    pub reaction_s: f64,
    /// DEM sub-steps run.
    pub substeps: u64,
    /// Elements advanced × sub-steps (passed logs' elements not counted).
    pub element_substeps: u64,
    /// Long steps of free logs (`schedule`), and elements advanced × long steps.
    pub free_steps: u64,
    /// See `free_steps`.
    pub free_element_steps: u64,
    /// Fluid samples taken at elements after their steps (an element that kept its sample,
    /// `dem.resample_cells`, takes none).
    pub element_samples: u64,
}

impl DemTimings {
    /// Sum of the phases \[s\].
    pub fn total_s(&self) -> f64 {
        self.fluid_s
            + self.neighbours_s
            + self.contacts_s
            + self.bodies_s
            + self.other_s
            + self.reaction_s
    }

    /// Element sub-steps per wall second of the whole DEM (0 before any).
    pub(crate) fn element_substeps_per_s(&self) -> f64 {
        let t = self.total_s();
        if t > 0.0 {
            self.element_substeps as f64 / t
        } else {
            0.0
        }
    }

    /// The phases as (name, seconds), in the order of the fields.
    pub fn phases(&self) -> [(&'static str, f64); 6] {
        [
            ("fluid sampling", self.fluid_s),
            ("neighbour list", self.neighbours_s),
            ("contact forces", self.contacts_s),
            ("bodies", self.bodies_s),
            ("other", self.other_s),
            ("reaction", self.reaction_s),
        ]
    }

    /// A one-line summary: each phase in seconds and per cent of the total, and the rate.
    pub fn summary(&self) -> String {
        let t = self.total_s();
        let pct = |s: f64| if t > 0.0 { 100.0 * s / t } else { 0.0 };
        let parts: Vec<String> = self
            .phases()
            .iter()
            .map(|(n, s)| format!("{n} {s:.3} s ({:.1} %)", pct(*s)))
            .collect();
        format!(
            "DEM {t:.3} s: {}; {} sub-steps, {:.3e} element sub-steps/s; {} long steps of free logs ({:.3e} element steps); {:.3e} element samples",
            parts.join(", "),
            self.substeps,
            self.element_substeps_per_s(),
            self.free_steps,
            self.free_element_steps as f64,
            self.element_samples as f64
        )
    }
}

impl std::ops::Sub for DemTimings {
    type Output = DemTimings;
    /// The time spent between two readings.
    fn sub(self, o: DemTimings) -> DemTimings {
        DemTimings {
            fluid_s: self.fluid_s - o.fluid_s,
            neighbours_s: self.neighbours_s - o.neighbours_s,
            contacts_s: self.contacts_s - o.contacts_s,
            bodies_s: self.bodies_s - o.bodies_s,
            other_s: self.other_s - o.other_s,
            reaction_s: self.reaction_s - o.reaction_s,
            substeps: self.substeps - o.substeps,
            element_substeps: self.element_substeps - o.element_substeps,
            free_steps: self.free_steps - o.free_steps,
            free_element_steps: self.free_element_steps - o.free_element_steps,
            element_samples: self.element_samples - o.element_samples,
        }
    }
}
