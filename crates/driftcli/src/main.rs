//! The `driftwood` command: a thin layer over `driftcore` (parse arguments, call the core,
//! print one line per error and exit non-zero).
mod compare;
mod ensemble;
mod plot;
mod runs;
mod verify;

use clap::{Parser, Subcommand};
use driftcore::{Error, Scene, Simulation};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "driftwood",
    version,
    about = "Driftwood in rivers: shallow-water flow on boundary-fitted grids with DEM logs (Shimizu & Osada 2008)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene and write an HDF5 file (+ XDMF sidecar for ParaView).
    Run {
        scene: PathBuf,
        /// Output file; default: the scene's file name with .h5, in the current directory.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Override a scene key, e.g. --set grid.cells_along=400 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// No progress output.
        #[arg(short, long)]
        quiet: bool,
        /// Continue the run whose output is OUT.h5 from its latest checkpoint (a killed or
        /// finished run; with --set time.end_s=... past its old end to run longer). The scene
        /// and its --set overrides must be those it was made with.
        #[arg(long)]
        resume: bool,
    },
    /// Validate a scene and print what it contains and which physics terms are active.
    Check {
        scene: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
    },
    /// Run each scene over several seeds in parallel (no HDF5 output) and report the mean and
    /// spread of the final accumulation rate and backwater rise; one CSV row per run.
    Compare {
        /// One or more scenes with driftwood (e.g. with and without branches).
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// Number of seeds per scene (driftwood.seed = first-seed, first-seed + 1, ...).
        #[arg(long, default_value_t = 4)]
        seeds: usize,
        #[arg(long, default_value_t = 1)]
        first_seed: u64,
        /// Override a scene key in every scene, e.g. --set time.end_s=120 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// CSV of the runs; default compare.csv.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// No line per finished run.
        #[arg(short, long)]
        quiet: bool,
    },
    /// One scene over many seeds and a sweep of scene keys, in parallel: the trapping
    /// probability per parameter point with its confidence interval; CSV of the runs and of
    /// the points, PNG of probability against the swept key.
    Ensemble(ensemble::EnsembleArgs),
    /// Draw a PNG figure from run files: plan view, accumulation rate, centreline profile.
    Plot(plot::PlotArgs),
    /// Run the analytic cases at doubling resolutions: error, order and wall time per level;
    /// writes verify.csv and a work-precision PNG.
    Verify(verify::VerifyArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            scene,
            output,
            overrides,
            quiet,
            resume,
        } => run(&scene, output, &overrides, quiet, resume),
        Command::Check { scene, overrides } => check(&scene, &overrides),
        Command::Plot(args) => plot::run(args),
        Command::Verify(args) => verify::run(args),
        Command::Ensemble(args) => {
            parse_overrides(&args.sets).and_then(|sets| ensemble::run(args, &sets))
        }
        Command::Compare {
            scenes,
            seeds,
            first_seed,
            overrides,
            output,
            quiet,
        } => parse_overrides(&overrides).and_then(|pairs| {
            compare::compare(
                compare::Args {
                    scenes: &scenes,
                    seeds,
                    first_seed,
                    overrides: &pairs,
                    output,
                    quiet,
                },
                |p| load(p, &[]),
            )
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("driftwood: error: {e}");
            ExitCode::from(match e {
                Error::Numerical { .. } | Error::Driftwood { .. } => 3,
                Error::Interrupted { .. } => 130,
                _ => 2,
            })
        }
    }
}

/// `--set KEY=VALUE` arguments as (key, value) pairs.
fn parse_overrides(overrides: &[String]) -> Result<Vec<(String, String)>, Error> {
    overrides
        .iter()
        .map(|o| {
            o.split_once('=')
                .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
                .ok_or_else(|| Error::arg("--set", o, "KEY=VALUE, e.g. grid.cells_along=400"))
        })
        .collect()
}

fn load(path: &Path, overrides: &[String]) -> Result<Scene, Error> {
    let mut scene = Scene::from_path(path)?;
    for (k, v) in parse_overrides(overrides)? {
        scene = scene.with_override(&k, &v)?;
    }
    Ok(scene)
}

fn check(path: &Path, overrides: &[String]) -> Result<(), Error> {
    let sim = Simulation::new(load(path, overrides)?)?;
    print!("{}", driftcore::simulation::describe(&sim));
    Ok(())
}

fn run(
    path: &Path,
    output: Option<PathBuf>,
    overrides: &[String],
    quiet: bool,
    resume: bool,
) -> Result<(), Error> {
    let scene = load(path, overrides)?;
    let out = output.unwrap_or_else(|| {
        PathBuf::from(path.file_stem().unwrap_or_default()).with_extension("h5")
    });
    // Every output path checked against the inputs and each other before the spin-up and
    // before anything is written; then the scene is built (validated, spun up).
    let mut inputs = vec![path.to_path_buf()];
    if let (driftcore::scene::schema::GridKind::File, Some(p)) =
        (scene.file.grid.kind, scene.file.grid.path.as_ref())
    {
        inputs.push(scene.base_dir.join(p));
    }
    driftcore::output::check_output_paths(&out, &inputs)?;
    if resume {
        let sim = Simulation::resume(scene, &out)?;
        if !quiet {
            eprintln!(
                "resuming {} at t = {:.3} s ({} saved steps)",
                out.display(),
                sim.time_s(),
                sim.saved_steps
            );
        }
        return run_to_end(sim, &out, quiet);
    }
    let mut sim = Simulation::new(scene)?;
    if !quiet {
        if let Some(s) = sim.spinup {
            eprintln!(
                "spin-up: {:.1} s in {} steps, {}",
                s.simulated_s,
                s.steps,
                if s.converged {
                    "converged"
                } else {
                    "not converged"
                }
            );
        }
    }
    sim.open_output(&out)?;
    run_to_end(sim, &out, quiet)
}

/// Runs an open simulation to its end time with progress, then closes its output.
fn run_to_end(mut sim: Simulation, out: &Path, quiet: bool) -> Result<(), Error> {
    let started = Instant::now();
    let end = sim.end_s;
    let tty = std::io::stderr().is_terminal();
    let bar = if quiet || !tty {
        None
    } else {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {msg}").expect("static template"),
        );
        Some(b)
    };
    let mut last_line = Instant::now();
    let mut last_frac = 0.0;
    let interrupted = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let result = sim.run(|p| {
        let wall = started.elapsed().as_secs_f64();
        let frac = p.time_s / end;
        let rate = p.steps as f64 / wall.max(1e-9);
        let eta = if frac > 0.0 {
            wall * (1.0 - frac) / frac
        } else {
            f64::NAN
        };
        let msg = format!(
            "t = {:.2} / {:.2} s  {:.0} steps/s  ETA {:.0} s",
            p.time_s, end, rate, eta
        );
        if let Some(b) = &bar {
            b.set_position((frac * 1000.0) as u64);
            b.set_message(msg);
        } else if !quiet && (last_line.elapsed().as_secs_f64() > 5.0 || frac - last_frac >= 0.1) {
            eprintln!("{msg}");
            last_line = Instant::now();
            last_frac = frac;
        }
        !interrupted.load(std::sync::atomic::Ordering::Relaxed)
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let summary = match result {
        Ok(s) => s,
        Err(e) => {
            eprintln!(
                "driftwood: the output {} holds the {} steps saved before the failure",
                out.display(),
                sim.saved_steps
            );
            return Err(e);
        }
    };
    sim.finish_output()?;
    sim.close_output()?;
    println!("{summary}");
    println!(
        "wrote {} ({} saved steps), {} and {}",
        out.display(),
        summary.saved_steps,
        out.with_extension("xmf").display(),
        out.with_extension("csv").display()
    );
    Ok(())
}
