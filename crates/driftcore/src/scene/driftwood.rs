//! Scene → driftwood: log classes, obstacles (piers, trees), bank walls, supplies, DEM
//! parameters; every value checked with its scene key.
use super::limits::{self, in_range, positive_up_to};
use super::schema::{DemSection, DriftwoodSection, LogClassSection, SceneFile, SupplySection};
use crate::coupling::{Driftwood, WaterForcing};
use crate::dem::{
    bank_walls, BranchPosition, ContactMass, DemParams, DemSystem, DragModel, FluidField,
    FluidSample, LogClass, LogForces, Obstacle, Orientation, Placement, RateSupply, Region, Rng,
    RootWadShape,
};
use crate::diagnostics::TrappedRule;
use crate::error::{Error, Result};
use crate::flow::FlowState;
use crate::grid::Grid;
use crate::model::{Pier, TreeZone};
use crate::output_layout::LogSlots;

fn pos(key: &str, v: f64, what: &str) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::arg(key, v, &format!("{what}: a finite number > 0")))
    }
}

/// Nothing if `ok`, else the error of `key` = `v`, which should be `expected`.
fn require(ok: bool, key: &str, v: impl std::fmt::Display, expected: &str) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(Error::arg(key, v, expected))
    }
}

/// The end time `until_s` of the rate supply `k` [s], which it must have.
fn rate_supply_end(k: usize, until_s: Option<f64>) -> Result<f64> {
    until_s.ok_or_else(|| {
        Error::arg(
            &format!("driftwood.supply[{k}].until_s"),
            "missing",
            "the end of a rate supply [s]",
        )
    })
}

/// The option `value` of `key` names: one of `options` (name, what it stands for); an error
/// gives `allowed` otherwise.
fn choice<T: Clone>(key: &str, value: &str, options: &[(&str, T)], allowed: &str) -> Result<T> {
    match options.iter().find(|(name, _)| *name == value) {
        Some((_, v)) => Ok(v.clone()),
        None => Err(Error::arg(key, format!("{value:?}"), allowed)),
    }
}

/// DEM parameters of the scene; `dt_dem` is checked later against the classes' limit.
fn dem_params(d: &DemSection, rho: f64, g: f64, grid: &Grid) -> Result<DemParams> {
    positive_up_to(
        "dem.normal_stiffness_n_per_m",
        d.normal_stiffness_n_per_m,
        limits::MAX_STIFFNESS_N_PER_M,
        "normal contact stiffness [N/m]",
    )?;
    positive_up_to(
        "dem.stiffness_ratio",
        d.stiffness_ratio,
        10.0,
        "k_s/k_n [-]",
    )?;
    require(
        d.restitution > 0.0 && d.restitution <= 1.0,
        "dem.restitution",
        d.restitution,
        "a coefficient of restitution in (0, 1]",
    )?;
    in_range(
        "dem.friction",
        d.friction,
        0.0,
        limits::MAX_FRICTION,
        "a friction coefficient",
    )?;
    in_range(
        "dem.bed_friction",
        d.bed_friction,
        0.0,
        limits::MAX_FRICTION,
        "a friction coefficient",
    )?;
    require(
        d.dt_fraction > 0.0 && d.dt_fraction <= 0.5,
        "dem.dt_fraction",
        d.dt_fraction,
        "a fraction of the contact duration in (0, 0.5]",
    )?;
    if let Some(dt) = d.dt_s {
        pos("dem.dt_s", dt, "DEM sub-step [s]")?;
    }
    require(
        d.free_step_cells > 0.0 && d.free_step_cells <= 1.0,
        "dem.free_step_cells",
        d.free_step_cells,
        "a fraction of a cell in (0, 1]",
    )?;
    require(
        d.resample_cells.is_finite() && (0.0..=0.5).contains(&d.resample_cells),
        "dem.resample_cells",
        d.resample_cells,
        "a fraction of a cell in [0, 0.5] (0: sample at every sub-step)",
    )?;
    require(
        d.sleep_speed_ms.is_finite() && d.sleep_speed_ms >= 0.0 && d.sleep_speed_ms <= 1.0,
        "dem.sleep_speed_ms",
        d.sleep_speed_ms,
        "a speed in [0, 1] m/s",
    )?;
    require(
        d.wake_speed_ms.is_finite() && d.wake_speed_ms >= 0.0 && d.wake_speed_ms <= 10.0,
        "dem.wake_speed_ms",
        d.wake_speed_ms,
        "a speed in [0, 10] m/s",
    )?;
    require(
        d.sleep_after_s.is_finite() && d.sleep_after_s >= 0.0,
        "dem.sleep_after_s",
        d.sleep_after_s,
        "a time >= 0 [s]",
    )?;
    // checked whatever `dem.drag` says: a bad value is a mistake either way
    require(
        d.axial_drag_ratio.is_finite() && d.axial_drag_ratio > 0.0 && d.axial_drag_ratio <= 1.0,
        "dem.axial_drag_ratio",
        d.axial_drag_ratio,
        "axial over normal drag coefficient in (0, 1]",
    )?;
    let drag = choice(
        "dem.drag",
        &d.drag,
        &[
            ("isotropic", DragModel::Isotropic),
            (
                "normal_axial",
                DragModel::NormalAxial {
                    axial_ratio: d.axial_drag_ratio,
                },
            ),
        ],
        "\"normal_axial\" (a cylinder) or \"isotropic\" (the paper)",
    )?;
    let surface_velocity = choice(
        "dem.floating_velocity",
        &d.floating_velocity,
        &[("surface", true), ("depth_averaged", false)],
        "\"surface\" (secondary flow of bends) or \"depth_averaged\" (the paper)",
    )?;
    let step_mass = choice(
        "dem.step_mass",
        &d.step_mass,
        &[("body", ContactMass::Body), ("element", ContactMass::Element)],
        "\"body\" (the lightest pair of logs) or \"element\" (the lightest pair of elements, the reference)",
    )?;
    let forces = LogForces {
        surface_slope: d.surface_slope_force,
        fluid_acceleration: d.fluid_acceleration_force,
        drag,
        surface_velocity,
    };
    let cell_m = grid
        .metrics
        .area
        .iter()
        .copied()
        .fold(f64::MAX, f64::min)
        .sqrt();
    Ok(DemParams {
        k_n: d.normal_stiffness_n_per_m,
        k_s_ratio: d.stiffness_ratio,
        restitution: d.restitution,
        friction: d.friction,
        bed_friction: d.bed_friction,
        rho,
        gravity: g,
        dt_dem: None,
        dt_fraction: d.dt_fraction,
        step_mass,
        local_steps: d.local_steps,
        split_exact_static: d.split_exact_static,
        free_step_m: d.free_step_cells * cell_m,
        resample_cells: d.resample_cells,
        sleep: d.sleep,
        sleep_speed_ms: d.sleep_speed_ms,
        sleep_after_s: d.sleep_after_s,
        sleep_calm_logs: d.sleep_calm_logs,
        wake_speed_ms: d.wake_speed_ms,
        cell_forms: d.cell_forms,
        contact_stability: d.contact_stability,
        bounded_damping: d.bounded_damping,
        forces,
        ..DemParams::default()
    })
}

/// Size checks of a log class before any of its elements is placed: lengths, the diameter
/// against the channel, and the element count in f64 against its bound, naming the part
/// (stem, branch, root wad) that asks for too many.
fn class_sizes(k: usize, c: &LogClassSection, width_m: f64, length_m: f64) -> Result<f64> {
    let key = |n: &str| format!("driftwood.classes[{k}].{n}");
    let longest = limits::MAX_LOG_LENGTH_M.min(0.5 * length_m);
    positive_up_to(
        &key("length_m"),
        c.length_m,
        longest,
        &format!(
            "stem length [m], at most {} m and half the channel length ({:.4} m)",
            limits::MAX_LOG_LENGTH_M,
            length_m
        ),
    )?;
    let widest = limits::MAX_LOG_DIAMETER_M.min(0.25 * width_m);
    positive_up_to(
        &key("diameter_m"),
        c.diameter_m,
        widest,
        &format!(
            "element diameter [m], at most {} m and a quarter of the channel width ({:.4} m)",
            limits::MAX_LOG_DIAMETER_M,
            width_m
        ),
    )?;
    let spacing = match c.spacing_m {
        Some(sp) => in_range(
            &key("spacing_m"),
            sp,
            0.01 * c.diameter_m,
            c.diameter_m,
            "element spacing [m] from 1 % of the diameter up to the diameter",
        )?,
        None => c.diameter_m,
    };
    let spacing_key = if c.spacing_m.is_some() {
        key("spacing_m")
    } else {
        key("length_m")
    };
    let max = limits::MAX_ELEMENTS_PER_LOG;
    let too_many = |what_key: &str, v: f64, n: f64| {
        Error::arg(
            what_key,
            v,
            &format!("a log of at most {max} elements (this part alone needs {n:.3e}); use a larger spacing_m or a shorter part"),
        )
    };
    let stem = limits::elements_per_log(c.length_m, spacing, std::iter::empty(), None);
    if stem > max {
        return Err(too_many(
            &spacing_key,
            c.spacing_m.unwrap_or(c.length_m),
            stem,
        ));
    }
    let mut total = stem;
    for (b, br) in c.branches.iter().enumerate() {
        let bkey = format!("driftwood.classes[{k}].branches[{b}].length_m");
        positive_up_to(
            &bkey,
            br.length_m,
            longest,
            "branch length [m], at most the longest stem",
        )?;
        let n = (br.length_m / spacing).round().max(1.0);
        total += n;
        if total > max {
            return Err(too_many(&bkey, br.length_m, total));
        }
    }
    if let Some(rw) = &c.root_wad {
        let rkey = key("root_wad.radius_m");
        positive_up_to(
            &rkey,
            rw.radius_m,
            0.5 * longest,
            "root wad radius [m], at most half the longest stem",
        )?;
        let ring = rw.shape.as_deref() == Some("ring");
        let n =
            limits::elements_per_log(0.0, spacing, std::iter::empty(), Some((rw.radius_m, ring)))
                - 1.0;
        total += n;
        if total > max {
            return Err(too_many(&rkey, rw.radius_m, total));
        }
    }
    Ok(total)
}

/// What the driftwood of a scene asks for, counted before anything is allocated.
pub(crate) struct Count {
    pub logs: f64,
    pub elements: f64,
    pub tree_circles: f64,
    pub main_key: String,
    pub main_value: String,
}

/// Counts logs, elements and tree circles, checking every count against its bound.
/// `width_m` is the channel width (the grid section's; a node file's is checked again at
/// build).
pub(crate) fn count(w: &DriftwoodSection, f: &SceneFile, width_m: f64) -> Result<Count> {
    if w.supply.is_empty() {
        return Err(Error::arg(
            "driftwood.supply",
            "none",
            "at least one [[driftwood.supply]]: a [driftwood] section without a supply has no logs (remove the section for a run without driftwood)",
        ));
    }
    // The channel length as the grid section gives it (a node file's is checked at build).
    let g = &f.grid;
    let length = match g.kind {
        super::schema::GridKind::Straight => {
            g.length_m.unwrap_or(0.0) + g.straight_in_m + g.straight_out_m
        }
        k if !k.is_generated() => limits::MAX_CHANNEL_LENGTH_M,
        _ => g.bends as f64 * g.wavelength_m / 2.0 + g.straight_in_m + g.straight_out_m,
    };
    let per_class: Vec<f64> = w
        .classes
        .iter()
        .enumerate()
        .map(|(k, c)| class_sizes(k, c, width_m, length))
        .collect::<Result<_>>()?;
    let mut out = Count {
        logs: 0.0,
        elements: 0.0,
        tree_circles: 0.0,
        main_key: String::new(),
        main_value: String::new(),
    };
    let mut largest = 0.0;
    for (k, s) in w.supply.iter().enumerate() {
        let (n, key, value) = match (s.count, s.rate_per_s) {
            (Some(0), None) => {
                return Err(Error::arg(
                    &format!("driftwood.supply[{k}].count"),
                    0,
                    "at least 1 log",
                ))
            }
            (Some(n), _) => (
                n as f64,
                format!("driftwood.supply[{k}].count"),
                n.to_string(),
            ),
            (None, Some(rate)) => {
                let rkey = format!("driftwood.supply[{k}].rate_per_s");
                positive_up_to(&rkey, rate, limits::MAX_LOGS, "logs per second")?;
                let until = rate_supply_end(k, s.until_s)?;
                in_range(
                    &format!("driftwood.supply[{k}].until_s"),
                    until,
                    0.0,
                    limits::MAX_TIME_S,
                    "the end of a rate supply [s]",
                )?;
                in_range(
                    &format!("driftwood.supply[{k}].from_s"),
                    s.from_s,
                    0.0,
                    limits::MAX_TIME_S,
                    "the start of a rate supply [s]",
                )?;
                if until <= s.from_s {
                    return Err(Error::arg(
                        &format!("driftwood.supply[{k}].until_s"),
                        until,
                        &format!("a time after from_s = {} s", s.from_s),
                    ));
                }
                (
                    (rate * (until - s.from_s)).round().max(0.0),
                    rkey,
                    rate.to_string(),
                )
            }
            (None, None) => (0.0, String::new(), String::new()),
        };
        if n > limits::MAX_LOGS {
            return Err(Error::arg(
                &key,
                &value,
                &format!(
                    "at most {:e} logs per supply (this one gives {n:.3e})",
                    limits::MAX_LOGS
                ),
            ));
        }
        out.logs += n;
        let per_log = w
            .classes
            .iter()
            .position(|c| c.name == s.class)
            .map_or(0.0, |c| per_class[c]);
        let e = n * per_log;
        out.elements += e;
        if e > largest {
            largest = e;
            out.main_key = key;
            out.main_value = value;
        }
    }
    if out.logs < 1.0 {
        return Err(Error::arg(
            "driftwood.supply",
            out.logs,
            "supplies that give at least one log (rate_per_s × (until_s − from_s) rounds to the number of logs)",
        ));
    }
    if out.logs > limits::MAX_LOGS {
        return Err(Error::arg(
            "driftwood.supply",
            out.logs,
            &format!("at most {:e} logs in all supplies", limits::MAX_LOGS),
        ));
    }
    if w.max_tree_obstacles > 10_000_000 {
        return Err(Error::arg(
            "driftwood.max_tree_obstacles",
            w.max_tree_obstacles,
            "at most 1e7 tree circles",
        ));
    }
    if w.trees_are_obstacles {
        let circles: f64 = f
            .trees
            .iter()
            .map(|t| ((t.s_to_m - t.s_from_m) * (t.n_to_m - t.n_from_m) * t.density_per_m2).abs())
            .fold(0.0, |a, b| a + b);
        out.tree_circles = if circles.is_finite() {
            circles.min(w.max_tree_obstacles as f64)
        } else {
            w.max_tree_obstacles as f64
        };
    }
    Ok(out)
}

fn classes(w: &DriftwoodSection, grid: &Grid) -> Result<Vec<LogClass>> {
    if w.classes.is_empty() {
        return Err(Error::arg(
            "driftwood.classes",
            "[]",
            "at least one [[driftwood.classes]]",
        ));
    }
    let mut out = vec![];
    for (k, c) in w.classes.iter().enumerate() {
        let key = |n: &str| format!("driftwood.classes[{k}].{n}");
        if w.classes[..k].iter().any(|o| o.name == c.name) {
            return Err(Error::arg(
                &key("name"),
                &c.name,
                "a name not used by another class",
            ));
        }
        let width = grid.n_cols[0] - grid.n_cols[grid.nj];
        class_sizes(k, c, width, grid.length())?;
        let mut lc = LogClass::stem(
            &c.name,
            pos(&key("length_m"), c.length_m, "stem length [m]")?,
            pos(&key("diameter_m"), c.diameter_m, "element diameter [m]")?,
            pos(&key("density_ratio"), c.density_ratio, "σ/ρ [-]")?,
        );
        if c.density_ratio >= 1.0 {
            return Err(Error::arg(
                &key("density_ratio"),
                c.density_ratio,
                "σ/ρ < 1 (the log must float)",
            ));
        }
        if let Some(sp) = c.spacing_m {
            lc = lc.with_spacing(pos(&key("spacing_m"), sp, "element spacing [m]")?);
        }
        in_range(
            &key("drag_coefficient"),
            c.drag_coefficient,
            0.0,
            limits::MAX_COEFFICIENT,
            "C_D [-]",
        )?;
        in_range(
            &key("added_mass_coefficient"),
            c.added_mass_coefficient,
            0.0,
            limits::MAX_COEFFICIENT,
            "C_M [-]",
        )?;
        lc = lc
            .with_drag_coefficient(c.drag_coefficient)
            .with_added_mass_coefficient(c.added_mass_coefficient);
        if let Some(a2) = c.a2 {
            lc.a2 = positive_up_to(&key("a2"), a2, limits::MAX_COEFFICIENT, "A₂ [-]")?;
        }
        if let Some(a3) = c.a3 {
            lc.a3 = positive_up_to(&key("a3"), a3, limits::MAX_COEFFICIENT, "A₃ [-]")?;
        }
        for (b, br) in c.branches.iter().enumerate() {
            let bkey = |n: &str| format!("driftwood.classes[{k}].branches[{b}].{n}");
            if !(0.0..=1.0).contains(&br.position) {
                return Err(Error::arg(
                    &bkey("position"),
                    br.position,
                    "a fraction of the stem in [0, 1] from base to tip",
                ));
            }
            if !br.angle_deg.is_finite() {
                return Err(Error::arg(
                    &bkey("angle_deg"),
                    br.angle_deg,
                    "a finite angle [deg]",
                ));
            }
            lc = lc.with_branch(
                BranchPosition::Fraction(br.position),
                br.angle_deg,
                pos(&bkey("length_m"), br.length_m, "branch length [m]")?,
            );
        }
        if let Some(rw) = &c.root_wad {
            let shape = match rw.shape.as_deref() {
                None | Some("disc") => RootWadShape::Disc,
                Some("ring") => RootWadShape::Ring,
                Some(s) => {
                    return Err(Error::arg(
                        &key("root_wad.shape"),
                        format!("\"{s}\""),
                        "\"disc\" or \"ring\"",
                    ))
                }
            };
            lc = lc.with_root_wad(
                pos(
                    &key("root_wad.radius_m"),
                    rw.radius_m,
                    "root wad radius [m]",
                )?,
                shape,
            );
        }
        // The class's own check names its fields `log_class[NAME].FIELD`: give the scene key.
        let internal = format!("log_class[{}].", c.name);
        lc.validate().map_err(|e| match e {
            Error::InvalidArgument {
                name,
                value,
                allowed,
            } => Error::InvalidArgument {
                name: match name.strip_prefix(&internal) {
                    Some(field) => key(field),
                    None => format!("driftwood.classes[{k}]"),
                },
                value,
                allowed,
            },
            other => other,
        })?;
        out.push(lc);
    }
    Ok(out)
}

/// The boundary of an (s, n) rectangle traced in world coordinates.
fn channel_polygon(grid: &Grid, s0: f64, s1: f64, n0: f64, n1: f64) -> Vec<[f64; 2]> {
    let k = 32;
    let mut p = vec![];
    for a in 0..k {
        p.push(grid.channel_to_world(s0 + (s1 - s0) * a as f64 / k as f64, n0));
    }
    for a in 0..k {
        p.push(grid.channel_to_world(s1, n0 + (n1 - n0) * a as f64 / k as f64));
    }
    for a in 0..k {
        p.push(grid.channel_to_world(s1 - (s1 - s0) * a as f64 / k as f64, n1));
    }
    for a in 0..k {
        p.push(grid.channel_to_world(s0, n1 - (n1 - n0) * a as f64 / k as f64));
    }
    p
}

fn placement(s: &SupplySection, k: usize, class: usize, grid: &Grid) -> Result<Placement> {
    let key = |n: &str| format!("driftwood.supply[{k}].{n}");
    for (n, v) in [
        ("s_from_m", s.s_from_m),
        ("s_to_m", s.s_to_m),
        ("n_from_m", s.n_from_m),
        ("n_to_m", s.n_to_m),
    ] {
        if !v.is_finite() {
            return Err(Error::arg(&key(n), v, "a finite channel coordinate [m]"));
        }
    }
    if s.s_to_m <= s.s_from_m || s.s_from_m < 0.0 || s.s_to_m > grid.length() {
        return Err(Error::arg(
            &key("s_to_m"),
            s.s_to_m,
            &format!("s_from_m < s_to_m within [0, {:.2}] m", grid.length()),
        ));
    }
    if s.n_to_m <= s.n_from_m {
        return Err(Error::arg(
            &key("n_to_m"),
            s.n_to_m,
            "greater than n_from_m",
        ));
    }
    let (left, right) = (grid.n_cols[0], grid.n_cols[grid.nj]);
    for (n, v) in [("n_from_m", s.n_from_m), ("n_to_m", s.n_to_m)] {
        if v > left || v < right {
            return Err(Error::arg(
                &key(n),
                v,
                &format!(
                    "a position across the channel within [{right:.3}, {left:.3}] m (+ = left bank)"
                ),
            ));
        }
    }
    let orientation = match s.orientation.as_str() {
        "random" => Orientation::Random,
        "along_flow" => Orientation::AlongFlow { jitter_rad: 0.0 },
        other => match other.parse::<f64>() {
            Ok(deg) if deg.is_finite() => Orientation::Fixed {
                angle_rad: deg.to_radians(),
            },
            _ => {
                return Err(Error::arg(
                    &key("orientation"),
                    format!("\"{other}\""),
                    "\"random\", \"along_flow\", or an angle in degrees such as \"30\"",
                ))
            }
        },
    };
    Ok(Placement::new(
        class,
        Region::Polygon(channel_polygon(
            grid, s.s_from_m, s.s_to_m, s.n_from_m, s.n_to_m,
        )),
    )
    .with_orientation(orientation))
}

/// After the spin-up, before the first log is placed: every supply region must have water
/// where logs can be placed (depth at least `dry` on a lattice of points over the region), or
/// the scene is wrong — a scene error naming the supply, not a failure of the run. A rate
/// supply is checked only when the inflow is steady (`steady`: no hydrograph), since a rising
/// hydrograph may wet its region before its logs are due.
pub(crate) fn check_supply_regions_wet(
    w: &DriftwoodSection,
    grid: &Grid,
    depth: &[f64],
    dry: f64,
    steady: bool,
) -> Result<()> {
    const LATTICE: usize = 24;
    for (k, s) in w.supply.iter().enumerate() {
        if s.count.is_none() && !steady {
            continue;
        }
        let pl = placement(s, k, 0, grid)?;
        let (lo, hi) = pl.region.bbox();
        let (mut inside, mut wet) = (0usize, 0usize);
        let mut hint = usize::MAX;
        for a in 0..LATTICE {
            for b in 0..LATTICE {
                let p = [
                    lo[0] + (hi[0] - lo[0]) * (a as f64 + 0.5) / LATTICE as f64,
                    lo[1] + (hi[1] - lo[1]) * (b as f64 + 0.5) / LATTICE as f64,
                ];
                if !pl.region.contains(p) {
                    continue;
                }
                if let Some((c, _, _)) = grid.locate(p[0], p[1], hint) {
                    hint = c;
                    inside += 1;
                    wet += usize::from(depth[c] >= dry);
                }
            }
        }
        if inside > 0 && wet == 0 {
            return Err(Error::arg(
                &format!("driftwood.supply[{k}].s_from_m"),
                format!(
                    "{} (region s {}..{} m, n {}..{} m)",
                    s.s_from_m, s.s_from_m, s.s_to_m, s.n_from_m, s.n_to_m
                ),
                &format!(
                    "a supply region with water after the spin-up: the depth is below \
                     flow.dry_depth_m = {dry:e} m everywhere in it; move it onto the wetted channel"
                ),
            ));
        }
    }
    Ok(())
}

/// The failure to place the logs supplied at once after the spin-up (`Error::Driftwood` of
/// the log that found no room) as a scene error naming that supply's `count`.
pub(crate) fn initial_supply_error(w: &DriftwoodSection, e: Error) -> Error {
    let Error::Driftwood { log, message, .. } = &e else {
        return e;
    };
    let mut first = 0usize;
    for (k, s) in w.supply.iter().enumerate() {
        let Some(n) = s.count else { continue };
        if *log < first + n {
            return Error::arg(
                &format!("driftwood.supply[{k}].count"),
                n,
                &format!(
                    "logs that fit in the supply region on the water after the spin-up: {message}"
                ),
            );
        }
        first += n;
    }
    e
}

/// Fixed circles for the trees of each zone, on a jittered lattice of spacing 1/√density.
fn tree_obstacles(trees: &[TreeZone], grid: &Grid, seed: u64, cap: usize) -> Result<Vec<Obstacle>> {
    let mut out = vec![];
    let mut rng = Rng::new(seed ^ 0x7265_6573);
    for (k, t) in trees.iter().map(|z| &z.section).enumerate() {
        let a = 1.0 / t.density_per_m2.sqrt();
        // Counted in f64 and checked before the conversion to usize.
        let (ns, nn) = (
            ((t.s_to_m - t.s_from_m) / a).floor().max(1.0),
            ((t.n_to_m - t.n_from_m) / a).floor().max(1.0),
        );
        if !(out.len() as f64 + ns * nn <= cap as f64) {
            return Err(Error::arg(&format!("trees[{k}].density_per_m2"), t.density_per_m2, &format!("at most driftwood.max_tree_obstacles = {cap} tree circles in all (this zone needs {:.3e}); lower the density or raise the cap", ns * nn)));
        }
        let (ns, nn) = (ns as usize, nn as usize);
        let (ds, dn) = (
            (t.s_to_m - t.s_from_m) / ns as f64,
            (t.n_to_m - t.n_from_m) / nn as f64,
        );
        for i in 0..ns {
            for j in 0..nn {
                let s = t.s_from_m + (i as f64 + 0.5 + 0.4 * (rng.next_f64() - 0.5)) * ds;
                let n = t.n_from_m + (j as f64 + 0.5 + 0.4 * (rng.next_f64() - 0.5)) * dn;
                out.push(Obstacle::circle(
                    grid.channel_to_world(s, n),
                    0.5 * t.stem_diameter_m,
                ));
            }
        }
    }
    Ok(out)
}

/// Builds the driftwood of a scene (no logs yet: the initial supply comes after the spin-up).
pub(crate) fn build(
    w: &DriftwoodSection,
    d: &DemSection,
    grid: &Grid,
    piers: &[Pier],
    trees: &[TreeZone],
    rho: f64,
    g: f64,
    manning_n: f64,
    end_s: f64,
    initial_state: Option<&FlowState>,
) -> Result<Driftwood> {
    let params = dem_params(d, rho, g, grid)?;
    let classes = classes(w, grid)?;
    require(
        w.trapped_speed_ms.is_finite() && w.trapped_speed_ms >= 0.0,
        "driftwood.trapped_speed_ms",
        w.trapped_speed_ms,
        "a speed ≥ 0 [m/s]",
    )?;
    require(
        w.trapped_after_s.is_finite() && w.trapped_after_s >= 0.0,
        "driftwood.trapped_after_s",
        w.trapped_after_s,
        "a time ≥ 0 [s] (0: held at the output instant)",
    )?;
    let mut obstacles: Vec<Obstacle> = piers
        .iter()
        .map(|p| Obstacle::rectangle([p.x, p.y], p.length_m, p.width_m, p.angle_rad))
        .collect();
    if w.trees_are_obstacles {
        obstacles.extend(tree_obstacles(trees, grid, w.seed, w.max_tree_obstacles)?);
    }
    let [left, right] = grid.banks();
    static_grid_work(&left, &right, &classes)?;
    let walls = bank_walls(&left, &right);
    let mut system = DemSystem::new(
        params.clone(),
        classes.clone(),
        obstacles.clone(),
        walls.clone(),
    )?;
    let dt_dem = d.dt_s.unwrap_or_else(|| system.dt_dem());
    let substeps = end_s / dt_dem;
    if !(substeps <= limits::MAX_DEM_SUBSTEPS) {
        let (key, value) = match d.dt_s {
            Some(dt) => ("dem.dt_s", dt),
            None => ("dem.normal_stiffness_n_per_m", d.normal_stiffness_n_per_m),
        };
        return Err(Error::arg(
            key,
            value,
            &format!(
                "a DEM sub-step that reaches time.end_s = {end_s} s in at most {:e} sub-steps: dt_dem = {:.3e} s needs {substeps:.3e} (lower the stiffness or raise dem.dt_fraction)",
                limits::MAX_DEM_SUBSTEPS,
                dt_dem
            ),
        ));
    }
    if let Some(dt) = d.dt_s {
        let limit = system.dt_limit();
        if dt > limit {
            return Err(Error::arg("dem.dt_s", dt, &format!("at most the stability limit {limit:.4e} s of these log classes and dem.normal_stiffness_n_per_m (or remove it: automatic {:.4e} s)", system.dt_dem())));
        }
        system = DemSystem::new(
            DemParams {
                dt_dem: Some(dt),
                ..params.clone()
            },
            classes.clone(),
            obstacles.clone(),
            walls.clone(),
        )?;
    }
    // Downstream exit: the centre is past the outlet section.
    let [_, down] = grid.sections();
    let (a, b) = (down[0], down[down.len() - 1]);
    let (tx, ty) = (b[0] - a[0], b[1] - a[1]);
    // Outward normal: the section runs from the left to the right bank, so rotate by +90°.
    let (nx, ny) = (-ty, tx);
    let len = nx.hypot(ny);
    let (nx, ny) = (nx / len, ny / len);
    let (mx, my) = (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]));
    let margin = 2.0 * grid.metrics.xi_len[0].max(grid.metrics.area[grid.n_cells() - 1].sqrt());
    system.set_downstream_exit(move |x, y| (x - mx) * nx + (y - my) * ny > -margin);
    let mut slot_class = vec![];
    let mut initial = vec![];
    let mut initial_keys = vec![];
    for (k, s) in w.supply.iter().enumerate() {
        let class = w
            .classes
            .iter()
            .position(|c| c.name == s.class)
            .ok_or_else(|| {
                Error::arg(
                    &format!("driftwood.supply[{k}].class"),
                    format!("\"{}\"", s.class),
                    &format!(
                        "one of the class names: {}",
                        w.classes
                            .iter()
                            .map(|c| format!("\"{}\"", c.name))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })?;
        let seed = s.seed.unwrap_or(w.seed.wrapping_add(k as u64));
        let pl = placement(s, k, class, grid)?;
        match (s.count, s.rate_per_s) {
            (Some(n), None) => {
                if n == 0 {
                    return Err(Error::arg(
                        &format!("driftwood.supply[{k}].count"),
                        0,
                        "at least 1 log",
                    ));
                }
                slot_class.extend(std::iter::repeat(class).take(n));
                initial.push((pl, n, seed));
                initial_keys.push(k);
            }
            (None, Some(rate)) => {
                let rkey = format!("driftwood.supply[{k}].rate_per_s");
                pos(&rkey, rate, "logs per second")?;
                let until = rate_supply_end(k, s.until_s)?;
                if !(s.from_s.is_finite()
                    && s.from_s >= 0.0
                    && until > s.from_s
                    && until <= limits::MAX_TIME_S)
                {
                    return Err(Error::arg(
                        &format!("driftwood.supply[{k}].until_s"),
                        until,
                        "a time after from_s ≥ 0 [s]",
                    ));
                }
                let rs = RateSupply::new(pl, rate, s.from_s, until, seed);
                slot_class.extend(std::iter::repeat(class).take(rs.total_logs()));
                system.add_rate_supply(rs)?;
            }
            _ => {
                return Err(Error::arg(
                    &format!("driftwood.supply[{k}].count"),
                    "both or neither of count and rate_per_s",
                    "exactly one of count (all at once) and rate_per_s",
                ))
            }
        }
    }
    // The initial supplies placed once now, on a copy, as they will be after the spin-up:
    // a region that cannot hold its logs is a scene error here, not a failure after the
    // spin-up. Without a spin-up the water is the initial state (dry cells refuse logs);
    // with one, the water after it is not known yet and the region is taken as wet.
    if !initial.is_empty() {
        let mut trial = DemSystem::new(
            DemParams {
                dt_dem: d.dt_s,
                ..params
            },
            classes,
            obstacles,
            walls,
        )?;
        let water = InitialWater {
            grid,
            state: initial_state,
        };
        for ((pl, n, seed), &k) in initial.iter().zip(&initial_keys) {
            let before = trial.n_logs();
            if let Err(e) = trial.supply_now(pl, *n, *seed, &water) {
                let placed = match e {
                    Error::Driftwood { log, .. } => log.saturating_sub(before),
                    other => return Err(other),
                };
                return Err(Error::arg(
                    &format!("driftwood.supply[{k}].count"),
                    n,
                    &format!(
                        "logs that fit in the supply region without overlap{}: only {placed} could be placed (make the region s_from_m..s_to_m, n_from_m..n_to_m larger, or supply fewer logs)",
                        if initial_state.is_some() {
                            ", on wet cells of the initial state"
                        } else {
                            ""
                        }
                    ),
                ));
            }
        }
    }
    let forces = system.params().forces;
    Ok(Driftwood::new(
        system,
        grid.n_cells(),
        TrappedRule {
            speed_ms: w.trapped_speed_ms,
            after_s: w.trapped_after_s,
        },
        LogSlots::new(slot_class),
        initial,
        WaterForcing::new(forces, manning_n, g),
    ))
}

/// Most cell visits of the DEM's static grid of the banks: it rasterises the bounding box of
/// each bank segment at cells of 2 d_max, so long diagonal segments (cells hundreds of metres
/// long) against small logs cost (length / 2d)² each.
const MAX_STATIC_GRID_WORK: f64 = 5e7;

/// Bounds the work (and memory) of the DEM's static grid before it is built.
fn static_grid_work(left: &[[f64; 2]], right: &[[f64; 2]], classes: &[LogClass]) -> Result<()> {
    let d_max = classes.iter().map(|c| c.diameter_m).fold(0.0, f64::max);
    let (cell, reach) = (2.0 * d_max, 1.01 * d_max);
    let mut work = 0.0;
    let mut longest: f64 = 0.0;
    for bank in [left, right] {
        for w in bank.windows(2) {
            let (dx, dy) = ((w[1][0] - w[0][0]).abs(), (w[1][1] - w[0][1]).abs());
            longest = longest.max(dx.hypot(dy));
            work += ((dx + 2.0 * reach) / cell + 2.0) * ((dy + 2.0 * reach) / cell + 2.0);
        }
    }
    if !(work <= MAX_STATIC_GRID_WORK) {
        return Err(Error::arg(
            "grid.cells_along",
            left.len().saturating_sub(1),
            &format!(
                "bank segments short enough for the DEM's contact grid of logs {d_max} m in diameter: the longest cell side along the banks is {longest:.4e} m, which needs {work:.3e} cell visits (at most {MAX_STATIC_GRID_WORK:e}); use more cells along the channel"
            ),
        ));
    }
    Ok(())
}

/// The water a trial supply sees: the initial state, or (None) a channel wet everywhere
/// with a unit velocity along it.
struct InitialWater<'a> {
    grid: &'a Grid,
    state: Option<&'a FlowState>,
}

impl FluidField for InitialWater<'_> {
    fn sample(&self, x: f64, y: f64, hint: usize) -> Option<FluidSample> {
        let (cell, _, _) = self.grid.locate(x, y, hint)?;
        let (depth, u, v) = match self.state {
            Some(st) => {
                let h = st.h[cell];
                if h > 0.0 {
                    (h, st.hu[cell] / h, st.hv[cell] / h)
                } else {
                    (0.0, 0.0, 0.0)
                }
            }
            // Wet everywhere, flowing along the channel (so that "along_flow" logs are
            // placed along it, as after a spin-up).
            None => {
                let (s, _) = self.grid.cell_sn(cell);
                let t = self.grid.tangent_at(s);
                (1e3, t[0], t[1])
            }
        };
        Some(FluidSample {
            u,
            v,
            depth,
            bed: self.grid.z_bed[cell],
            cell,
        })
    }

    fn n_cells(&self) -> usize {
        self.grid.n_cells()
    }
}
