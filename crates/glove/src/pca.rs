//! Principal component analysis of glove signals.

use nalgebra::{DMatrix, SymmetricEigen};
use telehand_msgs::GLOVE_ENCODERS;

/// Explained-variance ratios of the principal components of glove
/// samples, largest first, summing to 1 (all zeros for fewer than two
/// samples or a constant signal). The covariance of the mean-centred
/// encoders (11 x 11) is decomposed with nalgebra's `SymmetricEigen`.
///
/// ```
/// let s: Vec<[f64; 11]> = (0..100).map(|i| [i as f64; 11]).collect();
/// let r = telehand_glove::pca_explained_variance(&s);
/// assert!((r[0] - 1.0).abs() < 1e-9);
/// ```
pub fn pca_explained_variance(samples: &[[f64; GLOVE_ENCODERS]]) -> Vec<f64> {
    let n = samples.len();
    if n < 2 {
        return vec![0.0; GLOVE_ENCODERS];
    }
    let mut mean = [0.0; GLOVE_ENCODERS];
    for s in samples {
        for (m, x) in mean.iter_mut().zip(s) {
            *m += x / n as f64;
        }
    }
    let mut cov = DMatrix::<f64>::zeros(GLOVE_ENCODERS, GLOVE_ENCODERS);
    for s in samples {
        for i in 0..GLOVE_ENCODERS {
            let di = s[i] - mean[i];
            for j in i..GLOVE_ENCODERS {
                cov[(i, j)] += di * (s[j] - mean[j]);
            }
        }
    }
    for i in 0..GLOVE_ENCODERS {
        for j in 0..i {
            cov[(i, j)] = cov[(j, i)];
        }
    }
    cov /= (n - 1) as f64;
    let mut ev: Vec<f64> = SymmetricEigen::new(cov).eigenvalues.iter().map(|x| x.max(0.0)).collect();
    ev.sort_by(|a, b| b.total_cmp(a));
    let total: f64 = ev.iter().sum();
    if total <= 0.0 {
        return vec![0.0; GLOVE_ENCODERS];
    }
    ev.iter().map(|x| x / total).collect()
}
