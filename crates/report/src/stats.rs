//! Summary statistics of error values: percentiles (numpy's "linear" method), mean and median.

use serde::{Deserialize, Serialize};

use crate::error::ReportError;

/// The percentiles reported for a set of errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Percentiles {
    pub p50: f64,
    pub p90: f64,
    pub p99: f64,
    pub max: f64,
}

/// p50, p90, p99 and max of `values`, by linear interpolation between order statistics
/// (numpy's default "linear" method). Errors on an empty slice or on any NaN value.
pub fn percentiles(values: &[f64]) -> Result<Percentiles, ReportError> {
    if values.is_empty() {
        return Err(ReportError::Empty("percentiles".into()));
    }
    if values.iter().any(|v| v.is_nan()) {
        return Err(ReportError::Invalid("percentiles: NaN among the values".into()));
    }
    let sorted = sorted_copy(values);
    Ok(Percentiles {
        p50: quantile(&sorted, 0.5),
        p90: quantile(&sorted, 0.9),
        p99: quantile(&sorted, 0.99),
        max: sorted[sorted.len() - 1],
    })
}

/// The `q`-quantile (`q` in [0, 1], clamped) of a slice sorted ascending, numpy's "linear"
/// method: position `h = (n - 1) q`, interpolated between `sorted[floor h]` and the next value.
/// NaN for an empty slice or a NaN `q`.
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() || q.is_nan() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    let frac = h - lo as f64;
    if frac == 0.0 { sorted[lo] } else { sorted[lo] + frac * (sorted[hi] - sorted[lo]) }
}

/// Arithmetic mean; NaN for an empty slice.
pub fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.iter().sum::<f64>() / values.len() as f64
}

/// Median of an unsorted slice (the mean of the two middle values for an even count);
/// NaN for an empty slice.
pub fn median(values: &[f64]) -> f64 {
    quantile(&sorted_copy(values), 0.5)
}

/// Spearman's rank correlation of paired values (ties get their mean rank, as scipy's
/// `spearmanr`); `None` for fewer than two pairs, different lengths, or a constant side.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    let (rx, ry) = (ranks(x), ranks(y));
    let (mx, my) = (mean(&rx), mean(&ry));
    let cov: f64 = rx.iter().zip(&ry).map(|(a, b)| (a - mx) * (b - my)).sum();
    let vx: f64 = rx.iter().map(|a| (a - mx).powi(2)).sum();
    let vy: f64 = ry.iter().map(|b| (b - my).powi(2)).sum();
    (vx > 0.0 && vy > 0.0).then(|| cov / (vx * vy).sqrt())
}

/// Ranks from 1, ties sharing their mean rank.
fn ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut ranks = vec![0.0; values.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && values[order[j + 1]] == values[order[i]] {
            j += 1;
        }
        let rank = (i + j) as f64 / 2.0 + 1.0;
        for &k in &order[i..=j] {
            ranks[k] = rank;
        }
        i = j + 1;
    }
    ranks
}

fn sorted_copy(values: &[f64]) -> Vec<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn spearman_matches_hand_computed_ranks() {
        // Monotone, any scale: +1 and -1.
        assert!(close(spearman(&[1.0, 2.0, 3.0], &[10.0, 50.0, 51.0]).unwrap(), 1.0));
        assert!(close(spearman(&[1.0, 2.0, 3.0], &[3.0, 2.0, -7.0]).unwrap(), -1.0));
        // scipy.stats.spearmanr([1, 2, 3, 4], [1, 3, 2, 4]) = 0.8
        assert!(close(spearman(&[1.0, 2.0, 3.0, 4.0], &[1.0, 3.0, 2.0, 4.0]).unwrap(), 0.8));
        // Ties share their mean rank: spearmanr([1, 2, 3, 4], [1, 2, 2, 3]) = 0.9486832980505138
        assert!(close(spearman(&[1.0, 2.0, 3.0, 4.0], &[1.0, 2.0, 2.0, 3.0]).unwrap(), 0.9486832980505138));
        assert_eq!(spearman(&[1.0, 2.0], &[5.0, 5.0]), None);
        assert_eq!(spearman(&[1.0], &[5.0]), None);
    }

    #[test]
    fn small_hand_computed_case() {
        // numpy.percentile([1, 2, 3, 4], [50, 90, 99]) = [2.5, 3.7, 3.97]
        let p = percentiles(&[4.0, 1.0, 3.0, 2.0]).unwrap();
        assert!(close(p.p50, 2.5), "{p:?}");
        assert!(close(p.p90, 3.7), "{p:?}");
        assert!(close(p.p99, 3.97), "{p:?}");
        assert_eq!(p.max, 4.0);
    }

    #[test]
    fn one_to_hundred() {
        // h = 99 q: p50 -> x[49] + 0.5 = 50.5, p90 -> x[89] + 0.1 = 90.1, p99 -> x[98] + 0.01 = 99.01
        let values: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        let p = percentiles(&values).unwrap();
        assert!(close(p.p50, 50.5), "{p:?}");
        assert!(close(p.p90, 90.1), "{p:?}");
        assert!(close(p.p99, 99.01), "{p:?}");
        assert_eq!(p.max, 100.0);
    }

    #[test]
    fn single_value_and_quantile_ends() {
        let p = percentiles(&[7.0]).unwrap();
        assert_eq!((p.p50, p.p90, p.p99, p.max), (7.0, 7.0, 7.0, 7.0));
        let s = [1.0, 2.0, 10.0];
        assert_eq!(quantile(&s, 0.0), 1.0);
        assert_eq!(quantile(&s, 1.0), 10.0);
        assert!(close(quantile(&s, 0.75), 6.0));
        assert!(quantile(&[], 0.5).is_nan());
    }

    #[test]
    fn empty_and_nan_are_errors() {
        assert!(matches!(percentiles(&[]), Err(ReportError::Empty(_))));
        assert!(percentiles(&[1.0, f64::NAN, 2.0]).is_err());
    }

    #[test]
    fn mean_and_median() {
        assert!(close(mean(&[1.0, 2.0, 6.0]), 3.0));
        assert_eq!(median(&[5.0, 1.0, 3.0]), 3.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(mean(&[]).is_nan());
        assert!(median(&[]).is_nan());
    }
}
