//! The ensemble tables as CSV: one row per run ([`write_csv`]) and one row per parameter
//! point ([`write_summary_csv`]). Both are written to a temporary file beside the target and
//! renamed, so a failure leaves an older file intact.
use super::{PointSummary, RunOutcome, OUTCOME_NUMBERS};
use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// Column names of [`write_csv`], after the `label` column.
pub fn csv_columns() -> Vec<&'static str> {
    let mut columns = vec!["seed", "overrides"];
    columns.extend(OUTCOME_NUMBERS);
    columns.push("error");
    columns
}

/// Column names of [`write_summary_csv`], after the `label` column.
pub(crate) const SUMMARY_COLUMNS: &[&str] = &[
    "overrides",
    "runs",
    "failed",
    "logs_supplied",
    "logs_trapped",
    "trap_probability",
    "ci_low",
    "ci_high",
    "confidence",
    "accumulation_rate_mean",
    "accumulation_rate_sd",
    "backwater_rise_m_mean",
    "backwater_rise_m_sd",
    "wall_s_mean",
];

fn overrides_text(o: &[(String, String)]) -> String {
    let v: Vec<String> = o.iter().map(|(k, v)| format!("{k}={v}")).collect();
    quote(&v.join(";"))
}

/// Writes one row per outcome, `label` naming the scene or group of each.
pub fn write_csv(path: &Path, rows: &[(String, RunOutcome)]) -> Result<()> {
    let mut text = format!("label,{}\n", csv_columns().join(","));
    for (label, o) in rows {
        text.push_str(&format!(
            "{},{},{}",
            quote(label),
            o.seed,
            overrides_text(&o.overrides)
        ));
        for (_, value) in o.numbers() {
            text.push_str(&format!(",{value}"));
        }
        text.push_str(&format!(",{}\n", quote(o.error.as_deref().unwrap_or(""))));
    }
    write_atomically(path, &text, "runs")
}

/// Writes one row per parameter point.
pub fn write_summary_csv(path: &Path, rows: &[(String, PointSummary)]) -> Result<()> {
    let mut text = format!("label,{}\n", SUMMARY_COLUMNS.join(","));
    for (label, s) in rows {
        text.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            quote(label),
            overrides_text(&s.overrides),
            s.runs,
            s.failed,
            s.logs_supplied,
            s.logs_trapped,
            s.trap_probability,
            s.ci_low,
            s.ci_high,
            s.confidence,
            s.accumulation_rate.mean,
            s.accumulation_rate.sd,
            s.backwater_rise_m.mean,
            s.backwater_rise_m.sd,
            s.wall_s.mean
        ));
    }
    write_atomically(path, &text, "summary")
}

fn write_atomically(path: &Path, text: &str, what: &str) -> Result<()> {
    let err = |e: std::io::Error| Error::Output {
        path: path.to_path_buf(),
        message: format!("cannot write the {what} CSV: {e}"),
    };
    let tmp = path.with_extension("csv.partial");
    let mut f = std::fs::File::create(&tmp).map_err(err)?;
    f.write_all(text.as_bytes()).map_err(err)?;
    f.sync_all().map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}

/// A CSV field, quoted when it holds a comma, quote or line break.
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting_keeps_fields_apart() {
        assert_eq!(quote("a"), "a");
        assert_eq!(quote("a,b"), "\"a,b\"");
        assert_eq!(quote("say \"x\""), "\"say \"\"x\"\"\"");
    }
}
