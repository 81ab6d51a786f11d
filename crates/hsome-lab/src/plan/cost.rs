//! What a run will cost before it starts: the memory its recordings, traces and trained
//! hierarchies hold, the time its physics takes and the work of training its bottom maps.
//! Every key has its own range, but ranges multiply (10,000 trials of the longest
//! demonstration, 1000 starts of an hour's swim, a 1024x1024 map trained for 10^8 steps); a
//! run whose estimate exceeds the machine is refused with the estimate, unless the scenario
//! says `allow_large_run = true` (`--force`). A sweep's points and a tune's seeds and points
//! are estimated together too ([`Cost::in_turn`], [`Cost::tune`]).

use anyhow::Result;
use hsome_core::HierarchyConfig;

use super::Plan;

/// The estimate, in the parts a tuner repeats or keeps: teaching (the demonstrations and
/// the training, done once per seed) and reproducing (done again for every point a tuner
/// tries).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Cost {
    /// Bytes teaching leaves held until the run ends: the demonstrations' recordings and the
    /// trained hierarchies.
    pub taught_bytes: f64,
    /// Bytes the reproductions hold at once: their traces.
    pub traced_bytes: f64,
    /// Seconds one core simulates the demonstrations for, about (their physics steps at
    /// the world's typical speed).
    pub teach_seconds: f64,
    /// Seconds one core simulates the reproductions for, about.
    pub reproduce_seconds: f64,
    /// Weight-steps of the bottom maps' training ([`Maps::work`]).
    pub training_work: f64,
}

impl Cost {
    fn bytes(&self) -> f64 {
        self.taught_bytes + self.traced_bytes
    }

    fn physics_seconds(&self) -> f64 {
        self.teach_seconds + self.reproduce_seconds
    }

    /// Runs made one after another, each freeing its memory before the next starts (a
    /// sweep's points): the most memory any one holds, and the sum of the rest.
    pub(crate) fn in_turn(costs: impl IntoIterator<Item = Cost>) -> Cost {
        costs.into_iter().fold(Cost::default(), |all, c| Cost {
            taught_bytes: 0.0,
            traced_bytes: all.bytes().max(c.bytes()),
            teach_seconds: all.teach_seconds + c.teach_seconds,
            reproduce_seconds: all.reproduce_seconds + c.reproduce_seconds,
            training_work: all.training_work + c.training_work,
        })
    }

    /// A weight tune: every choosing seed taught once and kept, its reproductions repeated
    /// at each of `points` weights (one seed's at a time), then each judging seed run once,
    /// in turn, while the choosing seeds' teaching is still held.
    pub(crate) fn tune(choosing: &[Cost], points: usize, judging: &[Cost]) -> Cost {
        let sum = |costs: &[Cost], part: fn(&Cost) -> f64| costs.iter().map(part).sum::<f64>();
        let most =
            |costs: &[Cost], part: fn(&Cost) -> f64| costs.iter().map(part).fold(0.0, f64::max);
        Cost {
            taught_bytes: sum(choosing, |c| c.taught_bytes),
            traced_bytes: most(choosing, |c| c.traced_bytes).max(most(judging, Cost::bytes)),
            teach_seconds: sum(choosing, |c| c.teach_seconds) + sum(judging, |c| c.teach_seconds),
            reproduce_seconds: points as f64 * sum(choosing, |c| c.reproduce_seconds)
                + sum(judging, |c| c.reproduce_seconds),
            training_work: sum(choosing, |c| c.training_work) + sum(judging, |c| c.training_work),
        }
    }

    /// What is wrong with a run of this cost, if it exceeds the machine: "would hold …",
    /// "would simulate …" or "needs …", naming the estimate and the limit.
    pub(crate) fn problem(&self) -> Option<String> {
        let (memory, source) = memory_limit();
        let gib = |b: f64| b / f64::from(1u32 << 30);
        if self.bytes() > memory {
            Some(format!(
                "would hold about {:.1} GiB of recordings, traces and hierarchies in memory, \
                 more than the {:.1} GiB allowed ({source})",
                gib(self.bytes()),
                gib(memory)
            ))
        } else if self.physics_seconds() > MAX_PHYSICS_SECONDS {
            Some(format!(
                "would simulate for about {:.0} hours on one core, more than the {:.0} allowed",
                self.physics_seconds() / 3600.0,
                MAX_PHYSICS_SECONDS / 3600.0
            ))
        } else {
            training_problem(self.training_work)
        }
    }
}

/// The bottom maps a run trains: how many, of which configuration, on samples of how many
/// values.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Maps<'a> {
    pub config: &'a HierarchyConfig,
    pub count: usize,
    pub dim: usize,
}

impl Maps<'_> {
    fn weights(&self) -> f64 {
        let b = &self.config.bottom;
        (b.rows * b.cols) as f64 * self.dim as f64
    }

    /// Bytes the trained hierarchies hold at once, about: each bottom map's weights twice
    /// in `f64`, as stored and unscaled for the recall (the observation part, held a third
    /// time scaled, is left out).
    pub fn bytes(&self) -> f64 {
        self.count as f64 * self.weights() * 16.0
    }

    /// Weight-steps of the trainings: a training step may update or read every weight of
    /// its map (a Gaussian neighbourhood moves them all; a Moore step's search may read
    /// them all), so this bounds the work from above.
    pub fn work(&self) -> f64 {
        self.count as f64 * self.config.bottom.steps as f64 * self.weights()
    }
}

/// Most weight-steps of training a run may take unasked: about a day on one core at the
/// 1 ns a weight that a step costs once its map outgrows the caches (docs/performance.md,
/// "The cost model"); the paper's double tap, 20 maps of 12x12 for 100,000 steps, is
/// 3.7e9.
pub(crate) const MAX_TRAINING_WORK: f64 = 1e14;

/// Most simulated physics a run may take unasked: a day on one core.
const MAX_PHYSICS_SECONDS: f64 = 86_400.0;
/// Heap a row's vectors add beyond its own size (level winners, an observation).
pub(crate) const ROW_HEAP: f64 = 64.0;

/// Refuses a run that would not fit, naming the estimate, the limit and the way out;
/// returns the estimate.
pub(crate) fn check<E>(plan: &Plan<E>, cost: Cost) -> Result<Cost> {
    match cost.problem().filter(|_| !plan.allow_large_run) {
        None => Ok(cost),
        Some(problem) => Err(plan.key_error(
            "allow_large_run",
            format!(
                "this run {problem}. Check the trials, starts and durations and the bottom \
                 map's rows, cols and steps, or set \
                 `allow_large_run = true` (`--force`) for a deliberate big run"
            ),
        )),
    }
}

/// What is wrong with training for `work` weight-steps, if it is too much.
pub(crate) fn training_problem(work: f64) -> Option<String> {
    (work > MAX_TRAINING_WORK).then(|| {
        format!(
            "needs about {work:.1e} weight-steps of training (steps x nodes x sample values, \
             summed over its bottom maps), more than the {MAX_TRAINING_WORK:.0e} allowed (about \
             a day on one core)"
        )
    })
}

/// Half the memory the system reports available, or 8 GiB where it cannot be read.
fn memory_limit() -> (f64, &'static str) {
    let available = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        m.lines()
            .find_map(|l| l.strip_prefix("MemAvailable:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
    });
    match available {
        Some(kib) => (kib * 1024.0 / 2.0, "half the memory available"),
        None => (
            8.0 * f64::from(1u32 << 30),
            "8 GiB where the available memory is unknown",
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(taught: f64, traced: f64, teach: f64, reproduce: f64, work: f64) -> Cost {
        Cost {
            taught_bytes: taught,
            traced_bytes: traced,
            teach_seconds: teach,
            reproduce_seconds: reproduce,
            training_work: work,
        }
    }

    #[test]
    fn runs_in_turn_hold_the_most_memory_of_one_and_take_the_time_of_all() {
        let total = Cost::in_turn([run(5.0, 1.0, 10.0, 20.0, 3.0), run(2.0, 2.0, 1.0, 2.0, 4.0)]);
        assert_eq!(total.bytes(), 6.0);
        assert_eq!(total.physics_seconds(), 33.0);
        assert_eq!(total.training_work, 7.0);
        assert_eq!(Cost::in_turn([]), Cost::default());
    }

    #[test]
    fn a_tune_keeps_every_choosing_seed_taught_and_repeats_only_reproductions() {
        let choosing = [
            run(5.0, 1.0, 10.0, 20.0, 3.0),
            run(7.0, 3.0, 10.0, 30.0, 3.0),
        ];
        let judging = [run(4.0, 4.0, 10.0, 20.0, 3.0)];
        let total = Cost::tune(&choosing, 100, &judging);
        // Both choosing seeds' teaching, and the largest of one choosing seed's traces
        // and one judging run.
        assert_eq!(total.bytes(), 12.0 + 8.0);
        assert_eq!(total.teach_seconds, 30.0);
        assert_eq!(total.reproduce_seconds, 100.0 * 50.0 + 20.0);
        assert_eq!(total.training_work, 9.0);
        // A shard evaluates points without judging.
        assert_eq!(Cost::tune(&choosing, 3, &[]).reproduce_seconds, 150.0);
    }

    #[test]
    fn a_cost_beyond_a_day_or_the_memory_is_a_problem_and_names_its_estimate() {
        assert_eq!(run(1e6, 1e6, 3600.0, 3600.0, 3.7e9).problem(), None);
        let slow = run(1e6, 1e6, 50_000.0, 50_000.0, 0.0)
            .problem()
            .unwrap_or_default();
        assert!(slow.contains("about 28 hours"), "{slow}");
        let big = run(1e6, 1e6, 0.0, 0.0, 2e14).problem().unwrap_or_default();
        assert!(big.contains("2.0e14 weight-steps"), "{big}");
        let huge = run(1e18, 0.0, 0.0, 0.0, 0.0).problem().unwrap_or_default();
        assert!(huge.contains("GiB"), "{huge}");
    }
}
