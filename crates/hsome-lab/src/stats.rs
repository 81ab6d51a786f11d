//! The statistics the reports print beside their counts: a 95 % interval for a share of
//! trials (Wilson's score interval, which stays inside [0, 1] and is honest at 0 of n and n
//! of n, where the normal approximation claims certainty) and Fisher's exact test of two
//! runs' counts (exact at the small trial counts these experiments run).

use std::fmt;

/// The normal quantile of a two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

/// `k` of `n` trials.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Share {
    pub k: usize,
    pub n: usize,
}

impl Share {
    pub fn new(k: usize, n: usize) -> Self {
        debug_assert!(k <= n, "{k} of {n}");
        Share { k, n }
    }

    /// Wilson's 95 % score interval of the share, as fractions; `None` without trials.
    pub fn wilson95(self) -> Option<(f64, f64)> {
        if self.n == 0 {
            return None;
        }
        let n = self.n as f64;
        let p = self.k as f64 / n;
        let z2 = Z95 * Z95;
        let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
        let half = Z95 / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
        // At 0 of n and n of n the bound is exactly 0 or 1; rounding must not move it.
        let lo = if self.k == 0 { 0.0 } else { centre - half };
        let hi = if self.k == self.n { 1.0 } else { centre + half };
        Some((lo.max(0.0), hi.min(1.0)))
    }

    /// The interval as whole percents, "76–99 %" ("—" without trials).
    pub fn interval(self) -> String {
        self.wilson95().map_or("—".to_owned(), |(lo, hi)| {
            format!("{:.0}–{:.0} %", 100.0 * lo, 100.0 * hi)
        })
    }
}

/// "19 of 20 (95 % CI 76–99 %)".
impl fmt::Display for Share {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} of {} (95 % CI {})", self.k, self.n, self.interval())
    }
}

/// The two-sided p-value of Fisher's exact test that `a` and `b` come from one success rate;
/// `None` when either has no trials (or counts beyond the test's range).
pub fn fisher(a: Share, b: Share) -> Option<f64> {
    if a.n == 0 || b.n == 0 {
        return None;
    }
    let count = |v: usize| u32::try_from(v).ok();
    let table = [
        count(a.k)?,
        count(a.n - a.k)?,
        count(b.k)?,
        count(b.n - b.k)?,
    ];
    fishers_exact::fishers_exact(&table)
        .ok()
        .map(|p| p.two_tail_pvalue.min(1.0))
}

/// A p-value as a reader takes it in: two significant digits, "< 0.001" below.
pub fn p_value(p: f64) -> String {
    if p < 0.001 {
        "< 0.001".to_owned()
    } else if p >= 0.1 {
        format!("{p:.2}")
    } else {
        format!("{p:.1e}")
            .parse::<f64>()
            .map_or(format!("{p:.3}"), |v| format!("{v}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 5e-5
    }

    #[test]
    fn wilson_matches_its_published_values() {
        // statsmodels' proportion_confint(k, n, method="wilson"), to five digits.
        let (lo, hi) = Share::new(19, 20).wilson95().unwrap();
        assert!(close(lo, 0.763_87) && close(hi, 0.991_12), "{lo} {hi}");
        let (lo, hi) = Share::new(8, 20).wilson95().unwrap();
        assert!(close(lo, 0.218_81) && close(hi, 0.613_42), "{lo} {hi}");
        let (lo, hi) = Share::new(20, 20).wilson95().unwrap();
        assert!(close(lo, 0.838_87) && hi == 1.0, "{lo} {hi}");
        let (lo, hi) = Share::new(0, 2).wilson95().unwrap();
        assert!(lo == 0.0 && close(hi, 0.657_62), "{lo} {hi}");
        assert_eq!(Share::new(0, 0).wilson95(), None);
        assert_eq!(Share::new(19, 20).to_string(), "19 of 20 (95 % CI 76–99 %)");
    }

    #[test]
    fn wilson_intervals_hold_their_share_and_narrow_with_more_trials() {
        for n in 1..60 {
            for k in 0..=n {
                let (lo, hi) = Share::new(k, n).wilson95().unwrap();
                let p = k as f64 / n as f64;
                assert!(
                    (0.0..=p).contains(&lo) && (p..=1.0).contains(&hi),
                    "{k}/{n}"
                );
                let (lo4, hi4) = Share::new(4 * k, 4 * n).wilson95().unwrap();
                assert!(hi4 - lo4 < hi - lo, "{k}/{n}");
            }
        }
    }

    #[test]
    fn fisher_matches_scipy() {
        // scipy.stats.fisher_exact([[19, 1], [8, 12]]), [[3, 17], [9, 11]], [[20, 0], [20, 0]].
        let p = fisher(Share::new(19, 20), Share::new(8, 20)).unwrap();
        assert!((p - 0.000_431_625).abs() < 1e-8, "{p}");
        let p = fisher(Share::new(3, 20), Share::new(9, 20)).unwrap();
        assert!((p - 0.082_358_777).abs() < 1e-8, "{p}");
        let same = fisher(Share::new(20, 20), Share::new(20, 20)).unwrap();
        assert!(close(same, 1.0), "{same}");
        assert_eq!(fisher(Share::new(1, 1), Share::new(0, 0)), None);
    }

    #[test]
    fn p_values_read_as_two_digits() {
        assert_eq!(p_value(0.000_2), "< 0.001");
        assert_eq!(p_value(0.012_34), "0.012");
        assert_eq!(p_value(0.5), "0.50");
        assert_eq!(p_value(1.0), "1.00");
    }
}
