//! `driftwood verify`: runs the analytic cases of `driftcore::verify` at doubling resolutions,
//! prints the table as it goes, writes `DIR/verify.csv` and the work-precision diagram
//! `DIR/work_precision.png` (L1 error against wall time, log–log, one line per case and scheme).
use clap::Args;
use driftcore::verify::{self, Case, Row};
use driftcore::Error;
use driftplot::chart::{Axis, LineChart, Series, SeriesStyle};
use std::io::Write as _;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct VerifyArgs {
    /// Fewer and smaller levels: the whole suite in under a minute.
    #[arg(long)]
    pub quick: bool,
    /// Run only this case (repeatable; every scheme of it); default: every case.
    #[arg(long = "case", value_name = "NAME")]
    pub cases: Vec<String>,
    /// Directory of verify.csv and work_precision.png (created if missing).
    #[arg(short, long, default_value = "verify")]
    pub output: PathBuf,
    /// Print the cases (what each measures, its levels) and exit.
    #[arg(long)]
    pub list: bool,
}

pub fn run(args: VerifyArgs) -> Result<(), Error> {
    if args.list {
        print!("{}", verify::describe_cases());
        return Ok(());
    }
    // Check the names (exit 2 with the valid ones) before creating anything.
    let cases = verify::select(&args.cases)?;
    let out = &args.output;
    std::fs::create_dir_all(out).map_err(|e| Error::Output {
        path: out.clone(),
        message: e.to_string(),
    })?;
    println!("{}", verify::table_header());
    let rows = verify::run(&cases, args.quick, |r| {
        println!("{}", verify::table_line(r));
        let _ = std::io::stdout().flush();
        true
    })?;
    let csv_path = out.join("verify.csv");
    write_atomically(&csv_path, verify::csv(&rows).as_bytes())?;
    let png_path = out.join("work_precision.png");
    let chart = work_precision_chart(&cases, &rows);
    driftplot::chart::line_chart(&chart, &png_path).map_err(|e| Error::Output {
        path: png_path.clone(),
        message: e.to_string(),
    })?;
    let total: f64 = rows.iter().map(|r| r.measured.wall_s).sum();
    println!(
        "{} rows, {total:.1} s of runs; wrote {} and {}",
        rows.len(),
        csv_path.display(),
        png_path.display()
    );
    Ok(())
}

/// L1 error against wall time, log–log: one line per case and scheme that has an order (the
/// round-off cases would only stretch the error axis to 1e-16); DEM cases dashed.
pub fn work_precision_chart(cases: &[Case], rows: &[Row]) -> LineChart {
    let mut chart = LineChart::new(
        "Work precision: L1 error against wall time (round-off cases left out)",
        Axis::new("wall time", "s").log(),
        Axis::new("L1 error", "case units").log(),
    );
    let mut seen: Vec<(&str, &str)> = vec![];
    for c in cases.iter().filter(|c| c.has_order) {
        if seen.contains(&(c.name, c.scheme)) {
            continue;
        }
        seen.push((c.name, c.scheme));
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.case == c.name && r.scheme == c.scheme)
            .filter(|r| r.measured.wall_s > 0.0 && r.measured.l1 > 0.0 && r.measured.l1.is_finite())
            .map(|r| (r.measured.wall_s, r.measured.l1))
            .collect();
        if pts.is_empty() {
            continue;
        }
        let style = if c.kind == verify::CaseKind::Dem {
            SeriesStyle::Dashed
        } else {
            SeriesStyle::LineMarkers
        };
        chart.series.push(
            Series::line(
                &format!("{} ({})", c.name, c.scheme),
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| p.1).collect(),
            )
            .with_style(style),
        );
    }
    // The legend sits in the upper right corner: leave the right of the plot to it.
    let walls = chart.series.iter().flat_map(|s| s.x.iter().copied());
    let (lo, hi) = walls.fold((f64::INFINITY, 0.0f64), |(lo, hi), w| {
        (lo.min(w), hi.max(w))
    });
    if lo.is_finite() && hi > 0.0 {
        chart.x = chart.x.range(lo / 2.0, hi * 300.0);
    }
    chart
}

/// Writes `bytes` to a temporary file next to `path`, then renames it over `path`.
fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let err = |e: std::io::Error| Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(err)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e)
    })
}
