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

#[cfg(test)]
mod tests {
    use super::*;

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
