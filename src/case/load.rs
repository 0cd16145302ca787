//! Reading a case: RON text → `Case`, with `--set path=value` overrides and
//! errors that name the file, line and column.
//!
//! Every message names the field by its dotted path (`time.end`,
//! `walls.0.max`, `output.probes.1`: list entries by index, enum variant
//! wrappers such as `Box(...)` left out) and says what is allowed.
//!
//! Overrides work on the serde data model: the parsed case is turned into a
//! JSON value, each `path=value` replaces one node (`time.end`,
//! `walls.0.max`, `mps.collision.distance`; an enum variant's wrapper is
//! stepped through, so `walls.0.min` reaches inside `Box(...)`), and the
//! value is typed again with `serde_path_to_error` after each override, so a
//! bad override is reported by its own `--set` text, its path and the
//! allowed values.

use super::schema::Case;
use anyhow::{anyhow, bail, Context, Result};
use std::path::Path;

/// RON options: `implicit_some` lets Option fields be written without `Some(...)`.
pub(super) fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(
        ron::extensions::Extensions::IMPLICIT_SOME
            | ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES,
    )
}

/// Parses case text. `origin` names the source in messages (a path).
///
/// Errors read `origin:line:col: path: message`, e.g.
/// `tank.ron:10:26: time: unknown field `ned`; allowed fields are: end, courant, max_dt`.
pub fn parse_case(text: &str, origin: &str) -> Result<Case> {
    let mut case: Case = parse_ron(text, origin, "case")?;
    case.named = super::preset::named_in_text(text);
    Ok(case)
}

/// Parses any schema type from RON text with the messages of [`parse_case`];
/// `noun` names the document in them ("case", "study").
pub fn parse_ron<T: serde::de::DeserializeOwned>(
    text: &str,
    origin: &str,
    noun: &str,
) -> Result<T> {
    let spanned = |e: ron::error::SpannedError, path: &str| {
        let (mut line, mut col) = (e.position.line, e.position.col);
        // RON reports a missing field at the struct's end; its start (the
        // field's parent) is where to add it.
        if let ron::Error::MissingStructField { .. } = e.code {
            if let Some(at) = locate(text, path) {
                (line, col) = at;
            }
        }
        let at = format!("{origin}:{line}:{col}");
        let msg = describe_ron(&e.code, path, noun);
        if path.is_empty() {
            anyhow!("{at}: {msg}")
        } else {
            anyhow!("{at}: {path}: {msg}")
        }
    };
    let mut de = ron::Deserializer::from_str_with_options(text, ron_options())
        .map_err(|e| spanned(e, ""))?;
    match serde_path_to_error::deserialize::<_, T>(&mut de) {
        Ok(value) => {
            de.end().map_err(|e| spanned(de.span_error(e), ""))?;
            Ok(value)
        }
        Err(e) => {
            let path = dotted(e.path());
            let code = e.into_inner();
            Err(spanned(de.span_error(code), &path))
        }
    }
}

/// A serde path as `a.b.0.c`: list indices as numbers, enum variants left
/// out (the convention of `--set` paths and `FieldError` paths).
fn dotted(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for seg in path {
        let part = match seg {
            Segment::Seq { index } => index.to_string(),
            Segment::Map { key } => key.clone(),
            Segment::Enum { .. } | Segment::Unknown => continue,
        };
        if !out.is_empty() {
            out.push('.');
        }
        out.push_str(&part);
    }
    out
}

/// Rust type names in serde messages, in the words of the case file.
fn plain_types(msg: &str) -> String {
    let mut s = msg.to_string();
    for (from, to) in [
        ("expected f64", "expected a number"),
        ("expected f32", "expected a number"),
        ("expected usize", "expected a whole number >= 0"),
        ("expected u64", "expected a whole number >= 0"),
        ("expected u32", "expected a whole number >= 0"),
        ("expected u16", "expected a whole number >= 0"),
        ("expected u8", "expected a whole number >= 0"),
        ("expected i64", "expected a whole number"),
        ("expected i32", "expected a whole number"),
    ] {
        s = s.replace(from, to);
    }
    s
}

/// What an enum of the schema is, for "unknown ..." messages.
fn enum_word(outer: Option<&str>) -> &'static str {
    match outer {
        Some("WallSpec") => "wall shape",
        Some("ProbeSpec") => "probe kind",
        Some("BoxFace") => "box face",
        Some("Side") => "fluid side",
        Some("SurfaceSpec") => "block surface",
        Some("Slip") => "slip condition",
        Some("SourceTerm") => "PPE source term",
        Some("GradientModel") => "gradient model",
        Some("LinearSolver") => "linear solver",
        Some("PreconditionerKind") => "preconditioner",
        Some("MetricSpec") => "metric",
        _ => "variant",
    }
}

fn list(names: &[&str]) -> String {
    names.join(", ")
}

/// A RON error in words that name what is allowed.
fn describe_ron(code: &ron::Error, path: &str, noun: &str) -> String {
    use ron::Error as E;
    let here = if path.is_empty() {
        format!(" at the top level of the {noun}")
    } else {
        String::new()
    };
    match code {
        E::NoSuchStructField {
            expected, found, ..
        } => format!(
            "unknown field `{found}`{here}; allowed fields are: {}",
            list(expected)
        ),
        E::NoSuchEnumVariant {
            expected,
            found,
            outer,
        } => format!(
            "unknown {} `{found}`; allowed: {}",
            enum_word(outer.as_deref()),
            list(expected)
        ),
        E::MissingStructField { field, .. } => {
            format!("missing required field `{field}`{here}")
        }
        E::DuplicateStructField { field, .. } => {
            format!("field `{field}` is given more than once")
        }
        E::ExpectedFloat => "expected a number (e.g. 0.01)".into(),
        E::ExpectedInteger => "expected a whole number (e.g. 2)".into(),
        E::IntegerOutOfBounds => "the whole number is out of range (negative or too large)".into(),
        E::ExpectedBoolean => "expected true or false".into(),
        E::ExpectedString | E::ExpectedStringEnd => {
            "expected a string in double quotes (e.g. \"tank\")".into()
        }
        E::ExpectedArray => "expected a list `[...]`".into(),
        E::ExpectedArrayEnd => "expected `,` or the closing `]` of the list".into(),
        E::ExpectedStructLike => "expected `(`".into(),
        E::ExpectedStructLikeEnd => "expected `,` or the closing `)`".into(),
        E::ExpectedComma => "expected a comma".into(),
        E::ExpectedMapColon => "expected `:` after the field name".into(),
        E::Eof => "unexpected end of file (a bracket or parenthesis is not closed?)".into(),
        E::TrailingCharacters => format!("unexpected text after the end of the {noun}"),
        E::InvalidValueForType { expected, found } => {
            plain_types(&format!("expected {expected}, found {found}"))
        }
        other => plain_types(&other.to_string()),
    }
}

/// Reads a case file and applies `overrides` (each `path=value`).
pub fn load_case(path: &Path, overrides: &[String]) -> Result<(Case, String)> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read case file {}", path.display()))?;
    let origin = path.display().to_string();
    let mut case = parse_case(&text, &origin)?;
    if !overrides.is_empty() {
        case = apply_overrides(&case, overrides)?;
    }
    case.source_dir = path.parent().map(|d| d.to_path_buf());
    Ok((case, text))
}

/// Applies `path=value` overrides to a case. Each override is typed as soon
/// as it is applied, so an error names the `--set` that caused it.
pub fn apply_overrides(case: &Case, overrides: &[String]) -> Result<Case> {
    let mut tree = serde_json::to_value(case).context("internal: case is not serialisable")?;
    for item in overrides {
        let (path, value) = item
            .split_once('=')
            .ok_or_else(|| anyhow!("--set {item}: expected path=value, e.g. --set time.end=0.2"))?;
        let (path, value) = (path.trim(), value.trim());
        if path.is_empty() {
            bail!("--set {item}: the path before `=` is empty; e.g. --set time.end=0.2");
        }
        if value.is_empty() {
            bail!("--set {item}: no value after `=`; e.g. --set time.end=0.2");
        }
        let node = find_node(&mut tree, path).with_context(|| format!("--set {item}"))?;
        *node = super::override_value::parse_value(value);
        serde_path_to_error::deserialize::<_, Case>(&tree).map_err(|e| {
            let at = dotted(e.path());
            let at = if at.is_empty() { path.to_string() } else { at };
            anyhow!(
                "--set {item}: `{at}`: {}",
                plain_types(&e.inner().to_string())
            )
        })?;
    }
    let mut out = serde_path_to_error::deserialize::<_, Case>(tree)
        .map_err(|e| anyhow!("--set: `{}`: {}", dotted(e.path()), e.inner()))?;
    out.named.clone_from(&case.named);
    for item in overrides {
        let path = item.split_once('=').map_or("", |(p, _)| p.trim());
        out.named.extend(
            super::preset::named_by_override(path)
                .into_iter()
                .map(String::from),
        );
    }
    out.source_dir.clone_from(&case.source_dir);
    Ok(out)
}

/// The node at a dotted path, stepping through enum-variant wrappers
/// (`{"Box": {...}}`) when the path does not name the variant.
fn find_node<'a>(root: &'a mut serde_json::Value, path: &str) -> Result<&'a mut serde_json::Value> {
    let mut node = root;
    let mut walked = String::new();
    for seg in path.split('.') {
        if seg.is_empty() {
            bail!("empty segment in path `{path}`");
        }
        node = step_into(node, seg, &walked)?;
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(seg);
    }
    Ok(node)
}

fn step_into<'a>(
    node: &'a mut serde_json::Value,
    seg: &str,
    walked: &str,
) -> Result<&'a mut serde_json::Value> {
    use serde_json::Value as J;
    // Step through a single-key variant wrapper that the segment does not name.
    let wrapper = match &*node {
        J::Object(map) if map.len() == 1 && !map.contains_key(seg) => map
            .keys()
            .next()
            .filter(|k| k.chars().next().is_some_and(|c| c.is_uppercase()))
            .cloned(),
        _ => None,
    };
    if let Some(key) = wrapper {
        let inner = node
            .get_mut(&key)
            .ok_or_else(|| anyhow!("internal: variant `{key}` vanished"))?;
        return step_into(inner, seg, walked);
    }
    let here = if walked.is_empty() {
        "the case".to_string()
    } else {
        format!("`{walked}`")
    };
    match node {
        J::Object(map) => {
            // `walls[0]`: a list is indexed by a path segment of its own.
            if let Some((name, rest)) = seg.split_once('[') {
                if map.contains_key(name) {
                    let index = rest.trim_end_matches(']');
                    bail!("{here}: lists are indexed with a dot, not brackets: write `{name}.{index}` for `{seg}`");
                }
            }
            let keys: Vec<String> = map.keys().cloned().collect();
            map.get_mut(seg).ok_or_else(|| {
                anyhow!(
                    "{here} has no field `{seg}`; fields are: {}",
                    keys.join(", ")
                )
            })
        }
        J::Array(items) => {
            let len = items.len();
            let k: usize = seg
                .parse()
                .map_err(|_| anyhow!("{here} is a list: use an index 0..{len}, not `{seg}`"))?;
            let valid = match len {
                0 => "it is empty".to_string(),
                1 => "the only index is 0".to_string(),
                _ => format!("indices are 0..={}", len - 1),
            };
            items.get_mut(k).ok_or_else(|| {
                anyhow!("{here} has {len} entries; index {k} is out of range ({valid})")
            })
        }
        J::Null => bail!("{here} is not set (None): set the whole of it, e.g. {walked}=(...)"),
        _ => bail!("{here} is a value, not a structure: it has no field `{seg}`"),
    }
}

/// Line and column (1-based) of the field a dotted path names (`time.end`,
/// `walls.0.max`, `fluid_blocks.1`), for messages about values that parsed
/// but are invalid. A path the text does not spell out (a default) falls
/// back to its nearest written parent, and finally to the case's opening
/// parenthesis. `None` only for text with no value at all.
pub fn locate(text: &str, path: &str) -> Option<(usize, usize)> {
    let found = field_offsets(text);
    let mut path = path.trim_matches('.');
    loop {
        if let Some(&(_, at)) = found.iter().find(|(p, _)| p == path) {
            return Some(line_col(text, at));
        }
        if path.is_empty() {
            return None;
        }
        path = path.rfind('.').map_or("", |k| &path[..k]);
    }
}

/// 1-based line and column (in characters) of a byte offset.
fn line_col(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |p| p + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// Every value of a RON text with its dotted path and byte offset (a named
/// field at its name, a list entry at its first character; the root is
/// `""`). A lenient scanner: it skips comments and strings, never fails and
/// always makes progress, so it is safe on any text.
fn field_offsets(text: &str) -> Vec<(String, usize)> {
    let mut scan = Scan {
        s: text.as_bytes(),
        i: 0,
        found: Vec::new(),
        depth: 0,
    };
    scan.value("");
    scan.found
}

struct Scan<'a> {
    s: &'a [u8],
    i: usize,
    found: Vec<(String, usize)>,
    depth: usize,
}

fn join(path: &str, seg: &str) -> String {
    if path.is_empty() {
        seg.to_string()
    } else {
        format!("{path}.{seg}")
    }
}

fn is_ident_start(c: u8) -> bool {
    c.is_ascii_alphabetic() || c == b'_'
}

fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

impl Scan<'_> {
    fn peek(&self) -> Option<u8> {
        self.s.get(self.i).copied()
    }

    fn peek_at(&self, k: usize) -> Option<u8> {
        self.s.get(self.i + k).copied()
    }

    fn record(&mut self, path: &str, at: usize) {
        if !self.found.iter().any(|(p, _)| p == path) {
            self.found.push((path.to_string(), at));
        }
    }

    /// Whitespace and comments (`// ...`, nested `/* ... */`).
    fn skip_ws(&mut self) {
        loop {
            match (self.peek(), self.peek_at(1)) {
                (Some(c), _) if c.is_ascii_whitespace() => self.i += 1,
                (Some(b'/'), Some(b'/')) => {
                    while self.peek().is_some_and(|c| c != b'\n') {
                        self.i += 1;
                    }
                }
                (Some(b'/'), Some(b'*')) => {
                    self.i += 2;
                    let mut level = 1;
                    while level > 0 && self.i < self.s.len() {
                        match (self.peek(), self.peek_at(1)) {
                            (Some(b'/'), Some(b'*')) => {
                                level += 1;
                                self.i += 2;
                            }
                            (Some(b'*'), Some(b'/')) => {
                                level -= 1;
                                self.i += 2;
                            }
                            _ => self.i += 1,
                        }
                    }
                }
                _ => return,
            }
        }
    }

    /// A quoted string or char starting at `self.i` (the quote).
    fn skip_quoted(&mut self, quote: u8) {
        self.i += 1;
        while let Some(c) = self.peek() {
            self.i += 1;
            if c == b'\\' {
                self.i += 1;
            } else if c == quote {
                return;
            }
        }
    }

    /// `r"..."` / `r#"..."#` starting at the `r`.
    fn skip_raw_string(&mut self) {
        self.i += 1;
        let mut hashes = 0;
        while self.peek() == Some(b'#') {
            hashes += 1;
            self.i += 1;
        }
        if self.peek() != Some(b'"') {
            return;
        }
        self.i += 1;
        while self.i < self.s.len() {
            if self.s[self.i] == b'"'
                && self.s[self.i + 1..]
                    .iter()
                    .take(hashes)
                    .filter(|&&c| c == b'#')
                    .count()
                    == hashes
            {
                self.i += 1 + hashes;
                return;
            }
            self.i += 1;
        }
    }

    fn ident(&mut self) -> &str {
        let start = self.i;
        while self.peek().is_some_and(is_ident) {
            self.i += 1;
        }
        std::str::from_utf8(&self.s[start..self.i]).unwrap_or("")
    }

    /// At `name :` (or `"name" :` in a map): the name and the offset after
    /// the colon. Does not move.
    fn field_name(&mut self) -> Option<(String, usize)> {
        let start = self.i;
        let name = match self.peek()? {
            c if is_ident_start(c) => self.ident().to_string(),
            b'"' => {
                self.skip_quoted(b'"');
                let inner = &self.s[start + 1..self.i.saturating_sub(1).max(start + 1)];
                String::from_utf8_lossy(inner).into_owned()
            }
            _ => return None,
        };
        self.skip_ws();
        let result = (self.peek() == Some(b':') && self.peek_at(1) != Some(b':'))
            .then(|| (name, self.i + 1));
        self.i = start;
        result
    }

    fn value(&mut self, path: &str) {
        self.skip_ws();
        let start = self.i;
        let Some(c) = self.peek() else { return };
        self.record(path, start);
        if self.depth > 64 {
            self.i = self.s.len();
            return;
        }
        match c {
            b'(' | b'[' | b'{' => self.group(path, false),
            b'"' | b'\'' => self.skip_quoted(c),
            b'r' if matches!(self.peek_at(1), Some(b'"' | b'#')) => self.skip_raw_string(),
            c if is_ident_start(c) => {
                // `Name(...)`: a struct or enum variant; the name adds no
                // path segment. `true`, `None`, `Top`: a bare word.
                self.ident();
                self.skip_ws();
                if self.peek() == Some(b'(') {
                    self.group(path, true);
                }
            }
            _ => {
                // A number or anything else: up to the next delimiter.
                while self
                    .peek()
                    .is_some_and(|c| !c.is_ascii_whitespace() && !b",:()[]{}".contains(&c))
                {
                    self.i += 1;
                }
                if self.i == start {
                    self.i += 1;
                }
            }
        }
    }

    /// `( ... )`, `[ ... ]` or `{ ... }` at `self.i`: named fields get
    /// `path.name`, unnamed entries `path.index`. After a name
    /// (`Some(x)`, `Box(x)`), a lone unnamed entry is the value itself.
    fn group(&mut self, path: &str, named: bool) {
        self.depth += 1;
        self.i += 1;
        let mut index = 0;
        loop {
            self.skip_ws();
            match self.peek() {
                None => break,
                Some(b')' | b']' | b'}') => {
                    self.i += 1;
                    break;
                }
                Some(b',') => {
                    self.i += 1;
                    continue;
                }
                _ => {}
            }
            let before = self.i;
            if let Some((name, after)) = self.field_name() {
                let p = join(path, &name);
                self.record(&p, before);
                self.i = after;
                self.value(&p);
            } else if named && index == 0 {
                self.value(path);
                index += 1;
            } else {
                let p = join(path, &index.to_string());
                self.value(&p);
                index += 1;
            }
            if self.i == before {
                self.i += 1;
            }
        }
        self.depth -= 1;
    }
}

#[cfg(test)]
mod tests {
    use super::locate;

    const TEXT: &str = r#"// Comment with time: (end: 9) and spacing: 1
/* block /* nested */ spacing: 2 */
(
    dim: 2,
    title: "a string with spacing: 3 and ) ] inside",
    spacing: 0.01,
    walls: [
        Box(name: "tank", min: [0.0, 0.0], max: [1.0, 1.0], marker_spacing: 0.5),
        Polygon(points: [(0.0, 0.0), (1.0, 0.0),
            (1.0, 1.0)]),
    ],
    fluid_blocks: [
        (min: [0.0, 0.0], max: [0.5, 0.5]),
        (min: [0.5, 0.0], max: [0.6, 0.5], velocity: Some([1.0, 0.0])),
    ],
    time: (end: 1.0),
)
"#;

    #[test]
    fn locates_fields_entries_and_defaults() {
        assert_eq!(locate(TEXT, "dim"), Some((4, 5)));
        assert_eq!(
            locate(TEXT, "spacing"),
            Some((6, 5)),
            "not in comments or strings"
        );
        assert_eq!(locate(TEXT, "walls.0"), Some((8, 9)));
        assert_eq!(locate(TEXT, "walls.0.max"), Some((8, 44)));
        assert_eq!(locate(TEXT, "walls.0.marker_spacing"), Some((8, 61)));
        assert_eq!(locate(TEXT, "walls.1.points"), Some((9, 17)));
        assert_eq!(locate(TEXT, "walls.1.points.2"), Some((10, 13)));
        assert_eq!(locate(TEXT, "fluid_blocks.1"), Some((14, 9)));
        assert_eq!(locate(TEXT, "fluid_blocks.1.max"), Some((14, 27)));
        assert_eq!(locate(TEXT, "fluid_blocks.1.velocity"), Some((14, 44)));
        assert_eq!(locate(TEXT, "fluid_blocks.1.velocity.0"), Some((14, 60)));
        assert_eq!(locate(TEXT, "time.end"), Some((16, 12)));
        // Not written: the nearest written parent, then the case itself.
        assert_eq!(locate(TEXT, "time.courant"), Some((16, 5)));
        assert_eq!(locate(TEXT, "fluid_blocks.7.min"), Some((12, 5)));
        assert_eq!(locate(TEXT, "output.probes.0"), Some((3, 1)));
    }

    #[test]
    fn never_fails_on_broken_text() {
        for text in [
            "",
            "(",
            "((((",
            "[,,:",
            "(a: \"unclosed",
            "/* open",
            "r#\"x",
            ")))",
        ] {
            let _ = locate(text, "a.b");
        }
        assert_eq!(locate("", "dim"), None);
    }
}
