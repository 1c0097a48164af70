//! The scene reference, `docs/scenes.md`, generated from the scene schema
//! (`crates/driftcore/src/scene/schema.rs`): every table and key, its type, its default and
//! its doc comment. The doc comments of the schema are the one source; this file reads them
//! as text (the schema is rustfmt-formatted serde structs), and its tests fail when
//! `docs/scenes.md` differs from what they generate, when a key has no doc comment or no
//! default that can be stated, when a doc comment states a default other than the code's,
//! and when the reference and the parser disagree about which keys exist.
//!
//! Regenerate: `DRIFTWOOD_BLESS=1 cargo test --release --test scene_reference`.
//!
//! What the generator understands, and refuses anything else in the schema (so the reference
//! cannot silently leave a key out): structs with named fields, unit enums and internally
//! tagged enums (`#[serde(tag = "kind")]`) with struct variants; the serde attributes
//! `default`, `default = "f"` (f a function of schema.rs whose body is one literal or a
//! quotient of two), `deserialize_with`, `deny_unknown_fields`, `rename_all = "snake_case"`
//! and `tag`. Enums named by path (`crate::flow::Limiter`) are read from the file of
//! `crates/driftcore/src` that defines them.
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const BLESS: &str = "DRIFTWOOD_BLESS=1 cargo test --release --test scene_reference";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn schema_path() -> PathBuf {
    root().join("crates/driftcore/src/scene/schema.rs")
}

// ---------------------------------------------------------------------------------------
// Reading the schema

/// A field of a struct or of a struct variant.
#[derive(Debug, Clone)]
struct Field {
    name: String,
    ty: String,
    doc: Vec<String>,
    default: DefaultAttr,
}

/// The field's `#[serde(default ...)]`.
#[derive(Debug, Clone, PartialEq)]
enum DefaultAttr {
    /// No default: required unless the type is an `Option`.
    None,
    /// `#[serde(default)]`: the type's `Default`.
    Plain,
    /// `#[serde(default = "f")]`.
    Fn(String),
}

#[derive(Debug, Clone)]
struct Struct {
    name: String,
    doc: Vec<String>,
    fields: Vec<Field>,
    deny_unknown: bool,
}

#[derive(Debug, Clone)]
struct Variant {
    /// As spelt in the scene (after `rename_all`).
    name: String,
    doc: Vec<String>,
    fields: Vec<Field>,
    is_default: bool,
}

#[derive(Debug, Clone)]
struct Enum {
    name: String,
    doc: Vec<String>,
    variants: Vec<Variant>,
    /// `#[serde(tag = "...")]`: a table whose key `tag` names the variant.
    tag: Option<String>,
    deny_unknown: bool,
    /// Defined outside schema.rs: its variants' docs are about the code that uses it, so
    /// the key's doc comment describes the values.
    external: bool,
}

#[derive(Debug, Default)]
struct Schema {
    module_doc: Vec<String>,
    structs: BTreeMap<String, Struct>,
    enums: BTreeMap<String, Enum>,
    /// Bodies of the default functions, by name.
    default_fns: BTreeMap<String, String>,
}

/// What one `#[serde(...)]` list says.
#[derive(Debug, Default)]
struct SerdeAttrs {
    default: Option<DefaultAttr>,
    deny_unknown: bool,
    snake_case: bool,
    tag: Option<String>,
}

fn parse_serde_attrs(attrs: &[String], at: &str) -> SerdeAttrs {
    let mut out = SerdeAttrs::default();
    for a in attrs {
        let Some(inner) = a
            .strip_prefix("#[serde(")
            .and_then(|s| s.strip_suffix(")]"))
        else {
            continue;
        };
        for part in split_top(inner, ',') {
            let part = part.trim();
            let (key, value) = match part.split_once('=') {
                Some((k, v)) => (k.trim(), Some(v.trim().trim_matches('"').to_string())),
                None => (part, None),
            };
            match (key, value) {
                ("default", None) => out.default = Some(DefaultAttr::Plain),
                ("default", Some(f)) => out.default = Some(DefaultAttr::Fn(f)),
                ("deny_unknown_fields", None) => out.deny_unknown = true,
                ("rename_all", Some(r)) if r == "snake_case" => out.snake_case = true,
                ("tag", Some(t)) => out.tag = Some(t),
                // Changes how a value is read, not which keys exist or their defaults.
                ("deserialize_with", Some(_)) => {}
                _ => panic!(
                    "{at}: the scene reference generator does not know `#[serde({part})]`; \
                     teach tests/scene_reference.rs what it means for the keys of a scene"
                ),
            }
        }
    }
    out
}

/// Splits at `sep` outside brackets and quotes.
fn split_top(s: &str, sep: char) -> Vec<&str> {
    let (mut depth, mut quoted, mut start, mut out) = (0i32, false, 0, vec![]);
    for (i, c) in s.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '<' | '(' | '[' | '{' if !quoted => depth += 1,
            '>' | ')' | ']' | '}' if !quoted => depth -= 1,
            c if c == sep && depth == 0 && !quoted => {
                out.push(&s[start..i]);
                start = i + c.len_utf8();
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out
}

/// Net `{` minus `}` of a line of code, outside string literals and `//` comments.
fn brace_balance(line: &str) -> i32 {
    let (mut n, mut quoted, mut prev) = (0, false, ' ');
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if prev != '\\' => quoted = !quoted,
            '/' if !quoted && chars.peek() == Some(&'/') => break,
            '{' if !quoted => n += 1,
            '}' if !quoted => n -= 1,
            _ => {}
        }
        prev = c;
    }
    n
}

/// A declaration without its `pub`, `pub(crate)`, `pub(super)` or `pub(in path)`.
fn without_visibility(decl: &str) -> &str {
    match decl.strip_prefix("pub") {
        Some(rest) if rest.starts_with(' ') => rest.trim_start(),
        Some(rest) if rest.starts_with('(') => match rest.find(')') {
            Some(end) => rest[end + 1..].trim_start(),
            None => decl,
        },
        _ => decl,
    }
}

fn snake_case(camel: &str) -> String {
    let mut out = String::new();
    for (i, c) in camel.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// A line-based reader of rustfmt-formatted item declarations.
struct Reader<'a> {
    lines: Vec<&'a str>,
    at: usize,
    file: String,
}

impl<'a> Reader<'a> {
    fn new(text: &'a str, file: &str) -> Self {
        Reader {
            lines: text.lines().collect(),
            at: 0,
            file: file.to_string(),
        }
    }

    fn here(&self) -> String {
        format!("{}:{}", self.file, self.at + 1)
    }

    /// The doc comments and attributes before the next item, and the item's first line.
    fn preamble(&mut self) -> Option<(Vec<String>, Vec<String>, &'a str)> {
        let (mut doc, mut attrs) = (vec![], vec![]);
        while self.at < self.lines.len() {
            let line = self.lines[self.at].trim();
            self.at += 1;
            if let Some(d) = line.strip_prefix("///") {
                doc.push(d.strip_prefix(' ').unwrap_or(d).to_string());
            } else if line.starts_with("#[") {
                // rustfmt may break a long attribute over lines
                let mut a = line.to_string();
                while !a.ends_with(']') && self.at < self.lines.len() {
                    a.push_str(self.lines[self.at].trim());
                    self.at += 1;
                }
                attrs.push(a);
            } else if line.is_empty() || line.starts_with("//") {
                // blank lines and plain comments (and the module's //! docs)
                continue;
            } else {
                return Some((doc, attrs, line));
            }
        }
        None
    }

    /// Skips the rest of a block whose first line (already read) had balance `open`.
    fn skip_block(&mut self, mut open: i32) {
        while open > 0 && self.at < self.lines.len() {
            open += brace_balance(self.lines[self.at]);
            self.at += 1;
        }
    }

    /// The members of a body up to its closing `}`, each read by `each` from its doc
    /// comment, attributes and first line.
    fn members<T>(
        &mut self,
        what: &str,
        mut each: impl FnMut(&mut Self, Vec<String>, Vec<String>, &'a str) -> T,
    ) -> Vec<T> {
        let mut out = vec![];
        loop {
            let (doc, attrs, line) = self
                .preamble()
                .unwrap_or_else(|| panic!("{}: unterminated {what}", self.here()));
            if line.starts_with('}') {
                return out;
            }
            out.push(each(self, doc, attrs, line));
        }
    }

    /// Fields up to the closing `}` of a struct (or struct variant) body.
    fn fields(&mut self) -> Vec<Field> {
        self.members("struct", |r, doc, attrs, line| r.field(doc, &attrs, line))
    }

    fn field(&self, doc: Vec<String>, attrs: &[String], line: &str) -> Field {
        let decl = line.trim_end_matches(',');
        let decl = without_visibility(decl);
        let (name, ty) = decl
            .split_once(':')
            .unwrap_or_else(|| panic!("{}: not a field: {line}", self.here()));
        let serde = parse_serde_attrs(attrs, &self.here());
        Field {
            name: name.trim().to_string(),
            ty: ty.trim().to_string(),
            doc,
            default: serde.default.unwrap_or(DefaultAttr::None),
        }
    }

    fn variants(&mut self, snake: bool) -> Vec<Variant> {
        self.members("enum", |r, doc, attrs, line| {
            let is_default = attrs.iter().any(|a| a == "#[default]");
            parse_serde_attrs(&attrs, &r.here());
            let ident: String = line
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            let rest = line[ident.len()..].trim();
            let fields = if rest.starts_with('{') && rest.trim_end_matches(',').ends_with('}') {
                // `Step { s_m: f64, height_m: f64 },`
                let inner = rest.trim_end_matches(',');
                split_top(&inner[1..inner.len() - 1], ',')
                    .into_iter()
                    .filter(|f| !f.trim().is_empty())
                    .map(|f| r.field(vec![], &[], f.trim()))
                    .collect()
            } else if rest.starts_with('{') {
                r.fields()
            } else if rest == "," || rest.is_empty() {
                vec![]
            } else {
                panic!("{}: a variant the generator cannot read: {line}", r.here());
            };
            Variant {
                name: if snake { snake_case(&ident) } else { ident },
                doc,
                fields,
                is_default,
            }
        })
    }

    /// Reads every struct, enum and default function of the text.
    fn read(&mut self, schema: &mut Schema) {
        while let Some((doc, attrs, line)) = self.preamble() {
            let decl = without_visibility(line);
            let name_of = |rest: &str| -> String {
                rest.chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect()
            };
            if let Some(rest) = decl.strip_prefix("struct ") {
                let serde = parse_serde_attrs(&attrs, &self.here());
                let name = name_of(rest);
                assert!(
                    line.ends_with('{'),
                    "{}: a struct the generator cannot read: {line}",
                    self.here()
                );
                let fields = self.fields();
                schema.structs.insert(
                    name.clone(),
                    Struct {
                        name,
                        doc,
                        fields,
                        deny_unknown: serde.deny_unknown,
                    },
                );
            } else if let Some(rest) = decl.strip_prefix("enum ") {
                let serde = parse_serde_attrs(&attrs, &self.here());
                let name = name_of(rest);
                let variants = self.variants(serde.snake_case);
                schema.enums.insert(
                    name.clone(),
                    Enum {
                        name,
                        doc,
                        variants,
                        tag: serde.tag,
                        deny_unknown: serde.deny_unknown,
                        external: false,
                    },
                );
            } else if let (Some(rest), true) = (decl.strip_prefix("fn "), line.contains("() ->")) {
                // `fn d_width() -> f64 {`, one expression, `}`
                let name = name_of(rest);
                let mut body = vec![];
                let mut open = brace_balance(line);
                while open > 0 {
                    let l = self.lines[self.at];
                    self.at += 1;
                    open += brace_balance(l);
                    if open > 0 {
                        body.push(l.trim());
                    }
                }
                schema.default_fns.insert(name, body.join(" "));
            } else {
                let open = brace_balance(line);
                self.skip_block(open);
            }
        }
    }
}

/// The files under `dir` whose names end in `.ext`, sorted.
fn files_under(dir: &Path, ext: &str) -> Vec<PathBuf> {
    fn walk(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, ext, out);
            } else if p.extension().is_some_and(|x| x == ext) {
                out.push(p);
            }
        }
    }
    let mut files = vec![];
    walk(dir, ext, &mut files);
    files.sort();
    files
}

/// The enum `name` as defined somewhere in `crates/driftcore/src` (for enums of the schema
/// that live with the code that uses them, e.g. `crate::flow::Limiter`).
fn find_enum(name: &str) -> Option<(String, String)> {
    let decl = format!("enum {name} {{");
    for f in files_under(&root().join("crates/driftcore/src"), "rs") {
        let text = std::fs::read_to_string(&f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let Some(at) = lines
            .iter()
            .position(|l| without_visibility(l.trim()) == decl)
        else {
            continue;
        };
        // the doc comments and attributes above it, and the block
        let mut start = at;
        while start > 0 {
            let l = lines[start - 1].trim();
            if l.starts_with("///") || l.starts_with("#[") {
                start -= 1;
            } else {
                break;
            }
        }
        let mut end = at + 1;
        while end < lines.len() && lines[end].trim() != "}" {
            end += 1;
        }
        let rel = f.strip_prefix(root()).unwrap().display().to_string();
        return Some((lines[start..=end].join("\n"), rel));
    }
    None
}

fn read_schema() -> Schema {
    let text = std::fs::read_to_string(schema_path()).unwrap();
    let mut schema = Schema {
        module_doc: text
            .lines()
            .map_while(|l| l.strip_prefix("//!"))
            .map(|d| d.strip_prefix(' ').unwrap_or(d).to_string())
            .collect(),
        ..Schema::default()
    };
    Reader::new(&text, "crates/driftcore/src/scene/schema.rs").read(&mut schema);
    assert!(
        schema.structs.contains_key("SceneFile"),
        "crates/driftcore/src/scene/schema.rs: no struct SceneFile read; the generator in \
         tests/scene_reference.rs does not understand the file"
    );
    // Enums named by path: read from where they are defined.
    loop {
        let missing: BTreeSet<String> = schema
            .structs
            .values()
            .flat_map(|s| s.fields.iter())
            .chain(
                schema
                    .enums
                    .values()
                    .flat_map(|e| e.variants.iter().flat_map(|v| v.fields.iter())),
            )
            .filter_map(|f| match shape(&f.ty, &schema) {
                Shape::Unknown(n) => Some(n),
                _ => None,
            })
            .collect();
        if missing.is_empty() {
            break;
        }
        for name in missing {
            let (snippet, file) = find_enum(&name).unwrap_or_else(|| {
                panic!("type `{name}` of the schema is neither a struct, an enum nor a scalar")
            });
            let mut found = Schema::default();
            Reader::new(&snippet, &file).read(&mut found);
            assert!(
                found.enums.contains_key(&name),
                "{file}: enum {name} not read"
            );
            schema
                .enums
                .extend(found.enums.into_iter().map(|(k, mut e)| {
                    e.external = true;
                    (k, e)
                }));
        }
    }
    schema
}

// ---------------------------------------------------------------------------------------
// Types and defaults as a scene sees them

#[derive(Debug, Clone, PartialEq)]
enum Shape {
    Number,
    Integer,
    Bool,
    Str,
    Pair,
    PairList,
    NumberList,
    /// A table of a struct.
    Table(String),
    /// An array of tables of a struct, or of a tagged enum.
    Tables(String),
    /// A string naming a variant of a unit enum.
    Choice(String),
    Unknown(String),
}

/// Whether the type is an `Option`, and its shape.
fn optional(ty: &str) -> (bool, &str) {
    match ty.strip_prefix("Option<").and_then(|t| t.strip_suffix('>')) {
        Some(inner) => (true, inner),
        None => (false, ty),
    }
}

fn shape(ty: &str, schema: &Schema) -> Shape {
    let (_, ty) = optional(ty);
    let last = |t: &str| t.rsplit("::").next().unwrap().to_string();
    match ty {
        "f64" => Shape::Number,
        "usize" | "u64" | "u8" | "u32" => Shape::Integer,
        "bool" => Shape::Bool,
        "String" => Shape::Str,
        "[f64; 2]" => Shape::Pair,
        "Vec<[f64; 2]>" => Shape::PairList,
        "Vec<f64>" => Shape::NumberList,
        _ => {
            if let Some(inner) = ty.strip_prefix("Vec<").and_then(|t| t.strip_suffix('>')) {
                return Shape::Tables(last(inner));
            }
            let name = last(ty);
            if schema.structs.contains_key(&name) {
                Shape::Table(name)
            } else if let Some(e) = schema.enums.get(&name) {
                if e.tag.is_some() {
                    Shape::Table(name)
                } else {
                    Shape::Choice(name)
                }
            } else {
                Shape::Unknown(name)
            }
        }
    }
}

/// A default function's literal as it reads in a scene, and its number if it is one.
fn default_literal(f: &str, schema: &Schema) -> (String, Option<f64>) {
    let body = schema
        .default_fns
        .get(f)
        .unwrap_or_else(|| panic!("schema.rs: default function `{f}` not found"))
        .trim();
    let number = |s: &str| -> Option<f64> { s.trim().replace('_', "").parse::<f64>().ok() };
    let tidy = |s: &str| -> String {
        let s = s.trim().replace('_', "");
        let (mantissa, exp) = match s.split_once(['e', 'E']) {
            Some((m, e)) => (m.to_string(), format!("e{e}")),
            None => (s.clone(), String::new()),
        };
        let mantissa = match mantissa.strip_suffix(".0") {
            Some(m) => m.to_string(),
            None => mantissa,
        };
        format!("{mantissa}{exp}")
    };
    if let Some(s) = body
        .strip_suffix(".into()")
        .or_else(|| body.strip_suffix(".to_string()"))
    {
        return (s.to_string(), None);
    }
    if body == "true" || body == "false" {
        return (body.to_string(), None);
    }
    if let Some(x) = number(body) {
        return (tidy(body), Some(x));
    }
    if let Some((a, b)) = body.split_once('/') {
        if let (Some(x), Some(y)) = (number(a), number(b)) {
            let v = x / y;
            return (format!("{} ({}/{})", sig(v, 4), tidy(a), tidy(b)), Some(v));
        }
    }
    panic!("schema.rs: the body of `{f}` is not a literal the generator can read: {body}")
}

/// `x` to `digits` significant digits, without trailing zeros.
fn sig(x: f64, digits: i32) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let e = x.abs().log10().floor() as i32;
    let decimals = (digits - 1 - e).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The numbers written in a doc comment: decimals, exponents and quotients `a/b`.
fn numbers_in(text: &str) -> Vec<(String, f64)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = vec![];
    let mut i = 0;
    let read = |i: &mut usize| -> Option<String> {
        let start = *i;
        let prev_ok =
            start == 0 || !(chars[start - 1].is_alphanumeric() || chars[start - 1] == '_');
        if !prev_ok || !chars[start].is_ascii_digit() {
            return None;
        }
        let mut s = String::new();
        while *i < chars.len() && (chars[*i].is_ascii_digit() || chars[*i] == '_') {
            s.push(chars[*i]);
            *i += 1;
        }
        if *i + 1 < chars.len() && chars[*i] == '.' && chars[*i + 1].is_ascii_digit() {
            s.push('.');
            *i += 1;
            while *i < chars.len() && chars[*i].is_ascii_digit() {
                s.push(chars[*i]);
                *i += 1;
            }
        }
        if *i + 1 < chars.len() && (chars[*i] == 'e' || chars[*i] == 'E') {
            let mut j = *i + 1;
            let mut e = String::from("e");
            if j < chars.len() && (chars[j] == '-' || chars[j] == '+') {
                e.push(chars[j]);
                j += 1;
            }
            if j < chars.len() && chars[j].is_ascii_digit() {
                while j < chars.len() && chars[j].is_ascii_digit() {
                    e.push(chars[j]);
                    j += 1;
                }
                s.push_str(&e);
                *i = j;
            }
        }
        Some(s.replace('_', ""))
    };
    while i < chars.len() {
        match read(&mut i) {
            Some(a) => {
                let x: f64 = a.parse().unwrap();
                out.push((a.clone(), x));
                if i + 1 < chars.len() && chars[i] == '/' {
                    let mut j = i + 1;
                    if let Some(b) = read(&mut j) {
                        let y: f64 = b.parse().unwrap();
                        out.push((b.clone(), y));
                        out.push((format!("{a}/{b}"), x / y));
                        i = j;
                    }
                }
            }
            None => i += 1,
        }
    }
    out
}

/// Whether the number `written` (as in a doc comment) is `value` to the digits written.
fn states(written: &str, x: f64, value: f64) -> bool {
    if (x - value).abs() <= 1e-12 * value.abs() {
        return true;
    }
    if written.contains('/') {
        return false;
    }
    let mantissa = written.split(['e', 'E']).next().unwrap().replace('.', "");
    let digits = mantissa.trim_start_matches('0').len() as i32;
    digits > 0 && sig(value, digits).parse::<f64>().ok() == Some(x)
}

// ---------------------------------------------------------------------------------------
// The keys of a scene

/// The description of a key: its doc comment with the `Default:` and `Required` sentences
/// taken out (they go to the default column).
#[derive(Debug, Clone)]
struct Key {
    /// Dotted, with `[]` for an array of tables: `driftwood.classes[].length_m`.
    path: String,
    name: String,
    shape: Shape,
    /// Empty for a table: the link to its section is made from `target`.
    type_text: String,
    /// The section of a table or an array of tables.
    target: Option<usize>,
    default_text: String,
    /// The sample value the parser is shown for this key (TOML).
    sample: String,
    doc: String,
    /// Problems found with this key (no doc comment, no default, a default the doc
    /// contradicts).
    problems: Vec<String>,
}

/// A table of the reference: a struct at one or more paths, or one kind of a tagged enum.
#[derive(Debug, Clone)]
struct Section {
    /// `[grid]`, `[[piers]]`, `[[bed.features]] kind = "step"`...
    headings: Vec<String>,
    /// Dotted paths of the table (`grid.cluster_along`); with `[]` for arrays.
    paths: Vec<String>,
    doc: String,
    keys: Vec<Key>,
    /// Allowed values of the choice keys, with their docs: (key, [(value, doc)]).
    choices: Vec<(String, Vec<(String, String)>)>,
    /// For a kind of a tagged enum: the tag key and value.
    tag: Option<(String, String)>,
    /// The section that lists the kinds of a tagged enum.
    kinds: bool,
    depth: usize,
}

/// A doc comment as one line of Markdown: paragraphs joined by line breaks, intra-doc links
/// `` [`x`] `` as code.
fn doc_text(doc: &[String], paragraph: &str) -> String {
    let mut paragraphs: Vec<String> = vec![String::new()];
    for l in doc {
        if l.trim().is_empty() {
            paragraphs.push(String::new());
        } else {
            let p = paragraphs.last_mut().unwrap();
            if !p.is_empty() {
                p.push(' ');
            }
            p.push_str(l.trim());
        }
    }
    let text = paragraphs
        .into_iter()
        .filter(|p| !p.is_empty())
        .collect::<Vec<_>>()
        .join(paragraph);
    unlink(&text)
}

/// `` [`x`] `` (an intra-doc link) → `` `x` ``; `\[` `\]` → `[` `]`.
fn unlink(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find("[`") {
        out.push_str(&rest[..at]);
        let after = &rest[at + 2..];
        match after.find("`]") {
            Some(end) if !after[end + 2..].starts_with('(') => {
                out.push('`');
                out.push_str(&after[..end]);
                out.push('`');
                rest = &after[end + 2..];
            }
            _ => {
                out.push_str("[`");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out.replace("\\[", "[").replace("\\]", "]")
}

/// Takes the sentence that starts with `marker` out of `text`: (the rest, the sentence
/// after the marker without its full stop).
fn take_sentence(text: &str, marker: &str) -> (String, Option<String>) {
    let Some(at) = text.find(marker) else {
        return (text.to_string(), None);
    };
    if at > 0 && !text[..at].ends_with(' ') {
        return (text.to_string(), None);
    }
    let after = &text[at..];
    let end = after.find(". ").map(|e| e + 1).unwrap_or(after.len());
    let sentence = after[..end].trim_end_matches('.').to_string();
    let rest = format!("{}{}", &text[..at], after[end..].trim_start());
    (rest.trim().to_string(), Some(sentence))
}

struct Builder<'a> {
    schema: &'a Schema,
    sections: Vec<Section>,
    /// Struct name → index of its section (a struct at several paths is one section).
    placed: BTreeMap<String, usize>,
}

fn anchor(heading: &str) -> String {
    heading
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '_' || c == '-' => Some(c),
            _ => None,
        })
        .collect()
}

impl Builder<'_> {
    fn key(&self, prefix: &str, f: &Field) -> Key {
        let schema = self.schema;
        let path = join(prefix, &f.name);
        let (is_option, _) = optional(&f.ty);
        let shape = shape(&f.ty, schema);
        let mut problems = vec![];
        let doc_full = doc_text(&f.doc, "<br>");
        if doc_full.is_empty() {
            problems.push("no doc comment".to_string());
        }
        let (doc, stated_default) = take_sentence(&doc_full, "Default: ");
        let (doc, required) = take_sentence(&doc, "Required");
        let stated_default = stated_default.map(|s| s["Default: ".len()..].to_string());
        let type_text = match &shape {
            Shape::Number => "number".to_string(),
            Shape::Integer => "integer".to_string(),
            Shape::Bool => "boolean".to_string(),
            Shape::Str => "string".to_string(),
            Shape::Pair => "[number, number]".to_string(),
            Shape::PairList => "array of [number, number]".to_string(),
            Shape::NumberList => "array of numbers".to_string(),
            Shape::Table(_) | Shape::Tables(_) => String::new(), // filled in by the caller
            Shape::Choice(e) => format!(
                "one of {}",
                schema.enums[e]
                    .variants
                    .iter()
                    .map(|v| format!("`\"{}\"`", v.name))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Shape::Unknown(n) => panic!("{path}: type {n} unknown"),
        };
        // The code's default, when there is one.
        let code_default: Option<(String, Option<f64>)> = match (&f.default, &shape) {
            (DefaultAttr::Fn(name), _) => Some(default_literal(name, schema)),
            (DefaultAttr::Plain, _) if is_option => None,
            (DefaultAttr::Plain, Shape::Number) => Some(("0".into(), Some(0.0))),
            (DefaultAttr::Plain, Shape::Integer) => Some(("0".into(), Some(0.0))),
            (DefaultAttr::Plain, Shape::Bool) => Some(("false".into(), None)),
            (DefaultAttr::Plain, Shape::Str) => Some(("\"\"".into(), None)),
            (DefaultAttr::Plain, Shape::Pair) => Some(("[0, 0]".into(), None)),
            (DefaultAttr::Plain, Shape::Tables(_)) => Some(("none".into(), None)),
            (DefaultAttr::Plain, Shape::Table(_)) => Some(("every key's default".into(), None)),
            (DefaultAttr::Plain, Shape::Choice(e)) => {
                let v = schema.enums[e].variants.iter().find(|v| v.is_default);
                match v {
                    Some(v) => Some((format!("\"{}\"", v.name), None)),
                    None => panic!("{path}: `#[serde(default)]` on {e}, which has no #[default]"),
                }
            }
            (DefaultAttr::Plain, s) => panic!("{path}: `#[serde(default)]` on {s:?}"),
            (DefaultAttr::None, _) => None,
        };
        let default_text = match (&code_default, &stated_default, &required) {
            (Some((lit, value)), stated, _) => {
                // The doc comment, if it states the default, must state the code's.
                let text = format!("{doc_full} {}", stated.clone().unwrap_or_default());
                let agrees = match value {
                    Some(v) => numbers_in(&text).iter().any(|(w, x)| states(w, *x, *v)),
                    None if lit == "\"\"" || lit == "none" || lit == "every key's default" => true,
                    None => text.contains(lit.trim_matches('"')),
                };
                if !agrees {
                    problems.push(format!(
                        "the doc comment does not state the default {lit} of the code"
                    ));
                }
                match &shape {
                    Shape::Table(_) | Shape::Tables(_) => lit.clone(),
                    _ => format!("`{lit}`"),
                }
            }
            (None, Some(s), _) => {
                if let Shape::Choice(e) = &shape {
                    let first = s.trim_start_matches(['`', '"']);
                    if !schema.enums[e]
                        .variants
                        .iter()
                        .any(|v| first.starts_with(&v.name))
                    {
                        problems.push(format!("`Default: {s}` does not start with a value of {e}"));
                    }
                }
                s.clone()
            }
            (None, None, Some(r)) => format!("required{}", &r["Required".len()..]),
            (None, None, None) if !is_option => "**required**".to_string(),
            (None, None, None) if matches!(shape, Shape::Table(_)) => "absent".to_string(),
            (None, None, None) => {
                problems.push(
                    "an optional key whose doc comment has neither `Default: ...` nor \
                     `Required ...`"
                        .to_string(),
                );
                "?".to_string()
            }
        };
        let sample = match &shape {
            Shape::Number => "1.0".to_string(),
            Shape::Integer => "1".to_string(),
            Shape::Bool => "true".to_string(),
            Shape::Str => "\"x\"".to_string(),
            Shape::Pair => "[0.0, 1.0]".to_string(),
            Shape::PairList => "[[0.0, 1.0], [1.0, 2.0]]".to_string(),
            Shape::NumberList => "[1.0]".to_string(),
            Shape::Choice(e) => format!("\"{}\"", schema.enums[e].variants[0].name),
            _ => String::new(),
        };
        Key {
            path,
            name: f.name.clone(),
            shape,
            type_text,
            target: None,
            default_text,
            sample,
            doc,
            problems,
        }
    }

    /// Adds the section of struct `name` at `path` (with `[]` when in an array), and those of
    /// its tables; returns the index of its section.
    fn place_struct(&mut self, name: &str, path: &str, array: bool, depth: usize) -> usize {
        let heading = if array {
            format!("`[[{}]]`", path.replace("[]", ""))
        } else {
            format!("`[{}]`", path.replace("[]", ""))
        };
        if let Some(&k) = self.placed.get(name) {
            self.sections[k].headings.push(heading.clone());
            self.sections[k].paths.push(path.to_string());
            return k;
        }
        let s = self.schema.structs[name].clone();
        let at = self.sections.len();
        self.placed.insert(name.to_string(), at);
        self.sections.push(Section {
            headings: vec![heading],
            paths: vec![path.to_string()],
            doc: without_table_name(doc_text(&s.doc, "\n\n")),
            keys: vec![],
            choices: vec![],
            tag: None,
            kinds: false,
            depth,
        });
        let keys = self.keys_of(&s.fields, path, depth);
        let choices = self.choices_of(&keys);
        self.sections[at].keys = keys;
        self.sections[at].choices = choices;
        at
    }

    fn keys_of(&mut self, fields: &[Field], prefix: &str, depth: usize) -> Vec<Key> {
        let mut keys = vec![];
        for f in fields {
            let mut key = self.key(prefix, f);
            match key.shape.clone() {
                Shape::Table(t) => key.target = Some(self.place(&t, &key.path, false, depth + 1)),
                Shape::Tables(t) => {
                    let p = format!("{}[]", key.path);
                    key.target = Some(self.place(&t, &p, true, depth + 1));
                }
                _ => {}
            }
            keys.push(key);
        }
        keys
    }

    fn place(&mut self, name: &str, path: &str, array: bool, depth: usize) -> usize {
        if self.schema.structs.contains_key(name) {
            self.place_struct(name, path, array, depth)
        } else {
            self.place_tagged(name, path, array, depth)
        }
    }

    /// A tagged enum: one section per kind.
    fn place_tagged(&mut self, name: &str, path: &str, array: bool, depth: usize) -> usize {
        let e = self.schema.enums[name].clone();
        let tag = e.tag.clone().unwrap();
        let table = if array {
            format!("[[{}]]", path.replace("[]", ""))
        } else {
            format!("[{}]", path.replace("[]", ""))
        };
        let heading = format!("`{table}`");
        let at = self.sections.len();
        self.sections.push(Section {
            headings: vec![heading.clone()],
            paths: vec![path.to_string()],
            doc: without_table_name(doc_text(&e.doc, "\n\n")),
            keys: vec![Key {
                path: join(path, &tag),
                name: tag.clone(),
                shape: Shape::Choice(name.to_string()),
                type_text: e
                    .variants
                    .iter()
                    .map(|v| {
                        let h = format!("`{table}` {tag} = \"{}\"", v.name);
                        format!("[`\"{}\"`](#{})", v.name, anchor(&h))
                    })
                    .collect::<Vec<_>>()
                    .join(", "),
                target: None,
                default_text: "**required**".into(),
                sample: String::new(),
                doc: format!("Which kind of `{table}`; the keys of each kind are below."),
                problems: vec![],
            }],
            choices: vec![],
            tag: None,
            kinds: true,
            depth,
        });
        for v in &e.variants {
            let mut problems = vec![];
            if v.doc.is_empty() {
                problems.push(format!("kind \"{}\" has no doc comment", v.name));
            }
            let keys = self.keys_of(&v.fields, path, depth + 1);
            let idx = self.sections.len();
            self.sections.push(Section {
                headings: vec![format!("`{table}` {tag} = \"{}\"", v.name)],
                paths: vec![path.to_string()],
                doc: doc_text(&v.doc, "\n\n"),
                keys,
                choices: vec![],
                tag: Some((tag.clone(), v.name.clone())),
                kinds: false,
                depth: depth + 1,
            });
            let choices = self.choices_of(&self.sections[idx].keys.clone());
            self.sections[idx].choices = choices;
            self.sections[at].keys[0].problems.extend(problems);
        }
        at
    }

    fn choices_of(&self, keys: &[Key]) -> Vec<(String, Vec<(String, String)>)> {
        keys.iter()
            .filter_map(|k| match &k.shape {
                Shape::Choice(e) if !self.schema.enums[e].external => {
                    let e = &self.schema.enums[e];
                    let values: Vec<(String, String)> = e
                        .variants
                        .iter()
                        .map(|v| (v.name.clone(), doc_text(&v.doc, " ")))
                        .collect();
                    values
                        .iter()
                        .any(|(_, d)| !d.is_empty())
                        .then(|| (k.name.clone(), values))
                }
                _ => None,
            })
            .collect()
    }
}

/// A section's doc comment without the table name it starts with (the heading gives it):
/// "`[grid]`: the planform" → "The planform"; "`[time]`." → "".
fn without_table_name(doc: String) -> String {
    let mut rest = doc.as_str();
    while let Some(r) = rest.strip_prefix("`[") {
        match r.find("]`") {
            Some(end) => rest = r[end + 2..].trim_start_matches(']').trim_start_matches('`'),
            None => return doc,
        }
        rest = rest.strip_prefix(" / ").unwrap_or(rest);
    }
    if rest.len() == doc.len() {
        return doc;
    }
    let rest = rest.trim_start_matches([':', '.']).trim_start();
    let mut c = rest.chars();
    match c.next() {
        Some(first) => first.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

/// The reference: the top level of the scene, then every table in the order of the schema.
struct Reference {
    schema: Schema,
    sections: Vec<Section>,
}

fn reference() -> Reference {
    let schema = read_schema();
    let mut b = Builder {
        schema: &schema,
        sections: vec![],
        placed: BTreeMap::new(),
    };
    b.place_struct("SceneFile", "", false, 0);
    let mut sections = b.sections;
    sections[0].headings = vec!["The top level".into()];
    Reference { schema, sections }
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

fn markdown(r: &Reference) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Scene reference\n");
    let _ = writeln!(
        md,
        "<!-- Generated from the doc comments of crates/driftcore/src/scene/schema.rs by \
         tests/scene_reference.rs; do not edit. Regenerate: {BLESS} -->\n"
    );
    let _ = writeln!(md, "{}\n", doc_text(&r.schema.module_doc, "\n\n"));
    let _ = writeln!(md, "Tables:\n");
    for s in &r.sections {
        let h = s.headings.join(", ");
        let indent = "  ".repeat(s.depth);
        let _ = writeln!(md, "{indent}- [{h}](#{})", anchor(&h));
    }
    md.push('\n');
    for s in &r.sections {
        let h = s.headings.join(", ");
        let level = if s.tag.is_some() { "###" } else { "##" };
        let _ = writeln!(md, "{level} {h}\n");
        if !s.doc.is_empty() {
            let _ = writeln!(md, "{}\n", s.doc);
        }
        if s.keys.is_empty() {
            let _ = writeln!(md, "No keys besides `{}`.\n", s.tag.as_ref().unwrap().0);
            continue;
        }
        let _ = writeln!(md, "| key | type | default | meaning |");
        let _ = writeln!(md, "|---|---|---|---|");
        for k in &s.keys {
            let type_text = match k.target {
                Some(t) => {
                    let h = r.sections[t].headings.join(", ");
                    let what = match k.shape {
                        Shape::Tables(_) => "array of tables",
                        _ => "table",
                    };
                    format!("{what}, see [{h}](#{})", anchor(&h))
                }
                None => k.type_text.clone(),
            };
            let _ = writeln!(
                md,
                "| `{}` | {} | {} | {} |",
                k.name,
                cell(&type_text),
                cell(&k.default_text),
                cell(&k.doc)
            );
        }
        md.push('\n');
        for (key, values) in &s.choices {
            let _ = writeln!(md, "`{key}`:\n");
            for (v, d) in values {
                if d.is_empty() {
                    let _ = writeln!(md, "- `\"{v}\"`");
                } else {
                    let _ = writeln!(md, "- `\"{v}\"`: {d}");
                }
            }
            md.push('\n');
        }
    }
    md.trim_end().to_string() + "\n"
}

// ---------------------------------------------------------------------------------------
// Tests

#[test]
fn the_scene_reference_is_up_to_date() {
    let generated = markdown(&reference());
    let path = root().join("docs/scenes.md");
    if std::env::var_os("DRIFTWOOD_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
        return;
    }
    let current = std::fs::read_to_string(&path).unwrap_or_default();
    if current == generated {
        return;
    }
    let (a, b): (Vec<&str>, Vec<&str>) = (current.lines().collect(), generated.lines().collect());
    let mut diff = String::new();
    let mut shown = 0;
    for i in 0..a.len().max(b.len()) {
        let (x, y) = (a.get(i).copied(), b.get(i).copied());
        if x != y && shown < 12 {
            let _ = writeln!(
                diff,
                "line {}:\n  docs/scenes.md: {}\n  generated:      {}",
                i + 1,
                x.unwrap_or("(none)"),
                y.unwrap_or("(none)")
            );
            shown += 1;
        }
    }
    panic!(
        "docs/scenes.md is not what the schema's doc comments give (first differences below; \
         {} lines in the file, {} generated). Regenerate it with\n    {BLESS}\n{diff}",
        a.len(),
        b.len()
    );
}

#[test]
fn every_key_has_a_doc_comment_and_a_default_or_is_required() {
    let r = reference();
    let mut problems = vec![];
    for s in &r.sections {
        for k in &s.keys {
            for p in &k.problems {
                problems.push(format!("`{}`: {p}", k.path));
            }
        }
    }
    for st in r.schema.structs.values() {
        if !st.deny_unknown {
            problems.push(format!(
                "struct {}: no #[serde(deny_unknown_fields)], so a misspelt key would pass",
                st.name
            ));
        }
    }
    for e in r.schema.enums.values().filter(|e| e.tag.is_some()) {
        if !e.deny_unknown {
            problems.push(format!("enum {}: no #[serde(deny_unknown_fields)]", e.name));
        }
    }
    for e in ["GridKind", "InitialKind", "UpstreamKind", "DownstreamKind"] {
        for v in &r.schema.enums[e].variants {
            if v.doc.is_empty() {
                problems.push(format!("{e}::{}: no doc comment", v.name));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "crates/driftcore/src/scene/schema.rs: each key needs a doc comment that gives its \
         unit and meaning, and a default in the code (#[serde(default ...)]) or a sentence \
         `Default: ...` or `Required ...` in the comment; a default the comment repeats must \
         be the code's:\n  {}",
        problems.join("\n  ")
    );
}

/// A TOML table holding every key of the sections at `path` (with `[]` for arrays) with
/// sample values, one element per kind for an array of a tagged enum.
fn every_key(r: &Reference, path: &str) -> toml::Value {
    let sections: Vec<&Section> = r
        .sections
        .iter()
        .filter(|s| s.paths.iter().any(|p| p == path))
        .collect();
    let table_of = |s: &Section| -> toml::Table {
        let mut t = toml::Table::new();
        if let Some((tag, value)) = &s.tag {
            t.insert(tag.clone(), toml::Value::String(value.clone()));
        }
        for k in &s.keys {
            let value = match &k.shape {
                Shape::Table(_) => every_key(r, &k.path),
                Shape::Tables(_) => every_key(r, &format!("{}[]", k.path)),
                _ if k.sample.is_empty() => continue,
                _ => toml::from_str::<toml::Table>(&format!("v = {}", k.sample)).unwrap()["v"]
                    .clone(),
            };
            t.insert(k.name.clone(), value);
        }
        t
    };
    let kinds: Vec<&&Section> = sections.iter().filter(|s| s.tag.is_some()).collect();
    if !kinds.is_empty() {
        return toml::Value::Array(
            kinds
                .iter()
                .map(|s| toml::Value::Table(table_of(s)))
                .collect(),
        );
    }
    let t = toml::Value::Table(table_of(sections[0]));
    if path.ends_with("[]") {
        toml::Value::Array(vec![t])
    } else {
        t
    }
}

fn parse(text: &str) -> driftcore::Result<driftcore::Scene> {
    driftcore::Scene::from_toml(text, "<reference>", Path::new("."))
}

#[test]
fn a_scene_with_every_key_of_the_reference_parses() {
    let r = reference();
    let toml::Value::Table(every) = every_key(&r, "") else {
        unreachable!()
    };
    let text = toml::to_string(&every).unwrap();
    if let Err(e) = parse(&text) {
        panic!("the parser refuses a key of docs/scenes.md, or its documented type: {e}\n{text}");
    }
}

#[test]
fn a_misspelt_key_is_refused_in_every_table() {
    let r = reference();
    let mut tested = 0;
    for s in r.sections.iter().filter(|s| !s.kinds) {
        let Some(first) = s.keys.first() else {
            continue;
        };
        // every key of the reference, and one misspelt key in this table
        let toml::Value::Table(every) = every_key(&r, "") else {
            unreachable!()
        };
        let mut every = toml::Value::Table(every);
        let wrong = format!("{}x", first.name);
        let mut at = &mut every;
        let mut dotted = String::new();
        for part in s.paths[0].split('.').filter(|p| !p.is_empty()) {
            let name = part.trim_end_matches("[]");
            dotted = join(&dotted, name);
            at = at.get_mut(name).unwrap_or_else(|| panic!("{dotted}"));
            if part.ends_with("[]") {
                // the element of this kind, or the only one
                let k = match &s.tag {
                    Some((tag, value)) => at
                        .as_array()
                        .unwrap()
                        .iter()
                        .position(|e| e.get(tag).and_then(|v| v.as_str()) == Some(value))
                        .unwrap(),
                    None => 0,
                };
                dotted.push_str(&format!("[{k}]"));
                at = &mut at.as_array_mut().unwrap()[k];
            }
        }
        at.as_table_mut()
            .unwrap()
            .insert(wrong.clone(), toml::Value::Integer(1));
        let text = toml::to_string(&every).unwrap();
        let expected_key = join(&dotted, &wrong);
        match parse(&text) {
            Ok(_) => panic!("`{expected_key}` is accepted:\n{text}"),
            Err(driftcore::Error::SceneValue { key, allowed, .. }) => {
                assert_eq!(key, expected_key, "{allowed}");
                assert!(
                    allowed.contains(&format!("did you mean `{}`", join(&dotted, &first.name))),
                    "`{key}`: {allowed}"
                );
            }
            // In a kind of a tagged enum serde reports the field without the key's place:
            // the message still names the key, its line and the allowed keys.
            Err(driftcore::Error::SceneSyntax { message, .. })
                if s.tag.is_some()
                    && message.contains(&format!("unknown field `{wrong}`"))
                    && message.contains(&format!("`{}`", first.name)) => {}
            Err(e) => panic!("`{expected_key}`: {e}"),
        }
        tested += 1;
    }
    assert!(tested >= 20, "{tested} tables");
}

/// The dotted keys of a TOML table, arrays of tables as `[]`.
fn keys_of(prefix: &str, t: &toml::Table, out: &mut BTreeSet<String>) {
    for (k, v) in t {
        let path = join(prefix, k);
        match v {
            toml::Value::Table(inner) => keys_of(&path, inner, out),
            toml::Value::Array(a) if a.iter().all(|e| e.is_table()) && !a.is_empty() => {
                for e in a {
                    keys_of(&format!("{path}[]"), e.as_table().unwrap(), out);
                }
            }
            _ => {
                out.insert(path);
            }
        }
    }
}

#[test]
fn every_key_of_the_shipped_scenes_parses_and_is_in_the_reference() {
    let r = reference();
    let known: BTreeSet<String> = r
        .sections
        .iter()
        .flat_map(|s| {
            s.paths.iter().flat_map(move |p| {
                let tag = s.tag.as_ref().map(|(tag, _)| join(p, tag));
                s.keys.iter().map(move |k| join(p, &k.name)).chain(tag)
            })
        })
        .collect();
    let files = files_under(&root().join("scenes"), "toml");
    assert!(files.len() > 20, "{files:?}");
    let mut missing = vec![];
    for f in &files {
        driftcore::Scene::from_path(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let t: toml::Table = toml::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
        let mut used = BTreeSet::new();
        keys_of("", &t, &mut used);
        for k in used.difference(&known) {
            missing.push(format!("{}: {k}", f.display()));
        }
    }
    assert!(
        missing.is_empty(),
        "keys the parser accepts but docs/scenes.md does not list:\n  {}",
        missing.join("\n  ")
    );
}

#[test]
fn the_generator_reads_numbers_and_defaults() {
    let n = |s: &str| {
        numbers_in(s)
            .into_iter()
            .map(|(w, _)| w)
            .collect::<Vec<_>>()
    };
    assert_eq!(n("k_s / k_n [-]; 0.385."), ["0.385"]);
    assert_eq!(
        n("1e-6; 0.05 (1/20); x2 20000"),
        ["1e-6", "0.05", "1", "20", "1/20", "20000"]
    );
    assert!(states("0.385", 0.385, 1.0 / 2.6));
    assert!(states("0.38", 0.38, 1.0 / 2.6));
    assert!(!states("0.39", 0.39, 1.0 / 2.6));
    assert!(states("1e7", 1e7, 1.0e7));
    assert!(states("1/20", 0.05, 0.05));
    assert!(!states("50", 50.0, 60.0));
    assert_eq!(sig(1.0 / 2.6, 4), "0.3846");
    assert_eq!(snake_case("SubSuperSubJump"), "sub_super_sub_jump");
    assert_eq!(without_visibility("pub(crate) enum X {"), "enum X {");
    assert_eq!(without_visibility("pub width_m: f64,"), "width_m: f64,");
    assert_eq!(without_visibility("public: f64,"), "public: f64,");
    assert_eq!(
        take_sentence("Upper bound [s]. Default: none. More.", "Default: "),
        (
            "Upper bound [s]. More.".to_string(),
            Some("Default: none".to_string())
        )
    );
    assert_eq!(
        unlink("see [`analytic::X`] and \\[s\\]"),
        "see `analytic::X` and [s]"
    );
    assert_eq!(
        without_table_name("`[grid]`: the planform.".into()),
        "The planform."
    );
    assert_eq!(
        without_table_name("`[a]` / `[b]`: fine cells".into()),
        "Fine cells"
    );
    assert_eq!(without_table_name("`[[piers]]`: a pier".into()), "A pier");
    assert_eq!(without_table_name("`[time]`.".into()), "");
    assert_eq!(
        without_table_name("The whole scene.".into()),
        "The whole scene."
    );
}
