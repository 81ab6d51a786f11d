//! Property-based fuzzing of every reader of researchers' files: the scenario loader, the
//! hierarchy-configuration loader, the demonstration CSV reader and the hierarchy JSON
//! loader. Each starts from a valid file and mutates it (edits of characters, lines and
//! numbers, with the extreme values typos make); every mutant must give an error or a
//! valid result, never a panic, and within a time limit.
//!
//! `cargo test` runs [`CI_CASES`] cases per reader; `PROPTEST_CASES=N` (what `cargo xtask
//! fuzz --cases N` sets) runs N instead, for a long campaign.

use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Cases per reader in an ordinary test run: all four together take seconds.
const CI_CASES: u32 = 5000;

/// The longest one reader may take on one input. Everything here is parsing and checking,
/// a few milliseconds; a mutant that took this long would be a hang in waiting.
const LIMIT: Duration = Duration::from_secs(2);

/// The ordinary test run draws the same cases every time, so CI cannot pass or fail by
/// chance; a campaign (`PROPTEST_CASES` set) draws new ones unless `PROPTEST_RNG_SEED` fixes
/// them.
fn config() -> ProptestConfig {
    let mut config = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        config.cases = CI_CASES;
        if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
            config.rng_seed = proptest::test_runner::RngSeed::Fixed(2026);
        }
    }
    config
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

/// What typos and unit errors put where a number was.
const NUMBERS: [&str; 16] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "1e9",
    "1e-320",
    "18446744073709551615",
    "18446744073709551616",
    "-0",
    "0.5",
    "1e300",
    "99999999999",
    "",
];

/// Characters a mutation inserts: the syntax of TOML, CSV and JSON, and some that are not.
const ALPHABET: &[char] = &[
    '0', '1', '9', '-', '+', '.', 'e', 'E', '"', '\'', '[', ']', '{', '}', '=', ',', ':', '\n',
    ' ', '#', 'a', 'z', '_', '\\', '\0', 'é', '𝄞',
];

/// One edit of a text.
#[derive(Debug, Clone)]
enum Edit {
    /// Replace the n-th number-like token by one of [`NUMBERS`].
    Number(usize, usize),
    /// Insert a character of [`ALPHABET`] at a position.
    Insert(usize, usize),
    /// Delete up to `len` characters at a position.
    Delete(usize, usize),
    /// Duplicate a line.
    DuplicateLine(usize),
    /// Remove a line.
    RemoveLine(usize),
    /// Swap two lines.
    SwapLines(usize, usize),
    /// Cut the text at a position.
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let n = any::<usize>();
    prop_oneof![
        4 => (n, 0..NUMBERS.len()).prop_map(|(i, v)| Edit::Number(i, v)),
        2 => (n, 0..ALPHABET.len()).prop_map(|(i, c)| Edit::Insert(i, c)),
        2 => (n, 1usize..8).prop_map(|(i, l)| Edit::Delete(i, l)),
        1 => n.prop_map(Edit::DuplicateLine),
        1 => n.prop_map(Edit::RemoveLine),
        1 => (n, n).prop_map(|(a, b)| Edit::SwapLines(a, b)),
        1 => n.prop_map(Edit::Truncate),
    ]
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    proptest::collection::vec(edit(), 1..6)
}

/// Where the number-like tokens of `text` are, as char ranges.
fn numbers(chars: &[char]) -> Vec<(usize, usize)> {
    let mut found = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        if chars[i].is_ascii_digit() {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_alphanumeric() || ".-+_".contains(chars[i]))
            {
                i += 1;
            }
            found.push((start, i));
        } else {
            i += 1;
        }
    }
    found
}

fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for e in edits {
        let len = chars.len().max(1);
        match *e {
            Edit::Number(i, v) => {
                let spots = numbers(&chars);
                if let Some(&(a, b)) = spots.get(i % spots.len().max(1)) {
                    chars.splice(a..b, NUMBERS[v].chars());
                }
            }
            Edit::Insert(i, c) => chars.insert(i % (chars.len() + 1), ALPHABET[c]),
            Edit::Delete(i, l) => {
                let a = i % len;
                let b = (a + l).min(chars.len());
                if a < b {
                    chars.drain(a..b);
                }
            }
            Edit::Truncate(i) => chars.truncate(i % len),
            Edit::DuplicateLine(_) | Edit::RemoveLine(_) | Edit::SwapLines(..) => {
                let s: String = chars.iter().collect();
                let mut lines: Vec<&str> = s.split('\n').collect();
                let n = lines.len();
                match *e {
                    Edit::DuplicateLine(i) => lines.insert(i % n, lines[i % n]),
                    Edit::RemoveLine(i) if n > 1 => {
                        lines.remove(i % n);
                    }
                    Edit::SwapLines(a, b) => lines.swap(a % n, b % n),
                    _ => {}
                }
                chars = lines.join("\n").chars().collect();
            }
        }
    }
    chars.into_iter().collect()
}

/// Runs `read` on a mutant within [`LIMIT`]; a panic fails the property by itself.
fn within_limit<T>(mutant: &str, read: impl FnOnce(&str) -> T) -> Result<T, TestCaseError> {
    let started = Instant::now();
    let value = read(mutant);
    let took = started.elapsed();
    prop_assert!(took <= LIMIT, "took {took:?} on:\n{mutant}");
    Ok(value)
}

fn read(path: &str) -> String {
    std::fs::read_to_string(repo(path)).unwrap_or_default()
}

/// A small valid hierarchy, as `hsome train` writes it (trained once).
fn hierarchy_json() -> &'static str {
    static JSON: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    JSON.get_or_init(train_one)
}

fn train_one() -> String {
    let config = crate::plan::load_hierarchy_config(&repo("configs/abstract.toml"), &[]);
    let set = crate::demo_csv::parse(Path::new("d.csv"), DEMOS);
    match (config, set) {
        (Ok(config), Ok(set)) => hsome_core::Hierarchy::train(&config, &set)
            .map(|h| h.to_json_string())
            .unwrap_or_default(),
        _ => String::new(),
    }
}

const DEMOS: &str = "demo,step,obs.x,obs.y,act.dx,reward\n\
                     0,0,0,1,1,0\n0,1,1,0.5,1,0\n0,2,2,0,0,1\n\
                     1,0,0.1,1,1,0\n1,1,1.1,0.4,0.5,0\n1,2,2.1,0.1,-0.5,0\n1,3,2.5,0,0,1\n";

proptest! {
    #![proptest_config(config())]

    #[test]
    fn the_scenario_loader_gives_an_error_or_a_plan(edits in edits()) {
        // The paths in the shipped scenarios resolve against scenarios/.
        let scenario = repo("scenarios/double-tap-push.toml");
        let mutant = mutate(&read("scenarios/double-tap-push.toml"), &edits);
        let _ = within_limit(&mutant, |m| crate::kinds::load_text(&scenario, m).map(|_| ()))?;
        let swim = repo("scenarios/swim.toml");
        let mutant = mutate(&read("scenarios/swim.toml"), &edits);
        let _ = within_limit(&mutant, |m| crate::kinds::load_text(&swim, m).map(|_| ()))?;
    }

    #[test]
    fn the_hierarchy_config_loader_gives_an_error_or_a_valid_config(edits in edits()) {
        let path = repo("configs/tapping.toml");
        let mutant = mutate(&read("configs/tapping.toml"), &edits);
        if let Ok(config) =
            within_limit(&mutant, |m| crate::plan::hierarchy_config_from_text(&path, m))?
        {
            prop_assert!(config.validate().is_ok());
        }
    }

    #[test]
    fn the_demonstration_csv_reader_gives_an_error_or_a_valid_set(edits in edits()) {
        let mutant = mutate(DEMOS, &edits);
        if let Ok(set) = within_limit(&mutant, |m| crate::demo_csv::parse(Path::new("d.csv"), m))?
        {
            for demo in set.demonstrations() {
                for s in &demo.samples {
                    let values = s.observation.iter().chain(&s.action).chain([&s.reward]);
                    for v in values {
                        prop_assert!(v.is_finite() && v.abs() <= crate::demo_csv::MAX_MAGNITUDE);
                    }
                }
            }
        }
    }

    #[test]
    fn the_hierarchy_json_loader_gives_an_error_or_a_valid_hierarchy(edits in edits()) {
        let json = hierarchy_json();
        prop_assert!(!json.is_empty(), "the valid hierarchy to mutate");
        let mutant = mutate(json, &edits);
        if let Ok(h) = within_limit(&mutant, hsome_core::Hierarchy::from_json_str)? {
            // What loaded must save and load again as itself.
            let again = hsome_core::Hierarchy::from_json_str(&h.to_json_string());
            prop_assert!(again.is_ok(), "{:?}", again.err());
        }
    }
}

#[test]
fn a_mutation_changes_numbers_lines_and_characters() {
    let text = "a = 1\nb = 2.5\n";
    assert_eq!(mutate(text, &[Edit::Number(1, 2)]), "a = 1\nb = 1e308\n");
    assert_eq!(mutate(text, &[Edit::RemoveLine(0)]), "b = 2.5\n");
    assert_eq!(mutate(text, &[Edit::Truncate(3)]), "a =");
    assert_eq!(mutate(text, &[Edit::Insert(0, 0)]), "0a = 1\nb = 2.5\n");
}
