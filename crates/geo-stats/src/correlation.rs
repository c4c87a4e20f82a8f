//! Spatial correlation of a stress along a horizontal row, and what it means for sampling.
//!
//! One packing holds many nearly independent samples: the study took one per experiment.
//! For a statistically homogeneous row (Case 1 at a fixed depth, away from the walls), the
//! correlation coefficient of the per-disk stress at horizontal separation r is estimated by
//! pooling, over experiments, the products of deviations from the ensemble mean of every
//! pair of disks of one packing whose separation falls in a bin:
//! `rho(r) = mean[(a - m)(b - m)] / var`, m and var over all disks of the row (Bendat &
//! Piersol, Random Data, sec. 5.1). m equally spaced points s apart then carry the
//! information of `n_eff = m / (1 + 2 sum_{k=1}^{m-1} (1 - k/m) rho(k s))` independent
//! samples (the effective sample size of a correlated mean; Bayley & Hammersley 1946),
//! with rho linearly interpolated between bin centres and 0 beyond the last bin.

/// One lag bin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LagRow {
    /// Bin centre and width, m.
    pub lag: f64,
    pub width: f64,
    /// Pairs pooled in the bin.
    pub pairs: u64,
    /// Correlation coefficient.
    pub rho: f64,
}

/// Correlation against horizontal separation. `rows` holds, per experiment, the (x, value)
/// of the disks in the row; bin k holds the separations within `bin / 2` of `k bin`, up to
/// `max_lag` m (bin 0, closer than half a bin, is empty for disks that do not overlap).
pub fn row_correlation(rows: &[Vec<(f64, f64)>], bin: f64, max_lag: f64) -> Vec<LagRow> {
    let all: Vec<f64> = rows
        .iter()
        .flatten()
        .map(|p| p.1)
        .filter(|v| v.is_finite())
        .collect();
    let n = all.len() as f64;
    if all.len() < 2 || bin <= 0.0 || max_lag <= 0.0 {
        return Vec::new();
    }
    let mean = all.iter().sum::<f64>() / n;
    let var = all.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let nb = (max_lag / bin).round() as usize + 1;
    let mut sum = vec![0.0f64; nb];
    let mut count = vec![0u64; nb];
    for row in rows {
        let mut r: Vec<(f64, f64)> = row.iter().copied().filter(|p| p.1.is_finite()).collect();
        r.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (i, a) in r.iter().enumerate() {
            for b in &r[i + 1..] {
                let d = b.0 - a.0;
                let k = (d / bin).round() as usize;
                if k >= nb {
                    break;
                }
                sum[k] += (a.1 - mean) * (b.1 - mean);
                count[k] += 1;
            }
        }
    }
    (0..nb)
        .map(|k| LagRow {
            lag: k as f64 * bin,
            width: bin,
            pairs: count[k],
            rho: if count[k] > 0 && var > 0.0 {
                sum[k] / count[k] as f64 / var
            } else {
                f64::NAN
            },
        })
        .collect()
}

/// rho at separation r: linear between bin centres, 1 at r = 0, 0 past the last bin.
pub fn rho_at(table: &[LagRow], r: f64) -> f64 {
    let pts: Vec<(f64, f64)> = std::iter::once((0.0, 1.0))
        .chain(
            table
                .iter()
                .filter(|t| t.lag > 0.0 && t.rho.is_finite())
                .map(|t| (t.lag, t.rho)),
        )
        .collect();
    for w in pts.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if r <= x1 {
            return y0 + (y1 - y0) * (r - x0) / (x1 - x0);
        }
    }
    0.0
}

/// Effective number of independent samples of `m` points `spacing` m apart.
pub fn effective_samples(table: &[LagRow], m: usize, spacing: f64) -> f64 {
    if m == 0 {
        return 0.0;
    }
    let mf = m as f64;
    let s: f64 = (1..m)
        .map(|k| (1.0 - k as f64 / mf) * rho_at(table, k as f64 * spacing))
        .sum();
    (mf / (1.0 + 2.0 * s)).clamp(1.0, mf)
}

/// The first separation where rho falls below 1/e, m (None if it never does).
pub fn correlation_length(table: &[LagRow]) -> Option<f64> {
    let target = (-1.0f64).exp();
    let mut prev = (0.0, 1.0);
    for t in table.iter().filter(|t| t.lag > 0.0 && t.rho.is_finite()) {
        if t.rho < target {
            let (x0, y0) = prev;
            return Some(x0 + (t.lag - x0) * (y0 - target) / (y0 - t.rho));
        }
        prev = (t.lag, t.rho);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng, rngs::Xoshiro256PlusPlus};

    /// A moving average of white noise over w neighbours has rho(k) = 1 - k / w (k < w):
    /// the estimator recovers it, and independent values give rho ~ 0 and n_eff ~ m.
    #[test]
    fn recovers_a_known_correlation() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let (n, w) = (400usize, 4usize);
        let mut rows = Vec::new();
        let mut white_rows = Vec::new();
        for _ in 0..60 {
            let e: Vec<f64> = (0..n + w).map(|_| rng.random::<f64>() - 0.5).collect();
            rows.push(
                (0..n)
                    .map(|i| (i as f64 * 0.01, e[i..i + w].iter().sum::<f64>()))
                    .collect::<Vec<_>>(),
            );
            white_rows.push((0..n).map(|i| (i as f64 * 0.01, e[i])).collect::<Vec<_>>());
        }
        // Bins 0.01 wide centred on 0, 0.01, 0.02, ...: lag k sits in bin k.
        let t = row_correlation(&rows, 0.01, 0.08);
        for (k, row) in t.iter().enumerate().take(6).skip(1) {
            let want = if k < w {
                1.0 - k as f64 / w as f64
            } else {
                0.0
            };
            assert!(
                (row.rho - want).abs() < 0.03,
                "k = {k}: {} vs {want}",
                row.rho
            );
        }
        let white = row_correlation(&white_rows, 0.01, 0.08);
        assert!(white[1..].iter().all(|r| r.rho.abs() < 0.03));
        let m = 50;
        assert!((effective_samples(&white, m, 0.05) / m as f64 - 1.0).abs() < 0.1);
        // Neighbours 1 bin apart share 3/4 of their noise: far fewer than m independent.
        assert!(effective_samples(&t, m, 0.01) < 0.5 * m as f64);
        let l = correlation_length(&t).unwrap();
        assert!(l > 0.01 && l < 0.04, "{l}");
    }
}
