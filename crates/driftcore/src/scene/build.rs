//! Scene → model: every value is checked here, once, with the key that holds it.
use super::schema::*;
use super::Scene;
use crate::error::{Error, Result};
use crate::flow::sources::{
    DragTerm, EddyViscosity, ManningFriction, PierDrag, PierFootprint, VegetationDrag,
    VegetationZone,
};
use crate::flow::{
    Downstream, FlowParams, FlowSolver, FlowState, Hydrograph, InflowDepth, Limiter, Order, Regime,
    Upstream,
};
use crate::grid::generators::Planform;
use crate::grid::{BedFeature, BedSpec, Grid, GridSpec, PointBar};
use crate::model::{Model, Pier, TreeZone};

fn finite_pos(key: &str, v: f64, what: &str) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::arg(key, v, &format!("{what}: a finite number > 0")))
    }
}

fn finite_nonneg(key: &str, v: f64, what: &str) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(Error::arg(key, v, &format!("{what}: a finite number ≥ 0")))
    }
}

fn finite(key: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::arg(key, v, "a finite number"))
    }
}

fn required<T: Copy>(key: &str, v: Option<T>, when: &str) -> Result<T> {
    v.ok_or_else(|| Error::arg(key, "missing", &format!("required {when}")))
}

/// The grid spec of a scene.
pub fn grid_spec(s: &GridSection, scene: &Scene) -> Result<GridSpec> {
    let planform = match s.kind {
        GridKind::Straight => Planform::Straight,
        GridKind::Meander => Planform::Meander {
            theta0_rad: finite("grid.theta0_deg", s.theta0_deg)?.to_radians(),
            wavelength_m: finite_pos(
                "grid.wavelength_m",
                s.wavelength_m,
                "meander wavelength [m]",
            )?,
            bends: s.bends,
        },
        GridKind::Kinoshita => Planform::Kinoshita {
            theta0_rad: finite("grid.theta0_deg", s.theta0_deg)?.to_radians(),
            wavelength_m: finite_pos(
                "grid.wavelength_m",
                s.wavelength_m,
                "meander wavelength [m]",
            )?,
            bends: s.bends,
            skewness: finite("grid.skewness", s.skewness)?,
            flatness: finite("grid.flatness", s.flatness)?,
        },
        GridKind::File => {
            let p = s.path.as_ref().ok_or_else(|| {
                Error::arg(
                    "grid.path",
                    "missing",
                    "the node file's path, required when kind = \"file\"",
                )
            })?;
            return Ok(GridSpec::File {
                path: scene.base_dir.join(p),
            });
        }
    };
    finite_pos("grid.width_m", s.width_m, "channel width [m]")?;
    if s.cells_along == 0 {
        return Err(Error::arg("grid.cells_along", 0, "at least 1 cell"));
    }
    if s.cells_across == 0 {
        return Err(Error::arg("grid.cells_across", 0, "at least 1 cell"));
    }
    if s.kind != GridKind::Straight && s.bends == 0 {
        return Err(Error::arg("grid.bends", 0, "at least 1 bend"));
    }
    let straight_in = if s.kind == GridKind::Straight {
        let l = required("grid.length_m", s.length_m, "for kind = \"straight\"")?;
        finite_pos("grid.length_m", l, "channel length [m]")?
            + finite_nonneg("grid.straight_in_m", s.straight_in_m, "length [m]")?
    } else {
        if s.length_m.is_some() {
            return Err(Error::arg("grid.length_m", s.length_m.unwrap(), "not used by a meander: its length is bends × wavelength / 2 + straight_in_m + straight_out_m"));
        }
        finite_nonneg("grid.straight_in_m", s.straight_in_m, "length [m]")?
    };
    Ok(GridSpec::Channel {
        planform,
        straight_in_m: straight_in,
        straight_out_m: finite_nonneg("grid.straight_out_m", s.straight_out_m, "length [m]")?,
        width_m: s.width_m,
        cells_along: s.cells_along,
        cells_across: s.cells_across,
        distortion: s.distortion,
        origin_m: [
            finite("grid.origin_m", s.origin_m[0])?,
            finite("grid.origin_m", s.origin_m[1])?,
        ],
    })
}

/// The bed spec of a scene.
pub fn bed_spec(b: &BedSection) -> Result<BedSpec> {
    let point_bar = match &b.point_bar {
        None => None,
        Some(p) => {
            finite_nonneg("bed.point_bar.height_m", p.height_m, "bar height [m]")?;
            if !(p.extent > 0.0 && p.extent <= 1.0) {
                return Err(Error::arg(
                    "bed.point_bar.extent",
                    p.extent,
                    "a fraction of the width in (0, 1]",
                ));
            }
            Some(PointBar {
                height_m: p.height_m,
                extent: p.extent,
            })
        }
    };
    let mut features = vec![];
    for (k, f) in b.features.iter().enumerate() {
        let key = |n: &str| format!("bed.features[{k}].{n}");
        features.push(match *f {
            BedFeatureSection::ParabolicBump {
                centre_s_m,
                half_width_m,
                height_m,
            } => BedFeature::ParabolicBump {
                centre_s_m: finite(&key("centre_s_m"), centre_s_m)?,
                half_width_m: finite_pos(&key("half_width_m"), half_width_m, "half width [m]")?,
                height_m: finite(&key("height_m"), height_m)?,
            },
            BedFeatureSection::GaussianHill {
                s_m,
                n_m,
                radius_m,
                height_m,
            } => BedFeature::GaussianHill {
                s_m: finite(&key("s_m"), s_m)?,
                n_m: finite(&key("n_m"), n_m)?,
                radius_m: finite_pos(&key("radius_m"), radius_m, "radius [m]")?,
                height_m: finite(&key("height_m"), height_m)?,
            },
            BedFeatureSection::Macdonald {
                length_m,
                unit_discharge_m2s,
                manning_n,
                depth_scale,
                profile,
            } => BedFeature::MacDonald {
                profile: profile.unwrap_or(crate::analytic::MacDonaldProfile::Subcritical),
                depth_scale: finite_pos(&key("depth_scale"), depth_scale, "depth scale [-]")?,
                length_m: finite_pos(&key("length_m"), length_m, "reach length [m]")?,
                unit_discharge_m2s: finite_pos(
                    &key("unit_discharge_m2s"),
                    unit_discharge_m2s,
                    "unit discharge [m²/s]",
                )?,
                manning_n: finite_pos(&key("manning_n"), manning_n, "Manning n [s m^-1/3]")?,
            },
            BedFeatureSection::Step { s_m, height_m } => BedFeature::Step {
                s_m: finite(&key("s_m"), s_m)?,
                height_m: finite(&key("height_m"), height_m)?,
            },
            BedFeatureSection::Paraboloid {
                x_m,
                y_m,
                a_m,
                h0_m,
            } => BedFeature::Paraboloid {
                x_m: finite(&key("x_m"), x_m)?,
                y_m: finite(&key("y_m"), y_m)?,
                a_m: finite_pos(&key("a_m"), a_m, "radius [m]")?,
                h0_m: finite(&key("h0_m"), h0_m)?,
            },
        });
    }
    Ok(BedSpec {
        slope: finite("bed.slope", b.slope)?,
        outlet_elevation_m: finite("bed.outlet_elevation_m", b.outlet_elevation_m)?,
        point_bar,
        features,
    })
}

fn flow_params(f: &FlowSection) -> Result<FlowParams> {
    let order = match f.order {
        1 => Order::First,
        2 => Order::Second,
        o => {
            return Err(Error::arg(
                "flow.order",
                o,
                "1 (first order) or 2 (MUSCL + SSP-RK2)",
            ))
        }
    };
    if !(f.cfl.is_finite() && f.cfl > 0.0 && f.cfl <= 1.0) {
        return Err(Error::arg(
            "flow.cfl",
            f.cfl,
            "a Courant number in (0, 1]; 0.45 is the default",
        ));
    }
    Ok(FlowParams {
        g: finite_pos("flow.gravity_ms2", f.gravity_ms2, "gravity [m/s²]")?,
        cfl: f.cfl,
        order,
        limiter: f.limiter.unwrap_or(Limiter::VanLeer),
        dry_depth: finite_pos("flow.dry_depth_m", f.dry_depth_m, "dry depth threshold [m]")?,
        max_speed: finite_pos("flow.max_speed_ms", f.max_speed_ms, "velocity limit [m/s]")?,
    })
}

fn boundaries(
    b: &BoundariesSection,
    bed: &BedSpec,
    manning_n: f64,
) -> Result<(Upstream, Downstream)> {
    let up = match b.upstream.kind {
        UpstreamKind::Wall => {
            for (key, v) in [
                ("boundaries.upstream.depth_m", b.upstream.depth_m),
                ("boundaries.upstream.level_m", b.upstream.level_m),
            ] {
                if let Some(v) = v {
                    return Err(Error::arg(key, v, "only with kind = \"discharge\""));
                }
            }
            Upstream::Wall
        }
        UpstreamKind::Discharge => {
            let hydrograph = match (&b.upstream.discharge_m3s, &b.upstream.hydrograph) {
                (Some(q), None) => Hydrograph::Constant(*q),
                (None, Some(tab)) => Hydrograph::Table(tab.iter().map(|p| (p[0], p[1])).collect()),
                (Some(_), Some(_)) => {
                    return Err(Error::arg(
                        "boundaries.upstream.hydrograph",
                        "given with discharge_m3s",
                        "either discharge_m3s or hydrograph, not both",
                    ))
                }
                (None, None) => {
                    return Err(Error::arg(
                        "boundaries.upstream.discharge_m3s",
                        "missing",
                        "a discharge [m³/s] > 0, or a hydrograph, for kind = \"discharge\"",
                    ))
                }
            };
            let key = if matches!(hydrograph, Hydrograph::Constant(_)) {
                "boundaries.upstream.discharge_m3s"
            } else {
                "boundaries.upstream.hydrograph"
            };
            hydrograph.validate(key)?;
            if let Hydrograph::Constant(q) = hydrograph {
                finite_pos(key, q, "discharge [m³/s]")?;
            }
            let depth = match (b.upstream.depth_m, b.upstream.level_m) {
                (Some(d), None) => Some(InflowDepth::Depth(finite_pos(
                    "boundaries.upstream.depth_m",
                    d,
                    "inflow depth [m]",
                )?)),
                (None, Some(l)) => Some(InflowDepth::Level(finite(
                    "boundaries.upstream.level_m",
                    l,
                )?)),
                (Some(_), Some(_)) => {
                    return Err(Error::arg(
                        "boundaries.upstream.level_m",
                        "given with depth_m",
                        "either depth_m or level_m, not both",
                    ))
                }
                (None, None) => None,
            };
            // Conveyance weights need some n; without friction the section shares by h^{5/3}.
            Upstream::Discharge {
                hydrograph,
                manning_n: if manning_n > 0.0 { manning_n } else { 1.0 },
                depth,
            }
        }
    };
    let d = &b.downstream;
    let down = match d.kind {
        DownstreamKind::Wall => Downstream::Wall,
        DownstreamKind::Free => Downstream::Free,
        DownstreamKind::Critical => Downstream::Critical,
        DownstreamKind::Stage => Downstream::Stage {
            level_m: finite(
                "boundaries.downstream.level_m",
                required(
                    "boundaries.downstream.level_m",
                    d.level_m,
                    "for kind = \"stage\"",
                )?,
            )?,
        },
        DownstreamKind::NormalDepth => {
            let slope = finite_pos(
                "boundaries.downstream.slope",
                d.slope.unwrap_or(bed.slope),
                "energy slope [-] (defaults to bed.slope, which must then be > 0)",
            )?;
            finite_pos(
                "flow.manning_n",
                manning_n,
                "Manning n [s m^-1/3] (a normal-depth outflow needs friction)",
            )?;
            Downstream::NormalDepth { slope, manning_n }
        }
    };
    Ok((up, down))
}

/// The regime of a boundary and what it was judged from.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundaryRegime {
    pub regime: Regime,
    /// E.g. "at the mean depth of the first row 0.5000 m, q = 2.0000 m²/s".
    pub basis: String,
    /// Judged from water in the domain or a given depth (false: from the normal depth of a dry
    /// boundary row, or unknown).
    pub from_water: bool,
}

/// The regimes of the open boundaries (None for a wall) for the state `st`: at the inflow from
/// the given depth if there is one, else from the mean depth of the first row (or, on a dry
/// inlet, the Manning normal depth) carrying the inflow's unit discharge Q(0)/W; at the outflow
/// from the mean depth and discharge of the last row (the inflow's Q(0)/W where it is at rest;
/// the normal depth where it is dry).
#[allow(clippy::too_many_arguments)]
pub fn boundary_regimes(
    grid: &Grid,
    st: &FlowState,
    up: &Upstream,
    down: &Downstream,
    slope: f64,
    manning_n: f64,
    g: f64,
    dry: f64,
) -> (Option<BoundaryRegime>, Option<BoundaryRegime>) {
    let (ni, nj) = (grid.ni, grid.nj);
    let m = &grid.metrics;
    let width = |f0: usize| -> f64 { (0..nj).map(|j| m.xi_len[f0 + j]).sum() };
    // Mean depth, unit discharge along the face normals of row i (faces f0..f0+nj).
    let row = |i: usize, f0: usize| -> (f64, f64) {
        let (mut a, mut ha, mut q) = (0.0, 0.0, 0.0);
        for j in 0..nj {
            let c = i * nj + j;
            a += m.area[c];
            ha += m.area[c] * st.h[c];
            q += (st.hu[c] * m.xi_nx[f0 + j] + st.hv[c] * m.xi_ny[f0 + j]) * m.xi_len[f0 + j];
        }
        (ha / a, q / width(f0))
    };
    let normal = |q: f64| -> Option<f64> {
        (slope > 0.0 && manning_n > 0.0 && q > 0.0)
            .then(|| (manning_n * q / slope.sqrt()).powf(0.6))
    };
    let judge = |h: Option<f64>, q: f64, what: &str| -> BoundaryRegime {
        match h {
            Some(h) => BoundaryRegime {
                regime: Regime::of(h, q, g),
                basis: format!("{what} {h:.4} m, q = {q:.4} m²/s"),
                from_water: what != "at the normal depth",
            },
            None => BoundaryRegime {
                regime: Regime::Unknown,
                basis: "dry, and no normal depth (flat or frictionless bed)".into(),
                from_water: false,
            },
        }
    };
    let q_in = match up {
        Upstream::Discharge { hydrograph, .. } => Some(hydrograph.at(0.0) / width(0)),
        Upstream::Wall => None,
    };
    let upstream = match up {
        Upstream::Wall => None,
        Upstream::Discharge { depth, .. } => {
            let q = q_in.unwrap_or(0.0);
            Some(match depth {
                Some(d) => {
                    let z_face: f64 = (0..nj)
                        .map(|j| {
                            let z = &grid.z_bed;
                            if ni > 1 {
                                z[j] + 0.5 * (z[j] - z[j + nj])
                            } else {
                                z[j]
                            }
                        })
                        .sum::<f64>()
                        / nj as f64;
                    judge(Some(d.at(q, z_face)), q, "at the given depth")
                }
                None => {
                    let (h, _) = row(0, 0);
                    if h > dry {
                        judge(Some(h), q, "at the mean depth of the first row")
                    } else {
                        judge(normal(q), q, "at the normal depth")
                    }
                }
            })
        }
    };
    let downstream = match down {
        Downstream::Wall => None,
        _ => {
            let f0 = ni * nj;
            let (h, q_row) = row(ni - 1, f0);
            let q = if q_row.abs() > 1e-12 {
                q_row
            } else {
                q_in.map_or(0.0, |q| q * width(0) / width(f0))
            };
            Some(if h > dry {
                judge(Some(h), q, "at the mean depth of the last row")
            } else {
                judge(normal(q), q, "at the normal depth")
            })
        }
    };
    (upstream, downstream)
}

/// Checks that each open boundary gives as many conditions as its regime takes (module docs of
/// [`crate::flow::boundary`]), from the initial state; a supercritical discharge inflow without
/// a depth takes the normal depth where the bed slopes and has friction.
#[allow(clippy::too_many_arguments)]
fn check_boundary_conditions(
    b: &BoundariesSection,
    grid: &Grid,
    st: &FlowState,
    up: &mut Upstream,
    down: &Downstream,
    slope: f64,
    manning_n: f64,
    g: f64,
    dry: f64,
) -> Result<()> {
    let (ru, rd) = boundary_regimes(grid, st, up, down, slope, manning_n, g, dry);
    if let (Some(r), Upstream::Discharge { depth, .. }) = (&ru, &mut *up) {
        match (r.regime, depth.is_some()) {
            (Regime::Subcritical { .. }, true) => {
                let key = if b.upstream.depth_m.is_some() {
                    "boundaries.upstream.depth_m"
                } else {
                    "boundaries.upstream.level_m"
                };
                let value = b
                    .upstream
                    .depth_m
                    .or(b.upstream.level_m)
                    .unwrap_or(f64::NAN);
                return Err(Error::arg(
                    key,
                    value,
                    &format!(
                        "no depth for this inflow: it is {} {}, and a subcritical inflow takes \
                         one condition, the discharge (a depth is the second condition of a \
                         supercritical inflow, below the critical depth)",
                        r.regime, r.basis
                    ),
                ));
            }
            // A dry inlet judged supercritical at its normal depth: the water arrives as a
            // front; its depth follows from the outgoing invariant (as on a dry bed) until the
            // domain fills, so the discharge alone is accepted (give depth_m to impose one).
            (Regime::Supercritical { .. }, false) if !r.from_water => {}
            (Regime::Supercritical { .. }, false) => {
                if slope > 0.0 && manning_n > 0.0 {
                    *depth = Some(InflowDepth::Normal { slope, manning_n });
                } else {
                    return Err(Error::arg(
                        "boundaries.upstream.depth_m",
                        "missing",
                        &format!(
                            "a depth (or level_m) with the discharge: the inflow is {} {}, and a \
                             supercritical inflow takes two conditions (on a sloping bed with \
                             friction the normal depth is used without one)",
                            r.regime, r.basis
                        ),
                    ));
                }
            }
            _ => {}
        }
    }
    if let (Some(r), Downstream::Stage { level_m }) = (&rd, down) {
        if let Regime::Supercritical { .. } = r.regime {
            return Err(Error::arg(
                "boundaries.downstream.kind",
                format!("\"stage\" (level_m = {level_m})"),
                &format!(
                    "no stage for this outflow: it is {} {}, and a supercritical outflow takes \
                     no condition; use kind = \"free\" or \"critical\"",
                    r.regime, r.basis
                ),
            ));
        }
    }
    Ok(())
}

/// Pier geometry and its drag footprint.
fn piers(p: &[PierSection], grid: &Grid) -> Result<(Vec<Pier>, Vec<PierFootprint>)> {
    let mut out = vec![];
    let mut foot = vec![];
    for (k, s) in p.iter().enumerate() {
        let key = |n: &str| format!("piers[{k}].{n}");
        finite(&key("s_m"), s.s_m)?;
        finite(&key("n_m"), s.n_m)?;
        finite_pos(&key("width_m"), s.width_m, "pier width across the flow [m]")?;
        finite_pos(
            &key("length_m"),
            s.length_m,
            "pier length along the flow [m]",
        )?;
        finite_nonneg(
            &key("drag_coefficient"),
            s.drag_coefficient,
            "drag coefficient C_Db [-]",
        )?;
        if s.s_m < 0.0 || s.s_m > grid.length() {
            return Err(Error::arg(
                &key("s_m"),
                s.s_m,
                &format!(
                    "a position along the centreline in [0, {:.3}] m",
                    grid.length()
                ),
            ));
        }
        let c = grid.channel_to_world(s.s_m, s.n_m);
        let t = grid.tangent_at(s.s_m);
        let angle = t[1].atan2(t[0]);
        if grid.locate(c[0], c[1], usize::MAX).is_none() {
            return Err(Error::arg(
                &key("n_m"),
                s.n_m,
                "a position inside the channel (|n| < half width)",
            ));
        }
        // Drag split among cells by the share of footprint samples in each.
        let ns = 8;
        let mut counts: Vec<(usize, usize)> = vec![];
        for a in 0..ns {
            for b in 0..ns {
                let (fa, fb) = (
                    (a as f64 + 0.5) / ns as f64 - 0.5,
                    (b as f64 + 0.5) / ns as f64 - 0.5,
                );
                let (lx, ly) = (fa * s.length_m, fb * s.width_m);
                let (x, y) = (
                    c[0] + lx * angle.cos() - ly * angle.sin(),
                    c[1] + lx * angle.sin() + ly * angle.cos(),
                );
                if let Some((cell, _, _)) = grid.locate(x, y, usize::MAX) {
                    match counts.iter_mut().find(|e| e.0 == cell) {
                        Some(e) => e.1 += 1,
                        None => counts.push((cell, 1)),
                    }
                }
            }
        }
        let total: usize = counts.iter().map(|e| e.1).sum();
        for (cell, n) in counts {
            let share = n as f64 / total as f64;
            foot.push(PierFootprint {
                cell,
                half_cd_width_over_area: 0.5 * s.drag_coefficient * s.width_m * share
                    / grid.metrics.area[cell],
            });
        }
        out.push(Pier {
            x: c[0],
            y: c[1],
            angle_rad: angle,
            width_m: s.width_m,
            length_m: s.length_m,
            s_m: s.s_m,
            n_m: s.n_m,
        });
    }
    Ok((out, foot))
}

fn trees(t: &[TreeSection], grid: &Grid) -> Result<(Vec<TreeZone>, Vec<VegetationZone>)> {
    let mut zones = vec![];
    let mut veg = vec![];
    for (k, s) in t.iter().enumerate() {
        let key = |n: &str| format!("trees[{k}].{n}");
        for (n, v) in [
            ("s_from_m", s.s_from_m),
            ("s_to_m", s.s_to_m),
            ("n_from_m", s.n_from_m),
            ("n_to_m", s.n_to_m),
        ] {
            finite(&key(n), v)?;
        }
        if s.s_to_m <= s.s_from_m {
            return Err(Error::arg(
                &key("s_to_m"),
                s.s_to_m,
                &format!("greater than s_from_m = {}", s.s_from_m),
            ));
        }
        if s.n_to_m <= s.n_from_m {
            return Err(Error::arg(
                &key("n_to_m"),
                s.n_to_m,
                &format!("greater than n_from_m = {}", s.n_from_m),
            ));
        }
        finite_pos(
            &key("stem_diameter_m"),
            s.stem_diameter_m,
            "stem diameter [m]",
        )?;
        finite_pos(
            &key("density_per_m2"),
            s.density_per_m2,
            "stems per m² [1/m²]",
        )?;
        finite_nonneg(
            &key("drag_coefficient"),
            s.drag_coefficient,
            "drag coefficient C_Dv [-]",
        )?;
        let cells: Vec<usize> = (0..grid.n_cells())
            .filter(|&c| {
                let (sc, nc) = grid.cell_sn(c);
                sc >= s.s_from_m && sc <= s.s_to_m && nc >= s.n_from_m && nc <= s.n_to_m
            })
            .collect();
        if cells.is_empty() {
            return Err(Error::arg(
                &format!("trees[{k}]"),
                "zone",
                "a zone that covers at least one cell centre",
            ));
        }
        let lambda = s.density_per_m2 * s.stem_diameter_m;
        veg.push(VegetationZone {
            cells: cells.clone(),
            half_cd_lambda: 0.5 * s.drag_coefficient * lambda,
        });
        zones.push(TreeZone {
            s_from_m: s.s_from_m,
            s_to_m: s.s_to_m,
            n_from_m: s.n_from_m,
            n_to_m: s.n_to_m,
            stem_diameter_m: s.stem_diameter_m,
            density_per_m2: s.density_per_m2,
            cells,
        });
    }
    Ok((zones, veg))
}

/// Initial flow state (before any spin-up).
fn initial_state(
    ini: &InitialSection,
    grid: &Grid,
    up: &Upstream,
    bed: &BedSpec,
    manning_n: f64,
    g: f64,
) -> Result<FlowState> {
    let nc = grid.n_cells();
    let mut st = FlowState::zeros(nc);
    let [u0, v0] = ini.velocity_ms;
    finite("initial.velocity_ms", u0)?;
    finite("initial.velocity_ms", v0)?;
    match ini.kind {
        InitialKind::Depth => {
            let d = finite_nonneg(
                "initial.depth_m",
                required("initial.depth_m", ini.depth_m, "for kind = \"depth\"")?,
                "depth [m]",
            )?;
            for c in 0..nc {
                st.h[c] = d;
            }
        }
        InitialKind::Level => {
            let l = finite(
                "initial.level_m",
                required("initial.level_m", ini.level_m, "for kind = \"level\"")?,
            )?;
            for c in 0..nc {
                st.h[c] = (l - grid.z_bed[c]).max(0.0);
            }
        }
        InitialKind::DamBreak => {
            let s0 = finite(
                "initial.dam_s_m",
                required("initial.dam_s_m", ini.dam_s_m, "for kind = \"dam_break\"")?,
            )?;
            let ll = finite(
                "initial.level_left_m",
                required(
                    "initial.level_left_m",
                    ini.level_left_m,
                    "for kind = \"dam_break\"",
                )?,
            )?;
            let lr = finite(
                "initial.level_right_m",
                required(
                    "initial.level_right_m",
                    ini.level_right_m,
                    "for kind = \"dam_break\"",
                )?,
            )?;
            for c in 0..nc {
                let (s, _) = grid.cell_sn(c);
                let l = if s < s0 { ll } else { lr };
                st.h[c] = (l - grid.z_bed[c]).max(0.0);
            }
        }
        InitialKind::ThackerPlanar => {
            let th = crate::analytic::ThackerPlanar::new(
                finite_pos("initial.a_m", ini.a_m, "basin radius [m]")?,
                0.8,
                finite_pos("initial.h0_m", ini.h0_m, "centre depth [m]")?,
                finite("initial.eta_m", ini.eta_m)?,
                g,
                finite_pos("initial.domain_m", ini.domain_m, "domain side [m]")?,
            );
            for c in 0..nc {
                let (h, u, v) = th.state(grid.metrics.xc[c], grid.metrics.yc[c], 0.0);
                st.h[c] = h;
                st.hu[c] = h * u;
                st.hv[c] = h * v;
            }
            return Ok(st);
        }
        InitialKind::Macdonald => {
            let Some(BedFeature::MacDonald {
                length_m,
                unit_discharge_m2s,
                manning_n,
                depth_scale,
                profile,
            }) = bed
                .features
                .iter()
                .find(|f| matches!(f, BedFeature::MacDonald { .. }))
                .cloned()
            else {
                return Err(Error::arg(
                    "initial.kind",
                    "\"macdonald\"",
                    "a [[bed.features]] of kind = \"macdonald\" to take the state from",
                ));
            };
            let mac = crate::analytic::MacDonald::with_profile(
                length_m,
                unit_discharge_m2s,
                manning_n,
                g,
                depth_scale,
                profile,
            );
            for c in 0..nc {
                let (s, _) = grid.cell_sn(c);
                let (i, j) = (c / grid.nj, c % grid.nj);
                let (fw, fe) = (i * grid.nj + j, (i + 1) * grid.nj + j);
                let m = &grid.metrics;
                let (tx, ty) = (m.xi_nx[fw] + m.xi_nx[fe], m.xi_ny[fw] + m.xi_ny[fe]);
                let tl = tx.hypot(ty);
                st.h[c] = mac.depth(s);
                st.hu[c] = unit_discharge_m2s * tx / tl;
                st.hv[c] = unit_discharge_m2s * ty / tl;
            }
            return Ok(st);
        }
        InitialKind::NormalDepth => {
            let q = match up {
                Upstream::Discharge { hydrograph, .. } => hydrograph.at(0.0),
                Upstream::Wall => {
                    return Err(Error::arg(
                        "initial.kind",
                        "\"normal_depth\"",
                        "an upstream discharge boundary (normal depth needs a discharge)",
                    ))
                }
            };
            finite_pos(
                "bed.slope",
                bed.slope,
                "bed slope [-] (initial.kind = \"normal_depth\" needs a sloping bed)",
            )?;
            finite_pos(
                "flow.manning_n",
                manning_n,
                "Manning n [s m^-1/3] (initial.kind = \"normal_depth\" needs friction)",
            )?;
            normal_depth_state(grid, q, bed.slope, manning_n, &mut st);
            return Ok(st);
        }
    }
    for c in 0..nc {
        st.hu[c] = st.h[c] * u0;
        st.hv[c] = st.h[c] * v0;
    }
    Ok(st)
}

/// Uniform flow: per section, the level at which Σ_j (1/n) h_j^{5/3} √S w_j = Q (wide-strip
/// conveyance, i.e. slip banks, as the 2-D model has), with the velocity along the local
/// downstream direction.
pub fn normal_depth_state(grid: &Grid, q: f64, slope: f64, manning_n: f64, st: &mut FlowState) {
    let (ni, nj) = (grid.ni, grid.nj);
    let m = &grid.metrics;
    for i in 0..ni {
        let cells: Vec<usize> = (0..nj).map(|j| i * nj + j).collect();
        // Strip width: mean of the two ξ-face lengths.
        let w: Vec<f64> = (0..nj)
            .map(|j| 0.5 * (m.xi_len[i * nj + j] + m.xi_len[(i + 1) * nj + j]))
            .collect();
        let discharge = |level: f64| -> f64 {
            cells
                .iter()
                .zip(&w)
                .map(|(&c, wj)| {
                    (level - grid.z_bed[c]).max(0.0).powf(5.0 / 3.0) * slope.sqrt() / manning_n * wj
                })
                .sum()
        };
        let zmin = cells
            .iter()
            .map(|&c| grid.z_bed[c])
            .fold(f64::MAX, f64::min);
        let (mut lo, mut hi) = (zmin, zmin + 1.0);
        while discharge(hi) < q {
            hi = zmin + 2.0 * (hi - zmin);
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if discharge(mid) < q {
                lo = mid
            } else {
                hi = mid
            }
        }
        let level = 0.5 * (lo + hi);
        for (jj, &c) in cells.iter().enumerate() {
            let h = (level - grid.z_bed[c]).max(0.0);
            let speed = h.powf(2.0 / 3.0) * slope.sqrt() / manning_n;
            // Downstream direction: mean of the cell's two ξ-face normals.
            let (fw, fe) = (i * nj + jj, (i + 1) * nj + jj);
            let (tx, ty) = (m.xi_nx[fw] + m.xi_nx[fe], m.xi_ny[fw] + m.xi_ny[fe]);
            let tl = tx.hypot(ty);
            st.h[c] = h;
            st.hu[c] = h * speed * tx / tl;
            st.hv[c] = h * speed * ty / tl;
        }
    }
}

/// Builds the model of a scene. Errors name the key and its line.
pub fn build_model(scene: &Scene) -> Result<Model> {
    build_model_inner(scene).map_err(|e| scene.locate_error(e))
}

fn build_model_inner(scene: &Scene) -> Result<Model> {
    let f = &scene.file;
    let params = flow_params(&f.flow)?;
    let manning_n = finite_nonneg(
        "flow.manning_n",
        f.flow.manning_n,
        "Manning n [s m^-1/3] (0 = no friction)",
    )?;
    finite_pos(
        "flow.density_kgm3",
        f.flow.density_kgm3,
        "water density [kg/m³]",
    )?;
    let bed = bed_spec(&f.bed)?;
    let spec = grid_spec(&f.grid, scene)?;
    let grid = Grid::build(&spec, &bed, params.g)?;
    let (up, down) = boundaries(&f.boundaries, &bed, manning_n)?;
    let (pier_geometry, footprints) = piers(&f.piers, &grid)?;
    let (tree_zones, veg) = trees(&f.trees, &grid)?;
    let mut drag: Vec<Box<dyn DragTerm>> = vec![];
    let n_cells = vec![manning_n; grid.n_cells()];
    if manning_n > 0.0 {
        drag.push(Box::new(ManningFriction::new(
            &n_cells,
            params.g,
            params.dry_depth,
        )));
    }
    if !veg.is_empty() {
        drag.push(Box::new(VegetationDrag { zones: veg }));
    }
    if !footprints.is_empty() {
        drag.push(Box::new(PierDrag { footprints }));
    }
    let eddy = match &f.flow.eddy_viscosity {
        None => None,
        Some(e) => {
            finite_pos("flow.eddy_viscosity.alpha", e.alpha, "α in D = α h u* [-]")?;
            finite_pos(
                "flow.manning_n",
                manning_n,
                "Manning n [s m^-1/3] (eddy viscosity uses u* from bed friction)",
            )?;
            Some(EddyViscosity::new(e.alpha, &n_cells, params.g, &grid))
        }
    };
    let t = &f.time;
    finite_pos("time.end_s", t.end_s, "simulated duration [s]")?;
    if let Some(dt) = t.max_dt_s {
        finite_pos("time.max_dt_s", dt, "largest flow step [s]")?;
    }
    if let Some(dt) = t.fixed_dt_s {
        finite_pos("time.fixed_dt_s", dt, "fixed flow step [s]")?;
    }
    finite_pos(
        "output.interval_s",
        f.output.interval_s,
        "interval between saved steps [s]",
    )?;
    finite_nonneg(
        "initial.spinup_s",
        f.initial.spinup_s,
        "longest spin-up [s]",
    )?;
    finite_pos(
        "initial.spinup_tolerance_ms",
        f.initial.spinup_tolerance_ms,
        "spin-up tolerance on max |∂h/∂t| [m/s]",
    )?;
    let state = initial_state(&f.initial, &grid, &up, &bed, manning_n, params.g)?;
    let mut up = up;
    check_boundary_conditions(
        &f.boundaries,
        &grid,
        &state,
        &mut up,
        &down,
        bed.slope,
        manning_n,
        params.g,
        params.dry_depth,
    )?;
    let dem = match &f.driftwood {
        Some(w) => Some(super::driftwood::build(
            w,
            &f.dem,
            &grid,
            &pier_geometry,
            &tree_zones,
            f.flow.density_kgm3,
            params.g,
        )?),
        None => None,
    };
    let solver = FlowSolver::new(&grid, params, up, down, drag, eddy);
    Ok(Model::new(
        grid,
        state,
        solver,
        f.flow.density_kgm3,
        manning_n,
        pier_geometry,
        tree_zones,
        dem,
    ))
}
