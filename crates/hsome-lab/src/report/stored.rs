//! A run folder's files read back: the figures and `hsome compare` draw on what the folder
//! stores, never on a run's memory, so a folder redraws the same figures later.

use anyhow::{Context, Result};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A CSV file with a header, its cells kept as text until a column is asked for.
#[derive(Debug)]
pub(crate) struct Table {
    path: PathBuf,
    header: Vec<String>,
    rows: Vec<csv::StringRecord>,
}

impl Table {
    pub(crate) fn read(path: &Path) -> Result<Table> {
        crate::input::check_file(path, "a run folder's table", crate::input::MAX_DATA_BYTES)?;
        let mut reader = csv::Reader::from_path(path)
            .with_context(|| format!("{}: cannot read", path.display()))?;
        let header = reader
            .headers()
            .with_context(|| format!("{}: no header line", path.display()))?
            .iter()
            .map(str::to_owned)
            .collect();
        let rows = reader
            .records()
            .collect::<Result<Vec<_>, _>>()
            .with_context(|| format!("{}: not a CSV table", path.display()))?;
        Ok(Table {
            path: path.to_owned(),
            header,
            rows,
        })
    }

    /// Column `name` as text.
    pub(crate) fn text_column(&self, name: &str) -> Result<Vec<&str>> {
        let k = self.index(name)?;
        Ok(self.rows.iter().map(|r| r.get(k).unwrap_or("")).collect())
    }

    fn index(&self, name: &str) -> Result<usize> {
        self.header.iter().position(|h| h == name).with_context(|| {
            format!(
                "{}: no column `{name}` (expected a run folder's file as docs/formats.md \
                 describes it)",
                self.path.display()
            )
        })
    }

    /// Column `name` as numbers; an empty cell is NaN (a value the trace did not have).
    pub(crate) fn column(&self, name: &str) -> Result<Vec<f64>> {
        let k = self.index(name)?;
        self.rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let cell = r.get(k).unwrap_or("");
                if cell.is_empty() {
                    return Ok(f64::NAN);
                }
                cell.parse().with_context(|| {
                    format!(
                        "{}: line {}: column {name}: `{cell}` is not a number",
                        self.path.display(),
                        i + 2
                    )
                })
            })
            .collect()
    }
}

/// The parsed JSON file `name` of `folder`.
pub(crate) fn json(folder: &Path, name: &str) -> Result<Value> {
    let path = folder.join(name);
    let text = crate::input::read_text(&path, "a run folder's file", crate::input::MAX_TEXT_BYTES)?;
    serde_json::from_str(&text).with_context(|| format!("{}: not valid JSON", path.display()))
}

/// The run folder's `summary.json`, read as its kind's type `T`.
pub(crate) fn summary<T: serde::de::DeserializeOwned>(folder: &Path) -> Result<T> {
    let path = folder.join("summary.json");
    let text = crate::input::read_text(&path, "a run's summary", crate::input::MAX_TEXT_BYTES)?;
    serde_json::from_str(&text).with_context(|| {
        format!(
            "{}: not the summary an `hsome experiment` run writes",
            path.display()
        )
    })
}

/// Reads a number that JSON stored as `null`: serde_json writes a NaN or an infinity so, and
/// a measure of a trial that had nothing to measure is NaN.
pub(crate) fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(<Option<f64> as serde::Deserialize>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// [`nan_if_null`] for each number of a list.
pub(crate) fn nans_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v = <Vec<Option<f64>> as serde::Deserialize>::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// `value[key]` as a number, or an error naming the file and key.
pub(crate) fn number(value: &Value, key: &str, file: &str) -> Result<f64> {
    value[key]
        .as_f64()
        .with_context(|| format!("{file}: `{key}` is not a number"))
}

/// `value[key]` as an array, or an error naming the file and key.
pub(crate) fn array<'a>(value: &'a Value, key: &str, file: &str) -> Result<&'a [Value]> {
    value[key]
        .as_array()
        .map(Vec::as_slice)
        .with_context(|| format!("{file}: `{key}` is not a list"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_read_by_name_and_errors_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        std::fs::write(&path, "time,node\n0,3\n0.02,\n0.04,x\n").unwrap();
        let t = Table::read(&path).unwrap();
        assert_eq!(t.column("time").unwrap(), vec![0.0, 0.02, 0.04]);
        let err = format!("{:#}", t.column("node").unwrap_err());
        assert!(err.contains("t.csv: line 4: column node"), "{err}");
        let err = format!("{:#}", t.column("hm").unwrap_err());
        assert!(err.contains("no column `hm`"), "{err}");
        let err = format!("{:#}", json(dir.path(), "summary.json").unwrap_err());
        assert!(
            err.contains("summary.json: a run folder's file: no such file"),
            "{err}"
        );
    }
}
