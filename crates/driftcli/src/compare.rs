//! `driftwood compare`: each scene over several seeds, in parallel; mean and spread of the
//! final accumulation rate and backwater rise per scene, one CSV row per run.
use driftcore::ensemble::{self, RunOutcome, Spread};
use driftcore::{Error, Scene};
use std::path::{Path, PathBuf};

pub struct Args<'a> {
    pub scenes: &'a [PathBuf],
    pub seeds: usize,
    pub first_seed: u64,
    pub overrides: &'a [(String, String)],
    pub output: Option<PathBuf>,
    pub quiet: bool,
}

pub fn compare(a: Args, load: impl Fn(&Path) -> Result<Scene, Error>) -> Result<(), Error> {
    if a.seeds == 0 {
        return Err(Error::arg("--seeds", 0, "at least 1"));
    }
    let scenes: Vec<Scene> = a.scenes.iter().map(|p| load(p)).collect::<Result<_, _>>()?;
    // Check every scene and override before the first (long) run starts.
    for s in &scenes {
        ensemble::check(s, &ensemble::seed_specs(a.first_seed, 1, a.overrides)[0])?;
    }
    // The CSV is checked against the scenes before the runs (never replaces one).
    let out = a
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from("compare.csv"));
    driftcore::output::check_output_files(&[("the runs CSV", &out)], a.scenes)?;
    let specs = ensemble::seed_specs(a.first_seed, a.seeds, a.overrides);
    let labels: Vec<String> = a
        .scenes
        .iter()
        .map(|p| {
            p.file_stem()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    // All runs of all scenes in one parallel pass.
    let jobs: Vec<(&Scene, ensemble::RunSpec)> = scenes
        .iter()
        .flat_map(|s| specs.iter().cloned().map(move |spec| (s, spec)))
        .collect();
    let outcomes = crate::runs::run_jobs(&jobs, |k| labels[k / specs.len()].clone(), a.quiet);
    let rows: Vec<(String, RunOutcome)> = outcomes
        .into_iter()
        .enumerate()
        .map(|(k, o)| (labels[k / specs.len()].clone(), o))
        .collect();
    let mut means = Vec::new();
    // Rows are scene after scene, `specs.len()` each (two scenes may share a file stem).
    for (k, (label, runs)) in labels.iter().zip(rows.chunks(specs.len())).enumerate() {
        let mine: Vec<&RunOutcome> = runs.iter().map(|(_, o)| o).collect();
        let failed = mine.iter().filter(|o| o.error.is_some()).count();
        let acc = Spread::of(mine.iter().map(|o| o.accumulation_rate));
        let rise = Spread::of(mine.iter().map(|o| o.backwater_rise_m));
        let trapped = Spread::of(mine.iter().map(|o| o.logs_trapped));
        let passed = Spread::of(mine.iter().map(|o| o.logs_passed));
        let jam = Spread::of(mine.iter().map(|o| o.largest_jam));
        let rise_s = Spread::of(mine.iter().map(|o| o.backwater_rise_s_m));
        println!("{} ({}):", label, a.scenes[k].display());
        println!("  accumulation rate    {acc:.3}");
        println!("  backwater rise [m]   {rise:.3}");
        println!("  logs trapped         {trapped:.1}");
        println!("  logs passed          {passed:.1}");
        println!("  largest jam [logs]   {jam:.1}");
        println!("  rise at s [m]        {rise_s:.1}");
        if failed > 0 {
            println!("  {failed} of {} runs failed (see the CSV)", mine.len());
        }
        means.push(acc);
    }
    if means.len() == 2 && means[1].mean > 0.0 {
        let (r, half) = ensemble::ratio_of_means(&means[0], &means[1]);
        println!(
            "ratio of mean accumulation rates {} / {}: {r:.2} (95 % interval {:.2} .. {:.2}, delta method)",
            labels[0],
            labels[1],
            r - half,
            r + half
        );
    }
    ensemble::write_csv(&out, &rows)?;
    println!("wrote {} ({} runs)", out.display(), rows.len());
    if rows.iter().all(|(_, o)| o.error.is_some()) {
        return Err(Error::arg(
            "runs",
            "all failed",
            "at least one run that completes (see the errors above)",
        ));
    }
    Ok(())
}
