//! Fits scaling exponents to the CSV of `benches/scaling.rs` and draws the log–log figure.
//!
//!   cargo run --release -p driftplot --example scaling_plot -- [CSV] [PNG]
//!
//! (defaults `target/scaling.csv`, `docs/figures/scaling.png`). For each kind of case and
//! thread count it fits `cost = a · size^p` by least squares on (log size, log cost), cost
//! being the CPU seconds per step, and prints a markdown table: per size the CPU and wall
//! time per step, the rate per CPU second and the memory per unit, then the exponent p of the
//! CPU time and of the wall time. The figure shows CPU seconds per step against size, one
//! line per kind and thread count, with the fitted p in the legend.
use driftplot::{line_chart, Axis, LineChart, Series, SeriesStyle, PALETTE};
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Clone, Debug)]
struct Row {
    kind: String,
    size: f64,
    unit: String,
    threads: u32,
    cpu_per_step: f64,
    wall_per_step: f64,
    rate_cpu: f64,
    rate_wall: f64,
    bytes_per_unit: f64,
}

/// Least-squares slope and intercept of y on x.
fn fit(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len() as f64;
    if x.len() < 2 {
        return None;
    }
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let p = sxy / sxx;
    Some((p, my - p * mx))
}

fn exponent(rows: &[&Row], cost: impl Fn(&Row) -> f64) -> Option<f64> {
    let (x, y): (Vec<f64>, Vec<f64>) = rows
        .iter()
        .filter(|r| cost(r) > 0.0 && r.size > 0.0)
        .map(|r| (r.size.ln(), cost(r).ln()))
        .unzip();
    fit(&x, &y).map(|f| f.0)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let csv = args.first().map_or("target/scaling.csv", String::as_str);
    let png = args
        .get(1)
        .map_or("docs/figures/scaling.png", String::as_str);
    let text = std::fs::read_to_string(csv).unwrap_or_else(|e| panic!("{csv}: {e}"));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{csv}: no column {name}"))
    };
    let (ck, cs, cu, ct) = (col("kind"), col("size"), col("unit"), col("threads"));
    let (ccpu, cwall, crc, crw, cb) = (
        col("cpu_per_step_s"),
        col("wall_per_step_s"),
        col("rate_cpu"),
        col("rate_wall"),
        col("bytes_per_unit"),
    );
    let rows: Vec<Row> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let num = |k: usize| f[k].parse::<f64>().unwrap_or(f64::NAN);
            Row {
                kind: f[ck].to_string(),
                size: num(cs),
                unit: f[cu].to_string(),
                threads: f[ct].parse().unwrap_or(0),
                cpu_per_step: num(ccpu),
                wall_per_step: num(cwall),
                rate_cpu: num(crc),
                rate_wall: num(crw),
                bytes_per_unit: num(cb),
            }
        })
        .collect();
    // (kind, threads) → rows by size; kinds measured at one size only (lean / bare) are
    // tabulated but not fitted or drawn
    let mut groups: BTreeMap<(String, u32), Vec<&Row>> = BTreeMap::new();
    for r in &rows {
        groups
            .entry((r.kind.clone(), r.threads))
            .or_default()
            .push(r);
    }
    println!("| case | threads | size | CPU s / step | wall s / step | per CPU s | per wall s | memory [bytes per unit] |");
    println!("|---|---|---|---|---|---|---|---|");
    for ((kind, threads), g) in &groups {
        for r in g {
            println!(
                "| {kind} | {threads} | {:.0} {}s | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.0} |",
                r.size,
                r.unit,
                r.cpu_per_step,
                r.wall_per_step,
                r.rate_cpu,
                r.rate_wall,
                r.bytes_per_unit
            );
        }
    }
    println!();
    println!("| case | threads | sizes | exponent p (CPU time per step ∝ size^p) | exponent p (wall time) |");
    println!("|---|---|---|---|---|");
    let mut series = vec![];
    let mut kinds: Vec<&str> = vec![];
    let (mut y_lo, mut y_hi) = (f64::INFINITY, 0.0f64);
    for ((kind, threads), g) in groups.iter() {
        let (Some(pc), Some(pw)) = (
            exponent(g, |r| r.cpu_per_step),
            exponent(g, |r| r.wall_per_step),
        ) else {
            continue;
        };
        let lo = g.iter().map(|r| r.size).fold(f64::INFINITY, f64::min);
        let hi = g.iter().map(|r| r.size).fold(0.0, f64::max);
        println!(
            "| {kind} | {threads} | {lo:.0} – {hi:.0} {}s | {pc:.3} | {pw:.3} |",
            g[0].unit
        );
        // one colour per kind, solid with markers for 1 thread, dashed for 2
        let colour = match kinds.iter().position(|k| k == kind) {
            Some(c) => c,
            None => {
                kinds.push(kind);
                kinds.len() - 1
            }
        };
        let mut pts: Vec<(f64, f64)> = g.iter().map(|r| (r.size, r.cpu_per_step)).collect();
        for p in &pts {
            y_lo = y_lo.min(p.1);
            y_hi = y_hi.max(p.1);
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (x, y) = pts.into_iter().unzip();
        let style = if *threads == 1 {
            SeriesStyle::LineMarkers
        } else {
            SeriesStyle::Dashed
        };
        series.push(
            Series::line(
                &format!(
                    "{kind}, {threads} thread{} (p = {pc:.2})",
                    if *threads == 1 { "" } else { "s" }
                ),
                x,
                y,
            )
            .with_style(style)
            .with_colour(PALETTE[colour % PALETTE.len()]),
        );
    }
    if series.is_empty() {
        eprintln!("{csv}: nothing to fit (every case at one size)");
        return;
    }
    let mut chart = LineChart::new(
        "Cost per step against size (CPU time of the process; flow: cells, DEM: elements)",
        Axis::new("cells or elements", "").log(),
        // headroom above the data for the legend
        Axis::new("CPU time per step", "s")
            .log()
            .range(y_lo / 2.0, y_hi * 60.0),
    );
    chart.series = series;
    line_chart(&chart, Path::new(png)).unwrap_or_else(|e| panic!("{png}: {e}"));
    eprintln!("wrote {png}");
}
