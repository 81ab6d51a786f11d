//! Demonstrations as CSV, the format researchers fill from their own robots:
//! `demo, step, obs.<name>..., act.<name>..., reward`, one row per sample. The `obs.` and
//! `act.` prefixes define the channels; values are written in Rust's shortest round-trip
//! form, so a saved and reloaded set is bit-identical.

use crate::input;
use anyhow::{Context, Result, bail};
use hsome_core::readable;
use hsome_core::{Demonstration, Sample, TrainingSet};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

const OBS: &str = "obs.";
const ACT: &str = "act.";

/// Writes a training set to one CSV file; demonstration `i` gets `demo = i`.
pub fn write(path: &Path, set: &TrainingSet) -> Result<()> {
    let mut header = vec!["demo".to_owned(), "step".to_owned()];
    header.extend(set.observation_names().iter().map(|n| format!("{OBS}{n}")));
    header.extend(set.action_names().iter().map(|n| format!("{ACT}{n}")));
    header.push("reward".to_owned());
    let rows = set
        .demonstrations()
        .iter()
        .enumerate()
        .flat_map(|(d, demo)| {
            demo.samples.iter().enumerate().map(move |(t, s)| {
                let mut row = vec![d.to_string(), t.to_string()];
                row.extend(s.observation.iter().chain(&s.action).copied().map(readable));
                row.push(readable(s.reward));
                row
            })
        });
    crate::output::write_csv(path, &header, rows)
}

/// Reads a CSV file, or every `*.csv` file of a folder (in name order), as one training set.
pub fn read(path: &Path) -> Result<TrainingSet> {
    let files = csv_files(path)?;
    let mut names: Option<(Vec<String>, Vec<String>, PathBuf)> = None;
    let mut demos = Vec::new();
    for file in &files {
        let table = read_file(file)?;
        match &names {
            None => {
                names = Some((
                    table.obs_names.clone(),
                    table.act_names.clone(),
                    file.clone(),
                ))
            }
            Some((obs, act, first)) if *obs != table.obs_names || *act != table.act_names => bail!(
                "{}: its obs./act. columns differ from those of {}",
                file.display(),
                first.display()
            ),
            Some(_) => {}
        }
        demos.extend(table.demos);
    }
    let Some((obs, act, _)) = names else {
        bail!("{}: no CSV files", path.display())
    };
    TrainingSet::new(obs, act, demos).with_context(|| format!("{}", path.display()))
}

/// Reads the `obs.<name>` columns of a CSV in the order of `names`; other columns are ignored.
/// One row of `hsome recall`'s input: its episode (the `demo` column, when the file has
/// one) and the model's observation values.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservationRow {
    pub episode: Option<String>,
    pub values: Vec<f64>,
}

pub fn read_observations(path: &Path, names: &[String]) -> Result<Vec<ObservationRow>> {
    let mut reader = open(path)?;
    let header = reader
        .headers()
        .with_context(|| format!("{}: reading the header", path.display()))?
        .clone();
    // Each column looked up once by name: linear in the header, however wide.
    let mut by_name: HashMap<&str, usize> = HashMap::with_capacity(header.len());
    for (i, h) in header.iter().enumerate() {
        by_name.entry(h.trim()).or_insert(i);
    }
    let columns: Vec<usize> = names
        .iter()
        .map(|n| {
            let want = format!("{OBS}{n}");
            by_name.get(want.as_str()).copied().with_context(|| {
                format!(
                    "{}: missing column `{want}` (the model observes {})",
                    path.display(),
                    list(names)
                )
            })
        })
        .collect::<Result<_>>()?;
    let demo = header.iter().position(|h| h.trim() == "demo");
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.with_context(|| format!("{}: malformed CSV", path.display()))?;
        let line = line_of(&record);
        let values = columns
            .iter()
            .map(|&c| number(path, line, &header[c], record.get(c).unwrap_or("")))
            .collect::<Result<_>>()?;
        let episode = demo.map(|c| record.get(c).unwrap_or("").trim().to_owned());
        rows.push(ObservationRow { episode, values });
    }
    if rows.is_empty() {
        bail!("{}: no observation rows", path.display());
    }
    Ok(rows)
}

struct Table {
    obs_names: Vec<String>,
    act_names: Vec<String>,
    demos: Vec<Demonstration>,
}

fn read_file(path: &Path) -> Result<Table> {
    read_table(path, open(path)?)
}

/// Reads CSV text as one training set, as if it were the file `path`.
#[cfg(test)]
pub(crate) fn parse(path: &Path, text: &str) -> Result<TrainingSet> {
    let reader = reader_builder().from_reader(std::io::Cursor::new(text.as_bytes().to_vec()));
    let table = read_table(path, reader)?;
    TrainingSet::new(table.obs_names, table.act_names, table.demos)
        .with_context(|| format!("{}", path.display()))
}

fn read_table<R: std::io::Read>(path: &Path, mut reader: csv::Reader<R>) -> Result<Table> {
    let header = reader
        .headers()
        .with_context(|| format!("{}: reading the header", path.display()))?
        .clone();
    let find = |name: &str| -> Result<usize> {
        header
            .iter()
            .position(|h| h.trim() == name)
            .with_context(|| format!("{}: line 1: missing column `{name}`", path.display()))
    };
    let demo_col = find("demo")?;
    let step_col = find("step")?;
    let reward_col = find("reward")?;
    let prefixed = |prefix: &str| -> Vec<(usize, String)> {
        header
            .iter()
            .enumerate()
            .filter_map(|(i, h)| h.trim().strip_prefix(prefix).map(|n| (i, n.to_owned())))
            .collect()
    };
    let obs = prefixed(OBS);
    let act = prefixed(ACT);
    if obs.is_empty() {
        bail!("{}: line 1: no `obs.<name>` column", path.display());
    }
    if act.is_empty() {
        bail!("{}: line 1: no `act.<name>` column", path.display());
    }

    let mut demos: Vec<(String, Demonstration)> = Vec::new();
    // Where each demonstration's id sits in `demos`: a row finds its own in constant time.
    let mut index_of: HashMap<String, usize> = HashMap::new();
    for record in reader.records() {
        let record = record.with_context(|| format!("{}: malformed CSV", path.display()))?;
        let line = line_of(&record);
        let field = |c: usize| record.get(c).unwrap_or("").trim();
        let id = field(demo_col).to_owned();
        if id.is_empty() {
            bail!("{}: line {line}: column `demo` is empty", path.display());
        }
        let step: usize = field(step_col).parse().map_err(|_| {
            anyhow::anyhow!(
                "{}: line {line}: column `step`: `{}` is not a step number (0, 1, 2, ...)",
                path.display(),
                field(step_col)
            )
        })?;
        let values = |cols: &[(usize, String)]| -> Result<Vec<f64>> {
            cols.iter()
                .map(|(c, _)| number(path, line, &header[*c], field(*c)))
                .collect()
        };
        let sample = Sample {
            observation: values(&obs)?,
            action: values(&act)?,
            reward: number(path, line, "reward", field(reward_col))?,
        };
        let index = *index_of.entry(id.clone()).or_insert_with(|| {
            demos.push((id.clone(), Demonstration::default()));
            demos.len() - 1
        });
        let demo = &mut demos[index].1;
        if step != demo.len() {
            bail!(
                "{}: line {line}: demo `{id}` has step {step} where step {} was expected \
                 (steps of a demonstration count 0, 1, 2, ... in order)",
                path.display(),
                demo.len()
            );
        }
        demo.samples.push(sample);
    }
    Ok(Table {
        obs_names: obs.into_iter().map(|(_, n)| n).collect(),
        act_names: act.into_iter().map(|(_, n)| n).collect(),
        demos: demos.into_iter().map(|(_, d)| d).collect(),
    })
}

fn reader_builder() -> csv::ReaderBuilder {
    let mut builder = csv::ReaderBuilder::new();
    builder.trim(csv::Trim::All);
    builder
}

fn open(path: &Path) -> Result<csv::Reader<std::fs::File>> {
    input::check_file(path, "a CSV file", input::MAX_DATA_BYTES)?;
    reader_builder()
        .from_path(path)
        .with_context(|| format!("cannot read {}", path.display()))
}

fn csv_files(path: &Path) -> Result<Vec<PathBuf>> {
    if !path.is_dir() {
        input::check_file(path, "the demonstrations", input::MAX_DATA_BYTES)?;
        return Ok(vec![path.to_path_buf()]);
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(path)
        .with_context(|| format!("listing {}", path.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    files.sort();
    for file in &files {
        input::check_file(file, "a demonstrations file", input::MAX_DATA_BYTES)?;
    }
    if files.is_empty() {
        bail!("{}: the folder holds no .csv file", path.display());
    }
    Ok(files)
}

/// Largest magnitude a value may have. Each channel is scaled by its range, and a range
/// near `f64::MAX` (1e308 and -1e308 in one column) overflows; no sensor reads beyond this,
/// so a larger value is a typo or a unit error, refused where it is.
pub const MAX_MAGNITUDE: f64 = 1e12;

fn number(path: &Path, line: u64, column: &str, text: &str) -> Result<f64> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v.abs() <= MAX_MAGNITUDE => Ok(v),
        Ok(v) if v.is_finite() => bail!(
            "{}: line {line}: column `{column}`: {v:e} is beyond the ±{MAX_MAGNITUDE:e} a value may have",
            path.display()
        ),
        Ok(_) if is_written_non_finite(text) => bail!(
            "{}: line {line}: column `{column}`: {} is not a finite number",
            path.display(),
            text.trim()
        ),
        // Digits enough to overflow parse as infinity: say what the file holds.
        Ok(_) => bail!(
            "{}: line {line}: column `{column}`: `{}` is beyond the ±{MAX_MAGNITUDE:e} a value \
             may have",
            path.display(),
            shown(text)
        ),
        Err(_) => bail!(
            "{}: line {line}: column `{column}`: `{}` is not a number",
            path.display(),
            shown(text)
        ),
    }
}

/// Whether `text` spells a NaN or an infinity, rather than overflowing digits.
fn is_written_non_finite(text: &str) -> bool {
    let t = text
        .trim()
        .trim_start_matches(['+', '-'])
        .to_ascii_lowercase();
    matches!(t.as_str(), "nan" | "inf" | "infinity")
}

/// A cell as an error shows it: whole when short, else its start and its length.
fn shown(text: &str) -> String {
    const SHOWN: usize = 24;
    let text = text.trim();
    match text.char_indices().nth(SHOWN) {
        Some((cut, _)) => format!("{}... ({} characters)", &text[..cut], text.chars().count()),
        None => text.to_owned(),
    }
}

fn line_of(record: &csv::StringRecord) -> u64 {
    record.position().map_or(0, csv::Position::line)
}

fn list(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("`{OBS}{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set() -> TrainingSet {
        let demo = |o: &[f64], a: &[f64]| {
            Demonstration::with_final_reward(
                o.iter().map(|&x| vec![x, x / 3.0]).collect(),
                a.iter().map(|&x| vec![x]).collect(),
            )
            .unwrap()
        };
        TrainingSet::new(
            vec!["x".into(), "third".into()],
            vec!["dx".into()],
            vec![
                demo(&[0.0, 1.0, 2.0], &[1.0, 1.0, 0.0]),
                demo(&[0.1, 1e-17, -3.5], &[0.5, -0.25, 0.0]),
            ],
        )
        .unwrap()
    }

    #[test]
    fn round_trip_is_exact() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("demos.csv");
        write(&path, &set()).unwrap();
        assert_eq!(read(&path).unwrap(), set());
    }

    #[test]
    fn a_folder_loads_as_one_set() {
        let tmp = tempfile::tempdir().unwrap();
        write(&tmp.path().join("a.csv"), &set()).unwrap();
        write(&tmp.path().join("b.csv"), &set()).unwrap();
        assert_eq!(read(tmp.path()).unwrap().demonstrations().len(), 4);
    }

    fn error_of(text: &str) -> String {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("bad.csv");
        std::fs::write(&path, text).unwrap();
        format!("{:#}", read(&path).unwrap_err())
    }

    #[test]
    fn missing_column_is_named() {
        let err = error_of("demo,step,obs.x,act.dx\n0,0,1,1\n");
        assert!(
            err.contains("bad.csv: line 1: missing column `reward`"),
            "{err}"
        );
    }

    #[test]
    fn non_finite_value_names_line_and_column() {
        let err = error_of("demo,step,obs.x,act.dx,reward\n0,0,1,1,0\n0,1,NaN,1,1\n");
        assert!(
            err.contains("bad.csv: line 3: column `obs.x`: NaN is not a finite number"),
            "{err}"
        );
    }

    #[test]
    fn digits_that_overflow_are_shown_as_the_file_holds_them() {
        let huge = "9".repeat(400);
        let err = error_of(&format!("demo,step,obs.x,act.dx,reward\n0,0,{huge},1,0\n"));
        assert!(
            err.contains("`999999999999999999999999... (400 characters)` is beyond"),
            "{err}"
        );
        assert!(!err.contains("inf"), "{err}");
    }

    #[test]
    fn a_table_of_many_columns_and_demonstrations_reads_in_linear_time() {
        // 200,000 channels, and 100,000 one-sample demonstrations: comparing each name (or
        // id) with all before it would take minutes here.
        let width = 200_000;
        let mut text = String::from("demo,step,reward,act.a");
        for i in 0..width {
            text.push_str(&format!(",obs.c{i}"));
        }
        text.push('\n');
        for row in 0..3 {
            text.push_str(&format!("{row},0,1,0"));
            text.push_str(&",0.5".repeat(width));
            text.push('\n');
        }
        let set = parse(Path::new("wide.csv"), &text).unwrap();
        assert_eq!(set.observation_names().len(), width);
        assert_eq!(set.demonstrations().len(), 3);
        let demos = 100_000;
        let mut long = String::from("demo,step,obs.x,act.a,reward\n");
        for d in 0..demos {
            long.push_str(&format!("{d},0,1,0,1\n"));
        }
        let set = parse(Path::new("long.csv"), &long).unwrap();
        assert_eq!(set.demonstrations().len(), demos);
        let dup = "demo,step,reward,act.a,obs.x,obs.y,obs.x\n0,0,1,0,1,1,1\n";
        let err = format!("{:#}", parse(Path::new("dup.csv"), dup).unwrap_err());
        assert!(err.contains("`x` is used twice"), "{err}");
    }

    #[test]
    fn malformed_number_names_line_and_column() {
        let err = error_of("demo,step,obs.x,act.dx,reward\n0,0,one,1,0\n");
        assert!(
            err.contains("line 2: column `obs.x`: `one` is not a number"),
            "{err}"
        );
    }

    #[test]
    fn steps_must_count_up() {
        let err = error_of("demo,step,obs.x,act.dx,reward\n0,0,1,1,0\n0,2,1,1,1\n");
        assert!(
            err.contains("line 3: demo `0` has step 2 where step 1 was expected"),
            "{err}"
        );
    }

    #[test]
    fn observations_are_read_by_name() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("o.csv");
        std::fs::write(&path, "t,obs.b,obs.a\n0,2,1\n1,4,3\n").unwrap();
        let rows = read_observations(&path, &["a".into(), "b".into()]).unwrap();
        let values: Vec<Vec<f64>> = rows.iter().map(|r| r.values.clone()).collect();
        assert_eq!(values, vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
        assert!(rows.iter().all(|r| r.episode.is_none()));
        let err = read_observations(&path, &["c".into()])
            .unwrap_err()
            .to_string();
        assert!(err.contains("missing column `obs.c`"), "{err}");
    }
}
