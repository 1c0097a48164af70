//! Scene → model: every value is checked here, once, with the key that holds it.
use super::limits::{self, in_range, positive_below, positive_up_to};
use super::schema::*;
use super::Scene;
use crate::error::{Error, Result};
use crate::flow::sources::{
    DragTerm, EddyViscosity, ManningFriction, PierDrag, PierFootprint, VegetationDrag,
    VegetationZone,
};
use crate::flow::{
    boundary, Downstream, FlowParams, FlowSolver, FlowState, Hydrograph, InflowDepth, Limiter,
    Order, Regime, Upstream,
};
use crate::grid::generators::Planform;
use crate::grid::{BedFeature, BedSpec, Clustering, Grid, GridSpec};
use crate::model::{Model, Pier, TreeZone};

fn finite_pos(key: &str, v: f64, what: &str) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::arg(key, v, &format!("{what}: a finite number > 0")))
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

/// Node clustering of `[grid.cluster_along]` / `[grid.cluster_across]`.
fn clustering(s: &GridSection) -> Clustering {
    Clustering {
        along: s.cluster_along.clone(),
        across: s.cluster_across.clone(),
    }
}

/// The grid spec of a scene.
pub fn grid_spec(s: &GridSection, scene: &Scene) -> Result<GridSpec> {
    if s.kind == GridKind::Meander || s.kind == GridKind::Kinoshita {
        positive_up_to(
            "grid.wavelength_m",
            s.wavelength_m,
            limits::MAX_CHANNEL_LENGTH_M,
            "meander wavelength [m]",
        )?;
        if s.bends > limits::MAX_BENDS || s.bends > s.cells_along / 2 {
            return Err(Error::arg(
                "grid.bends",
                s.bends,
                &format!(
                    "at most {} bends and at most one bend per 2 cells along (grid.cells_along = {})",
                    limits::MAX_BENDS,
                    s.cells_along
                ),
            ));
        }
    }
    let planform = match s.kind {
        GridKind::Straight => Planform::Straight,
        GridKind::Meander => Planform::Meander {
            theta0_rad: finite("grid.theta0_deg", s.theta0_deg)?.to_radians(),
            wavelength_m: s.wavelength_m,
            bends: s.bends,
        },
        GridKind::Kinoshita => Planform::Kinoshita {
            theta0_rad: finite("grid.theta0_deg", s.theta0_deg)?.to_radians(),
            wavelength_m: s.wavelength_m,
            bends: s.bends,
            skewness: in_range("grid.skewness", s.skewness, -10.0, 10.0, "skewness J_s [-]")?,
            flatness: in_range("grid.flatness", s.flatness, -10.0, 10.0, "flatness J_f [-]")?,
        },
        GridKind::Banks | GridKind::Centreline => {
            return fitted_spec(s, scene, clustering(s)).map(GridSpec::Fitted);
        }
        GridKind::File | GridKind::Cgns => {
            if s.cluster_along.is_some() || s.cluster_across.is_some() {
                return Err(Error::arg(
                    "grid.cluster_along",
                    "set",
                    "absent for kind = \"file\" (the node file places the nodes); clustering is for generated grids",
                ));
            }
            let p = s.path.as_ref().ok_or_else(|| {
                Error::arg(
                    "grid.path",
                    "missing",
                    if s.kind == GridKind::File {
                        "the node file's path, required when kind = \"file\""
                    } else {
                        "the iRIC project file's path (a CGNS file), required when kind = \"cgns\""
                    },
                )
            })?;
            let path = scene.base_dir.join(p);
            return Ok(if s.kind == GridKind::File {
                GridSpec::File { path }
            } else {
                GridSpec::Cgns { path }
            });
        }
    };
    positive_up_to(
        "grid.width_m",
        s.width_m,
        limits::MAX_CHANNEL_WIDTH_M,
        "channel width [m]",
    )?;
    if s.cells_along == 0 {
        return Err(Error::arg("grid.cells_along", 0, "at least 1 cell"));
    }
    if s.cells_across == 0 {
        return Err(Error::arg("grid.cells_across", 0, "at least 1 cell"));
    }
    limits::grid_cells(&scene.file)?;
    if s.kind != GridKind::Straight && s.bends == 0 {
        return Err(Error::arg("grid.bends", 0, "at least 1 bend"));
    }
    let straight_in = if s.kind == GridKind::Straight {
        let l = required("grid.length_m", s.length_m, "for kind = \"straight\"")?;
        positive_up_to(
            "grid.length_m",
            l,
            limits::MAX_CHANNEL_LENGTH_M,
            "channel length [m]",
        )? + in_range(
            "grid.straight_in_m",
            s.straight_in_m,
            0.0,
            limits::MAX_CHANNEL_LENGTH_M,
            "length [m]",
        )?
    } else {
        if s.length_m.is_some() {
            return Err(Error::arg("grid.length_m", s.length_m.unwrap(), "not used by a meander: its length is bends × wavelength / 2 + straight_in_m + straight_out_m"));
        }
        in_range(
            "grid.straight_in_m",
            s.straight_in_m,
            0.0,
            limits::MAX_CHANNEL_LENGTH_M,
            "length [m]",
        )?
    };
    let straight_out = in_range(
        "grid.straight_out_m",
        s.straight_out_m,
        0.0,
        limits::MAX_CHANNEL_LENGTH_M,
        "length [m]",
    )?;
    let curved = match s.kind {
        GridKind::Straight => 0.0,
        _ => s.bends as f64 * s.wavelength_m / 2.0,
    };
    let length = straight_in + straight_out + curved;
    let length_key = match s.kind {
        GridKind::Straight => "grid.length_m",
        _ => "grid.wavelength_m",
    };
    if length > limits::MAX_CHANNEL_LENGTH_M {
        return Err(Error::arg(
            length_key,
            if s.kind == GridKind::Straight {
                straight_in
            } else {
                s.wavelength_m
            },
            &format!(
                "a channel at most {:e} m long in all (this one is {length:.4e} m)",
                limits::MAX_CHANNEL_LENGTH_M
            ),
        ));
    }
    for (key, size_key, size, n, what) in [
        (
            "grid.cells_along",
            length_key,
            length,
            s.cells_along,
            "along",
        ),
        (
            "grid.cells_across",
            "grid.width_m",
            s.width_m,
            s.cells_across,
            "across",
        ),
    ] {
        // A channel shorter (narrower) than one smallest cell is the size's fault, whatever
        // the count.
        if size <= limits::MIN_CELL_SIZE_M {
            return Err(Error::arg(
                size_key,
                size,
                &format!(
                    "a channel {} than {} m (the smallest cell size)",
                    if what == "along" { "longer" } else { "wider" },
                    limits::MIN_CELL_SIZE_M
                ),
            ));
        }
        limits::check_cell_size(key, n, size, what)?;
    }
    let clustering = clustering(s);
    if clustering != Clustering::default() && s.distortion != 0.0 {
        return Err(Error::arg(
            "grid.distortion",
            s.distortion,
            "0 on a clustered grid (grid.cluster_along / cluster_across): the distortion is a fraction of the uniform cell size",
        ));
    }
    Ok(GridSpec::Channel {
        planform,
        straight_in_m: straight_in,
        straight_out_m: straight_out,
        width_m: s.width_m,
        cells_along: s.cells_along,
        cells_across: s.cells_across,
        distortion: s.distortion,
        clustering,
        origin_m: [
            in_range(
                "grid.origin_m",
                s.origin_m[0],
                -limits::MAX_COORDINATE_M,
                limits::MAX_COORDINATE_M,
                "a coordinate [m]",
            )?,
            in_range(
                "grid.origin_m",
                s.origin_m[1],
                -limits::MAX_COORDINATE_M,
                limits::MAX_COORDINATE_M,
                "a coordinate [m]",
            )?,
        ],
    })
}

/// The bed spec of a scene.
pub fn bed_spec(b: &BedSection) -> Result<BedSpec> {
    // The point bar and the features are kept as parsed, once their values pass.
    if let Some(p) = &b.point_bar {
        in_range(
            "bed.point_bar.height_m",
            p.height_m,
            0.0,
            limits::MAX_DEPTH_M,
            "bar height [m]",
        )?;
        if !(p.extent > 0.0 && p.extent <= 1.0) {
            return Err(Error::arg(
                "bed.point_bar.extent",
                p.extent,
                "a fraction of the width in (0, 1]",
            ));
        }
    }
    for (k, f) in b.features.iter().enumerate() {
        let key = |n: &str| format!("bed.features[{k}].{n}");
        let (length, elevation, xy) = (
            limits::MAX_CHANNEL_LENGTH_M,
            limits::MAX_ELEVATION_M,
            limits::MAX_COORDINATE_M,
        );
        let position = |n: &str, v| in_range(&key(n), v, -length, length, "position [m]");
        let height = |n: &str, v| in_range(&key(n), v, -elevation, elevation, "height [m]");
        let coordinate = |n: &str, v| in_range(&key(n), v, -xy, xy, "coordinate [m]");
        let extent = |n: &str, v, what| positive_up_to(&key(n), v, length, what);
        let positive = |n: &str, v, max, what| positive_up_to(&key(n), v, max, what);
        match *f {
            BedFeature::ParabolicBump {
                centre_s_m,
                half_width_m,
                height_m,
            } => {
                position("centre_s_m", centre_s_m)?;
                extent("half_width_m", half_width_m, "half width [m]")?;
                height("height_m", height_m)?;
            }
            BedFeature::Parabola {
                centre_s_m,
                rise_m,
                over_m,
            } => {
                position("centre_s_m", centre_s_m)?;
                height("rise_m", rise_m)?;
                extent("over_m", over_m, "distance from the vertex [m]")?;
            }
            BedFeature::GaussianHill {
                s_m,
                n_m,
                radius_m,
                height_m,
            } => {
                position("s_m", s_m)?;
                position("n_m", n_m)?;
                extent("radius_m", radius_m, "radius [m]")?;
                height("height_m", height_m)?;
            }
            // `profile` is one of the names serde accepts: nothing to check.
            BedFeature::Macdonald {
                length_m,
                unit_discharge_m2s,
                manning_n,
                depth_scale,
                ..
            } => {
                positive("depth_scale", depth_scale, 1e3, "depth scale [-]")?;
                extent("length_m", length_m, "reach length [m]")?;
                positive(
                    "unit_discharge_m2s",
                    unit_discharge_m2s,
                    limits::MAX_DISCHARGE_M3S,
                    "unit discharge [m²/s]",
                )?;
                positive(
                    "manning_n",
                    manning_n,
                    limits::MAX_MANNING_N,
                    "Manning n [s m^-1/3]",
                )?;
            }
            BedFeature::Step { s_m, height_m } => {
                finite(&key("s_m"), s_m)?;
                finite(&key("height_m"), height_m)?;
            }
            BedFeature::Paraboloid {
                x_m,
                y_m,
                a_m,
                h0_m,
            } => {
                coordinate("x_m", x_m)?;
                coordinate("y_m", y_m)?;
                extent("a_m", a_m, "radius [m]")?;
                in_range(&key("h0_m"), h0_m, -elevation, elevation, "depth [m]")?;
            }
        }
    }
    Ok(BedSpec {
        slope: in_range(
            "bed.slope",
            b.slope,
            -limits::MAX_SLOPE,
            limits::MAX_SLOPE,
            "bed slope [-]",
        )?,
        outlet_elevation_m: in_range(
            "bed.outlet_elevation_m",
            b.outlet_elevation_m,
            -limits::MAX_ELEVATION_M,
            limits::MAX_ELEVATION_M,
            "elevation [m]",
        )?,
        point_bar: b.point_bar.clone(),
        features: b.features.clone(),
        surface: surface(b)?,
    })
}

/// The surveyed bed of `[bed.cross_sections]` or `[bed.raster]` (their paths resolved when
/// the scene was parsed), read.
fn surface(b: &BedSection) -> Result<Option<crate::grid::survey::BedSurface>> {
    use crate::grid::survey::{Crs, SurfaceSource};
    let source = match (&b.cross_sections, &b.raster) {
        (None, None) => return Ok(None),
        (Some(_), Some(_)) => {
            return Err(Error::arg(
                "bed.raster",
                "given with bed.cross_sections",
                "one surveyed bed: [bed.cross_sections] or [bed.raster]",
            ))
        }
        (Some(c), None) => SurfaceSource::CrossSections(c.path.clone().into()),
        (None, Some(r)) => {
            SurfaceSource::Raster(r.path.clone().into(), Crs::parse("bed.raster.crs", &r.crs)?)
        }
    };
    let key = if b.raster.is_some() {
        "bed.raster"
    } else {
        "bed.cross_sections"
    };
    for (k, v) in [
        ("bed.slope", b.slope),
        ("bed.outlet_elevation_m", b.outlet_elevation_m),
    ] {
        if v != 0.0 {
            return Err(Error::arg(
                k,
                v,
                &format!("0 with [{key}]: the survey gives the elevations (a normal-depth outflow takes boundaries.downstream.slope)"),
            ));
        }
    }
    if b.point_bar.is_some() {
        return Err(Error::arg(
            "bed.point_bar",
            "set",
            &format!("absent with [{key}]: the survey gives the bars"),
        ));
    }
    source.load().map(Some)
}

/// The grid spec of a grid fitted to bank lines or a centreline.
fn fitted_spec(
    s: &GridSection,
    scene: &Scene,
    clustering: Clustering,
) -> Result<crate::grid::fitted::FittedSpec> {
    use crate::grid::fitted::{BankLines, CellCount, FittedSpec, Width};
    use crate::grid::polyline::{arc_length, read_polyline};
    let path = |key: &str, v: &Option<String>| -> Result<std::path::PathBuf> {
        v.as_ref().map(|p| scene.base_dir.join(p)).ok_or_else(|| {
            Error::arg(
                key,
                "missing",
                &format!(
                    "a GeoJSON or CSV file, required when kind = \"{}\"",
                    if s.kind == GridKind::Banks {
                        "banks"
                    } else {
                        "centreline"
                    }
                ),
            )
        })
    };
    let lines = if s.kind == GridKind::Banks {
        BankLines::Banks {
            left: read_polyline(&path("grid.left_bank", &s.left_bank)?, "left")?,
            right: read_polyline(&path("grid.right_bank", &s.right_bank)?, "right")?,
        }
    } else {
        let line = read_polyline(&path("grid.path", &s.path)?, "centreline")?;
        let width = match (&s.widths_m, &line.values) {
            (Some(rows), _) => {
                if rows.is_empty() || rows.windows(2).any(|w| !(w[1][0] > w[0][0])) {
                    return Err(Error::arg(
                        "grid.widths_m",
                        format!("{rows:?}"),
                        "[[station_m, width_m], ...] with stations increasing",
                    ));
                }
                Width::PerStation(rows.clone())
            }
            (None, Some(w)) => {
                let s_vertex = arc_length(&line.points);
                Width::PerStation(
                    s_vertex
                        .into_iter()
                        .zip(w.iter())
                        .map(|(a, b)| [a, *b])
                        .collect(),
                )
            }
            (None, None) => Width::Constant(s.width_m),
        };
        let widths: Vec<f64> = match &width {
            Width::Constant(w) => vec![*w],
            Width::PerStation(rows) => rows.iter().map(|r| r[1]).collect(),
        };
        for w in widths {
            positive_up_to(
                if s.widths_m.is_some() {
                    "grid.widths_m"
                } else {
                    "grid.width_m"
                },
                w,
                limits::MAX_CHANNEL_WIDTH_M,
                "channel width [m]",
            )?;
        }
        BankLines::Centreline { line, width }
    };
    let cells = match s.cell_size_m {
        Some(h) => {
            let text: toml::Table = scene.text.parse().unwrap_or_default();
            let grid = text.get("grid").and_then(|g| g.as_table());
            if let Some(k) = ["cells_along", "cells_across"]
                .iter()
                .find(|k| grid.is_some_and(|g| g.contains_key(**k)))
            {
                return Err(Error::arg(
                    &format!("grid.{k}"),
                    "given with grid.cell_size_m",
                    "either the cell counts or a cell size",
                ));
            }
            CellCount::Size(positive_up_to(
                "grid.cell_size_m",
                h,
                limits::MAX_CHANNEL_WIDTH_M,
                "cell side [m]",
            )?)
        }
        None => CellCount::Counts {
            along: s.cells_along,
            across: s.cells_across,
        },
    };
    if s.smoothing_iterations > limits::MAX_SMOOTHING_ITERATIONS {
        return Err(Error::arg(
            "grid.smoothing_iterations",
            s.smoothing_iterations,
            &format!(
                "at most {} sweeps (they stop earlier when the grid has converged); 0 keeps the transfinite interpolation",
                limits::MAX_SMOOTHING_ITERATIONS
            ),
        ));
    }
    let spec = FittedSpec {
        lines,
        cells,
        clustering,
        smoothing_iterations: s.smoothing_iterations,
    };
    let (ni, nj, length, width) = spec.counts()?;
    let (key_i, key_j) = match cells {
        CellCount::Size(_) => ("grid.cell_size_m", "grid.cell_size_m"),
        CellCount::Counts { .. } => ("grid.cells_along", "grid.cells_across"),
    };
    limits::check_cells(ni as f64, nj as f64, key_i, key_j)?;
    for (key, size, n, what) in [(key_i, length, ni, "along"), (key_j, width, nj, "across")] {
        limits::check_cell_size(key, n, size, what)?;
    }
    Ok(spec)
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
        g: in_range(
            "flow.gravity_ms2",
            f.gravity_ms2,
            limits::GRAVITY_MS2.0,
            limits::GRAVITY_MS2.1,
            "gravity [m/s²]",
        )?,
        cfl: f.cfl,
        cfl_rule: f.cfl_rule.unwrap_or(crate::flow::CflRule::Directions),
        order,
        limiter: f.limiter.unwrap_or(Limiter::VanLeer),
        first_order_at_jumps: f.first_order_at_jumps,
        surface_slope_depth_change: in_range(
            "flow.surface_slope_depth_change",
            f.surface_slope_depth_change,
            0.0,
            1.0,
            "fraction of the depth (0: off)",
        )?,
        dry_depth: positive_up_to(
            "flow.dry_depth_m",
            f.dry_depth_m,
            limits::MAX_DRY_DEPTH_M,
            "dry depth threshold [m]",
        )?,
        film_depth: in_range(
            "flow.film_depth_m",
            f.film_depth_m,
            0.0,
            limits::MAX_DRY_DEPTH_M,
            "thin-film depth [m] (0: off)",
        )?,
        max_speed: positive_up_to(
            "flow.max_speed_ms",
            f.max_speed_ms,
            limits::MAX_SPEED_MS,
            "velocity limit [m/s]",
        )?,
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
            match &hydrograph {
                Hydrograph::Constant(q) => {
                    positive_up_to(key, *q, limits::MAX_DISCHARGE_M3S, "discharge [m³/s]")?;
                }
                Hydrograph::Table(tab) => {
                    for &(t, q) in tab {
                        if !(t.abs() <= limits::MAX_TIME_S && q <= limits::MAX_DISCHARGE_M3S) {
                            return Err(Error::arg(
                                key,
                                format!("[{t}, {q}]"),
                                &format!(
                                    "rows [time_s, discharge_m3s] with |time| ≤ {:e} s and discharges in [0, {:e}] m³/s",
                                    limits::MAX_TIME_S,
                                    limits::MAX_DISCHARGE_M3S
                                ),
                            ));
                        }
                    }
                    if tab.iter().all(|&(_, q)| q == 0.0) {
                        return Err(Error::arg(
                            key,
                            "all discharges 0",
                            "a hydrograph with some discharge > 0 (for no inflow use kind = \"wall\")",
                        ));
                    }
                }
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
            level_m: in_range(
                "boundaries.downstream.level_m",
                required(
                    "boundaries.downstream.level_m",
                    d.level_m,
                    "for kind = \"stage\"",
                )?,
                -limits::MAX_ELEVATION_M,
                limits::MAX_ELEVATION_M,
                "water level [m]",
            )?,
        },
        DownstreamKind::NormalDepth => {
            let slope = positive_up_to(
                "boundaries.downstream.slope",
                d.slope.unwrap_or(bed.slope),
                limits::MAX_SLOPE,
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
pub(crate) struct BoundaryRegime {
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
pub(crate) fn boundary_regimes(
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
            .then(|| boundary::normal_depth(q, slope, manning_n))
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
                        .map(|j| boundary::inlet_face_bed(grid, j))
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

/// Cells of a resolved pier narrower than this are an error: the walls around a one-cell pier
/// leave its blockage to the staircase of the grid.
const MIN_RESOLVED_CELLS: f64 = 2.0;

/// The piers of a scene as the flow sees them.
struct PierBuild {
    geometry: Vec<Pier>,
    /// Drag-model piers: their drag per cell.
    footprints: Vec<PierFootprint>,
    /// Resolved piers: the solid cells (all false without one).
    solid: Vec<bool>,
}

/// Whether the point at `(lx, ly)` in the frame of a pier (x along its axis, from its centre)
/// is inside its plan shape.
pub(crate) fn inside_pier(shape: PierShape, width_m: f64, length_m: f64, lx: f64, ly: f64) -> bool {
    let (hw, hl) = (0.5 * width_m, 0.5 * length_m);
    if ly.abs() > hw || lx.abs() > hl {
        return false;
    }
    match shape {
        PierShape::Rectangular => true,
        PierShape::RoundNosed => {
            // Semicircles of radius hw at both ends (a round nose and tail).
            let straight = (hl - hw).max(0.0);
            let d = lx.abs() - straight;
            d <= 0.0 || d * d + ly * ly <= hw * hw
        }
    }
}

/// Pier geometry, the drag footprints of drag-model piers and the solid cells of resolved ones.
fn piers(p: &[PierSection], grid: &Grid) -> Result<PierBuild> {
    let mut out = vec![];
    let mut foot = vec![];
    let mut solid = vec![false; grid.n_cells()];
    for (k, s) in p.iter().enumerate() {
        let key = |n: &str| format!("piers[{k}].{n}");
        finite(&key("s_m"), s.s_m)?;
        finite(&key("n_m"), s.n_m)?;
        let (left, right) = (grid.n_cols[0], grid.n_cols[grid.nj]);
        let width = left - right;
        positive_below(
            &key("width_m"),
            s.width_m,
            width,
            &format!(
                "a pier width across the flow > 0 and narrower than the channel ({width:.3} m)"
            ),
        )?;
        positive_up_to(
            &key("length_m"),
            s.length_m,
            0.5 * grid.length(),
            "pier length along the flow [m], at most half the channel length",
        )?;
        drag_coefficient(&key("drag_coefficient"), s.drag_coefficient, "C_Db")?;
        let half_l = 0.5 * s.length_m;
        if s.s_m - half_l < 0.0 || s.s_m + half_l > grid.length() {
            return Err(Error::arg(
                &key("s_m"),
                s.s_m,
                &format!(
                    "a pier inside the channel: s_m ± length_m/2 within [0, {:.3}] m",
                    grid.length()
                ),
            ));
        }
        let half_w = 0.5 * s.width_m;
        if s.n_m + half_w > left || s.n_m - half_w < right {
            return Err(Error::arg(
                &key("n_m"),
                s.n_m,
                &format!(
                    "a pier inside the channel: n_m ± width_m/2 within [{right:.3}, {left:.3}] m (+ = left bank)"
                ),
            ));
        }
        if let Some(o) = p[..k].iter().position(|o| {
            (o.s_m - s.s_m).abs() < 0.5 * (o.length_m + s.length_m)
                && (o.n_m - s.n_m).abs() < 0.5 * (o.width_m + s.width_m)
        }) {
            return Err(Error::arg(
                &key("s_m"),
                format!("{}, n_m = {}", s.s_m, s.n_m),
                &format!(
                    "a pier that does not overlap another: it overlaps piers[{o}] at s_m = {}, n_m = {}",
                    p[o].s_m, p[o].n_m
                ),
            ));
        }
        let c = grid.channel_to_world(s.s_m, s.n_m);
        let t = grid.tangent_at(s.s_m);
        let angle = t[1].atan2(t[0]);
        let Some((centre_cell, _, _)) = grid.locate(c[0], c[1], usize::MAX) else {
            return Err(Error::arg(
                &key("n_m"),
                s.n_m,
                "a position inside the channel (|n| < half width)",
            ));
        };
        if s.shape == PierShape::RoundNosed && s.length_m < s.width_m {
            return Err(Error::arg(
                &key("length_m"),
                s.length_m,
                &format!(
                    "a round-nosed pier at least as long as it is wide (width_m = {})",
                    s.width_m
                ),
            ));
        }
        out.push(Pier {
            x: c[0],
            y: c[1],
            angle_rad: angle,
            width_m: s.width_m,
            length_m: s.length_m,
            s_m: s.s_m,
            n_m: s.n_m,
            model: s.model,
            shape: s.shape,
        });
        if s.model == PierModel::Resolved {
            resolved_cells(k, s, grid, centre_cell, c, angle, &mut solid)?;
            continue;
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
    }
    let nj = grid.nj;
    if let Some(r) = (0..grid.ni).find(|&r| solid[r * nj..(r + 1) * nj].iter().all(|&x| x)) {
        let k = p
            .iter()
            .position(|s| {
                s.model == PierModel::Resolved
                    && (s.s_m - 0.5 * (grid.s_rows[r] + grid.s_rows[r + 1])).abs()
                        <= 0.5 * s.length_m
            })
            .unwrap_or(0);
        return Err(Error::arg(
            &format!("piers[{k}].s_m"),
            p[k].s_m,
            &format!(
                "resolved piers that leave water a way through: together they close the whole section of cell row {r}"
            ),
        ));
    }
    Ok(PierBuild {
        geometry: out,
        footprints: foot,
        solid,
    })
}

/// Marks the cells of resolved pier `k` (centre cell `centre_cell`, world centre `c`, axis
/// `angle`) solid: those whose centroid lies in its plan shape. Errors when it spans fewer
/// than [`MIN_RESOLVED_CELLS`] cells either way, or touches the inflow or outflow row.
#[allow(clippy::too_many_arguments)]
fn resolved_cells(
    k: usize,
    s: &PierSection,
    grid: &Grid,
    centre_cell: usize,
    c: [f64; 2],
    angle: f64,
    solid: &mut [bool],
) -> Result<()> {
    let key = |n: &str| format!("piers[{k}].{n}");
    let (i, j) = (centre_cell / grid.nj, centre_cell % grid.nj);
    let ds = grid.s_rows[i + 1] - grid.s_rows[i];
    let dn = grid.n_cols[j] - grid.n_cols[j + 1];
    for (name, size, cell, way, cluster) in [
        ("width_m", s.width_m, dn, "across", "grid.cluster_across"),
        ("length_m", s.length_m, ds, "along", "grid.cluster_along"),
    ] {
        let spans = size / cell;
        // Within 0.1 % of two cells is two: the node positions of a stretched grid fitted to the
        // pier are exact to a small fraction of a sample of Φ (grid::stretching).
        if spans < MIN_RESOLVED_CELLS * (1.0 - 1e-3) {
            return Err(Error::arg(
                &key(name),
                size,
                &format!(
                    "a resolved pier (piers[{k}].model = \"resolved\") spanning at least {MIN_RESOLVED_CELLS} cells {way}; it spans {spans:.2} cells of {cell:.3} m: refine the grid ({cluster} or more cells) or use model = \"drag\""
                ),
            ));
        }
    }
    let (ca, sa) = (angle.cos(), angle.sin());
    let m = &grid.metrics;
    let mut any = false;
    for cell in 0..grid.n_cells() {
        let (dx, dy) = (m.xc[cell] - c[0], m.yc[cell] - c[1]);
        let (lx, ly) = (dx * ca + dy * sa, -dx * sa + dy * ca);
        if inside_pier(s.shape, s.width_m, s.length_m, lx, ly) {
            let row = cell / grid.nj;
            if row == 0 || row + 1 == grid.ni {
                return Err(Error::arg(
                    &key("s_m"),
                    s.s_m,
                    &format!(
                        "a resolved pier clear of the inflow and outflow cells: its cells must lie within s = {:.3} .. {:.3} m",
                        grid.s_rows[1],
                        grid.s_rows[grid.ni - 1]
                    ),
                ));
            }
            solid[cell] = true;
            any = true;
        }
    }
    debug_assert!(
        any,
        "a pier of at least two cells each way covers a centroid"
    );
    Ok(())
}

/// A drag coefficient (`symbol`) of a pier or a tree zone, in [0, MAX_COEFFICIENT].
fn drag_coefficient(key: &str, value: f64, symbol: &str) -> Result<f64> {
    let what = format!("drag coefficient {symbol} [-]");
    in_range(key, value, 0.0, limits::MAX_COEFFICIENT, &what)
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
        positive_up_to(
            &key("stem_diameter_m"),
            s.stem_diameter_m,
            limits::MAX_STEM_DIAMETER_M,
            "stem diameter [m]",
        )?;
        // Stems on a lattice of spacing 1/√density must not overlap: density × d² ≤ 1.
        positive_up_to(
            &key("density_per_m2"),
            s.density_per_m2,
            1.0 / (s.stem_diameter_m * s.stem_diameter_m),
            &format!(
                "stems per m² [1/m²] that do not overlap (at most 1/d² for stem_diameter_m = {})",
                s.stem_diameter_m
            ),
        )?;
        drag_coefficient(&key("drag_coefficient"), s.drag_coefficient, "C_Dv")?;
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
            section: s.clone(),
            cells,
        });
    }
    Ok((zones, veg))
}

/// Initial flow state (before any spin-up).
#[allow(clippy::too_many_arguments)]
fn initial_state(
    ini: &InitialSection,
    base_dir: &std::path::Path,
    grid: &Grid,
    up: &Upstream,
    bed: &BedSpec,
    manning_n: f64,
    g: f64,
    max_speed: f64,
) -> Result<FlowState> {
    let nc = grid.n_cells();
    let mut st = FlowState::zeros(nc);
    let [u0, v0] = ini.velocity_ms;
    for v in [u0, v0] {
        in_range(
            "initial.velocity_ms",
            v,
            -max_speed,
            max_speed,
            "a velocity [m/s] within flow.max_speed_ms",
        )?;
    }
    match ini.kind {
        InitialKind::Depth => {
            let d = in_range(
                "initial.depth_m",
                required("initial.depth_m", ini.depth_m, "for kind = \"depth\"")?,
                0.0,
                limits::MAX_DEPTH_M,
                "depth [m]",
            )?;
            for c in 0..nc {
                st.h[c] = d;
            }
        }
        InitialKind::Level => {
            let l = in_range(
                "initial.level_m",
                required("initial.level_m", ini.level_m, "for kind = \"level\"")?,
                -limits::MAX_ELEVATION_M,
                limits::MAX_ELEVATION_M,
                "water level [m]",
            )?;
            check_level_depth("initial.level_m", l, grid)?;
            for c in 0..nc {
                st.h[c] = (l - grid.z_bed[c]).max(0.0);
            }
        }
        InitialKind::DamBreak => {
            let given = |key: &str, v: Option<f64>| {
                finite(key, required(key, v, "for kind = \"dam_break\"")?)
            };
            let s0 = given("initial.dam_s_m", ini.dam_s_m)?;
            let ll = given("initial.level_left_m", ini.level_left_m)?;
            let lr = given("initial.level_right_m", ini.level_right_m)?;
            check_level_depth("initial.level_left_m", ll, grid)?;
            check_level_depth("initial.level_right_m", lr, grid)?;
            for c in 0..nc {
                let (s, _) = grid.cell_sn(c);
                let l = if s < s0 { ll } else { lr };
                st.h[c] = (l - grid.z_bed[c]).max(0.0);
            }
        }
        InitialKind::Surface => {
            let l = finite(
                "initial.level_m",
                required("initial.level_m", ini.level_m, "for kind = \"surface\"")?,
            )?;
            let [gx, gy] = ini.level_gradient;
            finite("initial.level_gradient", gx)?;
            finite("initial.level_gradient", gy)?;
            let k = finite("initial.level_curvature_per_m", ini.level_curvature_per_m)?;
            let [x0, y0] = ini.centre_m;
            finite("initial.centre_m", x0)?;
            finite("initial.centre_m", y0)?;
            let m = &grid.metrics;
            for c in 0..nc {
                let (x, y) = (m.xc[c], m.yc[c]);
                let level = l + gx * x + gy * y + k * ((x - x0).powi(2) + (y - y0).powi(2));
                st.h[c] = (level - grid.z_bed[c]).max(0.0);
                if st.h[c] > limits::MAX_DEPTH_M {
                    return Err(Error::arg(
                        "initial.level_m",
                        l,
                        &format!(
                            "a surface at most {:e} m above the bed (cell {c} is {:.3e} m deep)",
                            limits::MAX_DEPTH_M,
                            st.h[c]
                        ),
                    ));
                }
            }
        }
        InitialKind::File => {
            let rel = required("initial.path", ini.path.as_deref(), "for kind = \"file\"")?;
            let path = base_dir.join(rel);
            let text = std::fs::read_to_string(&path).map_err(|e| Error::Io {
                path: path.clone(),
                message: format!("initial.path: {e}"),
            })?;
            read_initial_file(&text, grid, max_speed, &mut st).map_err(|message| {
                Error::arg(
                    "initial.path",
                    rel,
                    &format!("{message} ({})", path.display()),
                )
            })?;
            return Ok(st);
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
            let Some(mac) = bed.features.iter().find_map(|f| f.macdonald(g)) else {
                return Err(Error::arg(
                    "initial.kind",
                    "\"macdonald\"",
                    "a [[bed.features]] of kind = \"macdonald\" to take the state from",
                ));
            };
            let unit_discharge_m2s = mac.q();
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
            normal_depth_state(grid, q, bed.slope, manning_n, &mut st).ok_or_else(|| {
                Error::arg(
                    "boundaries.upstream.discharge_m3s",
                    q,
                    &format!("a discharge whose normal depth is at most {:e} m on this bed (bed.slope, flow.manning_n)", limits::MAX_DEPTH_M),
                )
            })?;
            return Ok(st);
        }
    }
    for c in 0..nc {
        st.hu[c] = st.h[c] * u0;
        st.hv[c] = st.h[c] * v0;
    }
    Ok(st)
}

/// The state of `initial.kind = "file"` from its `text` into `st`; the error says what is
/// allowed.
fn read_initial_file(
    text: &str,
    grid: &Grid,
    max_speed: f64,
    st: &mut FlowState,
) -> std::result::Result<(), String> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty());
    let numbers = |(k, l): (usize, &str), n: usize| -> std::result::Result<Vec<f64>, String> {
        let v: Vec<f64> = l
            .split_whitespace()
            .map(str::parse)
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| format!("line {k}: {e}: {l:?}"))?;
        if v.len() != n {
            return Err(format!(
                "line {k}: {} values where {n} are expected: {l:?}",
                v.len()
            ));
        }
        Ok(v)
    };
    let size = numbers(
        lines
            .next()
            .ok_or("an empty file: the first line is `ni nj`")?,
        2,
    )?;
    if size != [grid.ni as f64, grid.nj as f64] {
        return Err(format!(
            "a file for the grid's {} × {} cells (its first line says {} {})",
            grid.ni, grid.nj, size[0], size[1]
        ));
    }
    for c in 0..grid.n_cells() {
        let line = lines.next().ok_or_else(|| {
            format!(
                "{} lines `h u v` after `ni nj`, one per cell; it has {c}",
                grid.n_cells()
            )
        })?;
        let k = line.0;
        let v = numbers(line, 3)?;
        let (h, u, w) = (v[0], v[1], v[2]);
        if !(h.is_finite() && (0.0..=limits::MAX_DEPTH_M).contains(&h)) {
            return Err(format!(
                "line {k}: depth {h} outside [0, {:e}] m",
                limits::MAX_DEPTH_M
            ));
        }
        if !(u.abs() <= max_speed && w.abs() <= max_speed) {
            return Err(format!(
                "line {k}: velocity ({u}, {w}) beyond flow.max_speed_ms = {max_speed}"
            ));
        }
        (st.h[c], st.hu[c], st.hv[c]) = (h, h * u, h * w);
    }
    if let Some((k, l)) = lines.next() {
        return Err(format!(
            "line {k}: more than {} cells: {l:?}",
            grid.n_cells()
        ));
    }
    Ok(())
}

/// A level `l` [m] may not stand more than `MAX_DEPTH_M` above the lowest bed.
fn check_level_depth(key: &str, l: f64, grid: &Grid) -> Result<()> {
    let zmin = grid.z_bed.iter().copied().fold(f64::MAX, f64::min);
    if l - zmin > limits::MAX_DEPTH_M {
        return Err(Error::arg(
            key,
            l,
            &format!(
                "a level at most {:e} m above the lowest bed ({zmin:.3} m)",
                limits::MAX_DEPTH_M
            ),
        ));
    }
    Ok(())
}

/// Uniform flow: per section, the level at which Σ_j (1/n) h_j^{5/3} √S w_j = Q (wide-strip
/// conveyance, i.e. slip banks, as the 2-D model has), with the velocity along the local
/// downstream direction. None when the depth would exceed `limits::MAX_DEPTH_M` (the search
/// is bounded: at most 64 doublings of the bracket and 200 bisections).
pub(crate) fn normal_depth_state(
    grid: &Grid,
    q: f64,
    slope: f64,
    manning_n: f64,
    st: &mut FlowState,
) -> Option<()> {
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
                    boundary::manning_unit_discharge(
                        (level - grid.z_bed[c]).max(0.0),
                        slope,
                        manning_n,
                    ) * wj
                })
                .sum()
        };
        let zmin = cells
            .iter()
            .map(|&c| grid.z_bed[c])
            .fold(f64::MAX, f64::min);
        let (mut lo, mut hi) = (zmin, zmin + 1.0);
        let mut doublings = 0;
        while discharge(hi) < q {
            hi = zmin + 2.0 * (hi - zmin);
            doublings += 1;
            if doublings > 64 || hi - zmin > limits::MAX_DEPTH_M {
                return None;
            }
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            let was = (lo, hi);
            if discharge(mid) < q {
                lo = mid
            } else {
                hi = mid
            }
            if (lo, hi) == was {
                // a halving that changes nothing: every later one is the same
                break;
            }
        }
        let level = 0.5 * (lo + hi);
        for (jj, &c) in cells.iter().enumerate() {
            let h = (level - grid.z_bed[c]).max(0.0);
            let speed = boundary::manning_velocity(h, slope, manning_n);
            // Downstream direction: mean of the cell's two ξ-face normals.
            let (fw, fe) = (i * nj + jj, (i + 1) * nj + jj);
            let (tx, ty) = (m.xi_nx[fw] + m.xi_nx[fe], m.xi_ny[fw] + m.xi_ny[fe]);
            let tl = tx.hypot(ty);
            st.h[c] = h;
            st.hu[c] = h * speed * tx / tl;
            st.hv[c] = h * speed * ty / tl;
        }
    }
    Some(())
}

/// The clock: end time, steps, saved steps, spin-up; every loop of the run bounded.
fn time_bounds(f: &SceneFile) -> Result<()> {
    let t = &f.time;
    positive_up_to(
        "time.end_s",
        t.end_s,
        limits::MAX_TIME_S,
        "simulated duration [s]",
    )?;
    if let Some(dt) = t.max_dt_s {
        finite_pos("time.max_dt_s", dt, "largest flow step [s]")?;
    }
    if let Some(dt) = t.fixed_dt_s {
        finite_pos("time.fixed_dt_s", dt, "fixed flow step [s]")?;
        let steps = t.end_s / dt;
        if steps > limits::MAX_FIXED_STEPS {
            return Err(Error::arg(
                "time.fixed_dt_s",
                dt,
                &format!(
                    "a step that reaches time.end_s = {} s in at most {:e} steps (this one needs {steps:.3e})",
                    t.end_s,
                    limits::MAX_FIXED_STEPS
                ),
            ));
        }
    }
    finite_pos(
        "output.interval_s",
        f.output.interval_s,
        "interval between saved steps [s]",
    )?;
    let saved = t.end_s / f.output.interval_s;
    if saved > limits::MAX_SAVED_STEPS {
        return Err(Error::arg(
            "output.interval_s",
            f.output.interval_s,
            &format!(
                "an interval that saves at most {:e} steps over time.end_s = {} s (this one saves {saved:.3e}); at least {:.4e} s",
                limits::MAX_SAVED_STEPS,
                t.end_s,
                t.end_s / limits::MAX_SAVED_STEPS
            ),
        ));
    }
    in_range(
        "initial.spinup_s",
        f.initial.spinup_s,
        0.0,
        limits::MAX_TIME_S,
        "longest spin-up [s]",
    )?;
    finite_pos(
        "initial.spinup_tolerance_ms",
        f.initial.spinup_tolerance_ms,
        "spin-up tolerance on max |∂h/∂t| [m/s]",
    )?;
    Ok(())
}

/// An order-of-magnitude bound on the adaptive flow steps of the spin-up and the run, so that
/// `check` and `run` never start a run that cannot finish: the CFL step of the initial state,
/// dt ≈ C · min √A / (4 max(|u| + √(g h))), with h at least 1 m (a dry start fills later),
/// must reach `initial.spinup_s + time.end_s` in at most `limits::MAX_FLOW_STEPS` steps.
fn flow_steps_bound(f: &SceneFile, grid: &Grid, state: &FlowState, g: f64, cfl: f64) -> Result<()> {
    if f.time.fixed_dt_s.is_some() {
        return Ok(()); // counted exactly in time_bounds
    }
    let side = grid
        .metrics
        .area
        .iter()
        .fold(f64::MAX, |a, &b| a.min(b))
        .sqrt();
    let speed = (0..grid.n_cells())
        .map(|c| {
            let h = state.h[c];
            let u = if h > 0.0 {
                state.hu[c].hypot(state.hv[c]) / h
            } else {
                0.0
            };
            u + (g * h.max(1.0)).sqrt()
        })
        .fold(0.0, f64::max);
    let mut dt = cfl * side / (4.0 * speed);
    if let Some(max) = f.time.max_dt_s {
        dt = dt.min(max);
    }
    let total = f.initial.spinup_s + f.time.end_s;
    let steps = total / dt;
    if !(steps <= limits::MAX_FLOW_STEPS) {
        let (key, value) = if f.initial.spinup_s > f.time.end_s {
            ("initial.spinup_s", f.initial.spinup_s)
        } else {
            ("time.end_s", f.time.end_s)
        };
        return Err(Error::arg(
            key,
            value,
            &format!(
                "a run of at most about {:e} flow steps: with cells of {side:.3e} m the CFL step is about {dt:.3e} s, so initial.spinup_s + time.end_s = {total:e} s needs about {steps:.3e}",
                limits::MAX_FLOW_STEPS
            ),
        ));
    }
    Ok(())
}

/// Builds the model of a scene. Errors name the key and its line.
pub fn build_model(scene: &Scene) -> Result<Model> {
    build_model_inner(scene).map_err(|e| scene.locate_error(e))
}

fn build_model_inner(scene: &Scene) -> Result<Model> {
    let f = &scene.file;
    let params = flow_params(&f.flow)?;
    let manning_n = in_range(
        "flow.manning_n",
        f.flow.manning_n,
        0.0,
        limits::MAX_MANNING_N,
        "Manning n [s m^-1/3] (0 = no friction)",
    )?;
    in_range(
        "flow.density_kgm3",
        f.flow.density_kgm3,
        limits::DENSITY_KGM3.0,
        limits::DENSITY_KGM3.1,
        "water density [kg/m³]",
    )?;
    time_bounds(f)?;
    let bed = bed_spec(&f.bed)?;
    let spec = grid_spec(&f.grid, scene)?;
    // Everything the scene asks for, counted before the first allocation of its size.
    let mut estimate = limits::Estimate::default();
    let (cells, cells_value) = match &spec {
        GridSpec::Channel {
            cells_along,
            cells_across,
            ..
        } => (
            (*cells_along as f64) * (*cells_across as f64),
            format!("{cells_along} (cells_across = {cells_across})"),
        ),
        GridSpec::File { path } => {
            let (ni, nj) = crate::grid::generators::read_grid_header(path)?;
            (
                (ni as f64) * (nj as f64),
                format!("{ni} × {nj} cells in the node file"),
            )
        }
        GridSpec::Fitted(fs) => {
            let (ni, nj, _, _) = fs.counts()?;
            ((ni as f64) * (nj as f64), format!("{ni} × {nj} cells"))
        }
        GridSpec::Cgns { path } => {
            let (ni, nj) = crate::grid::cgns::cgns_cells(path)?;
            (
                (ni as f64) * (nj as f64),
                format!("{ni} × {nj} cells in the CGNS file"),
            )
        }
    };
    estimate.cells = cells;
    estimate.nodes = cells * 1.1 + 2.0;
    let mut main_value = cells_value;
    estimate.main_key = if matches!(f.grid.kind, GridKind::File | GridKind::Cgns) {
        "grid.path".into()
    } else {
        "grid.cells_along".into()
    };
    let reference_run = match &f.driftwood {
        Some(w) => {
            // A node file's width is known only once it is read: checked again at build.
            let width = if !f.grid.kind.is_generated() {
                limits::MAX_CHANNEL_WIDTH_M
            } else {
                f.grid.width_m
            };
            let count = super::driftwood::count(w, f, width)?;
            estimate.logs = count.logs;
            estimate.elements = count.elements;
            estimate.tree_circles = count.tree_circles;
            if count.elements * 1024.0 > cells * 400.0 {
                estimate.main_key = count.main_key;
                main_value = count.main_value;
            }
            f.output.backwater_reference
        }
        None => false,
    };
    limits::check_memory(&estimate, reference_run, main_value)?;
    let grid = Grid::build(&spec, &bed, params.g)?;
    if let Some(c) = grid
        .z_bed
        .iter()
        .position(|z| z.abs() > limits::MAX_ELEVATION_M)
    {
        return Err(Error::Grid {
            i: c / grid.nj,
            j: c % grid.nj,
            message: format!(
                "bed elevation {:.4e} m is beyond ±{:e} m (bed.slope × the channel length, bed.outlet_elevation_m, or the node file's z_b)",
                grid.z_bed[c],
                limits::MAX_ELEVATION_M
            ),
        });
    }
    // A CGNS file's roughness sets n cell by cell; the boundaries take its mean.
    let (n_cells, manning_n) = match &grid.manning_n_cells {
        Some(n) => (n.clone(), n.iter().sum::<f64>() / n.len() as f64),
        None => (vec![manning_n; grid.n_cells()], manning_n),
    };
    let (up, down) = boundaries(&f.boundaries, &bed, manning_n)?;
    let PierBuild {
        geometry: pier_geometry,
        footprints,
        solid,
    } = piers(&f.piers, &grid)?;
    let solid = crate::flow::SolidCells::new(grid.ni, grid.nj, solid);
    let (tree_zones, veg) = trees(&f.trees, &grid)?;
    let mut drag: Vec<Box<dyn DragTerm>> = vec![];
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
    let mut state = initial_state(
        &f.initial,
        &scene.base_dir,
        &grid,
        &up,
        &bed,
        manning_n,
        params.g,
        params.max_speed,
    )?;
    if let Some(solid) = &solid {
        for (c, _) in solid.solid.iter().enumerate().filter(|(_, &x)| x) {
            (state.h[c], state.hu[c], state.hv[c]) = (0.0, 0.0, 0.0);
        }
    }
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
    flow_steps_bound(f, &grid, &state, params.g, params.cfl)?;
    let dem = match &f.driftwood {
        Some(w) => Some(super::driftwood::build(
            w,
            &f.dem,
            &grid,
            &pier_geometry,
            &tree_zones,
            f.flow.density_kgm3,
            params.g,
            manning_n,
            f.time.end_s,
            (f.initial.spinup_s == 0.0).then_some(&state),
        )?),
        None => None,
    };
    let mut solver = FlowSolver::new(&grid, params, up, down, drag, eddy);
    solver.solid = solid;
    if f.flow.bed_steps.unwrap_or(crate::flow::BedSteps::Energy) == crate::flow::BedSteps::Energy {
        solver.steps = crate::flow::StepFaces::new(grid.ni, grid.nj, &grid.z_bed);
    }
    Ok(Model::new(
        grid,
        state,
        solver,
        f.flow.density_kgm3,
        pier_geometry,
        tree_zones,
        dem,
    ))
}
