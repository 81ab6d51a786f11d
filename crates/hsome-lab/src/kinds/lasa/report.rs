//! What a LASA run writes: the scenario as run, the dataset's demonstrations as read
//! (`data.csv`), every method's reproduction of every fold (`trajectories.csv`) and its
//! scores (`folds.csv`), the bottom maps' diagnostics, `summary.json`, `timing.json`,
//! `report.md` and the figures: the classic LASA sheet per method and the scores' spread.

use anyhow::{Context, Result, bail};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use super::plan::LasaPlan;
use super::runner::LasaRun;
use super::summary::{LasaSummary, Means};
use super::task;
use crate::plan::{Plan, ScaledFrom};
use crate::plots::{Figure, Line, Marker, Panel, Shape, colour};
use crate::report::stored::{self, Table};
use crate::report::{
    Drawn, Written, save_report_figures, som_figure, write_csv, write_scenario, write_som,
};
use crate::run_folder::RunFolder;
use crate::stats::Share;

/// Methods in the order tables and figures show them, with their names there and colours.
const METHODS: [(&str, &str, usize); 5] = [
    ("hsome", "HSOME", colour::REPRODUCTION),
    ("dmp", "DMP", colour::HIGHLIGHT),
    ("promp", "ProMP", colour::ORANGE),
    ("gmr", "GMR", colour::PURPLE),
    ("mean", "mean of the training demonstrations", colour::GREY),
];

/// A method's name on an axis.
fn short(method: &str) -> &str {
    if method == "mean" {
        "mean"
    } else {
        label(method)
    }
}

fn label(method: &str) -> &str {
    METHODS
        .iter()
        .find(|(m, _, _)| *m == method)
        .map_or(method, |(_, l, _)| l)
}

fn colour_of(method: &str) -> usize {
    METHODS
        .iter()
        .find(|(m, _, _)| *m == method)
        .map_or(colour::BLACK, |(_, _, c)| *c)
}

/// The methods of `names` in [`METHODS`]'s order, then any others.
fn ordered<'a>(names: impl Iterator<Item = &'a String>) -> Vec<&'a String> {
    let mut names: Vec<&String> = names.collect();
    let rank = |m: &str| {
        METHODS
            .iter()
            .position(|(n, _, _)| *n == m)
            .unwrap_or(METHODS.len())
    };
    names.sort_by_key(|m| (rank(m), (*m).clone()));
    names
}

pub(crate) fn write(
    folder: &RunFolder,
    plan: &Plan<LasaPlan>,
    run: &LasaRun,
    threads: usize,
) -> Result<Written> {
    let s = &plan.experiment;
    write_scenario(folder, plan, &[("data.folder", &s.data)])?;
    // The dataset's demonstrations of the run's shapes, as read.
    super::data::write_csv(&folder.path("data.csv"), &run.shapes)?;
    write_trajectories(folder, run)?;
    write_folds(folder, plan, run)?;
    let maps: Vec<(String, hsome_core::MapDiagnostics)> = run
        .folds
        .iter()
        .filter_map(|f| {
            f.diagnostics
                .clone()
                .map(|d| (format!("{} fold {}", f.shape, f.fold), d))
        })
        .collect();
    write_som(folder, &maps)?;
    let summary = LasaSummary::of(plan, &run.folds);
    folder.write(
        "summary.json",
        serde_json::to_string_pretty(&summary)? + "\n",
    )?;
    let times = method_times(run);
    write_timing(folder, run, &times, threads)?;
    let here = folder.path("");
    let (figures_md, _) = save_report_figures(&here, &figures(&here)?)?;
    let table = table(&summary, plan.scaled_from.as_ref());
    let report = report(
        plan,
        &summary,
        &table,
        &timing_markdown(&times, run, threads),
        &figures_md,
    );
    folder.write("report.md", report)?;
    Ok(Written {
        table,
        criteria_met: summary.criteria_met,
    })
}

fn write_trajectories(folder: &RunFolder, run: &LasaRun) -> Result<()> {
    let header = ["method", "shape", "fold", "sample", "x", "y"].map(String::from);
    let rows = run.folds.iter().flat_map(|f| {
        f.methods.iter().flat_map(move |m| {
            m.path.iter().enumerate().map(move |(t, p)| {
                vec![
                    m.method.clone(),
                    f.shape.clone(),
                    f.fold.to_string(),
                    t.to_string(),
                    p[0].to_string(),
                    p[1].to_string(),
                ]
            })
        })
    });
    write_csv(&folder.path("trajectories.csv"), &header, rows)
}

fn write_folds(folder: &RunFolder, plan: &Plan<LasaPlan>, run: &LasaRun) -> Result<()> {
    let header = [
        "shape",
        "fold",
        "role",
        "method",
        "start_x",
        "start_y",
        "rmse",
        "dtw",
        "sea",
        "goal_error",
        "reached",
    ]
    .map(String::from);
    let rows = run.folds.iter().flat_map(|f| {
        let role = if plan.experiment.choosing.contains(&f.shape) {
            "choosing"
        } else {
            "judging"
        };
        f.methods.iter().map(move |m| {
            let s = m.scores;
            vec![
                f.shape.clone(),
                f.fold.to_string(),
                role.to_owned(),
                m.method.clone(),
                f.start[0].to_string(),
                f.start[1].to_string(),
                s.rmse.to_string(),
                s.dtw.to_string(),
                s.sea.to_string(),
                s.goal_error.to_string(),
                u8::from(s.reached).to_string(),
            ]
        })
    });
    write_csv(&folder.path("folds.csv"), &header, rows)
}

/// A method's mean wall times per fold, s.
#[derive(Debug, Clone, Copy, Serialize)]
struct Times {
    fit_s: f64,
    reproduce_s: f64,
}

fn method_times(run: &LasaRun) -> BTreeMap<String, Times> {
    let mut sums: BTreeMap<String, (f64, f64, usize)> = BTreeMap::new();
    for m in run.folds.iter().flat_map(|f| &f.methods) {
        let e = sums.entry(m.method.clone()).or_default();
        e.0 += m.fit_s;
        e.1 += m.reproduce_s;
        e.2 += 1;
    }
    sums.into_iter()
        .map(|(name, (fit, reproduce, n))| {
            let n = n.max(1) as f64;
            (
                name,
                Times {
                    fit_s: fit / n,
                    reproduce_s: reproduce / n,
                },
            )
        })
        .collect()
}

/// `timing.json`: the run's phases and every method's mean fit and reproduce times per
/// fold (wall time, so not in `summary.json`).
fn write_timing(
    folder: &RunFolder,
    run: &LasaRun,
    times: &BTreeMap<String, Times>,
    threads: usize,
) -> Result<()> {
    #[derive(Serialize)]
    struct File<'a> {
        threads: usize,
        seconds: super::runner::Seconds,
        /// Mean per fold, by method.
        methods: &'a BTreeMap<String, Times>,
    }
    let file = File {
        threads,
        seconds: run.seconds,
        methods: times,
    };
    folder.write("timing.json", serde_json::to_string_pretty(&file)? + "\n")?;
    Ok(())
}

fn timing_markdown(times: &BTreeMap<String, Times>, run: &LasaRun, threads: usize) -> String {
    let t = run.seconds;
    let mut md = format!(
        "## Timing\n\nload {:.2} s; HSOME and the mean on every fold {:.2} s on {threads} \
         threads; the peers {:.2} s. Mean wall time per fold (each fold on one thread):\n\n\
         | method | fit (ms) | reproduce (ms) |\n|---|---:|---:|\n",
        t.load, t.folds, t.peers
    );
    for name in ordered(times.keys()) {
        let t = times[name];
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.2} |",
            label(name),
            1e3 * t.fit_s,
            1e3 * t.reproduce_s
        );
    }
    md
}

fn means_row(name: &str, m: &Means) -> String {
    // `reached` is a mean of 0s and 1s over the folds: a count again once rounded.
    let reached = Share::new((m.reached * m.folds as f64).round() as usize, m.folds);
    format!(
        "| {} | {} | {:.2} | {:.0} | {:.0} | {:.2} | {:.0} % ({}) |",
        label(name),
        m.folds,
        m.rmse,
        m.dtw,
        m.sea,
        m.goal_error,
        100.0 * m.reached,
        reached.interval()
    )
}

const HEADER: &str = "| method | folds | RMSE | DTW | SEA | goal error | reached (95 % Wilson) |\n\
                      |---|---:|---:|---:|---:|---:|---|";

/// The outcome table: the judging shapes' means first, then the choosing shapes'.
fn table(s: &LasaSummary, scaled: Option<&ScaledFrom>) -> String {
    let mut t = String::new();
    let judging = s.shapes.len() - s.choosing.len();
    if judging > 0 {
        let _ = writeln!(
            t,
            "Judged on {judging} shapes the settings were not chosen on ({} folds):\n\n{HEADER}",
            s.methods.values().next().map_or(0, |m| m.judging.folds)
        );
        for name in ordered(s.methods.keys()) {
            let _ = writeln!(t, "{}", means_row(name, &s.methods[name].judging));
        }
    }
    if !s.choosing.is_empty() {
        let _ = writeln!(
            t,
            "{}On the {} shapes the settings were chosen on ({}):\n\n{HEADER}",
            if judging > 0 { "\n" } else { "" },
            s.choosing.len(),
            s.choosing.join(", ")
        );
        for name in ordered(s.methods.keys()) {
            let _ = writeln!(t, "{}", means_row(name, &s.methods[name].choosing));
        }
    }
    let _ = writeln!(
        t,
        "\nHSOME reached the goal (within {} units) in {} of {} folds (95 % CI {}); the floor \
         is {}: {}.{}",
        s.criteria.goal_tolerance,
        s.success,
        s.trials,
        Share::new(s.success, s.trials).interval(),
        s.criteria.min_success,
        if s.criteria_met { "met" } else { "NOT met" },
        ScaledFrom::note(scaled)
    );
    t
}

fn report(
    plan: &Plan<LasaPlan>,
    s: &LasaSummary,
    table: &str,
    timing: &str,
    figures: &str,
) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "# {}\n\n{}\n", plan.name, plan.description);
    let w = s.weights;
    let _ = writeln!(
        r,
        "Leave-one-out on {} shapes of the LASA handwriting dataset: each method trains on six \
         demonstrations and reproduces the seventh from its start{}, scored against it. HSOME \
         observes {:?} and decides every {} samples (λ = {}, ψ = {}, φ = {}); seed {}. RMSE is \
         time-aligned; DTW sums Euclidean distances along the optimal warping path; SEA is the \
         swept error area; all in the data's units (see the benchmark's page, \
         docs/benchmark-lasa.md).\n",
        s.shapes.len(),
        if s.start_offset > 0.0 {
            format!(
                " moved {} units in a seeded random direction",
                s.start_offset
            )
        } else {
            String::new()
        },
        s.observation,
        s.decide_every,
        w.lambda,
        w.psi,
        w.phi,
        s.seed
    );
    let _ = writeln!(r, "## Outcomes\n\n{table}");
    let _ = writeln!(r, "{timing}");
    let _ = writeln!(r, "{figures}");
    r
}

/// The figures of a LASA run folder, from its files alone.
pub(crate) fn figures(folder: &Path) -> Result<Vec<Drawn>> {
    let summary: LasaSummary = stored::summary(folder)?;
    let data = Paths::read(&folder.join("data.csv"), "demo")?;
    let reproductions = Trajectories::read(&folder.join("trajectories.csv"))?;
    let mut drawn = Vec::new();
    for method in ordered(summary.methods.keys()) {
        drawn.push(sheet(&summary, &data, &reproductions, method)?);
    }
    drawn.push(spread(&summary));
    drawn.push(som_figure(folder, None)?);
    Ok(drawn)
}

/// Paths by (shape, index) from a run folder's table.
struct Paths {
    paths: BTreeMap<(String, usize), Vec<[f64; 2]>>,
}

impl Paths {
    fn read(path: &Path, index: &str) -> Result<Paths> {
        Self::from_table(&Table::read(path)?, index, |_| true)
    }

    fn from_table(table: &Table, index: &str, keep: impl Fn(usize) -> bool) -> Result<Paths> {
        let shapes = table.text_column("shape")?;
        let k = table.column(index)?;
        let x = table.column("x")?;
        let y = table.column("y")?;
        let mut paths: BTreeMap<(String, usize), Vec<[f64; 2]>> = BTreeMap::new();
        for row in (0..shapes.len()).filter(|&r| keep(r)) {
            if !(k[row].is_finite() && k[row] >= 0.0) {
                bail!("row {}: `{index}` is {}", row + 2, k[row]);
            }
            paths
                .entry((shapes[row].to_owned(), k[row] as usize))
                .or_default()
                .push([x[row], y[row]]);
        }
        Ok(Paths { paths })
    }

    fn of_shape<'a>(&'a self, shape: &'a str) -> impl Iterator<Item = &'a Vec<[f64; 2]>> + 'a {
        self.paths
            .iter()
            .filter(move |((s, _), _)| s == shape)
            .map(|(_, p)| p)
    }
}

/// Every method's reproductions (`trajectories.csv`): the figures' and the video's one reader.
pub(super) struct Trajectories {
    by_method: BTreeMap<String, Paths>,
}

impl Trajectories {
    pub(super) fn read(path: &Path) -> Result<Trajectories> {
        let table = Table::read(path)?;
        let methods = table.text_column("method")?;
        let names: std::collections::BTreeSet<&str> = methods.iter().copied().collect();
        let by_method = names
            .into_iter()
            .map(|name| {
                let paths = Paths::from_table(&table, "fold", |r| methods[r] == name)
                    .with_context(|| path.display().to_string())?;
                Ok((name.to_owned(), paths))
            })
            .collect::<Result<_>>()?;
        Ok(Trajectories { by_method })
    }

    /// `method`'s reproduction of `shape`'s fold `fold`, if the file holds one.
    #[cfg(feature = "video")]
    pub(super) fn path(&self, method: &str, shape: &str, fold: usize) -> Option<&[[f64; 2]]> {
        let paths = &self.by_method.get(method)?.paths;
        paths.get(&(shape.to_owned(), fold)).map(Vec::as_slice)
    }
}

/// The classic LASA sheet: a panel per shape, the demonstrations grey, `method`'s
/// reproductions coloured, the goal marked.
fn sheet(
    summary: &LasaSummary,
    data: &Paths,
    reproductions: &Trajectories,
    method: &str,
) -> Result<Drawn> {
    let Some(paths) = reproductions.by_method.get(method) else {
        bail!("trajectories.csv holds no reproduction by `{method}`");
    };
    let panels = summary
        .shapes
        .iter()
        .map(|shape| {
            let mut lines: Vec<Line> = data
                .of_shape(shape)
                .map(|p| Line {
                    label: "demonstrations".into(),
                    points: p.clone(),
                    color: colour::GREY,
                    ..Line::default()
                })
                .collect();
            lines.extend(paths.of_shape(shape).map(|p| Line {
                label: format!("{} (each fold from its start)", label(method)),
                points: p.clone(),
                color: colour_of(method),
                ..Line::default()
            }));
            let mut title = shape.clone();
            if summary.choosing.contains(shape) {
                title.push_str(" (choosing)");
            }
            Panel {
                title,
                x_label: "x".into(),
                y_label: "y".into(),
                lines,
                markers: vec![Marker {
                    label: "goal".into(),
                    at: task::GOAL,
                    shape: Shape::Square,
                    color: colour::BLACK,
                    size: 7.0,
                    hollow: false,
                }],
                equal_aspect: true,
                ..Panel::default()
            }
        })
        .collect();
    let m = &summary.methods[method];
    Ok(Drawn {
        stem: format!("lasa-{method}"),
        supplement: false,
        figure: Figure {
            title: format!("LASA handwriting: {}, leave-one-out", label(method)),
            panels,
            columns: 6,
            panel_size: (260, 260),
        },
        caption: format!(
            "Every shape's seven demonstrations (grey) and {}'s seven reproductions, each from \
             its held-out demonstration's start. Means over the judging shapes: DTW {:.0}, SEA \
             {:.0}, goal error {:.2}, reached {:.0} %. Units: the dataset's.",
            label(method),
            m.judging.dtw,
            m.judging.sea,
            m.judging.goal_error,
            100.0 * m.judging.reached
        ),
    })
}

/// DTW and SEA per method over the judging shapes' folds: a box from the lower to the upper
/// quartile with the median, whiskers to the 5th and 95th percentiles.
fn spread(summary: &LasaSummary) -> Drawn {
    let methods = ordered(summary.methods.keys());
    let judging: Vec<_> = summary
        .per_fold
        .iter()
        .filter(|f| !summary.choosing.contains(&f.shape))
        .collect();
    // A run of choosing shapes only shows those.
    let (folds, which) = if judging.is_empty() {
        (summary.per_fold.iter().collect(), "choosing")
    } else {
        (judging, "judging")
    };
    let n = folds.len();
    let panel = |title: &str, value: fn(&super::metrics::Scores) -> f64| {
        let mut lines = Vec::new();
        let mut markers = Vec::new();
        for (i, method) in methods.iter().enumerate() {
            let values: Vec<f64> = folds
                .iter()
                .filter_map(|f| f.scores.get(*method).map(value))
                .collect();
            let (boxed, dots) =
                crate::plots::box_plot(i as f64, &values, label(method), colour_of(method));
            lines.extend(boxed);
            markers.extend(dots);
        }
        Panel {
            title: title.to_owned(),
            x_label: "method".into(),
            y_label: format!("{title} (data units)"),
            lines,
            markers,
            x_range: Some((-0.6, methods.len() as f64 - 0.4)),
            ticks: Some((methods.len(), 8)),
            x_names: methods.iter().map(|m| short(m).to_owned()).collect(),
            ..Panel::default()
        }
    };
    Drawn {
        stem: "lasa-scores".into(),
        supplement: false,
        figure: Figure {
            title: format!("LASA handwriting: the {which} folds' scores by method"),
            panels: vec![panel("DTW", |s| s.dtw), panel("SEA", |s| s.sea)],
            columns: 2,
            panel_size: (520, 420),
        },
        caption: format!(
            "Over the {} folds of the {which} shapes: the box spans the middle half of the \
             folds, the bar across it is the median, the whiskers reach the 5th and 95th \
             percentiles; below 30 folds each fold is also a dot.",
            n
        ),
    }
}
