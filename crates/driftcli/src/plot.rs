//! `driftwood plot`: PNG figures from run files (the figures of Shimizu & Osada 2008).
//!
//! - `plan RUN.h5 --time T [--time T ...]`: plan view of depth or speed with the logs, one
//!   panel per time (Figs. 3, 4, 6); each time snaps to the nearest saved step;
//! - `accumulation A.h5 B.h5 ...`: accumulation rate (or another diagnostic) against time,
//!   one line per run (Fig. 7);
//! - `profile RUN.h5 ...`: water level along the centreline, with driftwood (solid) and,
//!   when the file has it, without (dashed) (Fig. 8).
//!
//! Reading is [`driftcore::output::RunFile`], drawing is `driftplot`; this file only picks
//! the data and checks the options. Every bad input is an [`Error`] (exit code 2).
use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use driftcore::output::RunFile;
use driftcore::{Error, LogStatus};
use driftplot::chart::{Axis, LineChart, Series, SeriesStyle};
use driftplot::plan::{LogKind, LogShape, PlanPanel, PlanView};
use driftplot::PALETTE;

#[derive(Args)]
pub struct PlotArgs {
    #[command(subcommand)]
    figure: Figure,
}

#[derive(Subcommand)]
enum Figure {
    /// Plan view of a field with the logs, one panel per time (paper Figs. 3, 4, 6).
    Plan {
        run: PathBuf,
        /// Time [s] of a panel; the nearest saved step is drawn (repeatable; default: the
        /// last saved step).
        #[arg(long = "time", value_name = "SECONDS", allow_negative_numbers = true)]
        times: Vec<f64>,
        /// Field to colour the cells with: depth [m], speed [m/s] or level (water surface,
        /// [m]).
        #[arg(long, default_value = "depth")]
        field: String,
        /// Cells shallower than this [m] are drawn grey as dry.
        #[arg(long, value_name = "METRES", default_value_t = 0.001)]
        dry_depth: f64,
        /// Lower end of the colour bar (default: the smallest value drawn).
        #[arg(long, allow_negative_numbers = true)]
        min: Option<f64>,
        /// Upper end of the colour bar (default: the largest value drawn).
        #[arg(long, allow_negative_numbers = true)]
        max: Option<f64>,
        /// Figure width [px].
        #[arg(long, default_value_t = 1400)]
        width: u32,
        /// Output PNG; default: RUN's file name with _plan.png, in the current directory.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// A diagnostic against time, one line per run (default: the accumulation rate, Fig. 7).
    Accumulation {
        #[arg(required = true)]
        runs: Vec<PathBuf>,
        /// Legend entry of each run, in the order of the files (default: the file names).
        #[arg(long = "label")]
        labels: Vec<String>,
        /// The /diagnostics series to draw.
        #[arg(long, default_value = "accumulation_rate")]
        diagnostic: String,
        /// Output PNG; default: the first run's file name with _accumulation.png.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Water level along the centreline, with and (when saved) without driftwood (Fig. 8).
    Profile {
        #[arg(required = true)]
        runs: Vec<PathBuf>,
        /// Legend entry of each run, in the order of the files (default: the file names).
        #[arg(long = "label")]
        labels: Vec<String>,
        /// Also draw the bed along the centreline (of the first run).
        #[arg(long)]
        bed: bool,
        /// Draw the rise of the level over the run without driftwood (backwater, z_s −
        /// z_s,ref) instead of the two levels; needs centreline_level_reference in every file.
        #[arg(long, conflicts_with = "bed")]
        rise: bool,
        /// Output PNG; default: the first run's file name with _profile.png.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Field {
    /// Water depth h [m].
    Depth,
    /// Flow speed |u| [m/s].
    Speed,
    /// Water-surface elevation z_s [m].
    Level,
}

impl Field {
    fn parse(s: &str) -> Result<Field, Error> {
        match s {
            "depth" => Ok(Field::Depth),
            "speed" => Ok(Field::Speed),
            "level" => Ok(Field::Level),
            _ => Err(Error::arg("--field", s, "depth, speed or level")),
        }
    }

    fn name_unit(self) -> (&'static str, &'static str) {
        match self {
            Field::Depth => ("depth", "m"),
            Field::Speed => ("speed", "m/s"),
            Field::Level => ("water level", "m"),
        }
    }
}

pub fn run(args: PlotArgs) -> Result<(), Error> {
    match args.figure {
        Figure::Plan {
            run,
            times,
            field,
            dry_depth,
            min,
            max,
            width,
            output,
        } => {
            let out = output_path(output, &run, "plan")?;
            let opts = PlanOptions {
                field: Field::parse(&field)?,
                dry_depth,
                range: (min, max),
                width,
            };
            plan(&run, &times, &opts, &out)
        }
        Figure::Accumulation {
            runs,
            labels,
            diagnostic,
            output,
        } => {
            let out = output_path(output, &runs[0], "accumulation")?;
            accumulation(&runs, &labels, &diagnostic, &out)
        }
        Figure::Profile {
            runs,
            labels,
            bed,
            rise,
            output,
        } => {
            let out = output_path(output, &runs[0], "profile")?;
            profile(&runs, &labels, bed, rise, &out)
        }
    }
}

/// The log statuses a plan view draws, in key and drawing order (trapped last, on top), with
/// their colours; logs not in the channel (passed, not supplied) are not drawn.
const DRAWN_STATUSES: [(LogStatus, (u8, u8, u8)); 3] = [
    (LogStatus::Floating, (0, 0, 0)),
    (LogStatus::Grounded, (255, 140, 0)),
    (LogStatus::Trapped, (230, 0, 40)),
];

/// `-o`, or `<stem of run>_<what>.png` in the current directory; must end in `.png`.
fn output_path(output: Option<PathBuf>, run: &Path, what: &str) -> Result<PathBuf, Error> {
    let out = output.unwrap_or_else(|| {
        let stem = run.file_stem().unwrap_or_default().to_string_lossy();
        PathBuf::from(format!("{stem}_{what}.png"))
    });
    let ext = out.extension().and_then(|e| e.to_str()).unwrap_or("");
    if !ext.eq_ignore_ascii_case("png") {
        return Err(Error::arg(
            "--output",
            out.display(),
            "a file name ending in .png (figures are written as PNG)",
        ));
    }
    if out.is_dir() {
        return Err(Error::arg(
            "--output",
            out.display(),
            "a file, not a directory",
        ));
    }
    Ok(out)
}

fn draw_err(out: &Path, e: driftplot::Error) -> Error {
    Error::Output {
        path: out.to_path_buf(),
        message: match e {
            driftplot::Error::Write { message, .. } => message,
            other => other.to_string(),
        },
    }
}

/// One legend label per run: `--label`s in order, else the file names.
fn labels_for(runs: &[PathBuf], labels: &[String]) -> Result<Vec<String>, Error> {
    if !labels.is_empty() && labels.len() != runs.len() {
        return Err(Error::arg(
            "--label",
            format!("given {} times", labels.len()),
            &format!("one --label per run file ({} files) or none", runs.len()),
        ));
    }
    Ok(runs
        .iter()
        .enumerate()
        .map(|(k, r)| {
            labels.get(k).cloned().unwrap_or_else(|| {
                r.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| r.display().to_string())
            })
        })
        .collect())
}

fn fmt_time(t: f64) -> String {
    let s = format!("{t:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

struct PlanOptions {
    field: Field,
    dry_depth: f64,
    range: (Option<f64>, Option<f64>),
    width: u32,
}

fn plan(run_path: &Path, times: &[f64], opts: &PlanOptions, out: &Path) -> Result<(), Error> {
    if !(opts.dry_depth.is_finite() && opts.dry_depth >= 0.0) {
        return Err(Error::arg(
            "--dry-depth",
            opts.dry_depth,
            "a depth >= 0 [m]",
        ));
    }
    if !(200..=8000).contains(&opts.width) {
        return Err(Error::arg("--width", opts.width, "200 to 8000 pixels"));
    }
    let range = match opts.range {
        (None, None) => None,
        (lo, hi) => {
            let lo = lo.unwrap_or(f64::NAN);
            let hi = hi.unwrap_or(f64::NAN);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(Error::arg(
                    "--min/--max",
                    format!("{lo} / {hi}"),
                    "both given, finite, with --min < --max",
                ));
            }
            Some((lo, hi))
        }
    };
    let run = RunFile::open(run_path)?;
    let flow_t = run.flow_times();
    let (Some(&first), Some(&last)) = (flow_t.first(), flow_t.last()) else {
        return Err(Error::Output {
            path: run_path.to_path_buf(),
            message: "/flow/time: the run saved no flow step, nothing to draw".into(),
        });
    };
    // A time is inside the run when it is within half an output interval of a saved step.
    let half_step = if flow_t.len() > 1 {
        0.5 * (last - first) / (flow_t.len() - 1) as f64
    } else {
        1e-9 * last.abs().max(1.0)
    };
    let wanted: Vec<f64> = if times.is_empty() {
        vec![last]
    } else {
        times.to_vec()
    };
    let mut steps = vec![];
    for &t in &wanted {
        if !(t.is_finite() && t >= first - half_step && t <= last + half_step) {
            return Err(Error::arg(
                "--time",
                t,
                &format!(
                    "a time [s] within the saved flow steps of {}: {} to {} s ({} steps)",
                    run_path.display(),
                    fmt_time(first),
                    fmt_time(last),
                    flow_t.len()
                ),
            ));
        }
        steps.push(run.nearest_flow_step(t).expect("steps exist"));
    }
    let grid = run.grid();
    let (ni, nj) = (grid.ni, grid.nj);
    let (name, unit) = opts.field.name_unit();
    let mut view = PlanView::new(ni, nj, grid.x.clone(), grid.y.clone());
    view.field = name.into();
    view.unit = unit.into();
    view.range = range;
    view.width = opts.width;
    view.log_kinds = DRAWN_STATUSES
        .iter()
        .map(|&(s, colour)| LogKind {
            name: s.name().into(),
            colour,
        })
        .collect();
    view.title = match run.title() {
        Some(t) if !t.trim().is_empty() => t,
        _ => run_path.display().to_string(),
    };
    match obstacles(&run) {
        Ok((piers, trees)) => {
            view.piers = piers;
            view.trees = trees;
        }
        Err(why) => eprintln!("driftwood: note: piers and trees not drawn ({why})"),
    }
    for (&t, &k) in wanted.iter().zip(&steps) {
        let f = run.flow_frame(k)?;
        let values: Vec<f64> = (0..ni * nj)
            .map(|c| {
                let h = f.depth[c];
                if h.is_nan() || h < opts.dry_depth || h <= 0.0 {
                    return f64::NAN;
                }
                match opts.field {
                    Field::Depth => f.depth[c],
                    Field::Speed => f.u[c].hypot(f.v[c]),
                    Field::Level => f.level[c],
                }
            })
            .collect();
        let mut title = format!("t = {} s", fmt_time(f.time_s));
        let mut logs = vec![];
        let mut note = String::new();
        if let (Some(info), Some(lk)) = (run.logs(), run.nearest_log_step(f.time_s)) {
            let step = run.log_frame(lk)?;
            if (step.time_s - f.time_s).abs() > 1e-9 * f.time_s.abs().max(1.0) {
                title.push_str(&format!(", logs at t = {} s", fmt_time(step.time_s)));
                note = format!(", logs from t = {} s", fmt_time(step.time_s));
            }
            let mut shapes: Vec<Option<LogShape>> = (0..info.n_logs)
                .map(|l| {
                    let kind = DRAWN_STATUSES.iter().position(|&(s, _)| s == step.state[l]);
                    kind.map(|kind| LogShape {
                        elements: vec![],
                        diameter_m: info.element_diameter[l],
                        kind,
                    })
                })
                .collect();
            for (e, &l) in info.element_log.iter().enumerate() {
                if let Some(s) = &mut shapes[l] {
                    s.elements.push(step.element_xy[e]);
                }
            }
            logs = shapes.into_iter().flatten().collect();
        }
        let drawn = logs.len();
        println!(
            "plan: --time {} s: saved step {k} at t = {} s{note}, {drawn} logs in the channel",
            fmt_time(t),
            fmt_time(f.time_s)
        );
        view.panels.push(PlanPanel {
            title,
            values,
            logs,
        });
    }
    driftplot::plan::plan_view(&view, out).map_err(|e| draw_err(out, e))?;
    println!("wrote {}", out.display());
    Ok(())
}

/// The obstacles of the run: pier footprints (four corners each) and riparian trees (centre,
/// radius), from the model rebuilt from the scene stored in the file (the same construction,
/// seeds included, that the run used; nothing is run).
fn obstacles(run: &RunFile) -> Result<Obstacles, String> {
    let Some(text) = run.scene_text() else {
        return Err("the file has no scene text".into());
    };
    // The scene's own folder (its node file, bank lines, sections, raster), else the run's.
    let base = run
        .scene_dir()
        .filter(|d| d.is_dir())
        .or_else(|| run.path().parent())
        .unwrap_or(Path::new("."));
    let scene =
        driftcore::Scene::from_toml(text, "the stored scene", base).map_err(|e| e.to_string())?;
    if scene.file.piers.is_empty() && scene.file.trees.is_empty() {
        return Ok((vec![], vec![]));
    }
    let model = driftcore::scene::build::build_model(&scene).map_err(|e| e.to_string())?;
    if (model.grid.ni, model.grid.nj) != (run.grid().ni, run.grid().nj) {
        return Err("the stored scene does not rebuild the stored grid".into());
    }
    let piers = model
        .piers
        .iter()
        .map(|p| {
            let t = [p.angle_rad.cos(), p.angle_rad.sin()];
            let (hl, hw) = (0.5 * p.length_m, 0.5 * p.width_m);
            let corner = |a: f64, b: f64| {
                [
                    p.x + a * hl * t[0] - b * hw * t[1],
                    p.y + a * hl * t[1] + b * hw * t[0],
                ]
            };
            [
                corner(-1.0, -1.0),
                corner(1.0, -1.0),
                corner(1.0, 1.0),
                corner(-1.0, 1.0),
            ]
        })
        .collect();
    let trees = model.dem.as_ref().map_or_else(Vec::new, |d| {
        d.system
            .obstacles()
            .iter()
            .filter_map(|o| match *o {
                driftcore::dem::Obstacle::Circle { centre, radius } => Some((centre, radius)),
                _ => None,
            })
            .collect()
    });
    Ok((piers, trees))
}

type Obstacles = (Vec<[[f64; 2]; 4]>, Vec<([f64; 2], f64)>);

fn accumulation(
    runs: &[PathBuf],
    labels: &[String],
    diagnostic: &str,
    out: &Path,
) -> Result<(), Error> {
    let labels = labels_for(runs, labels)?;
    let mut series = vec![];
    let mut unit = None;
    for (path, label) in runs.iter().zip(&labels) {
        let run = RunFile::open(path)?;
        let s = run.diagnostic(diagnostic)?;
        unit.get_or_insert(s.units.clone());
        series.push(Series::line(
            label,
            run.diagnostics_times().to_vec(),
            s.values,
        ));
    }
    let name = diagnostic.replace('_', " ");
    let title = if diagnostic == "accumulation_rate" {
        "Accumulation rate of driftwood".to_string()
    } else {
        capitalised(&name)
    };
    let mut chart = LineChart::new(
        &title,
        Axis::new("time", "s"),
        Axis::new(&name, unit.as_deref().unwrap_or("")),
    );
    chart.series = series;
    driftplot::chart::line_chart(&chart, out).map_err(|e| draw_err(out, e))?;
    println!("wrote {}", out.display());
    Ok(())
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

fn profile(
    runs: &[PathBuf],
    labels: &[String],
    bed: bool,
    rise: bool,
    out: &Path,
) -> Result<(), Error> {
    let labels = labels_for(runs, labels)?;
    let mut chart = if rise {
        LineChart::new(
            "Backwater: rise of the centreline level over the run without driftwood",
            Axis::new("distance along the centreline s", "m"),
            Axis::new("level rise", "m"),
        )
    } else {
        LineChart::new(
            "Water level along the centreline",
            Axis::new("distance along the centreline s", "m"),
            Axis::new("water level", "m"),
        )
    };
    for (k, (path, label)) in runs.iter().zip(&labels).enumerate() {
        let run = RunFile::open(path)?;
        let s = run.series("/diagnostics/centreline_s")?;
        let level = run.series("/diagnostics/centreline_level")?;
        let colour = PALETTE[k % PALETTE.len()];
        let mismatch = |what: &str, n: usize| Error::Output {
            path: path.clone(),
            message: format!(
                "{what}: {n} values, but /diagnostics/centreline_s has {}",
                s.values.len()
            ),
        };
        if level.values.len() != s.values.len() {
            return Err(mismatch(
                "/diagnostics/centreline_level",
                level.values.len(),
            ));
        }
        let reference = "/diagnostics/centreline_level_reference";
        let with_ref = run.has_dataset(reference);
        if rise {
            if !with_ref {
                return Err(Error::Output {
                    path: path.clone(),
                    message: format!(
                        "--rise needs {reference} (a run with driftwood and output.backwater_reference = true)"
                    ),
                });
            }
            let r = run.series(reference)?;
            if r.values.len() != s.values.len() {
                return Err(mismatch(reference, r.values.len()));
            }
            let d: Vec<f64> = level
                .values
                .iter()
                .zip(&r.values)
                .map(|(a, b)| a - b)
                .collect();
            println!(
                "profile: {}: largest rise {:.4} m",
                path.display(),
                d.iter()
                    .copied()
                    .filter(|x| x.is_finite())
                    .fold(f64::NEG_INFINITY, f64::max)
            );
            chart
                .series
                .push(Series::line(label, s.values.clone(), d).with_colour(colour));
            continue;
        }
        println!(
            "profile: {}: water level along the centreline{}",
            path.display(),
            if with_ref {
                ", with and without driftwood"
            } else {
                " (no run without driftwood saved: set output.backwater_reference = true)"
            }
        );
        chart.series.push(
            Series::line(
                &if with_ref {
                    format!("{label}, with driftwood")
                } else {
                    label.clone()
                },
                s.values.clone(),
                level.values,
            )
            .with_colour(colour),
        );
        if with_ref {
            let r = run.series(reference)?;
            if r.values.len() != s.values.len() {
                return Err(mismatch(reference, r.values.len()));
            }
            chart.series.push(
                Series::line(
                    &format!("{label}, without driftwood"),
                    s.values.clone(),
                    r.values,
                )
                .with_style(SeriesStyle::Dashed)
                // Darker than the run's colour, so the dashes show on top of the solid
                // line where the two levels coincide.
                .with_colour((colour.0 / 2, colour.1 / 2, colour.2 / 2)),
            );
        }
        if bed && k == 0 {
            let g = run.grid();
            if g.ni != s.values.len() {
                return Err(mismatch("/grid/z_b rows", g.ni));
            }
            // The bed under the centreline: the middle cell, or the mean of the two middle
            // cells, as for the water level.
            let cols: Vec<usize> = if g.nj % 2 == 0 {
                vec![g.nj / 2 - 1, g.nj / 2]
            } else {
                vec![g.nj / 2]
            };
            let z: Vec<f64> = (0..g.ni)
                .map(|i| {
                    cols.iter().map(|&j| g.z_bed[i * g.nj + j]).sum::<f64>() / cols.len() as f64
                })
                .collect();
            chart
                .series
                .push(Series::line("bed", s.values.clone(), z).with_colour((120, 80, 40)));
        }
    }
    driftplot::chart::line_chart(&chart, out).map_err(|e| draw_err(out, e))?;
    println!("wrote {}", out.display());
    Ok(())
}
