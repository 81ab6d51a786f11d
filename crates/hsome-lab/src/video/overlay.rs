//! Captions and paths drawn onto rendered frames, with the report's own font (compiled into
//! the binary, so a video looks the same on every machine).

use crate::plots::{FONT, register_font};
use anyhow::{Result, anyhow};
use plotters::prelude::*;

/// A line of text at (x, y) pixels from the top left of the frame.
struct Text<'a> {
    x: i32,
    y: i32,
    text: &'a str,
    size: f64,
}

/// Darkens the band `y0..y1` of the frame (`width` wide) and writes `lines` on it in white.
fn caption(
    rgb: &mut [u8],
    (width, height): (u32, u32),
    (y0, y1): (u32, u32),
    lines: &[Text<'_>],
) -> Result<()> {
    register_font();
    for y in y0.min(height)..y1.min(height) {
        let row = (y * width * 3) as usize;
        for v in &mut rgb[row..row + (width * 3) as usize] {
            *v = (f32::from(*v) * 0.35) as u8;
        }
    }
    let area = BitMapBackend::with_buffer(rgb, (width, height)).into_drawing_area();
    for l in lines {
        area.draw_text(
            l.text,
            &(FONT, l.size).into_font().color(&WHITE),
            (l.x, l.y),
        )
        .map_err(|e| anyhow!("drawing a caption: {e:?}"))?;
    }
    area.present()
        .map_err(|e| anyhow!("drawing a caption: {e:?}"))
}

/// Darkens the top `band` rows of a frame of side-by-side panes `pane_width` wide and writes
/// each pane's `lines` on it, `font` pixels high.
pub(crate) fn pane_captions<L: AsRef<[String]>>(
    rgb: &mut [u8],
    size: (u32, u32),
    band: u32,
    pane_width: u32,
    font: f64,
    lines: &[L],
) -> Result<()> {
    let mut texts = Vec::new();
    for (p, l) in lines.iter().enumerate() {
        for (j, line) in l.as_ref().iter().enumerate() {
            texts.push(Text {
                x: (p as u32 * pane_width) as i32 + 6,
                y: 3 + (j as f64 * font * 1.2) as i32,
                text: line,
                size: font,
            });
        }
    }
    caption(rgb, size, (0, band), &texts)
}

/// Draws a polyline of pixel points in `colour` onto a frame, `x0` pixels from its left,
/// clipped to the pane `x0..x0 + pane_width`.
pub(crate) fn path(
    rgb: &mut [u8],
    (width, height): (u32, u32),
    (x0, pane_width): (u32, u32),
    points: &[(f64, f64)],
    colour: [u8; 3],
) {
    let mut put = |x: f64, y: f64| {
        let (x, y) = (x.round(), y.round());
        if x < 0.0 || y < 0.0 || x >= f64::from(pane_width) || y >= f64::from(height) {
            return;
        }
        let (x, y) = (x as u32 + x0, y as u32);
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let (px, py) = (x + dx, y + dy);
            if px < x0 + pane_width && py < height {
                let i = ((py * width + px) * 3) as usize;
                rgb[i..i + 3].copy_from_slice(&colour);
            }
        }
    };
    for pair in points.windows(2) {
        let ((ax, ay), (bx, by)) = (pair[0], pair[1]);
        let steps = (bx - ax)
            .abs()
            .max((by - ay).abs())
            .ceil()
            .clamp(1.0, 4096.0) as usize;
        for k in 0..=steps {
            let u = k as f64 / steps as f64;
            put(ax + u * (bx - ax), ay + u * (by - ay));
        }
    }
}
