//! Statistics for judging metrics against simulated success rates (the success rates' Wilson
//! intervals are grasp-metrics' [`grasp_metrics::wilson_interval`]).

use grasp_metrics::Z_95;

use crate::error::SimError;

/// A Spearman rank correlation with its 95 % confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankCorrelation {
    /// Spearman's rho in [-1, 1] (Pearson correlation of the average ranks, so ties count
    /// half).
    pub rho: f64,
    /// 95 % interval from Fisher's z transform with the Fieller-Hartley-Pearson standard
    /// error `sqrt(1.06 / (n - 3))`.
    pub ci_95: (f64, f64),
    /// Number of pairs.
    pub n: usize,
}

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
        // Ranks are 1-based; tied entries share the mean of their positions.
        let average = (i + j) as f64 / 2.0 + 1.0;
        for &k in &order[i..=j] {
            ranks[k] = average;
        }
        i = j + 1;
    }
    ranks
}

fn check_finite(what: &'static str, values: &[f64]) -> Result<(), SimError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SimError::NonFiniteValue {
            what,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

/// Spearman rank correlation between metric `scores` and simulated success `rates` (one pair
/// per grasp), for judging a metric by how well it orders grasps.
///
/// ```
/// let scores = [0.1, 0.4, 0.35, 0.8, 0.9];
/// let rates = [0.0, 0.5, 0.6, 0.9, 1.0];
/// let c = grasp_sim::spearman(&scores, &rates)?;
/// assert!((c.rho - 0.9).abs() < 1e-12);
/// assert!(c.ci_95.0 < c.rho && c.rho < c.ci_95.1);
/// # Ok::<(), grasp_sim::SimError>(())
/// ```
///
/// # Errors
/// [`SimError::LengthMismatch`], [`SimError::TooFewPairs`] (fewer than 4),
/// [`SimError::NonFiniteValue`], [`SimError::ConstantSeries`] when all values of one series
/// are equal.
pub fn spearman(scores: &[f64], rates: &[f64]) -> Result<RankCorrelation, SimError> {
    if scores.len() != rates.len() {
        return Err(SimError::LengthMismatch {
            scores: scores.len(),
            rates: rates.len(),
        });
    }
    let n = scores.len();
    if n < 4 {
        return Err(SimError::TooFewPairs { n });
    }
    check_finite("scores", scores)?;
    check_finite("rates", rates)?;
    let (a, b) = (ranks(scores), ranks(rates));
    let mean = (n as f64 + 1.0) / 2.0;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(&b) {
        let (dx, dy) = (x - mean, y - mean);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    if saa == 0.0 {
        return Err(SimError::ConstantSeries { what: "scores" });
    }
    if sbb == 0.0 {
        return Err(SimError::ConstantSeries { what: "rates" });
    }
    let rho = (sab / (saa * sbb).sqrt()).clamp(-1.0, 1.0);
    let ci_95 = if n > 3 {
        let z = rho.atanh();
        let se = (1.06 / (n as f64 - 3.0)).sqrt();
        ((z - Z_95 * se).tanh(), (z + Z_95 * se).tanh())
    } else {
        (-1.0, 1.0)
    };
    Ok(RankCorrelation { rho, ci_95, n })
}

/// Indices of `scores` from best (highest) to worst; ties keep index order, so the order is
/// deterministic.
fn best_first(scores: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..scores.len()).collect();
    order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
    order
}

fn check_pairs(scores: &[f64], rates: &[f64]) -> Result<(), SimError> {
    if scores.len() != rates.len() {
        return Err(SimError::LengthMismatch {
            scores: scores.len(),
            rates: rates.len(),
        });
    }
    check_finite("scores", scores)?;
    check_finite("rates", rates)
}

/// The mean simulated success `rates` of the `k` grasps a metric ranks best (highest
/// `scores`; ties by index): what a planner that returns its top `k` would deliver. Fewer
/// than `k` grasps: the mean over all of them.
///
/// ```
/// let scores = [0.9, 0.1, 0.5, 0.7];
/// let rates = [1.0, 0.9, 0.0, 0.5];
/// assert_eq!(grasp_sim::top_k_mean(&scores, &rates, 2)?, 0.75);
/// # Ok::<(), grasp_sim::SimError>(())
/// ```
///
/// # Errors
/// [`SimError::LengthMismatch`], [`SimError::NonFiniteValue`], [`SimError::InvalidParameter`]
/// for no grasps (`scores`) or `k == 0`.
pub fn top_k_mean(scores: &[f64], rates: &[f64], k: usize) -> Result<f64, SimError> {
    check_pairs(scores, rates)?;
    for (name, n, expected) in [
        ("scores", scores.len(), "at least one grasp"),
        ("k", k, "at least 1"),
    ] {
        if n == 0 {
            return Err(SimError::InvalidParameter {
                name,
                value: 0.0,
                expected,
            });
        }
    }
    let top = best_first(scores);
    let top = &top[..k.min(top.len())];
    Ok(top.iter().map(|&i| rates[i]).sum::<f64>() / top.len() as f64)
}

/// Average precision of `scores` as a detector of good grasps, those whose simulated success
/// rate is at least `threshold`: the mean, over the good grasps, of the precision among the
/// grasps ranked at or above each (ranked by score, ties by index). 1 when every good grasp
/// outranks every other; the fraction of good grasps, in expectation, for a random ranking.
///
/// ```
/// // Good (rate >= 0.8): grasps 0 and 2; ranked 0, 1, 2: precision 1/1 at 0, 2/3 at 2.
/// let ap = grasp_sim::average_precision(&[0.9, 0.5, 0.4], &[1.0, 0.3, 0.85], 0.8)?;
/// assert!((ap.unwrap() - (1.0 + 2.0 / 3.0) / 2.0).abs() < 1e-15);
/// # Ok::<(), grasp_sim::SimError>(())
/// ```
///
/// # Errors
/// [`SimError::LengthMismatch`], [`SimError::NonFiniteValue`] (also for a threshold that is not
/// finite). `Ok(None)` when no grasp is good: precision is then undefined.
pub fn average_precision(
    scores: &[f64],
    rates: &[f64],
    threshold: f64,
) -> Result<Option<f64>, SimError> {
    check_pairs(scores, rates)?;
    check_finite("threshold", &[threshold])?;
    let (mut good, mut sum) = (0usize, 0.0);
    for (rank, &i) in best_first(scores).iter().enumerate() {
        if rates[i] >= threshold {
            good += 1;
            sum += good as f64 / (rank + 1) as f64;
        }
    }
    Ok((good > 0).then(|| sum / good as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranking_statistics_follow_the_scores_and_refuse_bad_input() {
        let scores = [0.2, 0.8, 0.5, 0.8];
        let rates = [0.9, 0.1, 0.4, 1.0];
        // Ties (grasps 1 and 3) rank by index: 1, 3, 2, 0.
        assert_eq!(top_k_mean(&scores, &rates, 1).unwrap(), 0.1);
        assert_eq!(top_k_mean(&scores, &rates, 3).unwrap(), 0.5);
        assert_eq!(top_k_mean(&scores, &rates, 10).unwrap(), 0.6);
        // Good at 0.8: grasps 3 (rank 2) and 0 (rank 4): (1/2 + 2/4) / 2.
        assert_eq!(average_precision(&scores, &rates, 0.8).unwrap(), Some(0.5));
        // A perfect ranking has AP 1; nothing good has none.
        assert_eq!(
            average_precision(&[3.0, 2.0, 1.0], &[1.0, 0.9, 0.0], 0.8).unwrap(),
            Some(1.0)
        );
        assert_eq!(average_precision(&scores, &rates, 1.1).unwrap(), None);
        assert!(matches!(
            top_k_mean(&scores, &rates[..3], 2),
            Err(SimError::LengthMismatch { .. })
        ));
        assert!(matches!(
            top_k_mean(&[], &[], 5),
            Err(SimError::InvalidParameter { name: "scores", .. })
        ));
        assert!(matches!(
            top_k_mean(&scores, &rates, 0),
            Err(SimError::InvalidParameter { name: "k", .. })
        ));
        assert!(matches!(
            average_precision(&[f64::NAN], &[1.0], 0.8),
            Err(SimError::NonFiniteValue { what: "scores", .. })
        ));
        assert!(matches!(
            average_precision(&[1.0], &[1.0], f64::NAN),
            Err(SimError::NonFiniteValue {
                what: "threshold",
                ..
            })
        ));
    }

    #[test]
    fn spearman_handles_ties_monotone_maps_and_bad_input() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let y: Vec<f64> = x.iter().map(|v: &f64| v.powi(3)).collect();
        assert_eq!(spearman(&x, &y).unwrap().rho, 1.0);
        let rev: Vec<f64> = y.iter().rev().copied().collect();
        assert_eq!(spearman(&x, &rev).unwrap().rho, -1.0);
        assert_eq!(ranks(&[3.0, 1.0, 3.0, 2.0]), vec![3.5, 1.0, 3.5, 2.0]);
        // A tie in y: ranks [1, 2, 3, 4] and [1, 2.5, 2.5, 4] give 4.5 / sqrt(5 * 4.5).
        let c = spearman(&[1.0, 2.0, 3.0, 4.0], &[1.0, 2.0, 2.0, 4.0]).unwrap();
        assert!((c.rho - 0.9486832980505138).abs() < 1e-12, "{}", c.rho);
        assert!(matches!(
            spearman(&[1.0, 2.0], &[1.0]),
            Err(SimError::LengthMismatch { .. })
        ));
        assert!(matches!(
            spearman(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]),
            Err(SimError::TooFewPairs { n: 3 })
        ));
        assert!(matches!(
            spearman(&[1.0, f64::NAN, 3.0, 4.0], &[1.0, 2.0, 3.0, 4.0]),
            Err(SimError::NonFiniteValue {
                what: "scores",
                index: 1,
                ..
            })
        ));
        assert!(matches!(
            spearman(&[1.0, 2.0, 3.0, 4.0], &[0.5; 4]),
            Err(SimError::ConstantSeries { what: "rates" })
        ));
        let x: Vec<f64> = (0..28).map(f64::from).collect();
        assert_eq!(spearman(&x, &x).unwrap().ci_95, (1.0, 1.0));
        // Fisher interval by hand: ranks [1..8] against [2,1,4,3,6,5,8,7] give
        // rho = 1 - 6 * 8 / (8 * 63) = 0.904762; z = atanh(rho), se = sqrt(1.06 / 5).
        let x: Vec<f64> = (1..=8).map(f64::from).collect();
        let y = [2.0, 1.0, 4.0, 3.0, 6.0, 5.0, 8.0, 7.0];
        let c = spearman(&x, &y).unwrap();
        assert!((c.rho - (1.0 - 48.0 / 504.0)).abs() < 1e-12);
        let (z, se) = (c.rho.atanh(), (1.06f64 / 5.0).sqrt());
        assert!((c.ci_95.0 - (z - Z_95 * se).tanh()).abs() < 1e-12);
        assert!(
            (c.ci_95.0 - 0.5338).abs() < 1e-4 && (c.ci_95.1 - 0.9837).abs() < 1e-4,
            "{:?}",
            c.ci_95
        );
    }
}
