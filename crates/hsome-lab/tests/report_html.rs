//! `report.html` in a real browser: a two-trial double tap's report, opened by headless
//! Chromium, loads without errors, holds every figure inline and the video's player, and
//! draws a full page. Ignored by a plain `cargo test` (it needs Chromium); `cargo xtask
//! test` installs Debian's `chromium` when missing and runs it with `HSOME_CHROMIUM` set.
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::process::Command;

mod common;

/// Chromium headless, as the machine's CI runs it (as root, so without its sandbox).
fn chromium(args: &[&str]) -> std::process::Output {
    let browser = std::env::var("HSOME_CHROMIUM").unwrap_or_else(|_| "chromium".into());
    Command::new(&browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
        ])
        .args(["--enable-logging=stderr", "--v=0"])
        .args(args)
        .output()
        .unwrap_or_else(|e| {
            panic!("{browser} does not start ({e}): `cargo xtask test` installs it")
        })
}

/// The width and height a PNG's header gives.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[1..4], b"PNG", "{} is no PNG", path.display());
    let word = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
    (word(16), word(20))
}

#[test]
#[ignore = "needs Chromium: `cargo xtask test` installs it and runs this test"]
fn the_html_report_loads_in_chromium_with_every_figure_and_the_video() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let scenario = common::repo("scenarios/double-tap.toml");
    let out = common::double_tap(&scenario, &run, &[]).output().unwrap();
    assert!(out.status.success(), "{}", common::stderr(&out));
    let page = run.join("report.html");
    let url = format!("file://{}", page.display());

    let dom = chromium(&["--dump-dom", &url]);
    let log = String::from_utf8_lossy(&dom.stderr);
    assert!(dom.status.success(), "{log}");
    for error in ["Page load failed", "Uncaught", "Failed to load resource"] {
        assert!(!log.contains(error), "{error}: {log}");
    }
    let html = String::from_utf8_lossy(&dom.stdout);
    // Every figure of the folder is inline, none is an image beside the page.
    let figures = std::fs::read_dir(&run)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "svg")
        })
        .count();
    assert_eq!(figures, 4, "profiles, historical match, task space, som");
    assert_eq!(html.matches("<svg").count(), figures, "{html}");
    assert!(!html.contains(".png\""), "a figure left as a PNG: {html}");
    assert!(
        html.matches("<table").count() >= 2,
        "the outcome and trial tables"
    );
    // The first trial's video has its player; everything the page loads is in the folder.
    assert!(html.contains("<video controls"), "{html}");
    let sources: Vec<&str> = html
        .split("src=\"")
        .skip(1)
        .filter_map(|s| s.split('"').next())
        .collect();
    assert!(sources.iter().any(|s| s.ends_with(".mp4")), "{sources:?}");
    for source in &sources {
        let file = run.join(source);
        assert!(
            file.metadata().is_ok_and(|m| m.len() > 0),
            "{source} is loaded by the page but missing"
        );
    }

    // A screenshot of the page's first 1200 x 3000 pixels: drawn, not blank.
    let shot = tmp.path().join("report.png");
    let screenshot = chromium(&[
        "--window-size=1200,3000",
        &format!("--screenshot={}", shot.display()),
        &url,
    ]);
    assert!(
        screenshot.status.success(),
        "{}",
        String::from_utf8_lossy(&screenshot.stderr)
    );
    assert_eq!(png_size(&shot), (1200, 3000));
    let bytes = shot.metadata().unwrap().len();
    assert!(
        bytes > 100_000,
        "a blank page compresses to little: {bytes} bytes"
    );
}
