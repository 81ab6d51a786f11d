//! Captions and paths drawn onto rendered frames, with the report's own font (compiled into
//! the binary, so a video looks the same on every machine).

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use anyhow::{Result, anyhow};

/// The colours the videos draw over their frames. The GIF's palette is learnt with each of
/// them, so a thin line keeps its colour even where the first frame has none of it.
pub(crate) mod ink {
    pub const WHITE: [u8; 3] = [255, 255, 255];
    pub const GREY: [u8; 3] = [150, 150, 150];
    /// The figures' bluish green: a demonstration.
    pub const DEMONSTRATION: [u8; 3] = [0, 158, 115];
    /// The figures' vermilion: a reproduction's path (LASA).
    pub const REPRODUCTION: [u8; 3] = [213, 94, 0];
    /// Reddish purple: the swim's path, apart from the eyes' yellow rays and the grey floor.
    pub const SWIM_PATH: [u8; 3] = [204, 60, 160];
    /// The figures' sky blue: the receiver's skin taxels.
    pub const SKIN: [u8; 3] = [86, 180, 233];
    /// The Okabe-Ito yellow: a contact force, apart from the orange arm and the blue skin.
    pub const FORCE: [u8; 3] = [240, 228, 66];
    pub const ALL: [[u8; 3]; 7] = [
        WHITE,
        GREY,
        DEMONSTRATION,
        REPRODUCTION,
        SWIM_PATH,
        SKIN,
        FORCE,
    ];
}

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
    for y in y0.min(height)..y1.min(height) {
        let row = (y * width * 3) as usize;
        for v in &mut rgb[row..row + (width * 3) as usize] {
            *v = (f32::from(*v) * 0.35) as u8;
        }
    }
    let font = FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT)
        .map_err(|e| anyhow!("the captions' font: {e}"))?;
    for l in lines {
        write(rgb, (width, height), &font, l);
    }
    Ok(())
}

/// Writes one line in white, its top at `l.y`: each glyph placed at its caret (with the
/// font's kerning) and drawn at its own pixel bounds, so side bearings keep their spacing.
fn write(rgb: &mut [u8], (width, height): (u32, u32), font: &FontRef<'_>, l: &Text<'_>) {
    let scaled = font.as_scaled(PxScale::from(l.size as f32));
    let mut caret = point(l.x as f32, l.y as f32 + scaled.ascent());
    let mut previous = None;
    for c in l.text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = previous {
            caret.x += scaled.kern(p, id);
        }
        previous = Some(id);
        let glyph = id.with_scale_and_position(scaled.scale(), caret);
        caret.x += scaled.h_advance(id);
        let Some(outline) = font.outline_glyph(glyph) else {
            continue;
        };
        let bounds = outline.px_bounds();
        outline.draw(|gx, gy, coverage| {
            let (x, y) = (
                bounds.min.x as i64 + i64::from(gx),
                bounds.min.y as i64 + i64::from(gy),
            );
            if x < 0 || y < 0 || x >= i64::from(width) || y >= i64::from(height) {
                return;
            }
            let i = ((y as usize) * width as usize + x as usize) * 3;
            for v in &mut rgb[i..i + 3] {
                *v = (f32::from(*v) * (1.0 - coverage) + 255.0 * coverage) as u8;
            }
        });
    }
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
