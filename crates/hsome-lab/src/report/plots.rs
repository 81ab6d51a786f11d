//! Figures in the spirit of the paper's (line plots with ±1.96σ envelopes, paths in a pool),
//! described as data and drawn twice: SVG for papers, PNG for a quick look. Text uses a
//! font compiled into the binary, so the PNG looks the same on every machine.

use anyhow::{Context, Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

pub(crate) const FONT: &str = "sans-serif";
const PALETTE: [RGBColor; 6] = [
    RGBColor(34, 139, 34),  // green: demonstrations, as in the paper
    RGBColor(31, 90, 200),  // blue: reproductions
    RGBColor(200, 40, 40),  // red: highlights
    RGBColor(230, 140, 20), // orange
    RGBColor(120, 60, 170), // purple
    RGBColor(90, 90, 90),   // grey
];

/// One curve, optionally with an envelope (x, low, high) drawn beneath it.
#[derive(Debug, Clone, Default)]
pub struct Line {
    pub label: String,
    pub points: Vec<[f64; 2]>,
    pub color: usize,
    pub dashed: bool,
    pub band: Vec<[f64; 3]>,
}

/// A filled dot coloured by `value` on the panel's viridis scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dot {
    pub at: [f64; 2],
    pub value: f64,
}

/// One set of axes.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub lines: Vec<Line>,
    /// Filled grey rectangles (walls, islands) as opposite corners.
    pub rects: Vec<[[f64; 2]; 2]>,
    /// Fixed axis ranges; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// Dots, and the values their colours span (viridis, dark to bright).
    pub dots: Vec<Dot>,
    pub dot_range: (f64, f64),
}

/// Panels on a grid, `columns` wide, each `panel_size` pixels.
#[derive(Debug, Clone)]
pub struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
    pub columns: usize,
    pub panel_size: (u32, u32),
}

impl Figure {
    /// Writes `<stem>.svg` and `<stem>.png`.
    pub fn save(&self, stem: &Path) -> Result<[PathBuf; 2]> {
        register_font();
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns).max(1);
        let size = (
            self.panel_size.0 * columns as u32,
            self.panel_size.1 * rows as u32 + 40,
        );
        let svg = stem.with_extension("svg");
        let png = stem.with_extension("png");
        self.draw(
            SVGBackend::new(&svg, size).into_drawing_area(),
            rows,
            columns,
        )
        .with_context(|| format!("drawing {}", svg.display()))?;
        self.draw(
            BitMapBackend::new(&png, size).into_drawing_area(),
            rows,
            columns,
        )
        .with_context(|| format!("drawing {}", png.display()))?;
        Ok([svg, png])
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
        rows: usize,
        columns: usize,
    ) -> Result<()> {
        root.fill(&WHITE).map_err(plot_error)?;
        let body = root
            .titled(&self.title, (FONT, 24).into_font())
            .map_err(plot_error)?;
        let cells = body.split_evenly((rows, columns));
        for (panel, area) in self.panels.iter().zip(cells) {
            panel.draw(&area)?;
        }
        root.present().map_err(plot_error)
    }
}

impl Panel {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let (x_range, y_range) = self.ranges();
        let mut chart = ChartBuilder::on(area)
            .caption(&self.title, (FONT, 17).into_font())
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style((FONT, 13).into_font())
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(plot_error)?;
        for rect in &self.rects {
            let corners = [(rect[0][0], rect[0][1]), (rect[1][0], rect[1][1])];
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    corners,
                    RGBColor(150, 150, 150).filled(),
                )))
                .map_err(plot_error)?;
        }
        let (lo, hi) = self.dot_range;
        chart
            .draw_series(self.dots.iter().map(|d| {
                let c = ViridisRGB::get_color_normalized(d.value, lo, hi.max(lo + 1e-12));
                Circle::new((d.at[0], d.at[1]), 4, c.filled())
            }))
            .map_err(plot_error)?;
        for line in &self.lines {
            let color = PALETTE[line.color % PALETTE.len()];
            if !line.band.is_empty() {
                let upper = line.band.iter().map(|b| (b[0], b[2]));
                let lower = line.band.iter().rev().map(|b| (b[0], b[1]));
                let outline: Vec<(f64, f64)> = upper.chain(lower).collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        outline,
                        color.mix(0.18).filled(),
                    )))
                    .map_err(plot_error)?;
            }
            let points = line.points.iter().map(|p| (p[0], p[1]));
            let style = color.stroke_width(2);
            let series = if line.dashed {
                chart.draw_series(DashedLineSeries::new(points, 6, 4, style))
            } else {
                chart.draw_series(LineSeries::new(points, style))
            }
            .map_err(plot_error)?;
            if !line.label.is_empty() {
                series.label(&line.label).legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 18, y)], color.stroke_width(2))
                });
            }
        }
        if self.lines.iter().any(|l| !l.label.is_empty()) {
            chart
                .configure_series_labels()
                .label_font((FONT, 13).into_font())
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(plot_error)?;
        }
        Ok(())
    }

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut xs = Bounds::default();
        let mut ys = Bounds::default();
        for line in &self.lines {
            for p in &line.points {
                xs.add(p[0]);
                ys.add(p[1]);
            }
            for b in &line.band {
                xs.add(b[0]);
                ys.add(b[1]);
                ys.add(b[2]);
            }
        }
        for r in &self.rects {
            for c in r {
                xs.add(c[0]);
                ys.add(c[1]);
            }
        }
        for d in &self.dots {
            xs.add(d.at[0]);
            ys.add(d.at[1]);
        }
        (
            self.x_range.unwrap_or_else(|| xs.padded(0.0)),
            self.y_range.unwrap_or_else(|| ys.padded(0.05)),
        )
    }
}

#[derive(Debug, Clone, Copy)]
struct Bounds {
    lo: f64,
    hi: f64,
}

impl Default for Bounds {
    fn default() -> Self {
        Self {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
        }
    }
}

impl Bounds {
    fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.lo = self.lo.min(v);
            self.hi = self.hi.max(v);
        }
    }

    /// The range widened by `margin` of its span; never empty.
    fn padded(self, margin: f64) -> (f64, f64) {
        if self.lo > self.hi {
            return (0.0, 1.0);
        }
        let span = (self.hi - self.lo).max(1e-9);
        let pad = if self.hi - self.lo < 1e-9 {
            0.5
        } else {
            span * margin
        };
        (self.lo - pad, self.hi + pad)
    }
}

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is a constant of a registry crate; registering it cannot fail in practice,
        // and if it did, text would be missing from the PNG only.
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

fn plot_error<E: std::fmt::Debug>(err: E) -> anyhow::Error {
    anyhow!("plotting failed: {err:?}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_figure_is_written_as_svg_and_png() {
        let tmp = tempfile::tempdir().unwrap();
        let xs: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
        let demo = Line {
            label: "demonstration".into(),
            points: xs.iter().map(|&x| [x, x.sin()]).collect(),
            band: xs
                .iter()
                .map(|&x| [x, x.sin() - 0.2, x.sin() + 0.2])
                .collect(),
            ..Line::default()
        };
        let repro = Line {
            label: "reproduction".into(),
            points: xs.iter().map(|&x| [x, x.sin() * 0.9]).collect(),
            color: 1,
            dashed: true,
            ..Line::default()
        };
        let figure = Figure {
            title: "Elbow roll".into(),
            panels: vec![
                Panel {
                    title: "a".into(),
                    lines: vec![demo, repro],
                    ..Panel::default()
                },
                Panel {
                    title: "pool".into(),
                    rects: vec![[[0.0, 0.0], [1.0, 1.0]]],
                    ..Panel::default()
                },
            ],
            columns: 2,
            panel_size: (400, 300),
        };
        let [svg, png] = figure.save(&tmp.path().join("fig")).unwrap();
        let svg_text = std::fs::read_to_string(svg).unwrap();
        assert!(svg_text.contains("Elbow roll") && svg_text.contains("reproduction"));
        let png_bytes = std::fs::read(png).unwrap();
        assert_eq!(&png_bytes[1..4], b"PNG");
    }
}
