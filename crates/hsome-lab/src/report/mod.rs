//! What a run folder holds besides its numbers: the inputs as run, the figures, and
//! `report.md`. One file per experiment writes its summary, traces and report.

pub(crate) mod html;
pub(crate) mod stored;

use anyhow::{Context, Result, bail};
use hsome_core::{MapDiagnostics, TrainingSet, readable};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::demo_csv;
use crate::plan::Plan;
use crate::plots::{self, Cell, Figure, Line, Marker, Panel, Shape, colour};
use crate::run_folder::RunFolder;

/// The run folder's copy of the hierarchy configuration as run.
const HIERARCHY_FILE: &str = "hierarchy.toml";
/// The run folder's copy of the world's model.
const MODEL_FILE: &str = "model.xml";

/// The inputs as run, so that the folder runs again as it is (`hsome rerun`): the
/// scenario, naming the folder's copies of the hierarchy configuration (overrides applied)
/// and of the model; and the demonstrations.
pub(crate) fn write_inputs<E>(
    folder: &RunFolder,
    plan: &Plan<E>,
    demonstrations: &TrainingSet,
) -> Result<()> {
    write_scenario(folder, plan, &[])?;
    demo_csv::write(&folder.path("demonstrations.csv"), demonstrations)
}

/// The scenario, the hierarchy configuration and the model as run (see [`write_inputs`]);
/// `paths` are the kind's own keys that name files outside the folder, written as absolute
/// paths.
pub(crate) fn write_scenario<E>(
    folder: &RunFolder,
    plan: &Plan<E>,
    paths: &[(&str, &Path)],
) -> Result<()> {
    folder.write(
        "scenario.toml",
        plan.self_contained(HIERARCHY_FILE, MODEL_FILE, paths)?,
    )?;
    let hierarchy =
        toml::to_string_pretty(&plan.hierarchy).context("writing the hierarchy configuration")?;
    folder.write(HIERARCHY_FILE, hierarchy)?;
    let model = folder.path(MODEL_FILE);
    std::fs::copy(&plan.model, &model)
        .with_context(|| format!("copying {} to {}", plan.model.display(), model.display()))?;
    Ok(())
}

/// A figure, the stem of its files, and its caption in `report.md`.
pub(crate) struct Drawn {
    pub stem: String,
    pub figure: Figure,
    pub caption: String,
    /// Saved like the others, but listed after them as a link instead of shown: a sheet of
    /// every trial is too large to read on the page (and would make report.html megabytes).
    pub supplement: bool,
}

/// Saves a run folder's figures (its kind's, with the bottom SOM's, [`som_figure`], all
/// drawn from the folder's files) into `out` as SVG and PNG; returns their section of
/// `report.md` and the files. A run and `hsome plot` both save through here, so a redraw is
/// the run's.
pub(crate) fn save_report_figures(out: &Path, figures: &[Drawn]) -> Result<(String, Vec<PathBuf>)> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut md = String::from("## Figures\n\n");
    let mut supplement = String::new();
    let mut files = Vec::new();
    for Drawn {
        stem,
        figure,
        caption,
        supplement: linked,
    } in figures
    {
        files.extend(figure.save(&out.join(stem))?);
        let title = &figure.title;
        if *linked {
            let colon = if caption.is_empty() { "" } else { ": " };
            let _ = writeln!(
                supplement,
                "- [{title}]({stem}.png) ([SVG]({stem}.svg)){colon}{caption}"
            );
        } else {
            let space = if caption.is_empty() { "" } else { " " };
            let _ = writeln!(
                md,
                "### {title}\n\n![{title}]({stem}.png)\n\n{caption}{space}([SVG]({stem}.svg))\n"
            );
        }
    }
    if !supplement.is_empty() {
        let _ = writeln!(md, "### Supplement\n\n{supplement}");
    }
    Ok((md, files))
}

/// Saves figures drawn from a run's memory (the tuner's), with no caption.
pub(crate) fn save_figures(folder: &RunFolder, figures: Vec<(String, Figure)>) -> Result<String> {
    let drawn: Vec<Drawn> = figures
        .into_iter()
        .map(|(stem, figure)| Drawn {
            stem,
            figure,
            caption: String::new(),
            supplement: false,
        })
        .collect();
    Ok(save_report_figures(&folder.path(""), &drawn)?.0)
}

/// Writes a CSV file of `header` and `rows`, creating its folder.
pub(crate) fn write_csv(
    path: &Path,
    header: &[String],
    rows: impl Iterator<Item = Vec<String>>,
) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    crate::output::write_csv(path, header, rows)
}

#[derive(Debug, Serialize)]
struct SomFile<'a> {
    /// Medians over the maps.
    median: SomMedian,
    maps: Vec<SomMap<'a>>,
}

#[derive(Debug, Serialize)]
struct SomMedian {
    quantisation_error: f64,
    topographic_error: f64,
    nodes_hit: f64,
}

#[derive(Debug, Serialize)]
struct SomMap<'a> {
    map: &'a str,
    nodes_hit: usize,
    #[serde(flatten)]
    diagnostics: &'a MapDiagnostics,
}

/// `som.json` (every bottom map's diagnostics, U-matrix and hits, and their medians) and
/// `som.csv` (one row of numbers per map).
pub(crate) fn write_som(folder: &RunFolder, maps: &[(String, MapDiagnostics)]) -> Result<()> {
    let median = |f: &dyn Fn(&MapDiagnostics) -> f64| {
        let mut v: Vec<f64> = maps.iter().map(|(_, d)| f(d)).collect();
        plots::quantile(&mut v, 0.5).unwrap_or(f64::NAN)
    };
    let file = SomFile {
        median: SomMedian {
            quantisation_error: median(&|d| d.quantisation_error),
            topographic_error: median(&|d| d.topographic_error),
            nodes_hit: median(&|d| d.nodes_hit() as f64),
        },
        maps: maps
            .iter()
            .map(|(name, d)| SomMap {
                map: name,
                nodes_hit: d.nodes_hit(),
                diagnostics: d,
            })
            .collect(),
    };
    folder.write("som.json", serde_json::to_string_pretty(&file)? + "\n")?;
    let header = [
        "map",
        "rows",
        "cols",
        "samples",
        "quantisation_error",
        "topographic_error",
        "nodes_hit",
    ]
    .map(String::from);
    write_csv(
        &folder.path("som.csv"),
        &header,
        maps.iter().map(|(name, d)| {
            vec![
                name.clone(),
                d.rows.to_string(),
                d.cols.to_string(),
                d.samples.to_string(),
                readable(d.quantisation_error),
                readable(d.topographic_error),
                d.nodes_hit().to_string(),
            ]
        }),
    )
}

/// The first bottom map of `som.json`: its U-matrix, the nodes its demonstrations use (a
/// ring each, its size the count), and, given as `(whose, nodes)`, the path of the nodes
/// that won a reproduction's decisions across the lattice.
pub(crate) fn som_figure(folder: &Path, winners: Option<(&str, &[usize])>) -> Result<Drawn> {
    let som = stored::json(folder, "som.json")?;
    let maps = stored::array(&som, "maps", "som.json")?;
    let Some(map) = maps.first() else {
        bail!("{}: no maps", folder.join("som.json").display());
    };
    let rows = stored::number(map, "rows", "som.json")? as usize;
    let cols = stored::number(map, "cols", "som.json")? as usize;
    let values = |key: &str| -> Result<Vec<f64>> {
        let v: Vec<f64> = stored::array(map, key, "som.json")?
            .iter()
            .filter_map(serde_json::Value::as_f64)
            .collect();
        if v.len() != rows * cols {
            bail!(
                "som.json: `{key}` has {} values, a {rows}x{cols} map {}",
                v.len(),
                rows * cols
            );
        }
        Ok(v)
    };
    let u = values("u_matrix")?;
    let hits = values("hits")?;
    let name = map["map"].as_str().unwrap_or("map");
    Ok(som_drawn(
        name,
        (rows, cols),
        &u,
        &hits,
        winners,
        [
            stored::number(map, "quantisation_error", "som.json")?,
            stored::number(map, "topographic_error", "som.json")?,
        ],
        maps.len(),
        [
            stored::number(&som["median"], "quantisation_error", "som.json")?,
            stored::number(&som["median"], "topographic_error", "som.json")?,
        ],
    ))
}

/// The SOM figure of one map's numbers; `errors` are its quantisation and topographic
/// errors, `medians` the same over all `maps` maps.
#[allow(clippy::too_many_arguments)]
fn som_drawn(
    name: &str,
    (rows, cols): (usize, usize),
    u: &[f64],
    hits: &[f64],
    winners: Option<(&str, &[usize])>,
    errors: [f64; 2],
    maps: usize,
    medians: [f64; 2],
) -> Drawn {
    let at = |j: usize| [(j % cols) as f64, (j / cols) as f64];
    let most = hits.iter().copied().fold(1.0, f64::max);
    let size = 520.0 / rows.max(cols) as f64;
    // Rings, not discs: the U-matrix's colour shows through them. White inside black, so
    // a ring shows on dark and bright cells and in the legend.
    let mut markers: Vec<Marker> = hits
        .iter()
        .enumerate()
        .filter(|(_, h)| **h > 0.0)
        .flat_map(|(j, &h)| {
            let diameter = 4.0 + 0.6 * size * (h / most).sqrt();
            [
                Marker {
                    label: format!(
                        "samples matched best (ring size grows with the count; most {most})"
                    ),
                    at: at(j),
                    shape: Shape::Circle,
                    color: colour::BLACK,
                    size: diameter + 4.0,
                    hollow: true,
                },
                Marker {
                    at: at(j),
                    shape: Shape::Circle,
                    color: colour::WHITE,
                    size: diameter,
                    hollow: true,
                    ..Marker::default()
                },
            ]
        })
        .collect();
    let mut lines = Vec::new();
    let mut path_note = String::new();
    if let Some((whose, nodes)) = winners.filter(|(_, n)| !n.is_empty()) {
        let inside: Vec<usize> = nodes.iter().copied().filter(|&j| j < rows * cols).collect();
        let mut points: Vec<[f64; 2]> = Vec::new();
        for &j in &inside {
            if points.last() != Some(&at(j)) {
                points.push(at(j));
            }
        }
        markers.extend(plots::start_and_end(&points).into_iter().map(|mut m| {
            m.color = colour::HIGHLIGHT;
            m.label = format!("{}, {whose}'s winners", m.label);
            m
        }));
        path_note = format!(
            " Line: the bottom node that won each of {whose}'s {} decisions, in order ({} \
             moves across the lattice).",
            inside.len(),
            points.len().saturating_sub(1)
        );
        lines.push(Line {
            label: format!("{whose}'s winners, decision by decision"),
            points,
            color: colour::HIGHLIGHT,
            ..Line::default()
        });
    }
    let (lo, hi) = u
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let panel = Panel {
        title: format!(
            "{name}: quantisation error {:.4}, topographic error {:.3}",
            errors[0], errors[1]
        ),
        x_label: "lattice column".into(),
        y_label: "lattice row".into(),
        cells: (0..rows * cols)
            .map(|j| {
                let [x, y] = at(j);
                Cell {
                    corners: [[x - 0.5, y - 0.5], [x + 0.5, y + 0.5]],
                    value: u[j],
                }
            })
            .collect(),
        dot_range: (lo.min(hi), hi),
        scale_label: "U-matrix: mean distance to the neighbouring nodes".into(),
        lines,
        markers,
        x_range: Some((-0.5, cols as f64 - 0.5)),
        y_range: Some((-0.5, rows as f64 - 0.5)),
        ticks: Some((cols + 1, rows + 1)),
        equal_aspect: true,
        ..Panel::default()
    };
    Drawn {
        stem: "som".into(),
        supplement: false,
        figure: Figure {
            title: "Bottom SOM: U-matrix, nodes used, a reproduction's path".into(),
            panels: vec![panel],
            columns: 1,
            panel_size: (640, 600),
        },
        caption: format!(
            "Map {name}, the first of {maps} (`som.json`, `som.csv`; their medians: \
             quantisation error {:.4}, topographic error {:.3}). Colour: each node's mean \
             distance to its up to eight lattice neighbours in the map's scaled training space \
             (bright = a border between clusters); rings: how many demonstration samples each \
             node matches best.{path_note}",
            medians[0], medians[1],
        ),
    }
}

/// What a report writer hands back to the command that ran the experiment.
pub(crate) struct Written {
    /// The outcome table printed at the end (also in `report.md`).
    pub table: String,
    /// Whether the scenario's `[criteria]` were met.
    pub criteria_met: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_supplement_is_saved_and_linked_after_the_figures_shown() {
        let drawn = |stem: &str, supplement| Drawn {
            stem: stem.into(),
            figure: Figure {
                title: format!("{stem} title"),
                panels: vec![Panel::default()],
                columns: 1,
                panel_size: (200, 150),
            },
            caption: format!("{stem} caption."),
            supplement,
        };
        let dir = tempfile::tempdir().unwrap();
        let figures = [drawn("every", true), drawn("one", false)];
        let (md, files) = save_report_figures(dir.path(), &figures).unwrap();
        for stem in ["every", "one"] {
            for ext in ["svg", "png"] {
                let name = format!("{stem}.{ext}");
                assert!(files.iter().any(|f| f.ends_with(&name)), "{files:?}");
            }
        }
        assert!(md.contains("![one title](one.png)"), "{md}");
        assert!(!md.contains("![every"), "a supplement is not shown: {md}");
        let shown = md.find("### one title").unwrap();
        let listed = md
            .find("### Supplement\n\n- [every title](every.png) ([SVG](every.svg)): every caption.")
            .unwrap();
        assert!(shown < listed, "{md}");
        // Without a supplement, no empty heading.
        let (md, _) = save_report_figures(dir.path(), &figures[1..]).unwrap();
        assert!(!md.contains("Supplement"), "{md}");
    }

    #[test]
    fn the_som_shows_its_colours_through_rings_and_a_trials_path_across_the_lattice() {
        let (rows, cols) = (3, 4);
        let u: Vec<f64> = (0..12).map(f64::from).collect();
        let mut hits = vec![0.0; 12];
        hits[0] = 5.0;
        hits[5] = 1.0;
        // A node repeated is one stay, not a move; a node beyond the map is left out.
        let winners = [0, 0, 1, 5, 5, 11, 99];
        let drawn = som_drawn(
            "trial-00",
            (rows, cols),
            &u,
            &hits,
            Some(("trial 0", &winners)),
            [0.1, 0.0],
            1,
            [0.1, 0.0],
        );
        let panel = &drawn.figure.panels[0];
        assert_eq!(panel.cells.len(), 12);
        let rings: Vec<&Marker> = panel
            .markers
            .iter()
            .filter(|m| m.label.starts_with("samples"))
            .collect();
        assert_eq!(rings.len(), 2);
        assert!(
            rings.iter().all(|m| m.hollow),
            "rings, not discs over the colours"
        );
        let path = &panel.lines[0].points;
        assert_eq!(path, &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [3.0, 2.0]]);
        assert!(
            drawn.caption.contains("6 decisions, in order (3 moves"),
            "{}",
            drawn.caption
        );
        let ends: Vec<&str> = panel
            .markers
            .iter()
            .filter(|m| m.label.ends_with("winners"))
            .map(|m| m.label.as_str())
            .collect();
        assert_eq!(ends, ["start, trial 0's winners", "end, trial 0's winners"]);
        // Without a trial, the map alone.
        let alone = som_drawn(
            "m",
            (rows, cols),
            &u,
            &hits,
            None,
            [0.1, 0.0],
            1,
            [0.1, 0.0],
        );
        assert!(alone.figure.panels[0].lines.is_empty());
    }
}
