//! The parser's errors as scene errors that name the key, the value and what is allowed.
//!
//! `toml` + serde report a schema error as one sentence ("unknown field `cells_acros`,
//! expected one of `kind`, `length_m`, ..."; "invalid type: string \"x\", expected f64";
//! "missing field `end_s`") with the byte span of the offending key or value. When the text
//! is valid TOML, such an error is about a value or a key of the scene, not its syntax: this
//! module finds the dotted key at the span, the value written there, and says what is allowed
//! in the words of the scene (a number, a key of `[grid]`, one of the kinds), with the
//! nearest allowed name for a misspelt key or kind ("did you mean `cells_across`?").
//! Only text that is not TOML at all stays a syntax error.

/// What a parser error of a scene is about.
#[derive(Debug, PartialEq)]
pub(super) enum Failure {
    /// The text is not TOML, or the error names no key: the parser's message.
    Syntax { message: String },
    /// A key of the scene (dotted, with indices), the value written for it and what is
    /// allowed there.
    Value {
        key: String,
        value: String,
        allowed: String,
        /// Whether the error's span is where the key is (or would be): false for a missing
        /// top-level table, which the parser puts at the start of the text.
        located: bool,
    },
}

/// Classifies the parser error `message` (at byte `offset` of `text`, when it has a span).
pub(super) fn classify(text: &str, message: &str, offset: Option<usize>) -> Failure {
    let syntax = || Failure::Syntax {
        message: match offset.and_then(|o| key_at_offset(text, o)) {
            Some(key) if !message.contains(&key) => format!("`{key}`: {message}"),
            _ => message.to_string(),
        },
    };
    let doc = match toml_edit::ImDocument::parse(text) {
        Ok(doc) => doc,
        Err(_) => return syntax(),
    };
    let Some(offset) = offset else {
        // Only a missing top-level table has no span.
        return match missing_field(message) {
            Some(name) => Failure::Value {
                key: name.to_string(),
                value: "missing".into(),
                allowed: "required".into(),
                located: false,
            },
            None => syntax(),
        };
    };
    let at = find(doc.as_table(), "", offset);
    if let Some(name) = missing_field(message) {
        return Failure::Value {
            key: join(at.table.as_deref().unwrap_or_default(), name),
            value: "missing".into(),
            allowed: "required".into(),
            located: at.table.is_some(),
        };
    }
    let Some(found) = at.key else {
        return syntax();
    };
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let name = rest.split('`').next().unwrap_or_default();
        let expected = backticked(after_expected(rest));
        let table = found
            .path
            .strip_suffix(name)
            .map(|p| p.trim_end_matches('.').to_string())
            .unwrap_or_default();
        let place = if table.is_empty() {
            "the scene".to_string()
        } else {
            format!("[{table}]")
        };
        let hint = nearest(name, &expected)
            .map(|n| format!("did you mean `{}`? ", join(&table, n)))
            .unwrap_or_default();
        return Failure::Value {
            key: found.path,
            value: found.value,
            allowed: format!(
                "an unknown key; {hint}{place} takes {}",
                list_or_none(&expected)
            ),
            located: true,
        };
    }
    if let Some(rest) = message.strip_prefix("unknown variant `") {
        let name = rest.split('`').next().unwrap_or_default();
        let expected = backticked(after_expected(rest));
        let hint = nearest(name, &expected)
            .map(|n| format!(" (did you mean `{n}`?)"))
            .unwrap_or_default();
        return Failure::Value {
            value: found.value_at(text, offset),
            key: found.path,
            allowed: format!("one of {}{hint}", list_or_none(&expected)),
            located: true,
        };
    }
    let value = found.value_at(text, offset);
    let allowed = match message
        .strip_prefix("invalid type: ")
        .and_then(|r| r.split_once(", expected "))
    {
        Some((what, expected)) => format!("{}, not {}", human(expected), found_kind(what)),
        None => match message.split_once(", expected ") {
            Some((_, expected)) => human(expected),
            None => message.to_string(),
        },
    };
    Failure::Value {
        key: found.path,
        value,
        allowed,
        located: true,
    }
}

/// The name in "missing field `name`".
fn missing_field(message: &str) -> Option<&str> {
    message
        .strip_prefix("missing field `")
        .and_then(|r| r.split('`').next())
}

fn join(table: &str, name: &str) -> String {
    if table.is_empty() {
        name.to_string()
    } else {
        format!("{table}.{name}")
    }
}

/// The part of serde's message after "expected" (the list of names).
fn after_expected(rest: &str) -> &str {
    rest.split_once("expected").map_or("", |(_, e)| e)
}

/// The `backticked` names of serde's "expected one of `a`, `b`" / "expected `a` or `b`".
fn backticked(list: &str) -> Vec<&str> {
    list.split('`').skip(1).step_by(2).collect()
}

fn list_or_none(names: &[&str]) -> String {
    if names.is_empty() {
        "no keys".into()
    } else {
        names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The allowed name nearest to `name`: within a third of its length in edits (a swap of two
/// letters is one edit), or one that `name` begins (`end` for `end_s`).
fn nearest<'a>(name: &str, allowed: &[&'a str]) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    allowed
        .iter()
        .map(|&a| (strsim::osa_distance(name, a), a))
        .filter(|&(d, a)| d <= limit || (name.len() >= 3 && a.starts_with(name)))
        .min_by_key(|&(d, _)| d)
        .map(|(_, a)| a)
}

/// A serde type name in the words of a scene.
fn human(expected: &str) -> String {
    let e = expected.trim();
    match e {
        "f64" | "f32" => "a number".into(),
        "u8" | "u16" | "u32" | "u64" | "usize" => "a whole number ≥ 0".into(),
        "i8" | "i16" | "i32" | "i64" | "isize" => "a whole number".into(),
        "a boolean" => "true or false".into(),
        "a sequence" => "an array".into(),
        "a map" => "a table".into(),
        _ if e.starts_with("struct ") || e.starts_with("internally tagged enum") => {
            "a table".into()
        }
        _ => e.to_string(),
    }
}

/// "string \"x\"" / "integer `3`" / "sequence" → "a string" / "an integer" / "an array".
fn found_kind(what: &str) -> String {
    let word = what.split_whitespace().next().unwrap_or(what);
    match word {
        "string" => "a string",
        "integer" => "an integer",
        "floating" => "a number",
        "boolean" => "true or false",
        "sequence" => "an array",
        "map" => "a table",
        _ => return what.to_string(),
    }
    .into()
}

/// The innermost key and table at an offset of the text.
#[derive(Default)]
struct At {
    key: Option<Found>,
    table: Option<String>,
}

struct Found {
    /// Dotted key with indices (`piers[1].width_m`).
    path: String,
    /// The value written for it, as in the text (`a table` for a table).
    value: String,
    /// Where that value starts in the text.
    value_start: Option<usize>,
}

impl Found {
    /// The value an error at `offset` is about: the whole value when the error is at its
    /// start, else the element of an array that starts there.
    fn value_at(&self, text: &str, offset: usize) -> String {
        if self.value_start == Some(offset) {
            return self.value.clone();
        }
        span_text(text, offset).unwrap_or_else(|| self.value.clone())
    }
}

/// The dotted key (with indices) whose key or value holds byte `offset` of `text`, the
/// innermost one; None when the text does not parse as TOML or no key holds it.
pub(super) fn key_at_offset(text: &str, offset: usize) -> Option<String> {
    let doc = toml_edit::ImDocument::parse(text).ok()?;
    find(doc.as_table(), "", offset).key.map(|f| f.path)
}

fn find(root: &dyn toml_edit::TableLike, prefix: &str, offset: usize) -> At {
    fn walk(table: &dyn toml_edit::TableLike, prefix: &str, offset: usize, at: &mut At) {
        let within = |r: Option<std::ops::Range<usize>>| {
            r.is_some_and(|r| r.start <= offset && offset <= r.end)
        };
        for (k, item) in table.iter() {
            let path = join(prefix, k);
            let key_span = table.key(k).and_then(|kk| kk.span());
            match item {
                toml_edit::Item::Value(v) => {
                    if within(key_span.clone()) || within(v.span()) {
                        at.key = Some(Found {
                            path: path.clone(),
                            value: inline_text(v),
                            value_start: v.span().map(|r| r.start),
                        });
                    }
                    match v {
                        toml_edit::Value::InlineTable(t) => {
                            if within(v.span()) {
                                at.table = Some(path.clone());
                            }
                            walk(t, &path, offset, at);
                        }
                        // `piers = [{ s_m = 1, ... }]`: the tables of an inline array
                        toml_edit::Value::Array(a) => {
                            for (i, e) in a.iter().enumerate() {
                                if let toml_edit::Value::InlineTable(t) = e {
                                    let path = format!("{path}[{i}]");
                                    if within(e.span()) {
                                        at.table = Some(path.clone());
                                    }
                                    walk(t, &path, offset, at);
                                }
                            }
                        }
                        _ => {}
                    }
                }
                toml_edit::Item::Table(t) => {
                    if within(key_span.clone()) || within(t.span()) {
                        at.table = Some(path.clone());
                        if within(key_span) {
                            at.key = Some(Found {
                                path: path.clone(),
                                value: "a table".into(),
                                value_start: None,
                            });
                        }
                    }
                    walk(t, &path, offset, at)
                }
                toml_edit::Item::ArrayOfTables(a) => {
                    for (i, t) in a.iter().enumerate() {
                        let path = format!("{path}[{i}]");
                        if within(t.span()) {
                            at.table = Some(path.clone());
                        }
                        walk(t, &path, offset, at);
                    }
                }
                toml_edit::Item::None => {}
            }
        }
    }
    let mut at = At::default();
    walk(root, prefix, offset, &mut at);
    at
}

/// A value as written, without its comments and surrounding spaces.
fn inline_text(v: &toml_edit::Value) -> String {
    let mut v = v.clone();
    v.decor_mut().clear();
    shorten(v.to_string().trim())
}

/// The value token that starts at `offset`, as written (for an element of an array, the
/// element, not the whole array).
fn span_text(text: &str, offset: usize) -> Option<String> {
    let rest = text.get(offset..)?;
    let end = rest.find(['\n', ',', ']', '}', '#']).unwrap_or(rest.len());
    let token = rest[..end].trim();
    // A key's span (an unknown field) is not a value.
    (!token.is_empty() && !token.contains('=')).then(|| shorten(token))
}

fn shorten(s: &str) -> String {
    const MAX: usize = 60;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        format!("{}…", s.chars().take(MAX).collect::<String>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_names() {
        let keys = ["kind", "length_m", "width_m", "cells_along", "cells_across"];
        assert_eq!(nearest("cells_acros", &keys), Some("cells_across"));
        assert_eq!(nearest("widht_m", &keys), Some("width_m"));
        assert_eq!(nearest("lenght", &keys), None);
        assert_eq!(nearest("length", &keys), Some("length_m"));
        assert_eq!(nearest("zzz", &keys), None);
        assert_eq!(
            nearest("strait", &["straight", "meander"]),
            Some("straight")
        );
    }

    #[test]
    fn serde_lists() {
        assert_eq!(backticked(" one of `a`, `b_c`, `d`"), vec!["a", "b_c", "d"]);
        assert_eq!(backticked(" `a` or `b`"), vec!["a", "b"]);
        assert!(backticked("").is_empty());
    }

    #[test]
    fn not_toml_is_syntax() {
        let f = classify("[grid]\nkind = \n", "invalid string", Some(14));
        assert!(matches!(f, Failure::Syntax { .. }), "{f:?}");
    }

    /// A whole scene; `edit` replaces one line of it.
    fn scene_error(from: &str, to: &str) -> crate::Error {
        let text = "title = \"x\"\n[grid]\nkind = \"straight\"\nlength_m = 100.0\n[[piers]]\ns_m = 1\nn_m = 0\n[[piers]]\ns_m = 2\nn_m = 0\n[boundaries.upstream]\nkind = \"wall\"\n[boundaries.downstream]\nkind = \"wall\"\n[initial]\nkind = \"depth\"\ndepth_m = 1.0\n[time]\nend_s = 1.0\n";
        assert!(text.contains(from), "{from}");
        let edited = text.replacen(from, to, 1);
        crate::Scene::from_toml(&edited, "s.toml", std::path::Path::new(".")).expect_err("an error")
    }

    fn value_error(e: &crate::Error) -> (usize, &str, &str, &str) {
        match e {
            crate::Error::SceneValue {
                line,
                key,
                value,
                allowed,
                ..
            } => (*line, key, value, allowed),
            other => panic!("not a value error: {other}"),
        }
    }

    /// Asserts that the scene edited `from` → `to` is refused with the value error `want`:
    /// (line, key, value, allowed).
    fn assert_value_error(from: &str, to: &str, want: (usize, &str, &str, &str)) {
        let e = scene_error(from, to);
        assert_eq!(value_error(&e), want, "{e}");
    }

    #[test]
    fn unknown_keys_name_key_value_allowed_and_the_nearest_key() {
        let e = scene_error("length_m = 100.0", "length_m = 100.0\ncells_acros = 12");
        let (line, key, value, allowed) = value_error(&e);
        assert_eq!((line, key, value), (5, "grid.cells_acros", "12"), "{e}");
        assert!(
            allowed.contains("did you mean `grid.cells_across`?")
                && allowed.contains("[grid] takes")
                && allowed.contains("cells_along"),
            "{e}"
        );
        // inside an array of tables
        let e = scene_error("s_m = 2", "s_m = 2\nwidht_m = 3");
        let (line, key, value, allowed) = value_error(&e);
        assert_eq!((line, key, value), (10, "piers[1].widht_m", "3"), "{e}");
        assert!(allowed.contains("did you mean `piers[1].width_m`?"), "{e}");
        // a misspelt section
        let e = scene_error("[time]", "[tiem]");
        let (line, key, value, allowed) = value_error(&e);
        assert_eq!((line, key, value), (18, "tiem", "a table"), "{e}");
        assert!(allowed.contains("did you mean `time`?"), "{e}");
    }

    #[test]
    fn wrong_types_and_kinds_name_what_is_allowed() {
        assert_value_error(
            "end_s = 1.0",
            "end_s = \"long\"",
            (19, "time.end_s", "\"long\"", "a number, not a string"),
        );
        let e = scene_error("kind = \"straight\"", "kind = \"strait\"");
        let (line, key, value, allowed) = value_error(&e);
        assert_eq!((line, key, value), (3, "grid.kind", "\"strait\""), "{e}");
        assert!(
            allowed.starts_with("one of ") && allowed.contains("(did you mean `straight`?)"),
            "{e}"
        );
    }

    #[test]
    fn missing_keys_and_tables_are_required() {
        let e = scene_error("end_s = 1.0\n", "");
        let (_, key, value, allowed) = value_error(&e);
        assert_eq!(
            (key, value, allowed),
            ("time.end_s", "missing", "required"),
            "{e}"
        );
        assert_value_error(
            "[time]\nend_s = 1.0\n",
            "",
            (0, "time", "missing", "required"),
        );
    }
}
