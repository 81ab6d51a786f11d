//! Progress of the phases of a run: bars when stderr is a terminal, and otherwise lines (a
//! phase's start and end, and between them one every few seconds), so a run under a batch
//! system, its stderr in a file, is not silent.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Least time between two lines of one phase, but for its last.
const LINE_EVERY: Duration = Duration::from_secs(5);

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Bars,
    Lines,
    Hidden,
}

#[derive(Debug, Clone, Copy)]
pub struct Progress {
    mode: Mode,
}

impl Progress {
    /// Bars when stderr is a terminal, lines when it is not, nothing when `quiet`.
    pub fn new(quiet: bool) -> Self {
        let mode = match (quiet, std::io::stderr().is_terminal()) {
            (true, _) => Mode::Hidden,
            (false, true) => Mode::Bars,
            (false, false) => Mode::Lines,
        };
        Self { mode }
    }

    pub fn hidden() -> Self {
        Self { mode: Mode::Hidden }
    }

    /// The progress of `phase`, of `len` steps.
    pub fn bar(&self, phase: &str, len: usize) -> Bar {
        let shown = match self.mode {
            Mode::Hidden => Shown::Hidden,
            Mode::Bars => {
                let bar = ProgressBar::new(len as u64);
                let style =
                    ProgressStyle::with_template("{prefix:>12} [{bar:32}] {pos}/{len} {elapsed}")
                        .unwrap_or_else(|_| ProgressStyle::default_bar())
                        .progress_chars("=> ");
                bar.set_style(style);
                bar.set_prefix(phase.to_owned());
                Shown::Bar(bar)
            }
            Mode::Lines => Shown::Lines(Lines {
                phase: phase.to_owned(),
                started: Instant::now(),
                len: AtomicU64::new(len as u64),
                pos: AtomicU64::new(0),
                printed: Mutex::new(Printed::default()),
            }),
        };
        if let Shown::Lines(lines) = &shown {
            lines.print(0);
        }
        Bar { shown }
    }
}

/// One phase's progress; shared by the threads that do its steps.
#[derive(Debug)]
pub struct Bar {
    shown: Shown,
}

#[derive(Debug)]
enum Shown {
    Hidden,
    Bar(ProgressBar),
    Lines(Lines),
}

#[derive(Debug)]
struct Lines {
    phase: String,
    started: Instant,
    len: AtomicU64,
    pos: AtomicU64,
    printed: Mutex<Printed>,
}

/// What a phase's lines have said so far.
#[derive(Debug, Default)]
struct Printed {
    /// When the last line was printed.
    at: Option<Instant>,
    /// Whether the phase's end has been printed.
    end: bool,
}

impl Lines {
    fn print(&self, pos: u64) {
        let len = self.len.load(Ordering::Relaxed);
        let last = pos >= len;
        let Ok(mut printed) = self.printed.lock() else {
            return;
        };
        let due = printed.at.is_none_or(|at| at.elapsed() >= LINE_EVERY);
        if !(due || last) || printed.end {
            return;
        }
        *printed = Printed {
            at: Some(Instant::now()),
            end: last,
        };
        // Progress is a courtesy: a closed stderr must not stop the run.
        let _ = writeln!(
            std::io::stderr(),
            "hsome: {}: {pos}/{len} after {:.1} s",
            self.phase,
            self.started.elapsed().as_secs_f64()
        );
    }
}

impl Bar {
    /// `n` more steps done.
    pub fn inc(&self, n: u64) {
        match &self.shown {
            Shown::Hidden => {}
            Shown::Bar(bar) => bar.inc(n),
            Shown::Lines(lines) => lines.print(lines.pos.fetch_add(n, Ordering::Relaxed) + n),
        }
    }

    /// `n` more steps to do.
    pub fn inc_length(&self, n: u64) {
        match &self.shown {
            Shown::Hidden => {}
            Shown::Bar(bar) => bar.inc_length(n),
            Shown::Lines(lines) => {
                lines.len.fetch_add(n, Ordering::Relaxed);
                // A phase that grows (a tune's refinement after its first grid) has not
                // ended: its lines go on.
                if n > 0
                    && let Ok(mut printed) = lines.printed.lock()
                {
                    printed.end = false;
                }
            }
        }
    }

    /// The phase is done; a bar stays drawn.
    pub fn finish(&self) {
        match &self.shown {
            Shown::Hidden => {}
            Shown::Bar(bar) => bar.finish(),
            Shown::Lines(lines) => lines.print(lines.len.load(Ordering::Relaxed)),
        }
    }

    /// The phase is done; a bar is removed.
    pub fn finish_and_clear(&self) {
        match &self.shown {
            Shown::Bar(bar) => bar.finish_and_clear(),
            _ => self.finish(),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn ended(bar: &Bar) -> bool {
        match &bar.shown {
            Shown::Lines(lines) => lines.printed.lock().unwrap().end,
            _ => unreachable!("a bar of lines"),
        }
    }

    #[test]
    fn a_phase_that_grows_after_its_end_goes_on_printing() {
        let bar = Progress { mode: Mode::Lines }.bar("tune", 2);
        bar.inc(2);
        assert!(ended(&bar), "its end was printed");
        bar.inc_length(3);
        assert!(!ended(&bar), "refinement added steps: the phase goes on");
        bar.inc(3);
        assert!(ended(&bar), "and its new end is printed");
    }
}
