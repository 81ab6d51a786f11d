//! Figures described as data and drawn as SVG for papers, then that SVG drawn as a PNG at
//! twice the resolution (resvg) for a quick look or a slide: one picture in two files. One
//! legend per figure, above the panels and off the data; colours from the Okabe-Ito
//! palette, which stays distinguishable with the common colour-vision deficiencies and in
//! greyscale by its dashes and markers. Text uses a font compiled into the binary, so the
//! PNG looks the same on every machine.

use anyhow::{Context, Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor;
use std::path::{Path, PathBuf};
use std::sync::Once;

pub(crate) const FONT: &str = "sans-serif";
/// The Okabe-Ito colours, by the role each plays in this project's figures.
const PALETTE: [RGBColor; 9] = [
    RGBColor(0, 158, 115),   // bluish green: demonstrations, as in the paper
    RGBColor(0, 114, 178),   // blue: reproductions, HSOME
    RGBColor(213, 94, 0),    // vermilion: highlights
    RGBColor(230, 159, 0),   // orange
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(140, 140, 140), // grey: context
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(0, 0, 0),       // black
    RGBColor(255, 255, 255), // white: marks on a heat map
];
/// Colour indices of [`PALETTE`] by role.
pub mod colour {
    pub const DEMONSTRATION: usize = 0;
    pub const REPRODUCTION: usize = 1;
    pub const HIGHLIGHT: usize = 2;
    pub const ORANGE: usize = 3;
    pub const PURPLE: usize = 4;
    pub const GREY: usize = 5;
    pub const SKY: usize = 6;
    pub const BLACK: usize = 7;
    pub const WHITE: usize = 8;
}
/// The PNG is drawn at this multiple of the SVG's size.
const PNG_SCALE: u32 = 2;
const TITLE_HEIGHT: u32 = 36;
const LEGEND_ROW: u32 = 22;

/// One curve, optionally with a band (x, low, high) drawn beneath it.
#[derive(Debug, Clone, Default)]
pub struct Line {
    /// The legend's entry; lines with the same label share one entry.
    pub label: String,
    pub points: Vec<[f64; 2]>,
    pub color: usize,
    pub dashed: bool,
    pub band: Vec<[f64; 3]>,
    /// Stroke width in the SVG's pixels; 0 is the default, 2. A wide grey line under a
    /// thin coloured one shows both where they coincide.
    pub width: u32,
}

impl Line {
    fn stroke(&self) -> u32 {
        if self.width == 0 { 2 } else { self.width }
    }
}

/// A filled dot coloured by `value` on the panel's viridis scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dot {
    pub at: [f64; 2],
    pub value: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shape {
    #[default]
    Circle,
    Square,
}

/// A symbol at a point (a path's start or end, a count), `size` pixels across.
#[derive(Debug, Clone, Default)]
pub struct Marker {
    /// The legend's entry; markers with the same label share one entry.
    pub label: String,
    pub at: [f64; 2],
    pub shape: Shape,
    pub color: usize,
    pub size: f64,
    /// Drawn as an outline, not filled.
    pub hollow: bool,
}

/// Below this many values a box plot also draws each value as a dot.
pub const EACH_VALUE_BELOW: usize = 30;

/// A box plot of `values` at `x` (a category axis' whole number): the box spans the middle
/// half, a bar marks the median, the whiskers reach the 5th and 95th percentiles; below
/// [`EACH_VALUE_BELOW`] values each is also a dot, spread a little sideways by its order
/// so equal values stay visible. Nothing for no finite values.
pub fn box_plot(x: f64, values: &[f64], label: &str, color: usize) -> (Vec<Line>, Vec<Marker>) {
    let mut v: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if v.is_empty() {
        return (Vec::new(), Vec::new());
    }
    let mut q = |p: f64| quantile(&mut v, p).unwrap_or(f64::NAN);
    let (p5, q1, median, q3, p95) = (q(0.05), q(0.25), q(0.5), q(0.75), q(0.95));
    let (l, r) = (x - 0.3, x + 0.3);
    let line = |points: Vec<[f64; 2]>| Line {
        label: label.to_owned(),
        points,
        color,
        ..Line::default()
    };
    let lines = vec![
        line(vec![[l, q1], [r, q1], [r, q3], [l, q3], [l, q1]]),
        line(vec![[l, median], [r, median]]),
        line(vec![[x, q3], [x, p95]]),
        line(vec![[x, q1], [x, p5]]),
    ];
    let n = values.len();
    let dots = if n < EACH_VALUE_BELOW {
        values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .map(|(i, &v)| Marker {
                label: "each value".into(),
                at: [x - 0.2 + 0.4 * (i as f64 + 0.5) / n as f64, v],
                shape: Shape::Circle,
                color: colour::BLACK,
                size: 6.0,
                hollow: true,
            })
            .collect()
    } else {
        Vec::new()
    };
    (lines, dots)
}

/// A path's start (a hollow circle) and end (a filled square), black; none for no points.
pub fn start_and_end(points: &[[f64; 2]]) -> Vec<Marker> {
    let (Some(&start), Some(&end)) = (points.first(), points.last()) else {
        return Vec::new();
    };
    vec![
        Marker {
            label: "start".into(),
            at: start,
            shape: Shape::Circle,
            color: colour::BLACK,
            size: 11.0,
            hollow: true,
        },
        Marker {
            label: "end".into(),
            at: end,
            shape: Shape::Square,
            color: colour::BLACK,
            size: 8.0,
            hollow: false,
        },
    ]
}

/// A rectangle of a heat map, coloured by `value` on the panel's viridis scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    pub corners: [[f64; 2]; 2],
    pub value: f64,
}

/// A label placed in a panel's data coordinates.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Note {
    pub at: [f64; 2],
    pub text: String,
    /// Larger and darker: an axis's name rather than a tick's value.
    pub title: bool,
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
    /// Dots and cells, and the values their colours span (viridis, dark to bright).
    pub dots: Vec<Dot>,
    pub cells: Vec<Cell>,
    pub dot_range: (f64, f64),
    /// What the colours of the dots and cells mean, for the figure's colour scale (none if
    /// empty).
    pub scale_label: String,
    pub markers: Vec<Marker>,
    /// One metre (or unit) is as long on the x axis as on the y axis.
    pub equal_aspect: bool,
    /// At most this many tick labels on the x and y axes (e.g. one per lattice node);
    /// `None` lets the axes choose.
    pub ticks: Option<(usize, usize)>,
    /// Names for the x axis's whole-number ticks (a category axis: 0 is the first name);
    /// empty for numbers.
    pub x_names: Vec<String>,
    /// Text at data coordinates, centred there (tick labels of a chart drawn without axes).
    pub notes: Vec<Note>,
    /// No Cartesian axes, ticks or grid: the panel draws its own (a ternary plot).
    pub no_axes: bool,
    /// Logarithmic axes: the data are drawn at their log10, ticks labelled with the values;
    /// points at or below 0 are left out.
    pub log_x: bool,
    pub log_y: bool,
}

/// Panels on a grid, `columns` wide, each `panel_size` pixels (in the SVG).
#[derive(Debug, Clone)]
pub struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
    pub columns: usize,
    pub panel_size: (u32, u32),
}

/// One entry of a figure's legend.
#[derive(Debug, Clone, PartialEq)]
enum Entry {
    Line {
        label: String,
        color: usize,
        dashed: bool,
        band: bool,
        width: u32,
    },
    Marker {
        label: String,
        color: usize,
        shape: Shape,
        hollow: bool,
    },
    Scale {
        label: String,
        range: (f64, f64),
    },
}

impl Entry {
    fn label(&self) -> &str {
        match self {
            Entry::Line { label, .. }
            | Entry::Marker { label, .. }
            | Entry::Scale { label, .. } => label,
        }
    }

    /// Width in pixels at scale 1: the sample, a gap, the text, and the space after it.
    fn width(&self) -> u32 {
        let text = text_width(self.label(), 13);
        let sample = match self {
            Entry::Scale { range, .. } => {
                text_width(&number(range.0), 12) + text_width(&number(range.1), 12) + 100
            }
            _ => 26,
        };
        sample + 6 + text + 22
    }
}

fn text_width(text: &str, size: u32) -> u32 {
    register_font();
    (FONT, f64::from(size))
        .into_font()
        .box_size(text)
        .map_or(text.chars().count() as u32 * size / 2, |(w, _)| w)
}

/// A number for an axis or scale: short, without trailing zeros.
fn number(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// The fonts an SVG's text is drawn with when it becomes a PNG: the report's own font,
/// compiled into the binary, as `sans-serif` (plotters' SVGs name that family).
static FONTS: std::sync::LazyLock<resvg::usvg::FontdbResolver> = std::sync::LazyLock::new(|| {
    resvg::usvg::FontdbResolver::new(|| {
        let mut db = resvg::usvg::fontdb::Database::new();
        db.load_font_data(epaint_default_fonts::UBUNTU_LIGHT.to_vec());
        let family = db
            .faces()
            .next()
            .and_then(|f| f.families.first())
            .map(|(name, _)| name.clone());
        if let Some(family) = family {
            db.set_sans_serif_family(family);
        }
        db
    })
});

/// An SVG drawn as a PNG at `scale` times its size. The PNG is the SVG's own picture, its
/// text laid out glyph by glyph (plotters' bitmap text drops the glyphs' side bearings and
/// spaces words unevenly, plotters-rs/plotters#576).
fn png_of(svg: &str, scale: u32) -> Result<Vec<u8>> {
    use resvg::{tiny_skia, usvg};
    let resolvers = usvg::Resolvers {
        font: &*FONTS,
        ..usvg::Resolvers::default()
    };
    let tree = usvg::Tree::from_str(svg, &usvg::Options::default(), &resolvers)
        .map_err(|e| anyhow!("reading the SVG back: {e}"))?;
    let s = scale as f32;
    let size = tree.size();
    let (w, h) = (
        (size.width() * s).round() as u32,
        (size.height() * s).round() as u32,
    );
    let mut pixmap =
        tiny_skia::Pixmap::new(w, h).ok_or_else(|| anyhow!("a {w} x {h} image cannot be drawn"))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(s, s),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| anyhow!("encoding the PNG: {e}"))
}

/// A log axis's tick, `10^v`, in two significant digits ("32", "0.0032", "1.4e6").
fn power_of_ten(v: f64) -> String {
    let x = 10f64.powf(v);
    if !(1e-3..1e5).contains(&x) {
        return format!("{x:.1e}").replace(".0e", "e");
    }
    let digits = (1 - x.log10().floor() as i32).max(0) as usize;
    let rounded: f64 = format!("{x:.1e}").parse().unwrap_or(x);
    number_with(rounded, digits)
}

fn number_with(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

impl Figure {
    /// Writes `<stem>.svg` and `<stem>.png` (the PNG at twice the SVG's pixel size).
    pub fn save(&self, stem: &Path) -> Result<[PathBuf; 2]> {
        register_font();
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns).max(1);
        let width = self.panel_size.0 * columns as u32;
        let legend = self.legend_rows(width);
        let top = TITLE_HEIGHT + LEGEND_ROW * legend.len() as u32 + 6;
        let size = (width, self.panel_size.1 * rows as u32 + top);
        let svg = stem.with_extension("svg");
        let png = stem.with_extension("png");
        let layout = Layout {
            rows,
            columns,
            top,
            legend: &legend,
        };
        // Each file is drawn under a temporary name and renamed into place (`output::Staged`):
        // a failure leaves the figure that was there, and a link at its name is replaced.
        let mut text = String::new();
        self.draw(
            SVGBackend::with_string(&mut text, size).into_drawing_area(),
            &layout,
            1,
        )
        .with_context(|| format!("drawing {}", svg.display()))?;
        crate::output::write_atomically(&svg, text.as_bytes())?;
        let image =
            png_of(&text, PNG_SCALE).with_context(|| format!("drawing {}", png.display()))?;
        crate::output::write_atomically(&png, &image)?;
        Ok([svg, png])
    }

    /// The legend's entries, first appearance first, laid out in rows `width` wide.
    fn legend_rows(&self, width: u32) -> Vec<Vec<Entry>> {
        let mut entries: Vec<Entry> = Vec::new();
        let mut add = |e: Entry| {
            if !e.label().is_empty() && !entries.iter().any(|o| o.label() == e.label()) {
                entries.push(e);
            }
        };
        for p in &self.panels {
            for l in &p.lines {
                add(Entry::Line {
                    label: l.label.clone(),
                    color: l.color,
                    dashed: l.dashed,
                    band: !l.band.is_empty(),
                    width: l.stroke(),
                });
            }
            for m in &p.markers {
                add(Entry::Marker {
                    label: m.label.clone(),
                    color: m.color,
                    shape: m.shape,
                    hollow: m.hollow,
                });
            }
            if !p.dots.is_empty() || !p.cells.is_empty() {
                add(Entry::Scale {
                    label: p.scale_label.clone(),
                    range: p.dot_range,
                });
            }
        }
        let mut rows: Vec<Vec<Entry>> = Vec::new();
        let mut used = width;
        for e in entries {
            let w = e.width();
            if used + w > width.saturating_sub(20) || rows.is_empty() {
                rows.push(Vec::new());
                used = 20;
            }
            used += w;
            if let Some(row) = rows.last_mut() {
                row.push(e);
            }
        }
        rows
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
        layout: &Layout<'_>,
        s: u32,
    ) -> Result<()> {
        root.fill(&WHITE).map_err(plot_error)?;
        let (head, body) = root.split_vertically(layout.top * s);
        let (title, legend) = head.split_vertically(TITLE_HEIGHT * s);
        let (w, h) = title.dim_in_pixel();
        title
            .draw_text(
                &self.title,
                &(FONT, 20 * s)
                    .into_font()
                    .color(&BLACK)
                    .pos(text_anchor::Pos::new(
                        text_anchor::HPos::Center,
                        text_anchor::VPos::Center,
                    )),
                (w as i32 / 2, h as i32 / 2),
            )
            .map_err(plot_error)?;
        for (i, row) in layout.legend.iter().enumerate() {
            draw_legend_row(
                &legend,
                row,
                (20 * s) as i32,
                (i as u32 * LEGEND_ROW * s) as i32,
                s,
            )?;
        }
        let cells = body.split_evenly((layout.rows, layout.columns));
        for (panel, area) in self.panels.iter().zip(cells) {
            panel.draw(&area, s)?;
        }
        root.present().map_err(plot_error)
    }
}

struct Layout<'a> {
    rows: usize,
    columns: usize,
    /// Pixels (at scale 1) above the panels: the title and the legend.
    top: u32,
    legend: &'a [Vec<Entry>],
}

fn draw_legend_row<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    row: &[Entry],
    x0: i32,
    y0: i32,
    s: u32,
) -> Result<()> {
    let si = s as i32;
    let mid = y0 + LEGEND_ROW as i32 * si / 2;
    let text = |label: &str, x: i32, size: u32| {
        area.draw_text(
            label,
            &(FONT, size * s)
                .into_font()
                .color(&BLACK)
                .pos(text_anchor::Pos::new(
                    text_anchor::HPos::Left,
                    text_anchor::VPos::Center,
                )),
            (x, mid),
        )
        .map_err(plot_error)
    };
    let mut x = x0;
    for e in row {
        match e {
            Entry::Line {
                color,
                dashed,
                band,
                width,
                ..
            } => {
                let c = PALETTE[color % PALETTE.len()];
                if *band {
                    area.draw(&Rectangle::new(
                        [(x, mid - 7 * si), (x + 26 * si, mid + 7 * si)],
                        c.mix(0.22).filled(),
                    ))
                    .map_err(plot_error)?;
                }
                let style = c.stroke_width(width * s);
                if *dashed {
                    for k in 0..3 {
                        let a = x + k * 10 * si;
                        area.draw(&PathElement::new([(a, mid), (a + 6 * si, mid)], style))
                            .map_err(plot_error)?;
                    }
                } else {
                    area.draw(&PathElement::new([(x, mid), (x + 26 * si, mid)], style))
                        .map_err(plot_error)?;
                }
                x += 32 * si;
            }
            Entry::Marker {
                color,
                shape,
                hollow,
                ..
            } => {
                draw_shape(area, (x + 13 * si, mid), *shape, *color, 10.0, *hollow, s)?;
                x += 32 * si;
            }
            Entry::Scale { range, .. } => {
                let lo = number(range.0);
                text(&lo, x, 12)?;
                x += (text_width(&lo, 12) + 4) as i32 * si;
                for k in 0..80 {
                    let c = ViridisRGB::get_color_normalized(f64::from(k), 0.0, 79.0);
                    area.draw(&Rectangle::new(
                        [(x + k * si, mid - 7 * si), (x + (k + 1) * si, mid + 7 * si)],
                        c.filled(),
                    ))
                    .map_err(plot_error)?;
                }
                x += 84 * si;
                let hi = number(range.1);
                text(&hi, x, 12)?;
                x += (text_width(&hi, 12) + 12) as i32 * si;
            }
        }
        text(e.label(), x, 13)?;
        x += (text_width(e.label(), 13) + 22) as i32 * si;
    }
    Ok(())
}

/// A shape's outline `r` pixels from its centre, as offsets from it.
fn outline(shape: Shape, r: i32) -> Vec<(i32, i32)> {
    match shape {
        Shape::Circle => (0..20)
            .map(|k| {
                let a = f64::from(k) * std::f64::consts::TAU / 20.0;
                let r = f64::from(r);
                ((r * a.cos()).round() as i32, (r * a.sin()).round() as i32)
            })
            .collect(),
        Shape::Square => vec![(-r, -r), (r, -r), (r, r), (-r, r)],
    }
}

/// A marker's symbol as offsets from where it stands: filled, or a closed outline.
fn symbol(
    shape: Shape,
    color: usize,
    size: f64,
    hollow: bool,
    s: u32,
) -> (Vec<(i32, i32)>, ShapeStyle, bool) {
    let c = PALETTE[color % PALETTE.len()];
    let r = (size * f64::from(s) / 2.0).round().max(1.0) as i32;
    let mut points = outline(shape, r);
    if hollow {
        if let Some(&first) = points.first() {
            points.push(first);
        }
        (points, c.stroke_width(2 * s), false)
    } else {
        (points, c.filled(), true)
    }
}

fn draw_shape<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    shape: Shape,
    color: usize,
    size: f64,
    hollow: bool,
    s: u32,
) -> Result<()> {
    let (points, style, filled) = symbol(shape, color, size, hollow, s);
    let shifted: Vec<(i32, i32)> = points.iter().map(|p| (x + p.0, y + p.1)).collect();
    if filled {
        area.draw(&Polygon::new(shifted, style))
    } else {
        area.draw(&PathElement::new(shifted, style))
    }
    .map_err(plot_error)
}

impl Panel {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, s: u32) -> Result<()> {
        if self.log_x || self.log_y {
            return self.logged().draw_scaled(area, s, (self.log_x, self.log_y));
        }
        self.draw_scaled(area, s, (false, false))
    }

    /// The panel with its log axes' coordinates replaced by their log10.
    fn logged(&self) -> Panel {
        let (lx, ly) = (self.log_x, self.log_y);
        let log = |v: f64, on: bool| if on { v.log10() } else { v };
        let ok = |v: f64, on: bool| !on || v > 0.0;
        let mut p = self.clone();
        p.log_x = false;
        p.log_y = false;
        for line in &mut p.lines {
            line.points = line
                .points
                .iter()
                .filter(|q| ok(q[0], lx) && ok(q[1], ly))
                .map(|q| [log(q[0], lx), log(q[1], ly)])
                .collect();
            line.band = line
                .band
                .iter()
                .filter(|b| ok(b[0], lx) && ok(b[1], ly) && ok(b[2], ly))
                .map(|b| [log(b[0], lx), log(b[1], ly), log(b[2], ly)])
                .collect();
        }
        for m in &mut p.markers {
            m.at = [log(m.at[0], lx), log(m.at[1], ly)];
        }
        p.x_range = self.x_range.map(|(a, b)| (log(a, lx), log(b, lx)));
        p.y_range = self.y_range.map(|(a, b)| (log(a, ly), log(b, ly)));
        p
    }

    fn draw_scaled<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        s: u32,
        (log_x, log_y): (bool, bool),
    ) -> Result<()> {
        let (margin, x_area, y_area) = (10 * s, 40 * s, 62 * s);
        let area = if self.title.is_empty() {
            area.clone()
        } else {
            area.titled(&self.title, (FONT, 15 * s).into_font())
                .map_err(plot_error)?
        };
        let (x_range, y_range) = self.ranges(area.dim_in_pixel(), (margin, x_area, y_area));
        let mut chart = ChartBuilder::on(&area)
            .margin(margin)
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
            .map_err(plot_error)?;
        let mut mesh = chart.configure_mesh();
        if let Some((x, y)) = self.ticks {
            mesh.x_labels(x).y_labels(y);
        }
        if self.no_axes {
            mesh.disable_mesh().disable_axes();
        }
        mesh.x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style((FONT, 12 * s).into_font())
            .axis_desc_style((FONT, 13 * s).into_font())
            .x_label_formatter(&|v| {
                if log_x {
                    return power_of_ten(*v);
                }
                if self.x_names.is_empty() {
                    return number(*v);
                }
                let whole = v.round();
                match self.x_names.get(whole as usize) {
                    Some(name) if (v - whole).abs() < 1e-6 && whole >= 0.0 => name.clone(),
                    _ => String::new(),
                }
            })
            .y_label_formatter(&|v| if log_y { power_of_ten(*v) } else { number(*v) })
            .bold_line_style(BLACK.mix(0.08).stroke_width(s))
            .light_line_style(WHITE.mix(0.0))
            .axis_style(BLACK.mix(0.6).stroke_width(s))
            .draw()
            .map_err(plot_error)?;
        let (lo, hi) = self.dot_range;
        let scale = |v: f64| ViridisRGB::get_color_normalized(v, lo, hi.max(lo + 1e-12));
        chart
            .draw_series(self.cells.iter().map(|c| {
                let corners = [
                    (c.corners[0][0], c.corners[0][1]),
                    (c.corners[1][0], c.corners[1][1]),
                ];
                Rectangle::new(corners, scale(c.value).filled())
            }))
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

        for line in &self.lines {
            let color = PALETTE[line.color % PALETTE.len()];
            if !line.band.is_empty() {
                let upper = line.band.iter().map(|b| (b[0], b[2]));
                let lower = line.band.iter().rev().map(|b| (b[0], b[1]));
                let outline: Vec<(f64, f64)> = upper.chain(lower).collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        outline,
                        color.mix(0.22).filled(),
                    )))
                    .map_err(plot_error)?;
            }
        }
        for line in &self.lines {
            let color = PALETTE[line.color % PALETTE.len()];
            let points = line.points.iter().map(|p| (p[0], p[1]));
            let style = color.stroke_width(line.stroke() * s);
            if line.dashed {
                chart.draw_series(DashedLineSeries::new(points, 6 * s, 4 * s, style))
            } else {
                chart.draw_series(LineSeries::new(points, style))
            }
            .map_err(plot_error)?;
        }
        // Dots above the lines: a chart's own gridlines (a ternary plot's) stay beneath.
        chart
            .draw_series(
                self.dots
                    .iter()
                    .map(|d| Circle::new((d.at[0], d.at[1]), 7 * s, scale(d.value).filled())),
            )
            .map_err(plot_error)?;
        for m in &self.markers {
            let (points, style, filled) = symbol(m.shape, m.color, m.size, m.hollow, s);
            let at = (m.at[0], m.at[1]);
            if filled {
                chart.draw_series(std::iter::once(
                    EmptyElement::at(at) + Polygon::new(points, style),
                ))
            } else {
                chart.draw_series(std::iter::once(
                    EmptyElement::at(at) + PathElement::new(points, style),
                ))
            }
            .map_err(plot_error)?;
        }
        for n in &self.notes {
            let size = if n.title { 16 } else { 12 } * s;
            let ink = BLACK.mix(if n.title { 1.0 } else { 0.7 });
            let style =
                TextStyle::from((FONT, size).into_font())
                    .color(&ink)
                    .pos(text_anchor::Pos::new(
                        text_anchor::HPos::Center,
                        text_anchor::VPos::Center,
                    ));
            chart
                .draw_series(std::iter::once(Text::new(
                    n.text.clone(),
                    (n.at[0], n.at[1]),
                    style,
                )))
                .map_err(plot_error)?;
        }
        Ok(())
    }

    /// The axis ranges: fixed, or fitted to the data; with `equal_aspect`, the shorter one
    /// widened about its centre so a unit is as long on both axes, given the panel's pixels.
    fn ranges(
        &self,
        pixels: (u32, u32),
        (margin, x_area, y_area): (u32, u32, u32),
    ) -> ((f64, f64), (f64, f64)) {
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
        for c in &self.cells {
            for p in &c.corners {
                xs.add(p[0]);
                ys.add(p[1]);
            }
        }
        for d in &self.dots {
            xs.add(d.at[0]);
            ys.add(d.at[1]);
        }
        for m in &self.markers {
            xs.add(m.at[0]);
            ys.add(m.at[1]);
        }
        let pad = if self.equal_aspect { 0.05 } else { 0.0 };
        let mut x = self.x_range.unwrap_or_else(|| xs.padded(pad));
        let mut y = self.y_range.unwrap_or_else(|| ys.padded(0.05));
        if self.equal_aspect {
            let w = f64::from(pixels.0.saturating_sub(2 * margin + y_area).max(1));
            let h = f64::from(pixels.1.saturating_sub(2 * margin + x_area).max(1));
            let per_px = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
            let widen = |r: (f64, f64), px: f64| {
                let (c, half) = ((r.0 + r.1) / 2.0, per_px * px / 2.0);
                (c - half, c + half)
            };
            x = widen(x, w);
            y = widen(y, h);
        }
        (x, y)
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

/// The `q`-quantile (0..=1) of `values`, linearly interpolated between order statistics;
/// `None` for no values.
pub fn quantile(values: &mut [f64], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let at = q.clamp(0.0, 1.0) * (values.len() - 1) as f64;
    let (i, frac) = (at.floor() as usize, at.fract());
    let next = values[(i + 1).min(values.len() - 1)];
    Some(values[i] + frac * (next - values[i]))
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
    fn a_figure_is_written_as_svg_and_a_png_at_twice_its_size() {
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
                    markers: vec![Marker {
                        label: "start".into(),
                        at: [0.0, 0.0],
                        size: 8.0,
                        ..Marker::default()
                    }],
                    ..Panel::default()
                },
                Panel {
                    title: "pool".into(),
                    rects: vec![[[0.0, 0.0], [1.0, 1.0]]],
                    equal_aspect: true,
                    ..Panel::default()
                },
            ],
            columns: 2,
            panel_size: (400, 300),
        };
        let [svg, png] = figure.save(&tmp.path().join("fig")).unwrap();
        let svg_text = std::fs::read_to_string(svg).unwrap();
        assert!(svg_text.contains("Elbow roll") && svg_text.contains("reproduction"));
        assert!(svg_text.contains("start"));
        let png_bytes = std::fs::read(png).unwrap();
        assert_eq!(&png_bytes[1..4], b"PNG");
        // The IHDR chunk: width and height, big-endian, at bytes 16..24.
        let width = u32::from_be_bytes(png_bytes[16..20].try_into().unwrap());
        assert_eq!(width, 2 * 800, "two 400-pixel panels, doubled");
    }

    #[test]
    fn equal_aspect_gives_both_axes_the_same_scale() {
        let panel = Panel {
            lines: vec![Line {
                points: vec![[0.0, 0.0], [2.0, 0.5]],
                ..Line::default()
            }],
            equal_aspect: true,
            ..Panel::default()
        };
        let (x, y) = panel.ranges((500, 300), (10, 40, 60));
        let per_px_x = (x.1 - x.0) / f64::from(500 - 20 - 60);
        let per_px_y = (y.1 - y.0) / f64::from(300 - 20 - 40);
        assert!((per_px_x - per_px_y).abs() < 1e-12, "{x:?} {y:?}");
        assert!(x.0 <= 0.0 && x.1 >= 2.0 && y.0 <= 0.0 && y.1 >= 0.5);
    }

    #[test]
    fn log_ticks_read_as_two_significant_digits() {
        assert_eq!(power_of_ten(1.5), "32");
        assert_eq!(power_of_ten(0.0), "1");
        assert_eq!(power_of_ten(-2.5), "0.0032");
        assert_eq!(power_of_ten(6.158), "1.4e6");
        assert_eq!(power_of_ten(3.0), "1000");
    }

    #[test]
    fn quantiles_interpolate_and_stay_within_the_values() {
        let mut v = vec![3.0, 0.0, 1.0, 2.0];
        assert_eq!(quantile(&mut v, 0.0), Some(0.0));
        assert_eq!(quantile(&mut v, 1.0), Some(3.0));
        assert_eq!(quantile(&mut v, 0.5), Some(1.5));
        assert_eq!(quantile(&mut [], 0.5), None);
    }
}
