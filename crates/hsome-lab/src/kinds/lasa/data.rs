//! The LASA handwriting dataset as this project reads it: one MAT file per shape, holding
//! `demos`, a cell array of structs with `pos` (2 x N positions), `vel`, `acc`, `t` and the
//! demonstration's own sampling period `dt`. Read with `matrw` (MAT v5, compressed
//! elements); only `pos` and `dt` are used: `vel` is the forward difference of `pos`, which
//! the task takes itself so that every method sees the same numbers.

use anyhow::{Context, Result, bail};
use std::path::Path;

/// The 26 single-pattern shapes, in the dataset's own spelling, sorted case-insensitively.
pub(crate) const SINGLE_SHAPES: [&str; 26] = [
    "Angle",
    "BendedLine",
    "CShape",
    "DoubleBendedLine",
    "GShape",
    "heee",
    "JShape",
    "JShape_2",
    "Khamesh",
    "Leaf_1",
    "Leaf_2",
    "Line",
    "LShape",
    "NShape",
    "PShape",
    "RShape",
    "Saeghe",
    "Sharpc",
    "Sine",
    "Snake",
    "Spoon",
    "Sshape",
    "Trapezoid",
    "Worm",
    "WShape",
    "Zshape",
];

/// The four shapes whose demonstrations follow two or more patterns.
pub(crate) const MULTI_MODELS: [&str; 4] = [
    "Multi_Models_1",
    "Multi_Models_2",
    "Multi_Models_3",
    "Multi_Models_4",
];

/// Largest MAT file read (the dataset's are about 0.36 MB).
const MAX_MAT_BYTES: u64 = 64 << 20;
/// Most samples in one demonstration (the dataset's have 1000).
pub(crate) const MAX_SAMPLES: usize = 100_000;
/// Most demonstrations of one shape (the dataset's have 7).
pub(crate) const MAX_DEMOS: usize = 100;
/// Largest coordinate, in the data's units (the dataset's stay within 50).
const MAX_COORDINATE: f64 = 1e6;

/// One demonstration: its positions, oldest first, sampled every `dt` seconds.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Recorded {
    pub dt: f64,
    pub positions: Vec<[f64; 2]>,
}

/// One shape: its name and demonstrations.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Shape {
    pub name: String,
    pub demos: Vec<Recorded>,
}

/// Whether `name` is one of the dataset's 30 shapes.
pub(crate) fn is_shape(name: &str) -> bool {
    SINGLE_SHAPES.contains(&name) || MULTI_MODELS.contains(&name)
}

/// Reads shape `name` from `folder/<name>.mat`, `dt` bounded by `dt_range` s.
pub(crate) fn read_shape(folder: &Path, name: &str, dt_range: (f64, f64)) -> Result<Shape> {
    let path = folder.join(format!("{name}.mat"));
    let bytes = crate::input::read_bytes(&path, "a LASA shape", MAX_MAT_BYTES)?;
    let demos = parse(&bytes, dt_range).with_context(|| format!("{}", path.display()))?;
    Ok(Shape {
        name: name.to_owned(),
        demos,
    })
}

/// The demonstrations of one MAT file's bytes.
fn parse(bytes: &[u8], (dt_lo, dt_hi): (f64, f64)) -> Result<Vec<Recorded>> {
    // A MAT v5 file opens with 116 bytes of text naming it.
    if !bytes.starts_with(b"MATLAB 5.0 MAT-file") {
        bail!("not a MAT v5 file (it does not begin \"MATLAB 5.0 MAT-file\")");
    }
    // The parser is a library's; a file it chokes on is an error here, not a crash.
    let parsed = std::panic::catch_unwind(|| matrw::load_matfile_from_u8(bytes));
    let mat = match parsed {
        Ok(Ok(mat)) => mat,
        Ok(Err(e)) => bail!("not a MAT file matrw can read: {e:?}"),
        Err(_) => bail!("not a MAT file matrw can read (its parser failed on it)"),
    };
    let demos = &mat["demos"];
    let count = match demos {
        matrw::MatVariable::CellArray(_) => demos.dim().iter().product::<usize>(),
        matrw::MatVariable::Null => bail!("holds no variable `demos`"),
        _ => bail!("`demos` is not a cell array of demonstrations"),
    };
    if !(2..=MAX_DEMOS).contains(&count) {
        bail!("`demos` holds {count} demonstrations, expected 2 to {MAX_DEMOS}");
    }
    (0..count)
        .map(|k| {
            let demo = &demos[k];
            let where_ = |field: &str| format!("`demos{{{}}}.{field}`", k + 1);
            let dt = demo["dt"]
                .to_f64()
                .with_context(|| format!("{} is not a number", where_("dt")))?;
            if !(dt.is_finite() && (dt_lo..=dt_hi).contains(&dt)) {
                bail!(
                    "{} is {dt} s, expected {dt_lo} to {dt_hi} s (the world steps once a sample)",
                    where_("dt")
                );
            }
            let pos = &demo["pos"];
            let dim = pos.dim();
            let samples = match dim[..] {
                [2, n] => n,
                _ => bail!("{} is {dim:?}, expected 2 x N", where_("pos")),
            };
            if !(2..=MAX_SAMPLES).contains(&samples) {
                bail!(
                    "{} has {samples} samples, expected 2 to {MAX_SAMPLES}",
                    where_("pos")
                );
            }
            let values = pos
                .to_vec_f64()
                .with_context(|| format!("{} is not an array of numbers", where_("pos")))?;
            if let Some(bad) = values
                .iter()
                .position(|v| !(v.is_finite() && v.abs() <= MAX_COORDINATE))
            {
                bail!(
                    "{} sample {}: {} is not a finite coordinate within ±{MAX_COORDINATE}",
                    where_("pos"),
                    bad / 2 + 1,
                    values[bad]
                );
            }
            // Column-major: x0, y0, x1, y1, ...
            let positions = values.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
            Ok(Recorded { dt, positions })
        })
        .collect()
}

/// `shapes` as a CSV file: shape, demo, sample, time, x, y.
pub(crate) fn write_csv(path: &Path, shapes: &[Shape]) -> Result<()> {
    let header = ["shape", "demo", "sample", "time", "x", "y"].map(String::from);
    let rows = shapes.iter().flat_map(|shape| {
        shape.demos.iter().enumerate().flat_map(move |(k, d)| {
            d.positions.iter().enumerate().map(move |(t, p)| {
                vec![
                    shape.name.clone(),
                    k.to_string(),
                    t.to_string(),
                    format!("{}", t as f64 * d.dt),
                    p[0].to_string(),
                    p[1].to_string(),
                ]
            })
        })
    });
    crate::report::write_csv(path, &header, rows)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// Where `cargo xtask setup` unpacks the dataset.
    pub(crate) fn dataset() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/lasa/0.1.1/DataSet")
    }

    const DT: (f64, f64) = (1e-5, 0.1);

    #[test]
    fn every_shape_has_seven_demonstrations_of_1000_samples_ending_at_the_goal() {
        for name in SINGLE_SHAPES.iter().chain(&MULTI_MODELS) {
            let shape = read_shape(&dataset(), name, DT).unwrap();
            assert_eq!(shape.demos.len(), 7, "{name}");
            for d in &shape.demos {
                assert_eq!(d.positions.len(), 1000, "{name}");
                assert_eq!(d.positions[999], [0.0, 0.0], "{name}");
                assert!(d.dt > 0.001 && d.dt < 0.01, "{name}: {}", d.dt);
                let far = d
                    .positions
                    .iter()
                    .map(|p| p[0].hypot(p[1]))
                    .fold(0.0, f64::max);
                assert!(far > 10.0 && far < 75.0, "{name}: {far}");
            }
        }
    }

    #[test]
    fn the_reader_gives_the_files_own_numbers() {
        // Angle's first demonstration, as SciPy's loadmat reads it.
        let angle = read_shape(&dataset(), "Angle", DT).unwrap();
        let d = &angle.demos[0];
        assert_eq!(d.positions[0], [-43.79310344827582, -3.10344827586205]);
        assert_eq!(d.positions[1][1], -3.1027849929678837);
        assert_eq!(d.dt, 0.00245392731147104);
    }

    #[test]
    fn a_file_that_is_not_a_lasa_shape_is_refused_by_name() {
        let tmp = tempfile::tempdir().unwrap();
        let err = |bytes: &[u8]| {
            std::fs::write(tmp.path().join("Bad.mat"), bytes).unwrap();
            format!("{:#}", read_shape(tmp.path(), "Bad", DT).unwrap_err())
        };
        let e = err(b"hello");
        assert!(
            e.contains("Bad.mat") && e.contains("not a MAT v5 file"),
            "{e}"
        );
        let mut header = b"MATLAB 5.0 MAT-file, forged".to_vec();
        header.resize(200, b' ');
        let e = err(&header);
        assert!(e.contains("not a MAT file matrw can read"), "{e}");
        let e = format!("{:#}", read_shape(tmp.path(), "Missing", DT).unwrap_err());
        assert!(
            e.contains("Missing.mat") && e.contains("no such file"),
            "{e}"
        );
        // A real shape with a step the world refuses.
        let e = format!(
            "{:#}",
            read_shape(&dataset(), "Angle", (0.01, 0.1)).unwrap_err()
        );
        assert!(e.contains("`demos{1}.dt` is 0.00245"), "{e}");
    }
}
