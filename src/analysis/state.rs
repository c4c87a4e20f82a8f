//! The stress state at each point under a footing: the shear ratio s and the rotation of the
//! principal directions of the *mean* extensive stress tensor (the study's Results give them
//! for O, A and B), measured against the theory's at the same point.
//!
//! s and the rotation are not means of per-sample values (a single cell's tensor swings
//! through every angle): they are `Stress2::principal` of the mean (S_xx, S_zz, S_xz) over the
//! experiments, with an experiment-level percentile bootstrap interval (whole experiments
//! resampled, `geo_stats::cluster::bootstrap_many`). The theory's are those of the expected
//! means of the comparison rows (gravity plus Flamant at each experiment's load and base).

use std::fmt::Write as _;

use geo_stats::cluster::{Clustered, Estimate, Resampling, bootstrap_many};
use geo_stats::compare::Row;
use geo_stats::theory::{Principal, Stress2};

use super::samples::{ReportError, clustered_by_point};

/// One point's stress state.
#[derive(Debug, Clone, PartialEq)]
pub struct PointState {
    pub point: String,
    pub experiments: usize,
    /// Of the mean tensor, with 95 % intervals over experiments.
    pub shear_ratio: Estimate,
    pub rotation_deg: Estimate,
    /// The theory's, at the expected means.
    pub theory: Principal,
}

/// The state at each of `points` that has samples of all three components and comparison
/// rows (`rows`) for them.
pub fn point_states(
    samples: &polars::prelude::DataFrame,
    key: &str,
    points: &[String],
    rows: &[Row],
) -> Result<Vec<PointState>, ReportError> {
    let (xx, zz, xz) = (
        clustered_by_point(samples, key, "sxx")?,
        clustered_by_point(samples, key, "szz")?,
        clustered_by_point(samples, key, "sxz")?,
    );
    let mut out = Vec::new();
    for name in points {
        let find = |set: &[(String, Clustered)]| {
            set.iter().find(|(n, _)| n == name).map(|(_, c)| c.clone())
        };
        let (Some(xx), Some(zz), Some(xz)) = (find(&xx), find(&zz), find(&xz)) else {
            continue;
        };
        let expected = |comp: &str| {
            rows.iter()
                .find(|r| &r.point == name && r.component == comp)
                .map(|r| r.expected_mean)
        };
        let (Some(exx), Some(ezz), Some(exz)) = (expected("sxx"), expected("szz"), expected("sxz"))
        else {
            continue;
        };
        // The three components of a sample stay together: the same rows grouped alike
        // (a non-finite component would break the pairing, and leaves the point out).
        let sizes = |c: &Clustered| c.groups.iter().map(Vec::len).collect::<Vec<_>>();
        if sizes(&xx) != sizes(&zz) || sizes(&xx) != sizes(&xz) {
            continue;
        }
        let (vxx, vzz, vxz) = (xx.pooled(), zz.pooled(), xz.pooled());
        // Resample sample indices by experiment.
        let index: Vec<f64> = (0..vxx.len()).map(|k| k as f64).collect();
        let ids: Vec<u64> = xx
            .groups
            .iter()
            .enumerate()
            .flat_map(|(g, v)| std::iter::repeat_n(g as u64, v.len()))
            .collect();
        let data = Clustered::new(&index, &ids);
        let state = |idx: &[f64]| {
            let n = idx.len() as f64;
            let mean = |v: &[f64]| idx.iter().map(|&k| v[k as usize]).sum::<f64>() / n;
            let p = Stress2 {
                sxx: mean(&vxx),
                szz: mean(&vzz),
                sxz: mean(&vxz),
            }
            .principal();
            vec![p.shear_ratio, p.rotation_deg]
        };
        let est =
            bootstrap_many(&data, &state, Resampling::default()).map_err(ReportError::Stats)?;
        out.push(PointState {
            point: name.clone(),
            experiments: data.experiments(),
            shear_ratio: est[0],
            rotation_deg: est[1],
            theory: Stress2 {
                sxx: exx,
                szz: ezz,
                sxz: exz,
            }
            .principal(),
        });
    }
    Ok(out)
}

/// The states as a Markdown section (empty without any).
pub fn markdown(states: &[PointState]) -> String {
    let mut s = String::new();
    if states.is_empty() {
        return s;
    }
    let _ = writeln!(
        s,
        "\n## Stress state at each point\n\nThe shear ratio s = (s1 - s3) / (s1 + s3) and the \
         rotation of the major principal direction from the vertical (degrees, counter-clockwise \
         positive, x right and z up) of the mean extensive stress tensor, with 95 % intervals \
         over experiments (whole experiments resampled), beside the theory's at the same \
         point.\n\n| point | experiments | s [95 % CI] | theory s | rotation deg [95 % CI] | \
         theory rotation deg |\n|---|---|---|---|---|---|"
    );
    for p in states {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} [{:.3}, {:.3}] | {:.3} | {:.1} [{:.1}, {:.1}] | {:.1} |",
            p.point,
            p.experiments,
            p.shear_ratio.value,
            p.shear_ratio.lo,
            p.shear_ratio.hi,
            p.theory.shear_ratio,
            p.rotation_deg.value,
            p.rotation_deg.lo,
            p.rotation_deg.hi,
            p.theory.rotation_deg
        );
    }
    s
}
