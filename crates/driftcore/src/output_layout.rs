//! Turns the driftwood state into the plain slices of [`crate::output`]: one row per output
//! slot (every log the scene will ever supply, in supply order), NaN poses for logs not yet
//! supplied. [`LogSlots`] is the map between the output slots and the DEM's logs (which the
//! DEM numbers as they are supplied).
use crate::coupling::Driftwood;
use crate::dem::DemSystem;
use crate::diagnostics::{slot_statuses, LogStatus};
use crate::output::{LogFrame, LogLayout};

/// The output slots of the logs: one per log the scene will ever supply, in supply order,
/// each of one log class, given to the DEM's logs as they appear (`LogSlots::assign`). The
/// output, the diagnostics, Python and the tests number logs by slot.
#[derive(Clone, Debug, PartialEq)]
pub struct LogSlots {
    /// The log class of each slot.
    class: Vec<usize>,
    /// The DEM log in each slot (None: not supplied yet).
    log_in: Vec<Option<usize>>,
    /// The slot of each DEM log (None: every slot of its class was taken when it appeared).
    slot_of: Vec<Option<usize>>,
}

impl LogSlots {
    /// Empty slots of the classes `class` (one entry per slot).
    pub(crate) fn new(class: Vec<usize>) -> LogSlots {
        LogSlots {
            log_in: vec![None; class.len()],
            class,
            slot_of: vec![],
        }
    }

    /// Number of slots (every log the scene will supply).
    pub fn len(&self) -> usize {
        self.class.len()
    }

    pub fn is_empty(&self) -> bool {
        self.class.is_empty()
    }

    /// The log class of each slot.
    pub(crate) fn classes(&self) -> &[usize] {
        &self.class
    }

    /// The slot of DEM log `k`, if it has one.
    pub(crate) fn slot_of(&self, k: usize) -> Option<usize> {
        self.slot_of.get(k).copied().flatten()
    }

    /// The DEM log in slot `slot`, if it has been supplied.
    pub fn log_in(&self, slot: usize) -> Option<usize> {
        self.log_in.get(slot).copied().flatten()
    }

    /// Gives each DEM log of `system` that has none yet the first free slot of its class.
    pub(crate) fn assign(&mut self, system: &DemSystem) {
        for k in self.slot_of.len()..system.n_logs() {
            let class = system.class_of(k);
            let slot =
                (0..self.class.len()).find(|&s| self.log_in[s].is_none() && self.class[s] == class);
            if let Some(s) = slot {
                self.log_in[s] = Some(k);
            }
            self.slot_of.push(slot);
        }
    }

    /// The slot of each DEM log, in DEM order (None: none).
    pub(crate) fn slot_of_logs(&self) -> &[Option<usize>] {
        &self.slot_of
    }

    /// Restores the slots of the DEM logs from `slot_of` (checkpoints); None if a slot is out
    /// of range or given twice.
    pub(crate) fn restore(&mut self, slot_of: Vec<Option<usize>>) -> Option<()> {
        let mut log_in = vec![None; self.class.len()];
        for (k, s) in slot_of.iter().enumerate() {
            if let Some(s) = *s {
                if log_in.get_mut(s)?.replace(k).is_some() {
                    return None;
                }
            }
        }
        (self.log_in, self.slot_of) = (log_in, slot_of);
        Some(())
    }
}

/// Owned data behind a [`LogLayout`].
pub struct LogLayoutData {
    offsets: Vec<[f64; 2]>,
    first: Vec<usize>,
    diameter: Vec<f64>,
    class_name: Vec<String>,
}

impl LogLayoutData {
    pub fn new(d: &Driftwood) -> Self {
        let shapes = d.system.shapes();
        let classes = d.system.classes();
        let mut offsets = vec![];
        let mut first = vec![0];
        let mut diameter = vec![];
        let mut class_name = vec![];
        for &c in d.slots.classes() {
            offsets.extend_from_slice(&shapes[c].offsets);
            first.push(offsets.len());
            diameter.push(shapes[c].diameter_m);
            class_name.push(classes[c].name.clone());
        }
        LogLayoutData {
            offsets,
            first,
            diameter,
            class_name,
        }
    }

    pub fn layout(&self) -> LogLayout<'_> {
        LogLayout {
            n_logs: self.diameter.len(),
            element_offsets: &self.offsets,
            first_element: &self.first,
            element_diameter: &self.diameter,
            class_name: &self.class_name,
        }
    }
}

/// Owned data behind a [`LogFrame`].
pub struct LogFrameData {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub theta: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub omega: Vec<f64>,
    pub state: Vec<LogStatus>,
    pub element_xy: Vec<[f64; 2]>,
}

impl LogFrameData {
    pub fn new(d: &Driftwood) -> Self {
        let n = d.slots.len();
        let shapes = d.system.shapes();
        let mut f = LogFrameData {
            x: vec![f64::NAN; n],
            y: vec![f64::NAN; n],
            theta: vec![f64::NAN; n],
            vx: vec![f64::NAN; n],
            vy: vec![f64::NAN; n],
            omega: vec![f64::NAN; n],
            state: slot_statuses(d),
            element_xy: vec![],
        };
        let mut first = vec![0usize; n + 1];
        for (s, &c) in d.slots.classes().iter().enumerate() {
            first[s + 1] = first[s] + shapes[c].n_elements;
        }
        f.element_xy = vec![[f64::NAN; 2]; first[n]];
        for k in 0..d.system.n_logs() {
            let Some(s) = d.slots.slot_of(k) else {
                continue;
            };
            let (p, t) = (d.system.pose(k), d.system.twist(k));
            (f.x[s], f.y[s], f.theta[s]) = (p.x, p.y, p.theta);
            (f.vx[s], f.vy[s], f.omega[s]) = (t.vx, t.vy, t.omega);
            for (m, e) in d.system.element_range(k).enumerate() {
                f.element_xy[first[s] + m] = d.system.element_position(e);
            }
        }
        f
    }

    pub(crate) fn frame(&self, time_s: f64) -> LogFrame<'_> {
        LogFrame {
            time_s,
            x: &self.x,
            y: &self.y,
            theta: &self.theta,
            vx: &self.vx,
            vy: &self.vy,
            omega: &self.omega,
            state: &self.state,
            element_xy: &self.element_xy,
        }
    }
}
