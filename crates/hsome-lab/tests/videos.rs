//! The videos of a run: `hsome experiment` puts the first trial's in report.md, `hsome video`
//! renders any trial again, and a run folder whose summary the re-simulation contradicts is
//! refused. Needs an EGL device (Mesa's software one works headless).

#![cfg(feature = "video")]

use hsome_lab::experiment::{self, RunOptions, progress::Progress};
use hsome_lab::plan::Override;
use hsome_lab::video::{self, Trials, VideoOptions};
use std::path::Path;

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(format!("{name}.toml"))
        .display()
        .to_string()
}

#[test]
fn a_run_reports_a_video_of_its_first_trial_and_any_trial_renders_again() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let options = RunOptions {
        scenario: scenario("double-tap"),
        overrides: ["trials=2", "criteria.min_success=0"]
            .iter()
            .map(|s| Override::parse(s).unwrap())
            .collect(),
        out: Some(out.clone()),
        runs: dir.path().to_path_buf(),
        threads: Some(2),
        progress: Progress::hidden(),
    };
    let finished = experiment::run(&options).unwrap();
    let report = std::fs::read_to_string(finished.folder.join("report.md")).unwrap();
    assert!(
        report.contains("![trial 0](videos/trial-00.gif)"),
        "{report}"
    );
    assert!(report.contains("(videos/trial-00.mp4)"), "{report}");
    let mp4 = finished.folder.join("videos/trial-00.mp4");
    let (frames, seconds) = video::mp4_frames(&mp4).unwrap();
    assert_eq!(
        f64::from(frames),
        (seconds * f64::from(video::REPORT_FPS)).round(),
        "{frames} frames in {seconds} s"
    );
    // A tapping trial lasts about 12 s; the video lasts as long as its longer pane.
    assert!((10.0..20.0).contains(&seconds), "{seconds} s");
    let gif = std::fs::metadata(finished.folder.join("videos/trial-00.gif")).unwrap();
    let mp4_size = std::fs::metadata(&mp4).unwrap();
    assert!(gif.len() < 5_000_000 && mp4_size.len() < 5_000_000);

    // The second trial, small and slow: frames match its duration at the asked rate.
    let small = VideoOptions {
        trials: Trials::One(1),
        fps: 4,
        size: (160, 120),
    };
    let done = hsome_lab::replay::render_run(&finished.folder, &small).unwrap();
    assert_eq!(done.len(), 1);
    let (frames, seconds) = video::mp4_frames(&done[0].video.mp4).unwrap();
    assert_eq!(frames as usize, done[0].video.frames);
    assert_eq!(f64::from(frames), (seconds * 4.0).round());

    // A trial that does not exist, and a summary the trial does not reproduce.
    let none = VideoOptions {
        trials: Trials::One(2),
        ..small.clone()
    };
    let err = hsome_lab::replay::render_run(&finished.folder, &none).unwrap_err();
    assert!(format!("{err:#}").contains("--trial 2"), "{err:#}");
    let path = finished.folder.join("summary.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let taps = summary["per_trial"][1]["taps"].as_u64().unwrap();
    summary["per_trial"][1]["taps"] = serde_json::json!(taps + 1);
    std::fs::write(&path, serde_json::to_string(&summary).unwrap()).unwrap();
    let err = hsome_lab::replay::render_run(&finished.folder, &small).unwrap_err();
    assert!(
        format!("{err:#}").contains("does not give the outcome"),
        "{err:#}"
    );
}
