//! TOML files that researchers edit (scenarios, hierarchy configurations), with `--set`
//! overrides, and errors that name the file, the line and column, and the key.

use serde::de::DeserializeOwned;
use std::fmt;
use std::ops::Range;
use std::path::{Component, Path, PathBuf};
use toml_edit::{Document, Item, Table, Value};

mod locate;

/// A `--set key.path=value` override of one scenario key.
#[derive(Debug, Clone)]
pub struct Override {
    pub path: Vec<String>,
    pub raw: String,
    /// The value set; `None` removes the key (`--unset`), so its default applies.
    value: Option<Value>,
}

/// How an override that removes a key is written (`--unset KEY`), in messages and records.
const UNSET: &str = "--unset ";

impl Override {
    /// Parses `key.path=value`. The value is read as TOML (`3`, `0.5`, `true`, `[1, 2]`,
    /// `"text"`); anything that is not valid TOML is taken as a plain string. `--unset
    /// key.path` removes the key instead.
    pub fn parse(text: &str) -> Result<Self, String> {
        if let Some(key) = text.strip_prefix(UNSET) {
            return Ok(Self {
                path: key_path(key, text)?,
                raw: text.to_owned(),
                value: None,
            });
        }
        let (key, value) = text
            .split_once('=')
            .ok_or_else(|| format!("--set {text}: expected key.path=value"))?;
        let path = key_path(key, &format!("--set {text}"))?;
        let value = value.trim();
        let value = value
            .parse::<Value>()
            .unwrap_or_else(|_| Value::from(value.to_owned()));
        Ok(Self {
            path,
            raw: text.to_owned(),
            value: Some(value),
        })
    }

    /// Removes `key` (`--unset KEY`): its default applies, as if the file never set it.
    pub fn unset(key: &str) -> Result<Self, String> {
        Self::parse(&format!("{UNSET}{}", key.trim()))
    }

    pub fn key(&self) -> String {
        self.path.join(".")
    }

    fn path_str(&self) -> Vec<&str> {
        self.path.iter().map(String::as_str).collect()
    }

    /// This override with `prefix.` taken off its key, if its key lies below `prefix`
    /// (`hierarchy.bottom.rows=10` within `hierarchy` sets `bottom.rows`). It keeps the text
    /// that was typed, which errors quote.
    pub fn within(&self, prefix: &str) -> Option<Override> {
        match self.path.split_first() {
            Some((first, rest)) if first == prefix && !rest.is_empty() => Some(Override {
                path: rest.to_vec(),
                raw: self.raw.clone(),
                value: self.value.clone(),
            }),
            _ => None,
        }
    }
}

/// Where a problem is: a file position, or one of the `--set` overrides.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    File { line: usize, column: usize },
    Override(String),
    Whole,
}

/// An error in a configuration file, located as precisely as possible.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigError {
    pub file: PathBuf,
    pub origin: Origin,
    pub key: Option<String>,
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        match &self.origin {
            Origin::File { line, column } => write!(f, ":{line}:{column}")?,
            Origin::Override(raw) if raw.starts_with(UNSET) => write!(f, " (in {raw})")?,
            Origin::Override(raw) => write!(f, " (in --set {raw})")?,
            Origin::Whole => {}
        }
        if let Some(key) = &self.key {
            write!(f, ": key `{key}`")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ConfigError {}

/// A parsed TOML file with overrides applied: the text that was deserialised, and a
/// document that can locate every key in it.
#[derive(Debug, Clone)]
pub struct ConfigFile {
    pub path: PathBuf,
    /// The file's text with the overrides applied; what a run folder stores as resolved.
    pub text: String,
    /// Keeps the spans of every key, which `DocumentMut` drops.
    doc: Document<String>,
    /// The file as written, before the overrides.
    written: Document<String>,
    overrides: Vec<Override>,
}

impl ConfigFile {
    /// Reads and parses `path`, then applies the overrides. Syntax errors carry the line
    /// and column of the file.
    pub fn read(path: &Path, overrides: &[Override]) -> Result<Self, ConfigError> {
        let text = crate::input::read_text(path, "the file", crate::input::MAX_TEXT_BYTES)
            .map_err(|err| ConfigError {
                file: path.to_path_buf(),
                origin: Origin::Whole,
                key: None,
                message: err.message,
            })?;
        Self::from_text(path, &text, overrides)
    }

    pub fn from_text(path: &Path, text: &str, overrides: &[Override]) -> Result<Self, ConfigError> {
        let written = Document::parse(text.to_owned()).map_err(|err: toml_edit::TomlError| {
            let (line, column) = err.span().map_or((1, 1), |s| line_column(text, s.start));
            ConfigError {
                file: path.to_path_buf(),
                origin: Origin::File { line, column },
                key: None,
                message: format!("invalid TOML: {}", err.message().trim()),
            }
        })?;
        let mut doc = written.clone().into_mut();
        for o in overrides {
            let done = match &o.value {
                Some(value) => set(doc.as_table_mut(), &o.path, value.clone()),
                None => unset(doc.as_table_mut(), &o.path),
            };
            done.map_err(|message| ConfigError {
                file: path.to_path_buf(),
                origin: Origin::Override(o.raw.clone()),
                key: Some(o.key()),
                message,
            })?;
        }
        let resolved = if overrides.is_empty() {
            text.to_owned()
        } else {
            doc.to_string()
        };
        // Re-parse so spans refer to the resolved text.
        let doc =
            Document::parse(resolved.clone()).map_err(|err: toml_edit::TomlError| ConfigError {
                file: path.to_path_buf(),
                origin: Origin::Whole,
                key: None,
                message: format!("the overrides make invalid TOML: {}", err.message().trim()),
            })?;
        Ok(Self {
            path: path.to_path_buf(),
            text: resolved,
            doc,
            written,
            overrides: overrides.to_vec(),
        })
    }

    /// Deserialises the whole file into `T` (which should deny unknown fields).
    pub fn deserialize<T: DeserializeOwned>(&self) -> Result<T, ConfigError> {
        toml::from_str(&self.text).map_err(|err| {
            let origin = err
                .span()
                .map_or(Origin::Whole, |span| self.origin_of(span));
            ConfigError {
                file: self.path.clone(),
                origin,
                key: None,
                message: err.message().trim().to_owned(),
            }
        })
    }

    /// An error about a key that parsed but holds an invalid value.
    pub fn key_error(&self, key: &str, message: impl Into<String>) -> ConfigError {
        let path: Vec<&str> = key.split('.').collect();
        // A key the file leaves to its default is pointed at by its nearest written table.
        let origin = (1..=path.len())
            .rev()
            .find_map(|n| self.span_of(&path[..n]))
            .map_or(Origin::Whole, |span| self.origin_of(span));
        ConfigError {
            file: self.path.clone(),
            origin,
            key: Some(key.to_owned()),
            message: message.into(),
        }
    }

    /// Whether an override sets `key`.
    pub fn overridden(&self, key: &str) -> bool {
        self.overrides.iter().any(|o| o.key() == key)
    }

    /// The count the file as written (before the overrides) gives at `key`: an integer's
    /// value or an array's length; `None` if it has no such key.
    pub fn written_count(&self, key: &str) -> Option<usize> {
        let path: Vec<&str> = key.split('.').collect();
        let (_, item) = entry(&self.written, &path)?;
        match (item.as_integer(), item.as_array()) {
            (Some(n), _) => usize::try_from(n).ok(),
            (None, Some(array)) => Some(array.len()),
            (None, None) => None,
        }
    }

    /// The string value of a top-level key, if the file has one.
    pub fn top_level_str(&self, key: &str) -> Option<&str> {
        self.doc.as_table().get(key).and_then(Item::as_str)
    }

    /// Where the byte range `span` of the resolved text is, as the user wrote it: in the
    /// file as written (the overrides move its lines), or in the `--set` override that
    /// set or inserted the key or value that holds it.
    fn origin_of(&self, span: Range<usize>) -> Origin {
        if self.overrides.is_empty() {
            let (line, column) = line_column(&self.text, span.start);
            return Origin::File { line, column };
        }
        let Some(place) = locate::locate(self.doc.as_table(), span.start) else {
            return Origin::Whole;
        };
        let keys = place.leading_keys();
        // The override that set this value or a value holding it (an inline table); of two
        // that set the same key, the last, whose value stands.
        let set = self
            .overrides
            .iter()
            .rev()
            .find(|o| keys.starts_with(&o.path_str()));
        if let Some(o) = set {
            return Origin::Override(o.raw.clone());
        }
        match locate::find(self.written.as_table(), &place.path, place.part) {
            Some(written) => {
                let within = (span.start - place.span.start).min(written.len().saturating_sub(1));
                let (line, column) = line_column(self.written.raw(), written.start + within);
                Origin::File { line, column }
            }
            // Not in the file as written: a table an override inserted.
            None => self
                .overrides
                .iter()
                .find(|o| o.path_str().starts_with(&keys))
                .map_or(Origin::Whole, |o| Origin::Override(o.raw.clone())),
        }
    }

    /// The span of a key's value (of the key, for a table).
    fn span_of(&self, path: &[&str]) -> Option<Range<usize>> {
        let (key, item) = self.entry(path)?;
        item.span().or_else(|| key.span())
    }

    fn entry(&self, path: &[&str]) -> Option<(&toml_edit::Key, &Item)> {
        entry(&self.doc, path)
    }
}

/// The key and item at a dotted `path` of `doc`.
fn entry<'d>(doc: &'d Document<String>, path: &[&str]) -> Option<(&'d toml_edit::Key, &'d Item)> {
    let (last, parents) = path.split_last()?;
    let mut table: &dyn toml_edit::TableLike = doc.as_table();
    for key in parents {
        table = table.get(key)?.as_table_like()?;
    }
    table.get_key_value(last)
}

fn set(table: &mut Table, path: &[String], value: Value) -> Result<(), String> {
    let Some((last, parents)) = path.split_last() else {
        return Err("empty key".to_owned());
    };
    let mut here: &mut dyn toml_edit::TableLike = table;
    for key in parents {
        let entry = here.entry(key).or_insert(Item::Table(Table::new()));
        here = entry
            .as_table_like_mut()
            .ok_or_else(|| format!("`{key}` is a value, not a table"))?;
    }
    match here.get_mut(last) {
        // An inline table (`weights = { ... }`) is a value and may be replaced by another.
        Some(item) if item.is_table() || (item.is_inline_table() && !value.is_inline_table()) => {
            Err(format!("`{last}` is a table, not a value"))
        }
        Some(item) => {
            // Keep the original key's decoration (comments) while replacing the value.
            let decor = item.as_value().map(|v| v.decor().clone());
            let mut value = value;
            if let Some(decor) = decor {
                *value.decor_mut() = decor;
            }
            *item = Item::Value(value);
            Ok(())
        }
        None => {
            here.insert(last, Item::Value(value));
            Ok(())
        }
    }
}

/// The key path of `key` (`a.b.c`); `shown` is how errors quote what was typed.
fn key_path(key: &str, shown: &str) -> Result<Vec<String>, String> {
    let path: Vec<String> = key.trim().split('.').map(|s| s.trim().to_owned()).collect();
    if path.iter().any(String::is_empty) {
        return Err(format!(
            "{shown}: `{}` is not a key path like a.b.c",
            key.trim()
        ));
    }
    Ok(path)
}

/// Removes the key at `path`; one the file does not set is an error (a typo would
/// otherwise change nothing, silently).
fn unset(table: &mut Table, path: &[String]) -> Result<(), String> {
    let Some((last, parents)) = path.split_last() else {
        return Err("empty key".to_owned());
    };
    let mut here: &mut dyn toml_edit::TableLike = table;
    for key in parents {
        here = here
            .get_mut(key)
            .and_then(Item::as_table_like_mut)
            .ok_or_else(|| format!("the file sets no `{}`: nothing to unset", path.join(".")))?;
    }
    match here.remove(last) {
        Some(_) => Ok(()),
        None => Err(format!(
            "the file sets no `{}`: nothing to unset",
            path.join(".")
        )),
    }
}

/// 1-based line and column of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Resolves a path written in a configuration file: relative to that file's folder
/// ([`tidy`]: `scenarios/../configs/x.toml` is `configs/x.toml`).
pub fn relative_to(file: &Path, path: &str) -> PathBuf {
    let candidate = Path::new(path);
    if candidate.is_absolute() {
        candidate.to_path_buf()
    } else {
        tidy(
            &file
                .parent()
                .unwrap_or_else(|| Path::new("."))
                .join(candidate),
        )
    }
}

/// `path` with each `folder/..` taken out where `folder` is a real folder, not a symbolic
/// link (through a link, `..` is the link target's parent, which only the file system
/// knows): the same file, named as a reader expects.
pub fn tidy(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for part in path.components() {
        let removable =
            matches!(out.components().next_back(), Some(Component::Normal(_))) && !out.is_symlink();
        match part {
            Component::ParentDir if removable => {
                out.pop();
            }
            Component::CurDir if !out.as_os_str().is_empty() => {}
            other => out.push(other),
        }
    }
    if out.as_os_str().is_empty() {
        out.push(".");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Demo {
        taps: u32,
        #[serde(default)]
        noise: f64,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Scenario {
        seed: u64,
        demonstrator: Demo,
    }

    const TEXT: &str = "seed = 7\n\n[demonstrator]\n# two taps\ntaps = 2\n";

    fn read(text: &str, sets: &[&str]) -> Result<Scenario, ConfigError> {
        let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        ConfigFile::from_text(Path::new("s.toml"), text, &overrides)?.deserialize()
    }

    #[test]
    fn syntax_error_names_line_and_column() {
        let err = read("seed = 7\n[demonstrator\ntaps = 2\n", &[]).unwrap_err();
        assert_eq!(
            err.origin,
            Origin::File {
                line: 2,
                column: 14
            },
            "{err}"
        );
        assert!(
            err.to_string().starts_with("s.toml:2:14: invalid TOML"),
            "{err}"
        );
    }

    #[test]
    fn unknown_key_names_its_line() {
        let err = read("seed = 7\n[demonstrator]\ntaps = 2\ntapz = 3\n", &[]).unwrap_err();
        assert_eq!(err.origin, Origin::File { line: 4, column: 1 }, "{err}");
        assert!(err.message.contains("unknown field `tapz`"), "{err}");
    }

    #[test]
    fn override_replaces_and_inserts_values() {
        let s = read(TEXT, &["demonstrator.taps=3", "demonstrator.noise=0.25"]).unwrap();
        assert_eq!(s.demonstrator.taps, 3);
        assert_eq!(s.demonstrator.noise, 0.25);
        assert_eq!(s.seed, 7);
    }

    #[test]
    fn bad_override_is_blamed_on_the_override() {
        let err = read(TEXT, &["demonstrator.taps=many"]).unwrap_err();
        assert_eq!(
            err.origin,
            Origin::Override("demonstrator.taps=many".into()),
            "{err}"
        );
        assert!(
            err.to_string().contains("--set demonstrator.taps=many"),
            "{err}"
        );
    }

    #[test]
    fn an_unknown_key_from_an_override_is_blamed_on_the_override() {
        let err = read(TEXT, &["demonstrator.tapz=3"]).unwrap_err();
        assert_eq!(
            err.origin,
            Origin::Override("demonstrator.tapz=3".into()),
            "{err}"
        );
        assert!(err.message.contains("unknown field `tapz`"), "{err}");
    }

    /// A scenario whose `[demonstrator]` takes any keys, and whose other tables are given.
    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Loose {
        seed: u64,
        demonstrator: toml::Table,
        #[serde(default)]
        item: Vec<Element>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Element {
        a: u32,
    }

    fn loose(text: &str, sets: &[&str]) -> (ConfigFile, ConfigError) {
        let sets: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        let file = ConfigFile::from_text(Path::new("s.toml"), text, &sets).unwrap();
        let err = file.deserialize::<Loose>().unwrap_err();
        (file, err)
    }

    #[test]
    fn a_line_after_an_inserted_key_is_named_as_written() {
        // The overrides insert two lines into `[demonstrator]`; `[other]` is at lines 7-8
        // of the file as written and 9-10 of the text that is deserialised.
        let text = "seed = 7\n\n[demonstrator]\n# two taps\ntaps = 2\n\n[other]\nv = 1\n";
        let (file, err) = loose(text, &["demonstrator.noise=0.5", "demonstrator.more=0.5"]);
        assert!(file.text.contains("more = 0.5\n\n[other]"), "{}", file.text);
        assert_eq!(err.origin, Origin::File { line: 7, column: 2 }, "{err}");
        assert!(err.message.contains("unknown field `other`"), "{err}");
        assert_eq!(
            file.key_error("other.v", "bad").to_string(),
            "s.toml:8:5: key `other.v`: bad"
        );
        // A value an override lengthened moves nothing after it.
        let (file, _) = loose(text, &["seed=70000"]);
        assert_eq!(
            file.key_error("demonstrator.taps", "bad").origin,
            Origin::File { line: 5, column: 8 }
        );
    }

    #[test]
    fn a_table_an_override_inserts_is_blamed_on_the_override() {
        let err = read(TEXT, &["physics.timestep=1e9"]).unwrap_err();
        assert_eq!(
            err.origin,
            Origin::Override("physics.timestep=1e9".into()),
            "{err}"
        );
        assert!(err.message.contains("unknown field `physics`"), "{err}");
    }

    #[test]
    fn an_array_of_tables_element_is_found_as_written() {
        let text = "seed = 1\n[demonstrator]\nold = 0\n\n[[item]]\na = 1\n\n[[item]]\na = -2\n";
        let (file, err) = loose(text, &["demonstrator.new=1"]);
        assert_eq!(err.origin, Origin::File { line: 9, column: 5 }, "{err}");
        assert!(err.message.contains("-2"), "{err}");
        assert_eq!(
            file.key_error("demonstrator.new", "bad").origin,
            Origin::Override("demonstrator.new=1".into())
        );
    }

    proptest::proptest! {
        /// Whatever the overrides insert or replace, every key the file has is reported at
        /// the line and column it has as written, and every key an override set at the
        /// override.
        #[test]
        fn every_key_is_found_where_it_was_written(
            tables in proptest::collection::vec(1usize..4, 1..5),
            sets in proptest::collection::vec((0usize..5, 0usize..5, 0usize..40), 0..6),
        ) {
            let mut text = String::from("# a scenario\ntop = 1\n");
            let mut keys = vec!["top".to_owned()];
            for (t, &n) in tables.iter().enumerate() {
                text.push_str(&format!("\n[t{t}]\n"));
                for k in 0..n {
                    text.push_str(&format!("k{k} = {k}  # note\n"));
                    keys.push(format!("t{t}.k{k}"));
                }
            }
            // Each override replaces `t.k` if the file has it, or inserts it (a new key
            // `k3`, `k4`, or a new table `t4`), with a value `len` characters long.
            let sets: Vec<Override> = sets
                .iter()
                .map(|&(t, k, len)| {
                    Override::parse(&format!("t{t}.k{k}=\"{}\"", "x".repeat(len))).unwrap()
                })
                .collect();
            let plain = ConfigFile::from_text(Path::new("s.toml"), &text, &[]).unwrap();
            let file = ConfigFile::from_text(Path::new("s.toml"), &text, &sets).unwrap();
            keys.extend(sets.iter().map(Override::key));
            for key in &keys {
                let origin = file.key_error(key, "bad").origin;
                match sets.iter().rev().find(|o| o.key() == *key) {
                    Some(o) => {
                        let set = Origin::Override(o.raw.clone());
                        proptest::prop_assert_eq!(origin, set, "{}", key)
                    }
                    None => {
                        let written = plain.key_error(key, "bad").origin;
                        proptest::prop_assert_eq!(origin, written, "{}", key)
                    }
                }
            }
        }
    }

    #[test]
    fn key_error_points_at_the_value() {
        let file = ConfigFile::from_text(Path::new("s.toml"), TEXT, &[]).unwrap();
        let err = file.key_error("demonstrator.taps", "must be at least 1");
        assert_eq!(
            err.to_string(),
            "s.toml:5:8: key `demonstrator.taps`: must be at least 1"
        );
    }

    #[test]
    fn unset_removes_a_key_so_its_default_applies_and_names_one_not_set() {
        let sets = [Override::unset("demonstrator.taps").unwrap()];
        let file = ConfigFile::from_text(Path::new("s.toml"), TEXT, &sets).unwrap();
        assert!(!file.text.contains("taps = 2"), "{}", file.text);
        assert!(file.text.contains("seed = 7"), "{}", file.text);
        for missing in ["demonstrator.dwell", "nothing.here"] {
            let sets = [Override::unset(missing).unwrap()];
            let err = ConfigFile::from_text(Path::new("s.toml"), TEXT, &sets).unwrap_err();
            let text = err.to_string();
            assert!(text.contains("nothing to unset"), "{text}");
            assert!(text.contains(&format!("(in --unset {missing})")), "{text}");
        }
        // As a shard's record keeps it: the text parses back to the same override.
        let again = Override::parse(&sets[0].raw).unwrap();
        assert_eq!(again.key(), "demonstrator.taps");
        assert!(Override::unset("a..b").is_err());
    }

    #[test]
    fn an_inline_table_is_replaced_by_an_inline_table() {
        let text = "[r]\nw = { a = 1, b = 2 }\n";
        let sets = [Override::parse("r.w={ a = 3, b = 4 }").unwrap()];
        let file = ConfigFile::from_text(Path::new("s.toml"), text, &sets).unwrap();
        assert!(file.text.contains("a = 3, b = 4"), "{}", file.text);
        let scalar = [Override::parse("r.w=3").unwrap()];
        let err = ConfigFile::from_text(Path::new("s.toml"), text, &scalar).unwrap_err();
        assert!(err.message.contains("is a table"), "{err}");
    }

    #[test]
    fn an_override_below_a_prefix_loses_the_prefix_and_keeps_its_text() {
        let o = Override::parse("hierarchy.bottom.rows=10").unwrap();
        let inner = o.within("hierarchy").unwrap();
        assert_eq!(inner.key(), "bottom.rows");
        assert_eq!(inner.raw, "hierarchy.bottom.rows=10");
        assert!(
            Override::parse("hierarchy=x.toml")
                .unwrap()
                .within("hierarchy")
                .is_none()
        );
        assert!(o.within("bottom").is_none());
    }

    #[test]
    fn override_cannot_replace_a_table() {
        let overrides = [Override::parse("demonstrator=3").unwrap()];
        let err = ConfigFile::from_text(Path::new("s.toml"), TEXT, &overrides).unwrap_err();
        assert!(err.message.contains("is a table"), "{err}");
    }

    #[test]
    fn a_path_beside_a_file_is_named_without_folder_dot_dot() {
        let p = |s: &str| PathBuf::from(s);
        assert_eq!(
            relative_to(Path::new("scenarios/x.toml"), "../configs/t.toml"),
            p("configs/t.toml")
        );
        assert_eq!(tidy(Path::new("/a/b/../../c/./d")), p("/c/d"));
        assert_eq!(tidy(Path::new("../a/../../b")), p("../../b"));
        assert_eq!(tidy(Path::new("a/..")), p("."));
        assert_eq!(tidy(Path::new("./a/./b")), p("./a/b"));
        // Through a symbolic link `..` is the target's parent: kept.
        let dir = tempfile::tempdir().unwrap();
        let (real, link) = (dir.path().join("deep/real"), dir.path().join("link"));
        std::fs::create_dir_all(&real).unwrap();
        std::os::unix::fs::symlink(&real, &link).unwrap();
        assert_eq!(tidy(&link.join("../x")), link.join("../x"));
        assert_eq!(tidy(&real.join("../x")), dir.path().join("deep/x"));
    }

    #[test]
    fn malformed_override_text_is_rejected() {
        assert!(Override::parse("nothing").is_err());
        assert!(Override::parse("a..b=1").is_err());
    }
}
