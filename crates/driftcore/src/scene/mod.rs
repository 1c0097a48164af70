//! Scenes: the TOML schema ([`schema`]), its validation, and the building of a
//! [`crate::model::Model`] from it ([`build`]).
//!
//! This is the one place where input is checked (STYLE §5). Syntax errors and unknown keys come
//! from the TOML parser with their line; value errors are raised by the builders as
//! `Error::InvalidArgument { name: "section.key", .. }` and turned here into
//! `Error::SceneValue` with the line of that key in the file.
pub mod build;
pub(crate) mod driftwood;
pub mod limits;
mod parse_error;
pub mod schema;

use crate::error::{Error, Result};
pub use schema::SceneFile;
use std::path::{Path, PathBuf};

/// A parsed scene with its source text (kept for error lines and stored in the output).
#[derive(Debug, Clone)]
pub struct Scene {
    pub file: SceneFile,
    /// The text that was parsed: the user's text with every override applied (stored in the
    /// output as the scene that ran).
    pub text: String,
    /// Where it came from: a path, or `<string>`.
    pub source: String,
    /// Directory that relative paths in the scene are resolved against.
    pub base_dir: PathBuf,
    /// The user's own text, before any override: error lines refer to it.
    pub user_text: String,
    /// The overrides applied to `user_text`, in order (`--set`, sweeps, Python).
    pub overrides: Vec<Override>,
}

/// One `KEY=VALUE` override of a scene.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Override {
    pub key: String,
    pub value: String,
    /// Where it was given: messages name it as the user wrote it.
    pub from: OverrideFrom,
}

/// Where an override was given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OverrideFrom {
    /// `--set KEY=VALUE` on the command line (and the sweeps built from it).
    #[default]
    CommandLine,
    /// `Scene.with_override(key, value)` / `Scene.with_overrides({...})` in Python.
    Python,
}

impl std::fmt::Display for Override {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (k, v) = (
            crate::error::one_line(&self.key),
            crate::error::one_line(&self.value),
        );
        match self.from {
            OverrideFrom::CommandLine => write!(f, "--set {k}={v}"),
            OverrideFrom::Python => write!(f, "Scene.with_override({k:?}, {v})"),
        }
    }
}

impl Override {
    /// Whether an error about `key` concerns this override (the same key, a key inside it,
    /// or the table that holds it).
    fn touches(&self, key: &str) -> bool {
        let within = |a: &str, b: &str| {
            a == b || a.starts_with(&format!("{b}.")) || a.starts_with(&format!("{b}["))
        };
        within(key, &self.key) || within(&self.key, key)
    }
}

/// One segment of a dotted key: `name` or `name[index]`.
struct Segment<'a> {
    name: &'a str,
    index: Option<usize>,
}

/// Splits `grid.cells_along` / `piers[0].width_m` / `boundaries.upstream.hydrograph[1]`.
fn parse_key(key: &str) -> Option<Vec<Segment<'_>>> {
    let valid = |n: &str| {
        !n.is_empty()
            && n.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    };
    let mut out = vec![];
    for part in key.split('.') {
        let seg = match part.split_once('[') {
            None => Segment {
                name: part,
                index: None,
            },
            Some((name, rest)) => {
                let index = rest.strip_suffix(']')?.trim().parse::<usize>().ok()?;
                Segment {
                    name,
                    index: Some(index),
                }
            }
        };
        if !valid(seg.name) {
            return None;
        }
        out.push(seg);
    }
    (!out.is_empty()).then_some(out)
}

const KEY_FORM: &str = "a dotted key of the scene such as grid.cells_along, piers[0].width_m or boundaries.upstream.hydrograph[1]";

impl Scene {
    /// Reads and parses a scene file.
    pub fn from_path(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Scene::from_toml(&text, &path.display().to_string(), &base)
    }

    /// Parses scene text; `source` names it in messages.
    pub fn from_toml(text: &str, source: &str, base_dir: &Path) -> Result<Scene> {
        Scene::parse(
            text.to_string(),
            source,
            base_dir,
            text.to_string(),
            Vec::new(),
        )
    }

    fn parse(
        text: String,
        source: &str,
        base_dir: &Path,
        user_text: String,
        overrides: Vec<Override>,
    ) -> Result<Scene> {
        let mut scene = Scene {
            file: match toml::from_str::<SceneFile>(&text) {
                Ok(f) => f,
                Err(e) => {
                    let offset = e.span().map(|sp| sp.start);
                    let (line, from) = match offset {
                        Some(offset) => {
                            let merged_line = line_of_offset(&text, offset);
                            user_line_of(&user_text, &text, merged_line, &overrides)
                        }
                        None => (0, None),
                    };
                    let file = source.to_string();
                    let from = |s: String| match from {
                        Some(o) => format!("{s} (from {o})"),
                        None => s,
                    };
                    return Err(
                        match parse_error::classify(&text, e.message().trim(), offset) {
                            parse_error::Failure::Syntax { message } => Error::SceneSyntax {
                                file,
                                line,
                                message: from(message),
                            },
                            parse_error::Failure::Value {
                                key,
                                value,
                                allowed,
                                located,
                            } => Error::SceneValue {
                                file,
                                line: if located { line } else { 0 },
                                key,
                                value: from(value),
                                allowed,
                            },
                        },
                    );
                }
            },
            text: String::new(),
            source: source.to_string(),
            base_dir: base_dir.to_path_buf(),
            user_text,
            overrides,
        };
        scene.text = text;
        // Paths in [bed] are relative to the scene file; the bed spec is built without it.
        let base = scene.base_dir.clone();
        let bed = &mut scene.file.bed;
        for p in [
            bed.cross_sections.as_mut().map(|c| &mut c.path),
            bed.raster.as_mut().map(|r| &mut r.path),
        ]
        .into_iter()
        .flatten()
        {
            *p = base.join(&*p).display().to_string();
        }
        Ok(scene)
    }

    /// Turns a builder's `InvalidArgument` naming a scene key into a `SceneValue` with the
    /// key's line in the user's text, and the override that set it, if one did; other errors
    /// pass through.
    pub fn locate_error(&self, e: Error) -> Error {
        match e {
            Error::InvalidArgument {
                name,
                value,
                allowed,
            } => {
                let from = self.overrides.iter().rev().find(|o| o.touches(&name));
                let line = match from {
                    // Set by an override: the line only when the key itself is in the text.
                    Some(_) => key_span_line(&self.user_text, &name, true),
                    None => key_line(&self.user_text, &name),
                };
                Error::SceneValue {
                    file: self.source.clone(),
                    line,
                    value: match from {
                        Some(o) => format!("{value} (from {o})"),
                        None => value,
                    },
                    key: name,
                    allowed,
                }
            }
            other => other,
        }
    }

    /// Sets a value by dotted key (`grid.cells_along`, `piers[0].width_m`,
    /// `boundaries.upstream.hydrograph[1]`) from TOML text of the value, re-parsing the scene;
    /// used by sweeps and by `--set`. The edit keeps the rest of the text as it is, and error
    /// lines keep referring to the user's own text.
    pub fn with_override(&self, key: &str, value_toml: &str) -> Result<Scene> {
        self.with_override_from(key, value_toml, OverrideFrom::CommandLine)
    }

    /// [`Scene::with_override`] given from `from` (named so in messages).
    pub fn with_override_from(
        &self,
        key: &str,
        value_toml: &str,
        from: OverrideFrom,
    ) -> Result<Scene> {
        let o = Override {
            key: key.to_string(),
            value: value_toml.to_string(),
            from,
        };
        let bad = |allowed: &str| Error::SceneValue {
            file: self.source.clone(),
            line: 0,
            key: key.to_string(),
            value: format!("{value_toml} (from {o})"),
            allowed: allowed.to_string(),
        };
        let segments = parse_key(key).ok_or_else(|| bad(KEY_FORM))?;
        // The value through the `toml` parser (one value, any form), then printed inline on
        // one line, so an edit never adds lines.
        let value: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value_toml}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .ok_or_else(|| bad("a TOML value (number, string in quotes, array)"))?;
        let value: toml_edit::Value = value
            .to_string()
            .parse()
            .map_err(|_| bad("a TOML value (number, string in quotes, array)"))?;
        let mut doc: toml_edit::DocumentMut =
            self.text
                .parse()
                .map_err(|e: toml_edit::TomlError| Error::SceneSyntax {
                    file: self.source.clone(),
                    line: 0,
                    message: e.message().to_string(),
                })?;
        set_path(doc.as_item_mut(), &segments, value).map_err(|allowed| bad(&allowed))?;
        let mut overrides = self.overrides.clone();
        overrides.push(o);
        Scene::parse(
            doc.to_string(),
            &self.source,
            &self.base_dir,
            self.user_text.clone(),
            overrides,
        )
    }
}

/// Sets `segments` below `item` to `value`, keeping the decoration (comments, spacing) of a
/// value it replaces. Missing tables are created; array elements must exist.
fn set_path(
    mut item: &mut toml_edit::Item,
    segments: &[Segment<'_>],
    mut value: toml_edit::Value,
) -> std::result::Result<(), String> {
    for (k, seg) in segments.iter().enumerate() {
        let last = k + 1 == segments.len();
        let table = item
            .as_table_like_mut()
            .ok_or_else(|| format!("`{}` is a value, not a table", seg.name))?;
        if last && seg.index.is_none() {
            match table.get_mut(seg.name) {
                Some(toml_edit::Item::Value(old)) => {
                    *value.decor_mut() = old.decor().clone();
                    *old = value;
                }
                Some(toml_edit::Item::None) | None => {
                    table.insert(seg.name, toml_edit::Item::Value(value));
                }
                // a whole array of tables replaced by an array (`piers=[]`), a whole table by
                // an inline table (`flow.eddy_viscosity={alpha = 0.1}`)
                Some(old @ toml_edit::Item::ArrayOfTables(_))
                    if matches!(value, toml_edit::Value::Array(_)) =>
                {
                    *old = toml_edit::Item::Value(value);
                }
                Some(old @ toml_edit::Item::Table(_))
                    if matches!(value, toml_edit::Value::InlineTable(_)) =>
                {
                    *old = toml_edit::Item::Value(value);
                }
                Some(_) => {
                    return Err(format!(
                        "a key that holds a value, an array for an array of tables or an inline table for a table; `{}` is a whole table",
                        seg.name
                    ))
                }
            }
            return Ok(());
        }
        if table.get(seg.name).is_none() {
            if seg.index.is_some() {
                return Err(format!(
                    "an existing array: `{}` is not in the scene",
                    seg.name
                ));
            }
            table.insert(seg.name, toml_edit::Item::Table(toml_edit::Table::new()));
        }
        let entry = table.get_mut(seg.name).expect("present or just inserted");
        item = match seg.index {
            None => entry,
            Some(i) => match entry {
                toml_edit::Item::ArrayOfTables(a) => {
                    let n = a.len();
                    let t = a
                        .get_mut(i)
                        .ok_or_else(|| format!("an index below {n} (`{}` has {n})", seg.name))?;
                    // A table inside an array of tables: keep walking from it.
                    return set_path_in_table(t, &segments[k + 1..], value, seg.name, i);
                }
                toml_edit::Item::Value(toml_edit::Value::Array(a)) => {
                    let n = a.len();
                    let elem = a
                        .get_mut(i)
                        .ok_or_else(|| format!("an index below {n} (`{}` has {n})", seg.name))?;
                    if last {
                        *value.decor_mut() = elem.decor().clone();
                        *elem = value;
                        return Ok(());
                    }
                    match elem {
                        toml_edit::Value::InlineTable(t) => {
                            let mut wrapped = toml_edit::Item::Value(
                                toml_edit::Value::InlineTable(std::mem::take(t)),
                            );
                            let r = set_path(&mut wrapped, &segments[k + 1..], value);
                            if let toml_edit::Item::Value(toml_edit::Value::InlineTable(back)) =
                                wrapped
                            {
                                *t = back;
                            }
                            return r;
                        }
                        _ => return Err(format!("`{}[{i}]` is a value, not a table", seg.name)),
                    }
                }
                _ => return Err(format!("`{}` is not an array", seg.name)),
            },
        };
    }
    Ok(())
}

fn set_path_in_table(
    t: &mut toml_edit::Table,
    rest: &[Segment<'_>],
    value: toml_edit::Value,
    name: &str,
    i: usize,
) -> std::result::Result<(), String> {
    if rest.is_empty() {
        return Err(format!("a key inside `{name}[{i}]`, not the whole table"));
    }
    let mut wrapped = toml_edit::Item::Table(std::mem::take(t));
    let r = set_path(&mut wrapped, rest, value);
    if let toml_edit::Item::Table(back) = wrapped {
        *t = back;
    }
    r
}

/// 1-based line of a byte offset.
fn line_of_offset(text: &str, offset: usize) -> usize {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The user's line for a line of the text with overrides applied, and the override that
/// wrote it when it is not a line of the user's text. The two texts differ only by the lines
/// the overrides changed or added, so matching equal lines in order (a longest common
/// subsequence) gives the user's line of every other line.
fn user_line_of<'a>(
    user: &str,
    merged: &str,
    merged_line: usize,
    overrides: &'a [Override],
) -> (usize, Option<&'a Override>) {
    if overrides.is_empty() {
        return (merged_line, None);
    }
    let a: Vec<&str> = user.lines().collect();
    let b: Vec<&str> = merged.lines().collect();
    let target = merged_line.saturating_sub(1);
    let line_text = b.get(target).copied().unwrap_or("");
    let blame = || {
        // The override whose last key segment starts this line, else the last one.
        overrides
            .iter()
            .rev()
            .find(|o| {
                let leaf = o.key.rsplit('.').next().unwrap_or(&o.key);
                let leaf = leaf.split('[').next().unwrap_or(leaf);
                line_text.trim_start().starts_with(leaf)
            })
            .or(overrides.last())
    };
    // O(n m) table; scenes are short, and a very long text falls back to the blame alone.
    if a.len().saturating_mul(b.len()) > 4_000_000 {
        return (0, blame());
    }
    let (n, m) = (a.len(), b.len());
    let mut lcs = vec![0u32; (n + 1) * (m + 1)];
    for i in (0..n).rev() {
        for j in (0..m).rev() {
            lcs[i * (m + 1) + j] = if a[i] == b[j] {
                lcs[(i + 1) * (m + 1) + j + 1] + 1
            } else {
                lcs[(i + 1) * (m + 1) + j].max(lcs[i * (m + 1) + j + 1])
            };
        }
    }
    let (mut i, mut j) = (0, 0);
    while i < n && j < m {
        if a[i] == b[j] {
            if j == target {
                return (i + 1, None);
            }
            i += 1;
            j += 1;
        } else if lcs[(i + 1) * (m + 1) + j] >= lcs[i * (m + 1) + j + 1] {
            i += 1;
        } else {
            if j == target {
                break;
            }
            j += 1;
        }
    }
    (0, blame())
}

/// Line of a dotted key (`boundaries.upstream.discharge_m3s`, `piers[1].width_m`,
/// `driftwood.classes[0].branches[1].length_m`) in TOML text, or of the innermost table
/// that holds it when the key itself is absent; 0 if neither is in the text.
pub(crate) fn key_line(text: &str, key: &str) -> usize {
    key_span_line(text, key, false)
}

/// [`key_line`]; with `exact`, 0 unless the key itself is in the text.
fn key_span_line(text: &str, key: &str, exact: bool) -> usize {
    let Ok(doc) = toml_edit::ImDocument::parse(text) else {
        return 0;
    };
    // Keys may also name a table with a suffix the builders add, e.g. `trees[0]`.
    let path = key.split(' ').next().unwrap_or(key);
    let Some(segments) = parse_key(path) else {
        return 0;
    };
    let mut best: Option<std::ops::Range<usize>> = None;
    let mut table: &dyn toml_edit::TableLike = doc.as_table();
    for (k, seg) in segments.iter().enumerate() {
        let last = k + 1 == segments.len();
        let Some((key, entry)) = table.get_key_value(seg.name) else {
            break;
        };
        let mut here = key.span().or_else(|| entry.span());
        if let (toml_edit::Item::Table(t), None) = (entry, seg.index) {
            here = t.span().or(here);
        }
        let next: Option<&dyn toml_edit::TableLike> = match seg.index {
            None => entry.as_table_like(),
            Some(i) => match entry {
                toml_edit::Item::ArrayOfTables(a) => a.get(i).map(|t| {
                    here = t.span().or(here.clone());
                    t as &dyn toml_edit::TableLike
                }),
                toml_edit::Item::Value(toml_edit::Value::Array(a)) => match a.get(i) {
                    Some(v) => {
                        here = v.span().or(here);
                        v.as_inline_table().map(|t| t as &dyn toml_edit::TableLike)
                    }
                    None => None,
                },
                _ => None,
            },
        };
        if here.is_some() {
            best = here;
        }
        if last {
            return best.map_or(0, |r| line_of_offset(text, r.start));
        }
        match next {
            Some(n) => table = n,
            None => break,
        }
    }
    if exact {
        0
    } else {
        best.map_or(0, |r| line_of_offset(text, r.start))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "title = \"x\"\n[grid]\nkind = \"straight\"\nwidth_m = -1\n[[piers]]\ns_m = 1\n[[piers]]\ns_m = 2\nwidth_m = 0\n[boundaries.upstream]\nkind = \"wall\"\n";

    #[test]
    fn key_lines() {
        assert_eq!(key_line(TEXT, "grid.width_m"), 4);
        assert_eq!(key_line(TEXT, "piers[1].width_m"), 9);
        assert_eq!(key_line(TEXT, "piers[0].s_m"), 6);
        assert_eq!(key_line(TEXT, "boundaries.upstream.kind"), 11);
        // Absent key: its table header.
        assert_eq!(key_line(TEXT, "grid.cells_along"), 2);
    }

    /// A whole scene (it parses): piers[1].s_m on line 9, piers[1].width_m on line 11.
    fn full() -> String {
        "title = \"x\"\n[grid]\nkind = \"straight\"\nwidth_m = -1\n[[piers]]\ns_m = 1\nn_m = 0\n[[piers]]\ns_m = 2\nn_m = 0\nwidth_m = 0\n[boundaries.upstream]\nkind = \"wall\"\n[boundaries.downstream]\nkind = \"wall\"\n[initial]\nkind = \"depth\"\n[time]\nend_s = 1.0\n".to_string()
    }

    #[test]
    fn key_lines_of_nested_arrays_of_tables() {
        let t = "[driftwood]\n[[driftwood.classes]]\nname = \"a\"\n[[driftwood.classes.branches]]\nlength_m = 1\n[[driftwood.classes.branches]]\nlength_m = 2\n[[driftwood.classes]]\nname = \"b\"\n";
        assert_eq!(key_line(t, "driftwood.classes[0].branches[1].length_m"), 7);
        assert_eq!(key_line(t, "driftwood.classes[1].name"), 9);
        assert_eq!(key_line(t, "driftwood.classes[1].length_m"), 8);
        assert_eq!(key_span_line(t, "driftwood.classes[1].length_m", true), 0);
    }

    #[test]
    fn an_array_of_tables_can_be_replaced_whole() {
        let s = Scene::from_toml(&full(), "s.toml", Path::new(".")).unwrap();
        let o = s.with_override("piers", "[]").unwrap();
        assert!(!o.text.contains("[[piers]]"), "{}", o.text);
        let o = s.with_override("piers", "[{s_m = 7, n_m = 0}]").unwrap();
        assert!(
            !o.text.contains("[[piers]]") && o.text.contains("s_m = 7"),
            "{}",
            o.text
        );
        let o = s
            .with_override("grid", "{kind = \"straight\", width_m = 9}")
            .unwrap();
        assert!(o.text.contains("width_m = 9") && !o.text.contains("width_m = -1"));
        // a scalar is not a table
        assert!(s.with_override("piers", "3").is_err());
    }

    #[test]
    fn malformed_override_keys_are_errors_not_panics() {
        let s = Scene::from_toml(&full(), "s.toml", Path::new(".")).unwrap();
        for key in [
            "piers[=1",
            "a[é",
            "piers[",
            "[grid]",
            "grid..x",
            "",
            "piers[0",
            "piers[x].s_m",
        ] {
            let e = s.with_override(key, "1").unwrap_err();
            assert!(matches!(e, Error::SceneValue { .. }), "{key}: {e}");
            assert!(e.to_string().contains("--set"), "{key}: {e}");
        }
    }

    #[test]
    fn override_errors_keep_the_users_lines() {
        let s = Scene::from_toml(&full(), "s.toml", Path::new(".")).unwrap();
        // A key added to [grid] (a new line there) and a changed value: the rest keeps its
        // user line, and a type error on the added line names the override.
        let o = s
            .with_override("grid.cells_along", "3")
            .and_then(|o| o.with_override("piers[1].s_m", "5"))
            .unwrap();
        assert!(o.text.contains("s_m = 5"));
        let e = o.locate_error(Error::arg("piers[1].width_m", 0, "x"));
        assert!(e.to_string().starts_with("s.toml: line 11:"), "{e}");
        let e = o.locate_error(Error::arg("piers[1].s_m", 5, "x"));
        assert!(
            e.to_string().contains("line 9") && e.to_string().contains("--set piers[1].s_m=5"),
            "{e}"
        );
        let e = s.with_override("grid.cells_along", "\"many\"").unwrap_err();
        let m = e.to_string();
        assert!(
            !m.contains("line")
                && m.contains("--set grid.cells_along")
                && m.contains("grid.cells_along"),
            "{m}"
        );
    }

    #[test]
    fn syntax_error_names_line() {
        let e = Scene::from_toml("[grid]\nkind = \n", "s.toml", Path::new(".")).unwrap_err();
        match e {
            Error::SceneSyntax { line, .. } => assert_eq!(line, 2),
            other => panic!("{other}"),
        }
    }
}
