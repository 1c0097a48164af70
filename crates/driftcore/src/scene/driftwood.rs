//! Scene → driftwood: log classes, obstacles (piers, trees), bank walls, supplies, DEM
//! parameters; every value checked with its scene key.
use super::schema::{DemSection, DriftwoodSection, SupplySection};
use crate::coupling::Driftwood;
use crate::dem::{
    bank_walls, BranchPosition, DemParams, DemSystem, LogClass, Obstacle, Orientation, Placement,
    RateSupply, Region, Rng, RootWadShape,
};
use crate::error::{Error, Result};
use crate::grid::Grid;
use crate::model::{Pier, TreeZone};

fn pos(key: &str, v: f64, what: &str) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::arg(key, v, &format!("{what}: a finite number > 0")))
    }
}

/// DEM parameters of the scene; `dt_dem` is checked later against the classes' limit.
fn dem_params(d: &DemSection, rho: f64, g: f64, grid: &Grid) -> Result<DemParams> {
    pos(
        "dem.normal_stiffness_n_per_m",
        d.normal_stiffness_n_per_m,
        "normal contact stiffness [N/m]",
    )?;
    pos("dem.stiffness_ratio", d.stiffness_ratio, "k_s/k_n [-]")?;
    if !(d.restitution > 0.0 && d.restitution <= 1.0) {
        return Err(Error::arg(
            "dem.restitution",
            d.restitution,
            "a coefficient of restitution in (0, 1]",
        ));
    }
    if !(d.friction.is_finite() && d.friction >= 0.0) {
        return Err(Error::arg(
            "dem.friction",
            d.friction,
            "a friction coefficient ≥ 0",
        ));
    }
    if !(d.bed_friction.is_finite() && d.bed_friction >= 0.0) {
        return Err(Error::arg(
            "dem.bed_friction",
            d.bed_friction,
            "a friction coefficient ≥ 0",
        ));
    }
    if !(d.dt_fraction > 0.0 && d.dt_fraction <= 0.5) {
        return Err(Error::arg(
            "dem.dt_fraction",
            d.dt_fraction,
            "a fraction of the contact duration in (0, 0.5]",
        ));
    }
    if let Some(dt) = d.dt_s {
        pos("dem.dt_s", dt, "DEM sub-step [s]")?;
    }
    if !(d.free_step_cells > 0.0 && d.free_step_cells <= 1.0) {
        return Err(Error::arg(
            "dem.free_step_cells",
            d.free_step_cells,
            "a fraction of a cell in (0, 1]",
        ));
    }
    if !(d.sleep_speed_ms.is_finite() && d.sleep_speed_ms >= 0.0 && d.sleep_speed_ms <= 1.0) {
        return Err(Error::arg(
            "dem.sleep_speed_ms",
            d.sleep_speed_ms,
            "a speed in [0, 1] m/s",
        ));
    }
    if !(d.sleep_after_s.is_finite() && d.sleep_after_s >= 0.0) {
        return Err(Error::arg(
            "dem.sleep_after_s",
            d.sleep_after_s,
            "a time >= 0 [s]",
        ));
    }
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
        local_steps: d.local_steps,
        free_step_m: d.free_step_cells * cell_m,
        sleep: d.sleep,
        sleep_speed_ms: d.sleep_speed_ms,
        sleep_after_s: d.sleep_after_s,
        ..DemParams::default()
    })
}

fn classes(w: &DriftwoodSection) -> Result<Vec<LogClass>> {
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
        if !(c.drag_coefficient.is_finite() && c.drag_coefficient >= 0.0) {
            return Err(Error::arg(
                &key("drag_coefficient"),
                c.drag_coefficient,
                "C_D ≥ 0",
            ));
        }
        if !(c.added_mass_coefficient.is_finite() && c.added_mass_coefficient >= 0.0) {
            return Err(Error::arg(
                &key("added_mass_coefficient"),
                c.added_mass_coefficient,
                "C_M ≥ 0",
            ));
        }
        lc = lc
            .with_drag_coefficient(c.drag_coefficient)
            .with_added_mass_coefficient(c.added_mass_coefficient);
        if let Some(a2) = c.a2 {
            lc.a2 = pos(&key("a2"), a2, "A₂ [-]")?;
        }
        if let Some(a3) = c.a3 {
            lc.a3 = pos(&key("a3"), a3, "A₃ [-]")?;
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
        lc.validate().map_err(|e| match e {
            Error::InvalidArgument {
                name,
                value,
                allowed,
            } => Error::InvalidArgument {
                name: format!("driftwood.classes[{k}] ({name})"),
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

/// Fixed circles for the trees of each zone, on a jittered lattice of spacing 1/√density.
fn tree_obstacles(trees: &[TreeZone], grid: &Grid, seed: u64, cap: usize) -> Result<Vec<Obstacle>> {
    let mut out = vec![];
    let mut rng = Rng::new(seed ^ 0x7265_6573);
    for (k, t) in trees.iter().enumerate() {
        let a = 1.0 / t.density_per_m2.sqrt();
        let ns = ((t.s_to_m - t.s_from_m) / a).floor().max(1.0) as usize;
        let nn = ((t.n_to_m - t.n_from_m) / a).floor().max(1.0) as usize;
        if out.len() + ns * nn > cap {
            return Err(Error::arg(&format!("trees[{k}].density_per_m2"), t.density_per_m2, &format!("at most driftwood.max_tree_obstacles = {cap} tree circles in all (this zone needs {}); lower the density or raise the cap", ns * nn)));
        }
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
pub fn build(
    w: &DriftwoodSection,
    d: &DemSection,
    grid: &Grid,
    piers: &[Pier],
    trees: &[TreeZone],
    rho: f64,
    g: f64,
) -> Result<Driftwood> {
    let params = dem_params(d, rho, g, grid)?;
    let classes = classes(w)?;
    if !(w.trapped_speed_ms.is_finite() && w.trapped_speed_ms >= 0.0) {
        return Err(Error::arg(
            "driftwood.trapped_speed_ms",
            w.trapped_speed_ms,
            "a speed ≥ 0 [m/s]",
        ));
    }
    let mut obstacles: Vec<Obstacle> = piers
        .iter()
        .map(|p| Obstacle::rectangle([p.x, p.y], p.length_m, p.width_m, p.angle_rad))
        .collect();
    if w.trees_are_obstacles {
        obstacles.extend(tree_obstacles(trees, grid, w.seed, w.max_tree_obstacles)?);
    }
    let [left, right] = grid.banks();
    let walls = bank_walls(&left, &right);
    let mut system = DemSystem::new(
        params.clone(),
        classes.clone(),
        obstacles.clone(),
        walls.clone(),
    )?;
    if let Some(dt) = d.dt_s {
        let limit = system.dt_limit();
        if dt > limit {
            return Err(Error::arg("dem.dt_s", dt, &format!("at most the stability limit {limit:.4e} s of these log classes and dem.normal_stiffness_n_per_m (or remove it: automatic {:.4e} s)", system.dt_dem())));
        }
        system = DemSystem::new(
            DemParams {
                dt_dem: Some(dt),
                ..params
            },
            classes,
            obstacles,
            walls,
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
            }
            (None, Some(rate)) => {
                let rkey = format!("driftwood.supply[{k}].rate_per_s");
                pos(&rkey, rate, "logs per second")?;
                let until = s.until_s.ok_or_else(|| {
                    Error::arg(
                        &format!("driftwood.supply[{k}].until_s"),
                        "missing",
                        "the end of a rate supply [s]",
                    )
                })?;
                if !(s.from_s.is_finite() && s.from_s >= 0.0 && until > s.from_s) {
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
    Ok(Driftwood::new(
        system,
        grid.n_cells(),
        w.trapped_speed_ms,
        slot_class,
        initial,
    ))
}
