//! A video written twice from the same RGB frames: an animated GIF, which markdown viewers
//! show inline, and an MP4 (H.264), which browsers and players play. Pure Rust around
//! OpenH264's encoder (compiled from its bundled source); nothing external runs.
//!
//! The GIF has one palette for the whole video, learnt from its first frame, and stores of
//! each later frame only the rectangle that changed, with unchanged pixels transparent: the
//! cameras of these videos stand still or follow smoothly, so most of a frame repeats the
//! one before and the file stays small.

use crate::output::Staged;
use anyhow::{Context, Result, bail};
use std::collections::HashMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The GIF shows at most this many frames a second (every k-th frame of the MP4).
const GIF_MAX_FPS: u32 = 15;

/// The palette index left transparent in every GIF frame after the first.
const TRANSPARENT: u8 = 255;

/// What a finished video is.
#[derive(Debug, Clone)]
pub struct Encoded {
    pub gif: PathBuf,
    pub mp4: PathBuf,
    pub frames: usize,
    pub fps: u32,
    pub gif_bytes: u64,
    pub mp4_bytes: u64,
}

impl Encoded {
    /// The MP4's duration, s.
    pub fn seconds(&self) -> f64 {
        self.frames as f64 / f64::from(self.fps)
    }
}

/// Writes `<stem>.gif` and `<stem>.mp4`, frame by frame.
pub struct VideoWriter {
    width: u32,
    height: u32,
    fps: u32,
    frames: usize,
    gif_every: usize,
    gif: gif::Encoder<BufWriter<Staged>>,
    palette: Option<Palette>,
    previous: Vec<u8>,
    h264: openh264::encoder::Encoder,
    yuv: openh264::formats::YUVBuffer,
    mp4: mp4::Mp4Writer<BufWriter<Staged>>,
    track: bool,
    sps_pps: Option<(Vec<u8>, Vec<u8>)>,
    gif_path: PathBuf,
    mp4_path: PathBuf,
}

impl std::fmt::Debug for VideoWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VideoWriter")
            .field("size", &(self.width, self.height))
            .field("fps", &self.fps)
            .field("frames", &self.frames)
            .finish_non_exhaustive()
    }
}

impl VideoWriter {
    /// Starts `<stem>.gif` and `<stem>.mp4` of `width` x `height` (even) at `fps`.
    pub fn create(stem: &Path, width: u32, height: u32, fps: u32) -> Result<Self> {
        if !width.is_multiple_of(2) || !height.is_multiple_of(2) || width > 4096 || height > 4096 {
            bail!("a video's width and height must be even and at most 4096, got {width}x{height}");
        }
        if !(1..=120).contains(&fps) {
            bail!("a video's frame rate must be 1 to 120, got {fps}");
        }
        let gif_path = stem.with_extension("gif");
        let mp4_path = stem.with_extension("mp4");
        // Both files are written under temporary names and renamed into place by `finish`:
        // a kill, a full disk or an error leaves the videos that were there.
        let create = |p: &Path| Staged::create(p).map(BufWriter::new);
        let mut gif = gif::Encoder::new(
            create(&gif_path)?,
            u16::try_from(width)?,
            u16::try_from(height)?,
            &[],
        )
        .with_context(|| format!("writing {}", gif_path.display()))?;
        gif.set_repeat(gif::Repeat::Infinite)
            .with_context(|| format!("writing {}", gif_path.display()))?;
        let config = openh264::encoder::EncoderConfig::new()
            .max_frame_rate(openh264::encoder::FrameRate::from_hz(fps as f32))
            // No rate control: every frame at OpenH264's fixed quality, none skipped (rate
            // control would skip frames, and the frame count must match the duration).
            .rate_control_mode(openh264::encoder::RateControlMode::Off)
            .skip_frames(false)
            .debug(false)
            .intra_frame_period(openh264::encoder::IntraFramePeriod::from_num_frames(
                2 * fps,
            ));
        let h264 = openh264::encoder::Encoder::with_api_config(
            openh264::OpenH264API::from_source(),
            config,
        )
        .context("starting the H.264 encoder")?;
        let mp4_config = mp4::Mp4Config {
            major_brand: mp4::FourCC::from(*b"isom"),
            minor_version: 512,
            compatible_brands: [*b"isom", *b"iso2", *b"avc1", *b"mp41"]
                .map(mp4::FourCC::from)
                .to_vec(),
            timescale: 1000,
        };
        let mp4 = mp4::Mp4Writer::write_start(create(&mp4_path)?, &mp4_config)
            .with_context(|| format!("writing {}", mp4_path.display()))?;
        Ok(Self {
            width,
            height,
            fps,
            frames: 0,
            gif_every: fps.div_ceil(GIF_MAX_FPS) as usize,
            gif,
            palette: None,
            previous: Vec::new(),
            h264,
            yuv: openh264::formats::YUVBuffer::new(width as usize, height as usize),
            mp4,
            track: false,
            sps_pps: None,
            gif_path,
            mp4_path,
        })
    }

    /// Appends one frame: RGB, row by row from the top, `width * height * 3` bytes.
    pub fn push(&mut self, rgb: &[u8]) -> Result<()> {
        let (w, h) = (self.width as usize, self.height as usize);
        if rgb.len() != w * h * 3 {
            bail!("a frame of {} bytes is not {w}x{h} RGB", rgb.len());
        }
        if self.frames.is_multiple_of(self.gif_every) {
            self.push_gif(rgb)?;
        }
        self.push_mp4(rgb)?;
        self.frames += 1;
        Ok(())
    }

    fn push_gif(&mut self, rgb: &[u8]) -> Result<()> {
        let (w, h) = (self.width as usize, self.height as usize);
        let shown = self.frames / self.gif_every;
        // Delays in hundredths of a second, rounded so that they add up to the true time.
        let cs =
            |k: usize| (k as f64 * 100.0 * self.gif_every as f64 / f64::from(self.fps)).round();
        let delay = (cs(shown + 1) - cs(shown)) as u16;
        let palette = self.palette.get_or_insert_with(|| Palette::learn(rgb));
        let mut frame = if self.previous.is_empty() {
            let indices: Vec<u8> = rgb.chunks_exact(3).map(|p| palette.index(p)).collect();
            gif::Frame {
                width: self.width as u16,
                height: self.height as u16,
                buffer: indices.into(),
                palette: Some(palette.colours.clone()),
                ..gif::Frame::default()
            }
        } else {
            // The rectangle of pixels that changed; the rest shows through.
            let changed = |i: usize| rgb[3 * i..3 * i + 3] != self.previous[3 * i..3 * i + 3];
            let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
            for y in 0..h {
                for x in 0..w {
                    if changed(y * w + x) {
                        x0 = x0.min(x);
                        x1 = x1.max(x + 1);
                        y0 = y0.min(y);
                        y1 = y1.max(y + 1);
                    }
                }
            }
            if x1 <= x0 {
                (x0, y0, x1, y1) = (0, 0, 1, 1);
            }
            let mut indices = Vec::with_capacity((x1 - x0) * (y1 - y0));
            for y in y0..y1 {
                for x in x0..x1 {
                    let i = y * w + x;
                    indices.push(if changed(i) {
                        palette.index(&rgb[3 * i..3 * i + 3])
                    } else {
                        TRANSPARENT
                    });
                }
            }
            gif::Frame {
                left: x0 as u16,
                top: y0 as u16,
                width: (x1 - x0) as u16,
                height: (y1 - y0) as u16,
                buffer: indices.into(),
                transparent: Some(TRANSPARENT),
                palette: Some(palette.colours.clone()),
                ..gif::Frame::default()
            }
        };
        frame.delay = delay;
        frame.dispose = gif::DisposalMethod::Keep;
        self.gif
            .write_frame(&frame)
            .with_context(|| format!("writing {}", self.gif_path.display()))?;
        // Compare the next frame with this render, not with its quantised picture: a pixel
        // that renders the same is left transparent and keeps the colour it was given.
        if self.previous.is_empty() {
            self.previous = rgb.to_vec();
        } else {
            self.previous.copy_from_slice(rgb);
        }
        Ok(())
    }

    fn push_mp4(&mut self, rgb: &[u8]) -> Result<()> {
        let (w, h) = (self.width as usize, self.height as usize);
        self.yuv
            .read_rgb8(openh264::formats::RgbSliceU8::new(rgb, (w, h)));
        let stream = self
            .h264
            .encode(&self.yuv)
            .context("encoding an H.264 frame")?
            .to_vec();
        let mut sample = Vec::with_capacity(stream.len() + 16);
        let mut sync = false;
        for nal in openh264::nal_units(&stream) {
            let body = strip_start_code(nal);
            let Some(&header) = body.first() else {
                continue;
            };
            match header & 0x1f {
                7 => {
                    let pps = self.sps_pps.get_or_insert_with(Default::default);
                    pps.0 = body.to_vec();
                }
                8 => {
                    let pps = self.sps_pps.get_or_insert_with(Default::default);
                    pps.1 = body.to_vec();
                }
                kind => {
                    sync |= kind == 5;
                    sample.extend_from_slice(&u32::try_from(body.len())?.to_be_bytes());
                    sample.extend_from_slice(body);
                }
            }
        }
        if !self.track {
            let Some((sps, pps)) = self.sps_pps.clone() else {
                bail!("the H.264 encoder's first frame carries no parameter sets");
            };
            let avc = mp4::AvcConfig {
                width: self.width as u16,
                height: self.height as u16,
                seq_param_set: sps,
                pic_param_set: pps,
            };
            let track = mp4::TrackConfig {
                track_type: mp4::TrackType::Video,
                timescale: self.fps * 1000,
                language: "und".into(),
                media_conf: mp4::MediaConfig::AvcConfig(avc),
            };
            self.mp4
                .add_track(&track)
                .with_context(|| format!("writing {}", self.mp4_path.display()))?;
            self.track = true;
        }
        let sample = mp4::Mp4Sample {
            start_time: self.frames as u64 * 1000,
            duration: 1000,
            rendering_offset: 0,
            is_sync: sync,
            bytes: sample.into(),
        };
        self.mp4
            .write_sample(1, &sample)
            .with_context(|| format!("writing {}", self.mp4_path.display()))
    }

    /// Finishes both files.
    pub fn finish(mut self) -> Result<Encoded> {
        if self.frames == 0 {
            bail!("a video needs at least one frame");
        }
        self.mp4
            .write_end()
            .with_context(|| format!("writing {}", self.mp4_path.display()))?;
        let mp4 = self
            .mp4
            .into_writer()
            .into_inner()
            .map_err(std::io::IntoInnerError::into_error)
            .with_context(|| format!("writing {}", self.mp4_path.display()))?;
        let gif = self
            .gif
            .into_inner()
            .with_context(|| format!("writing {}", self.gif_path.display()))?
            .into_inner()
            .map_err(std::io::IntoInnerError::into_error)
            .with_context(|| format!("writing {}", self.gif_path.display()))?;
        let (mp4_bytes, gif_bytes) = (mp4.commit()?, gif.commit()?);
        Ok(Encoded {
            gif_bytes,
            mp4_bytes,
            gif: self.gif_path,
            mp4: self.mp4_path,
            frames: self.frames,
            fps: self.fps,
        })
    }
}

fn strip_start_code(nal: &[u8]) -> &[u8] {
    nal.strip_prefix(&[0, 0, 0, 1])
        .or_else(|| nal.strip_prefix(&[0, 0, 1]))
        .unwrap_or(nal)
}

/// 255 colours learnt from one frame (NeuQuant), the 256th left for transparency, and a
/// cache of the colours already looked up.
struct Palette {
    quant: color_quant::NeuQuant,
    colours: Vec<u8>,
    cache: HashMap<[u8; 3], u8>,
}

impl Palette {
    fn learn(rgb: &[u8]) -> Self {
        // Each overlay ink as a swatch of 1 % of the frame's pixels: NeuQuant then keeps an
        // entry for it, where the first frame alone would map a thin line to the floor's grey.
        let swatch = (rgb.len() / 3 / 100).max(16);
        let inks = super::overlay::ink::ALL
            .iter()
            .flat_map(|c| std::iter::repeat_n(c.as_slice(), swatch))
            .flatten()
            .copied();
        let rgba: Vec<u8> = rgb
            .iter()
            .copied()
            .chain(inks)
            .collect::<Vec<u8>>()
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect();
        let quant = color_quant::NeuQuant::new(10, 255, &rgba);
        let mut colours = quant.color_map_rgb();
        colours.resize(256 * 3, 0);
        Self {
            quant,
            colours,
            cache: HashMap::new(),
        }
    }

    fn index(&mut self, p: &[u8]) -> u8 {
        let key = [p[0], p[1], p[2]];
        *self
            .cache
            .entry(key)
            .or_insert_with(|| self.quant.index_of(&[p[0], p[1], p[2], 255]) as u8)
    }
}

/// The number of frames and the duration (s) of an MP4's first track, from its header.
pub fn mp4_frames(path: &Path) -> Result<(u32, f64)> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let size = bytes.len() as u64;
    let reader = mp4::Mp4Reader::read_header(std::io::Cursor::new(bytes), size)
        .with_context(|| format!("reading {}", path.display()))?;
    let (&id, track) = reader
        .tracks()
        .iter()
        .next()
        .ok_or_else(|| anyhow::anyhow!("{} has no track", path.display()))?;
    Ok((reader.sample_count(id)?, track.duration().as_secs_f64()))
}

/// Reads an MP4 written by [`VideoWriter`] back: its duration and every frame decoded to
/// RGB (for tests).
#[cfg(test)]
pub(crate) fn decode_mp4(path: &Path) -> Result<(f64, Vec<Vec<u8>>)> {
    let bytes = std::fs::read(path)?;
    let size = bytes.len() as u64;
    let mut reader = mp4::Mp4Reader::read_header(std::io::Cursor::new(bytes), size)?;
    let (&id, track) = reader
        .tracks()
        .iter()
        .next()
        .ok_or_else(|| anyhow::anyhow!("no track"))?;
    let (w, h) = (usize::from(track.width()), usize::from(track.height()));
    let seconds = track.duration().as_secs_f64();
    let mut sps_pps = Vec::new();
    for p in [
        track.sequence_parameter_set()?,
        track.picture_parameter_set()?,
    ] {
        sps_pps.extend_from_slice(&[0, 0, 0, 1]);
        sps_pps.extend_from_slice(p);
    }
    let count = reader.sample_count(id)?;
    let mut decoder = openh264::decoder::Decoder::new()?;
    decoder.decode(&sps_pps)?;
    let mut frames = Vec::new();
    for s in 1..=count {
        let Some(sample) = reader.read_sample(id, s)? else {
            continue;
        };
        // Length-prefixed NAL units back to Annex B.
        let mut annex_b = Vec::new();
        let mut rest: &[u8] = &sample.bytes;
        while rest.len() > 4 {
            let n = u32::from_be_bytes([rest[0], rest[1], rest[2], rest[3]]) as usize;
            annex_b.extend_from_slice(&[0, 0, 0, 1]);
            annex_b.extend_from_slice(&rest[4..4 + n]);
            rest = &rest[4 + n..];
        }
        if let Some(yuv) = decoder.decode(&annex_b)? {
            let mut rgb = vec![0; w * h * 3];
            yuv.write_rgb8(&mut rgb);
            frames.push(rgb);
        }
    }
    Ok((seconds, frames))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A moving square on a grey ground, frame `k`.
    fn frame(w: usize, h: usize, k: usize) -> Vec<u8> {
        let mut rgb = vec![90u8; w * h * 3];
        for y in 10..20 {
            for x in (2 * k)..(2 * k + 10) {
                let i = (y * w + x % w) * 3;
                rgb[i..i + 3].copy_from_slice(&[230, 40, 40]);
            }
        }
        rgb
    }

    #[test]
    fn the_frame_count_matches_the_duration_in_both_files() -> Result<()> {
        let dir = tempfile::tempdir()?;
        let (w, h, fps, n) = (64, 48, 10, 25);
        let mut video = VideoWriter::create(&dir.path().join("v"), w, h, fps)?;
        for k in 0..n {
            video.push(&frame(w as usize, h as usize, k))?;
        }
        let done = video.finish()?;
        assert_eq!(done.frames, n);
        assert!((done.seconds() - 2.5).abs() < 1e-9);
        let (samples, seconds) = mp4_frames(&done.mp4)?;
        assert_eq!(samples as usize, n);
        assert!((seconds - 2.5).abs() < 1e-3, "{seconds}");
        let (_, frames) = decode_mp4(&done.mp4)?;
        assert_eq!(frames.len(), n, "every sample decodes to a frame");
        // The square moved: the last frame is red where the first was grey.
        let red = |f: &[u8], x: usize, y: usize| f[(y * w as usize + x) * 3] > 180;
        assert!(red(&frames[0], 5, 15) && !red(&frames[0], 53, 15));
        assert!(red(&frames[n - 1], 53, 15));
        // The GIF: one frame per video frame at 10 frames/s, 2.5 s in all.
        let mut decoder = gif::DecodeOptions::new().read_info(std::fs::File::open(&done.gif)?)?;
        let (mut count, mut centiseconds) = (0, 0u32);
        while let Some(f) = decoder.read_next_frame()? {
            count += 1;
            centiseconds += u32::from(f.delay);
        }
        assert_eq!(count, n);
        assert_eq!(centiseconds, 250);
        Ok(())
    }

    #[test]
    fn bad_sizes_and_rates_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        assert!(VideoWriter::create(&dir.path().join("a"), 63, 48, 10).is_err());
        assert!(VideoWriter::create(&dir.path().join("b"), 64, 48, 0).is_err());
        let mut v = VideoWriter::create(&dir.path().join("c"), 64, 48, 10).unwrap();
        assert!(v.push(&[0; 10]).is_err());
    }

    /// Writes every 30th frame of the MP4 named by HSOME_VIDEO_LOOK as PNG beside it.
    #[test]
    #[ignore = "a tool for looking at a video: HSOME_VIDEO_LOOK=path.mp4"]
    fn look() -> Result<()> {
        let Some(path) = std::env::var_os("HSOME_VIDEO_LOOK") else {
            return Ok(());
        };
        let path = PathBuf::from(path);
        let (seconds, frames) = decode_mp4(&path)?;
        let bytes = std::fs::read(&path)?;
        let size = bytes.len() as u64;
        let reader = mp4::Mp4Reader::read_header(std::io::Cursor::new(bytes), size)?;
        let track = reader
            .tracks()
            .values()
            .next()
            .ok_or_else(|| anyhow::anyhow!("no track"))?;
        let (w, h) = (u32::from(track.width()), u32::from(track.height()));
        println!("{seconds} s, {} frames", frames.len());
        for (k, f) in frames.iter().enumerate().step_by(30) {
            sim_mujoco::render::write_png(&path.with_extension(format!("{k:04}.png")), f, w, h)?;
        }
        Ok(())
    }
}
