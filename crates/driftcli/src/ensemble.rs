//! `driftwood ensemble`: one scene over many seeds and a sweep of scene keys, run in
//! parallel; the trapping probability per parameter point with its Wilson interval; a CSV of
//! the runs, a CSV of the points and a PNG of probability against the swept parameter.
use driftcore::ensemble::{self, PointSummary, RunSpec, Sweep};
use driftcore::{Error, Scene};
use driftplot::chart::{probability_chart, Axis};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct EnsembleArgs {
    /// A scene with driftwood.
    pub scene: PathBuf,
    /// Seeds per parameter point (driftwood.seed = first-seed, first-seed + 1, ...).
    #[arg(long, default_value_t = 20)]
    pub seeds: usize,
    #[arg(long, default_value_t = 1)]
    pub first_seed: u64,
    /// A scene key with one value (set in every run) or several separated by commas (swept:
    /// every combination of the swept keys is a parameter point), e.g.
    /// --set driftwood.classes[0].length_m=2,4,6,8 (repeatable).
    #[arg(long = "set", value_name = "KEY=V1,V2,...")]
    pub sets: Vec<String>,
    /// The swept keys change together, the k-th values of each making point k (e.g. both
    /// piers' positions for a gap: --set piers[0].n_m=-2,-3 --set piers[1].n_m=2,3 --zip),
    /// instead of every combination.
    #[arg(long)]
    pub zip: bool,
    /// The swept key on the x axis of the PNG; default the first swept key.
    #[arg(long, value_name = "KEY")]
    pub x: Option<String>,
    /// Confidence level of the intervals.
    #[arg(long, default_value_t = 0.95)]
    pub confidence: f64,
    /// Output prefix: writes PREFIX_runs.csv, PREFIX_summary.csv and PREFIX.png; default
    /// the scene's file name + _ensemble, in the current directory.
    #[arg(short, long, value_name = "PREFIX")]
    pub output: Option<PathBuf>,
    /// No line per finished run.
    #[arg(short, long)]
    pub quiet: bool,
}

pub fn run(a: EnsembleArgs, sets: &[(String, String)]) -> Result<(), Error> {
    if a.seeds == 0 {
        return Err(Error::arg("--seeds", 0, "at least 1"));
    }
    ensemble::wilson(0.0, 1.0, a.confidence).map_err(|_| {
        Error::arg(
            "--confidence",
            a.confidence,
            "a number in (0, 1), e.g. 0.95",
        )
    })?;
    let scene = Scene::from_path(&a.scene)?;
    let sweep = match Sweep::from_pairs(sets)? {
        s if a.zip => s.zipped()?,
        s => s,
    };
    let swept = sweep.swept();
    let x_key = match (&a.x, swept.first()) {
        (Some(x), _) if !swept.contains(&x.as_str()) => {
            return Err(Error::arg(
                "--x",
                x,
                &format!(
                    "one of the swept keys ({})",
                    if swept.is_empty() {
                        "none given".to_string()
                    } else {
                        swept.join(", ")
                    }
                ),
            ))
        }
        (Some(x), _) => Some(x.clone()),
        (None, first) => first.map(|s| s.to_string()),
    };
    let prefix = a.output.clone().unwrap_or_else(|| {
        let stem = a.scene.file_stem().unwrap_or_default().to_string_lossy();
        PathBuf::from(format!("{stem}_ensemble"))
    });
    // The output directory is made before the runs, so a bad path fails at once.
    if let Some(dir) = prefix.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::Output {
            path: dir.to_path_buf(),
            message: format!("cannot create the output directory: {e}"),
        })?;
    }
    let with = |suffix: &str| {
        let name = prefix.file_name().unwrap_or_default().to_string_lossy();
        prefix.with_file_name(format!("{name}{suffix}"))
    };
    let stem = a
        .scene
        .file_stem()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned();
    let (runs_csv, summary_csv, png) = (with("_runs.csv"), with("_summary.csv"), with(".png"));
    driftcore::output::check_output_files(
        &[
            ("the runs CSV", &runs_csv),
            ("the summary CSV", &summary_csv),
            ("the figure", &png),
        ],
        &[a.scene.clone()],
    )?;
    let specs = sweep.specs(a.first_seed, a.seeds);
    // Every point's scene is validated before the first run (the seed changes no check), so a
    // bad value of a sweep fails at once, exit 2, instead of in every row of its point.
    for spec in specs.iter().step_by(a.seeds) {
        ensemble::check(&scene, spec)?;
    }
    let jobs: Vec<(&Scene, RunSpec)> = specs.iter().map(|s| (&scene, s.clone())).collect();
    let label = |k: usize| point_label(&specs[k].overrides, &swept);
    let outcomes = crate::runs::run_jobs(&jobs, label, a.quiet);
    let points = ensemble::summarise(&outcomes, a.confidence)?;
    print_table(&points, &swept, a.confidence);

    let rows: Vec<_> = outcomes.into_iter().map(|o| (stem.clone(), o)).collect();
    ensemble::write_csv(&runs_csv, &rows)?;
    let labelled: Vec<_> = points.iter().map(|p| (stem.clone(), p.clone())).collect();
    ensemble::write_summary_csv(&summary_csv, &labelled)?;
    print!(
        "wrote {} ({} runs), {}",
        runs_csv.display(),
        rows.len(),
        summary_csv.display()
    );
    match x_key {
        Some(x) => {
            // Zipped keys change together: one curve, not one per value of the others.
            let grouping: Vec<&str> = if sweep.zipped {
                vec![x.as_str()]
            } else {
                swept.clone()
            };
            draw(&points, &x, &grouping, &scene.file.title, a.seeds, &png)?;
            println!(" and {}", png.display());
        }
        None => {
            println!("; no PNG: no key has more than one value (sweep with --set KEY=V1,V2,...)")
        }
    }
    let failed = rows.iter().filter(|(_, o)| o.error.is_some()).count();
    if failed == rows.len() {
        return Err(Error::arg(
            "runs",
            "all failed",
            "at least one run that completes (see the errors above and in the runs CSV)",
        ));
    }
    Ok(())
}

fn point_label(overrides: &[(String, String)], swept: &[&str]) -> String {
    let v: Vec<String> = overrides
        .iter()
        .filter(|(k, _)| swept.contains(&k.as_str()))
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    if v.is_empty() {
        "run".into()
    } else {
        v.join(" ")
    }
}

fn print_table(points: &[PointSummary], swept: &[&str], confidence: f64) {
    println!(
        "{:<40} {:>5} {:>6} {:>9} {:>8}  {:>2.0} % interval   {:>10} {:>8}",
        "point",
        "runs",
        "failed",
        "trapped",
        "P(trap)",
        100.0 * confidence,
        "acc. rate",
        "wall [s]"
    );
    for p in points {
        println!(
            "{:<40} {:>5} {:>6} {:>4}/{:<4} {:>8.3}  [{:.3}, {:.3}]   {:>10.3} {:>8.2}",
            point_label(&p.overrides, swept),
            p.runs,
            p.failed,
            p.logs_trapped,
            p.logs_supplied,
            p.trap_probability,
            p.ci_low,
            p.ci_high,
            p.accumulation_rate.mean,
            p.wall_s.mean
        );
    }
}

fn draw(
    points: &[PointSummary],
    x: &str,
    swept: &[&str],
    title: &str,
    seeds: usize,
    png: &Path,
) -> Result<(), Error> {
    let curves = ensemble::probability_curves(points, x, swept)?;
    let chart = probability_chart(
        &format!("{title} — {seeds} seeds a point"),
        Axis::new(x, ""),
        "trapping probability",
        curves
            .into_iter()
            .map(|c| {
                let ci = c
                    .ci_low
                    .iter()
                    .zip(&c.ci_high)
                    .map(|(l, h)| (*l, *h))
                    .collect();
                (c.name, c.x, c.p, ci)
            })
            .collect(),
    );
    driftplot::chart::line_chart(&chart, png)
        .map(|_| ())
        .map_err(|e| Error::Output {
            path: png.to_path_buf(),
            message: e.to_string(),
        })
}
