//! Diagnostics written every output step (DESIGN §4): the water budget and the step size;
//! the driftwood counts join them when a scene has logs, and the backwater rise when the run
//! carries a reference model (the same scene without logs, see
//! [`crate::simulation::Simulation`]).
use crate::model::Model;

/// Names and units of the time series in `/diagnostics`, in the order of [`record`].
pub const FLOW_SERIES: &[(&str, &str)] = &[
    ("dt", "s"),
    ("volume", "m3"),
    ("inflow_volume", "m3"),
    ("outflow_volume", "m3"),
    ("mass_error", "1"),
    ("inflow_discharge", "m3 s-1"),
    ("max_speed", "m s-1"),
    ("wet_cells", "1"),
];

/// Series added when the scene has driftwood, in the order of [`record`].
pub const DRIFTWOOD_SERIES: &[(&str, &str)] = &[
    ("logs_supplied", "1"),
    ("logs_floating", "1"),
    ("logs_grounded", "1"),
    ("logs_trapped", "1"),
    ("logs_passed", "1"),
    ("accumulation_rate", "1"),
    ("largest_jam", "1"),
    ("contacts", "1"),
    ("boundary_contacts", "1"),
    ("dt_dem", "s"),
    ("dem_substeps", "1"),
    ("max_overlap_ratio", "1"),
    ("drag_impulse_x", "N s"),
    ("drag_impulse_y", "N s"),
    ("log_momentum_x", "kg m s-1"),
    ("log_momentum_y", "kg m s-1"),
];

/// Series added when the run has a reference model without driftwood, in the order of
/// [`record`]: the largest rise of the centreline water level over the reference's, and the
/// centreline distance s where it occurs (see [`backwater`]).
pub const BACKWATER_SERIES: &[(&str, &str)] = &[("backwater_rise", "m"), ("backwater_rise_s", "m")];

/// Names and units of every series the model (and its reference, if any) records.
pub fn series(model: &Model, reference: Option<&Model>) -> Vec<(&'static str, &'static str)> {
    let mut s = FLOW_SERIES.to_vec();
    if model.dem.is_some() {
        s.extend_from_slice(DRIFTWOOD_SERIES);
    }
    if reference.is_some() {
        s.extend_from_slice(BACKWATER_SERIES);
    }
    s
}

/// One row of the diagnostics, matching [`series`].
pub fn record(model: &Model, reference: Option<&Model>, last_dt: f64) -> Vec<f64> {
    let mut row = flow_record(model, last_dt);
    if let Some(d) = &model.dem {
        let states = d.slot_states();
        let [floating, grounded, trapped, passed, supplied] =
            crate::coupling::Driftwood::counts(&states);
        let clusters = d.system.contact_clusters();
        let jam = clusters
            .size
            .iter()
            .zip(&clusters.touches_obstacle)
            .filter(|(_, &t)| t)
            .map(|(&s, _)| s)
            .max()
            .unwrap_or(0);
        let r = &d.last_report;
        let p = d.system.momentum();
        row.extend_from_slice(&[
            supplied as f64,
            floating as f64,
            grounded as f64,
            trapped as f64,
            passed as f64,
            if supplied > 0 {
                trapped as f64 / supplied as f64
            } else {
                0.0
            },
            jam as f64,
            r.contacts as f64,
            r.boundary_contacts as f64,
            d.system.dt_dem(),
            r.substeps as f64,
            r.max_overlap_ratio,
            d.drag_impulse_total[0],
            d.drag_impulse_total[1],
            p[0],
            p[1],
        ]);
    }
    if let Some(r) = reference {
        let (rise, s) = backwater(model, r);
        row.extend_from_slice(&[rise, s]);
    }
    row
}

/// Backwater against a reference run on the same grid: the largest rise of the centreline
/// water level of `model` over that of `reference`, max over rows of (z_s − z_s,ref), where
/// both are wet [m], and the centreline distance s of that row [m]. A jam raises the level
/// upstream of itself and lowers it downstream, so the maximum sits upstream of the jam.
/// (0, NaN) when no row is wet in both.
pub fn backwater(model: &Model, reference: &Model) -> (f64, f64) {
    let (s, level) = centreline_profile(model);
    let (_, level_ref) = centreline_profile(reference);
    let mut best = (f64::NEG_INFINITY, f64::NAN);
    for ((&s, &a), &b) in s.iter().zip(&level).zip(&level_ref) {
        if a.is_finite() && b.is_finite() && a - b > best.0 {
            best = (a - b, s);
        }
    }
    if best.0.is_finite() {
        best
    } else {
        (0.0, f64::NAN)
    }
}

fn flow_record(model: &Model, last_dt: f64) -> Vec<f64> {
    let area = &model.grid.metrics.area;
    let b = model.solver.volumes;
    let dry = model.solver.params.dry_depth;
    let (mut vmax, mut wet) = (0.0f64, 0usize);
    for c in 0..model.grid.n_cells() {
        if model.state.h[c] > dry {
            wet += 1;
            let (u, v) = model.state.velocity(c, dry);
            vmax = vmax.max(u.hypot(v));
        }
    }
    let q_in = match &model.solver.upstream {
        crate::flow::Upstream::Discharge { hydrograph, .. } => hydrograph.at(model.time_s),
        crate::flow::Upstream::Wall => 0.0,
    };
    vec![
        last_dt,
        model.state.volume(area),
        b.inflow_m3,
        b.outflow_m3,
        model.mass_error(),
        q_in,
        vmax,
        wet as f64,
    ]
}

/// Water level along the centreline: for each row i, (s [m], mean level of the wet cells of
/// the middle column(s) [m]). NaN where the centre is dry.
pub fn centreline_profile(model: &Model) -> (Vec<f64>, Vec<f64>) {
    let g = &model.grid;
    let dry = model.solver.params.dry_depth;
    let cols: Vec<usize> = if g.nj % 2 == 0 {
        vec![g.nj / 2 - 1, g.nj / 2]
    } else {
        vec![g.nj / 2]
    };
    let mut s = Vec::with_capacity(g.ni);
    let mut level = Vec::with_capacity(g.ni);
    for i in 0..g.ni {
        s.push(0.5 * (g.s_rows[i] + g.s_rows[i + 1]));
        let wet: Vec<f64> = cols
            .iter()
            .map(|&j| g.cell(i, j))
            .filter(|&c| model.state.h[c] > dry)
            .map(|c| model.state.h[c] + g.z_bed[c])
            .collect();
        level.push(if wet.is_empty() {
            f64::NAN
        } else {
            wet.iter().sum::<f64>() / wet.len() as f64
        });
    }
    (s, level)
}
