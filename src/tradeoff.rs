//! `mesogeo bench tradeoff`: what each backend and preset costs and what it changes.
//!
//! The same packings (same scene, same seeds) are poured on every backend and preset; each
//! seed is one experiment, and every figure of a row is a mean over its experiments with a
//! 95 % interval over experiments (`geo_stats::cluster`: a t interval for one value per
//! experiment, an experiment-level bootstrap for the S_zz distribution of the mid-depth
//! disks, whose disks of one packing are not independent). Per row:
//! - cost: wall time per experiment, steps, simulated time;
//! - accuracy against the physics: `floor_err` = |floor reaction / weight - 1|, the
//!   unbalanced force ratio at rest, `overlap_err` (mean overlap over the mean radius), and
//!   `sigma_ratio` = mean sigma_zz over gamma z in the slabs within 15 % of H of mid-depth;
//! - the packing and its stresses: porosity, K0, the CV of S_zz of the mid-depth disks;
//! - against the reference row (the last: dem / accurate): the differences of porosity, K0
//!   and S_zz's CV with their intervals, and the KS distance of the S_zz samples with the
//!   p-value of a permutation test that shuffles whole experiments between the two rows.

use crate::SceneConfig;
use geo_sim::config::{BackendKind, Preset};
use geo_stats::cluster::{
    Clustered, Estimate, Resampling, bootstrap, bootstrap_difference, cv, ks_distance,
    mean_difference, permutation_test,
};

use crate::run_experiment;

/// One row of the table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Row {
    pub backend: String,
    pub preset: String,
    pub experiments: usize,
    pub wall_time: Estimate,
    pub steps: f64,
    pub sim_time: f64,
    pub floor_err: f64,
    pub unbalanced_err: f64,
    pub overlap_err: f64,
    pub sigma_ratio: Estimate,
    pub porosity: Estimate,
    pub k0: Estimate,
    pub szz_cv: Estimate,
    /// Differences from the reference row (zero for the reference itself).
    pub porosity_diff: Estimate,
    pub k0_diff: Estimate,
    pub szz_cv_diff: Estimate,
    /// KS distance of the S_zz samples from the reference row's, and its permutation p.
    pub szz_ks: f64,
    pub szz_ks_p: f64,
}

/// What one experiment gives a row (and `examples/bench_deposition.rs` its comparison).
#[derive(Debug, Clone)]
pub struct Measured {
    /// Wall time, s.
    pub wall: f64,
    pub steps: f64,
    /// Simulated time, s.
    pub sim: f64,
    /// |floor reaction / weight - 1|.
    pub floor: f64,
    pub unbalanced: f64,
    /// Mean overlap over the mean radius.
    pub overlap: f64,
    /// |mean sigma_zz / (gamma z) - 1| in the mid-depth band, and the ratio itself.
    pub sigma: f64,
    pub sigma_ratio: f64,
    pub porosity: f64,
    pub k0: f64,
    /// Packing height H, m.
    pub height: f64,
    /// S_zz and S_xx of the disks of the mid-depth band (within 15 % of H of H / 2), J/m.
    pub szz: Vec<f64>,
    pub sxx: Vec<f64>,
}

/// Runs one experiment and measures it.
pub fn measure(cfg: &SceneConfig, seed: u64) -> Result<Measured, crate::ExperimentError> {
    let e = run_experiment(cfg, 0, seed, &mut |_| {})?;
    let s = &e.summary;
    let h = e.packing.height;
    let gamma = (1.0 - e.packing.porosity) * cfg.particles.density * cfg.gravity.g;
    let (num, den) = e
        .profile
        .iter()
        .filter(|sl| (sl.depth - 0.5 * h).abs() < 0.15 * h)
        .fold((0.0, 0.0), |(a, b), sl| {
            (a + sl.stress.szz, b + gamma * sl.depth)
        });
    let band: Vec<_> = e
        .depth
        .iter()
        .zip(&e.stresses)
        .filter(|(d, _)| (**d - 0.5 * h).abs() < 0.15 * h)
        .map(|(_, t)| t)
        .collect();
    Ok(Measured {
        wall: s.wall_time,
        steps: s.steps as f64,
        sim: s.sim_time,
        floor: (s.floor_reaction_over_weight - 1.0).abs(),
        unbalanced: s.unbalanced_force_ratio,
        overlap: 2.0 * s.mean_overlap_over_d,
        sigma: if den > 0.0 {
            (num / den - 1.0).abs()
        } else {
            f64::NAN
        },
        sigma_ratio: if den > 0.0 { num / den } else { f64::NAN },
        porosity: s.porosity,
        k0: s.k0,
        height: h,
        szz: band.iter().map(|t| t.szz).collect(),
        sxx: band.iter().map(|t| t.sxx).collect(),
    })
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// Every backend with every preset, the most accurate last (the reference row).
pub const ALL: [(BackendKind, Preset); 6] = [
    (BackendKind::Rapier, Preset::Fast),
    (BackendKind::Rapier, Preset::Balanced),
    (BackendKind::Rapier, Preset::Accurate),
    (BackendKind::Dem, Preset::Fast),
    (BackendKind::Dem, Preset::Balanced),
    (BackendKind::Dem, Preset::Accurate),
];

/// One value per experiment, as clusters of one.
fn per_experiment(rs: &[Measured], f: fn(&Measured) -> f64) -> Clustered {
    Clustered {
        groups: rs
            .iter()
            .map(|m| vec![f(m)])
            .filter(|g| g[0].is_finite())
            .collect(),
    }
}

/// The S_zz of each experiment's mid-depth disks, one cluster per experiment.
fn szz_clusters(rs: &[Measured]) -> Clustered {
    Clustered {
        groups: rs
            .iter()
            .map(|m| m.szz.clone())
            .filter(|g| !g.is_empty())
            .collect(),
    }
}

/// With one experiment an interval is not defined: the estimate alone (NaN bounds).
fn or_point(r: Result<Estimate, geo_stats::StatsError>, value: f64) -> Estimate {
    r.unwrap_or(Estimate {
        value,
        lo: f64::NAN,
        hi: f64::NAN,
    })
}

/// Runs every (backend, preset) of `combos` on `base` for `seeds`; the last combination is
/// the reference.
pub fn tradeoff(
    base: &SceneConfig,
    combos: &[(BackendKind, Preset)],
    seeds: &[u64],
    progress: &mut dyn FnMut(&str, &str, u64),
) -> Result<Vec<Row>, crate::ExperimentError> {
    let mut raws = Vec::new();
    for &(kind, preset) in combos {
        let mut cfg = base.clone();
        cfg.backend.kind = kind;
        cfg.backend.preset = Some(preset);
        let mut rs = Vec::new();
        for &seed in seeds {
            progress(kind.name(), preset.name(), seed);
            rs.push(measure(&cfg, seed)?);
        }
        raws.push(rs);
    }
    let opt = Resampling {
        reps: 999,
        seed: 1,
        level: 0.95,
    };
    let empty = Vec::new();
    let reference = raws.last().unwrap_or(&empty);
    let (rp, rk, rs) = (
        per_experiment(reference, |m| m.porosity),
        per_experiment(reference, |m| m.k0),
        szz_clusters(reference),
    );
    Ok(combos
        .iter()
        .zip(&raws)
        .map(|((kind, preset), ms)| {
            let por = per_experiment(ms, |m| m.porosity);
            let k0 = per_experiment(ms, |m| m.k0);
            let szz = szz_clusters(ms);
            let cv_all = cv(&szz.pooled());
            let (ks, ks_p) =
                permutation_test(&szz, &rs, &ks_distance, opt).unwrap_or((f64::NAN, f64::NAN));
            Row {
                backend: kind.name().to_string(),
                preset: preset.name().to_string(),
                experiments: ms.len(),
                wall_time: per_experiment(ms, |m| m.wall).mean_interval(opt.level),
                steps: mean(ms.iter().map(|x| x.steps)),
                sim_time: mean(ms.iter().map(|x| x.sim)),
                floor_err: mean(ms.iter().map(|x| x.floor)),
                unbalanced_err: mean(ms.iter().map(|x| x.unbalanced)),
                overlap_err: mean(ms.iter().map(|x| x.overlap)),
                sigma_ratio: per_experiment(ms, |m| m.sigma_ratio).mean_interval(opt.level),
                porosity: por.mean_interval(opt.level),
                k0: k0.mean_interval(opt.level),
                szz_cv: or_point(bootstrap(&szz, &cv, opt), cv_all),
                porosity_diff: mean_difference(&por, &rp, opt.level),
                k0_diff: mean_difference(&k0, &rk, opt.level),
                szz_cv_diff: or_point(
                    bootstrap_difference(&szz, &rs, &cv, opt),
                    cv_all - cv(&rs.pooled()),
                ),
                szz_ks: ks,
                szz_ks_p: ks_p,
            }
        })
        .collect())
}

/// The rows as a DataFrame (`tradeoff.parquet`): an estimate `name` is three columns,
/// `name`, `name_lo` and `name_hi`.
pub fn frame(rows: &[Row]) -> Result<polars::prelude::DataFrame, geo_io::IoError> {
    use polars::prelude::*;
    let f = |name: &str, g: &dyn Fn(&Row) -> f64| {
        Column::from(Series::new(
            name.into(),
            rows.iter().map(g).collect::<Vec<f64>>(),
        ))
    };
    let mut cols = vec![
        Column::from(Series::new(
            "backend".into(),
            rows.iter().map(|r| r.backend.as_str()).collect::<Vec<_>>(),
        )),
        Column::from(Series::new(
            "preset".into(),
            rows.iter().map(|r| r.preset.as_str()).collect::<Vec<_>>(),
        )),
        Column::from(Series::new(
            "experiments".into(),
            rows.iter()
                .map(|r| r.experiments as u64)
                .collect::<Vec<_>>(),
        )),
    ];
    type Pick = fn(&Row) -> &Estimate;
    let estimates: [(&str, Pick); 8] = [
        ("wall_time", |r| &r.wall_time),
        ("sigma_ratio", |r| &r.sigma_ratio),
        ("porosity", |r| &r.porosity),
        ("k0", |r| &r.k0),
        ("szz_cv", |r| &r.szz_cv),
        ("porosity_diff", |r| &r.porosity_diff),
        ("k0_diff", |r| &r.k0_diff),
        ("szz_cv_diff", |r| &r.szz_cv_diff),
    ];
    for (name, pick) in estimates {
        cols.push(f(name, &|r| pick(r).value));
        cols.push(f(&format!("{name}_lo"), &|r| pick(r).lo));
        cols.push(f(&format!("{name}_hi"), &|r| pick(r).hi));
    }
    type Plain = fn(&Row) -> f64;
    let plain: [(&str, Plain); 7] = [
        ("steps", |r| r.steps),
        ("sim_time", |r| r.sim_time),
        ("floor_err", |r| r.floor_err),
        ("unbalanced_err", |r| r.unbalanced_err),
        ("overlap_err", |r| r.overlap_err),
        ("szz_ks", |r| r.szz_ks),
        ("szz_ks_p", |r| r.szz_ks_p),
    ];
    for (name, g) in plain {
        cols.push(f(name, &g));
    }
    DataFrame::new(rows.len(), cols).map_err(|e| geo_io::IoError::Frame {
        table: "tradeoff",
        message: e.to_string(),
    })
}

fn pm(e: &Estimate, digits: usize) -> String {
    if e.lo.is_finite() {
        format!(
            "{:.digits$} [{:.digits$}, {:.digits$}]",
            e.value, e.lo, e.hi
        )
    } else {
        format!("{:.digits$}", e.value)
    }
}

/// The rows as a Markdown table (estimates with their 95 % intervals over experiments).
pub fn markdown(rows: &[Row]) -> String {
    let mut s = String::from(
        "| backend | preset | G | wall_time s | steps | floor_err | overlap_err | \
         sigma_ratio | porosity | porosity_diff | k0 | k0_diff | szz_cv | szz_cv_diff | szz_ks (p) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {:.0} | {:.2e} | {:.2e} | {} | {} | {} | {} | {} | {} | {} | {:.3} ({:.3}) |\n",
            r.backend,
            r.preset,
            r.experiments,
            pm(&r.wall_time, 2),
            r.steps,
            r.floor_err,
            r.overlap_err,
            pm(&r.sigma_ratio, 3),
            pm(&r.porosity, 4),
            pm(&r.porosity_diff, 4),
            pm(&r.k0, 3),
            pm(&r.k0_diff, 3),
            pm(&r.szz_cv, 3),
            pm(&r.szz_cv_diff, 3),
            r.szz_ks,
            r.szz_ks_p
        ));
    }
    s
}

/// The Pareto figures (`pareto_porosity`, `pareto_cv`, `pareto_sigma`, each SVG + PNG):
/// wall time per experiment (log axis) against a difference or error with its 95 % interval
/// over experiments as a bar, one marker per backend and preset; the rows that no other row
/// beats on both axes (by |estimate|) are joined by the Pareto front.
pub fn pareto_figures(
    rows: &[Row],
    out: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>, geo_plot::PlotError> {
    use geo_plot::{Figure, Layer, write_figure};
    let mut files = Vec::new();
    /// (file stem, axis label, the estimate of a row, the value that means "no error")
    type Axis = (&'static str, &'static str, fn(&Row) -> Estimate, f64);
    let axes: [Axis; 3] = [
        (
            "porosity",
            "porosity n - reference n (-)",
            |r| r.porosity_diff,
            0.0,
        ),
        (
            "cv",
            "CV of Σzz at mid-depth - reference CV (-)",
            |r| r.szz_cv_diff,
            0.0,
        ),
        (
            "sigma",
            "mean σzz / γz at mid-depth (-)",
            |r| r.sigma_ratio,
            1.0,
        ),
    ];
    for (stem, label, pick, ideal) in axes {
        let pts: Vec<(f64, Estimate, String)> = rows
            .iter()
            .map(|r| {
                (
                    r.wall_time.value,
                    pick(r),
                    format!("{} {}", r.backend, r.preset),
                )
            })
            .filter(|p| p.0 > 0.0 && p.1.value.is_finite())
            .collect();
        let err = |e: &Estimate| (e.value - ideal).abs();
        let mut front: Vec<(f64, f64)> = pts
            .iter()
            .filter(|a| {
                !pts.iter().any(|b| {
                    (b.0 <= a.0 && err(&b.1) <= err(&a.1)) && (b.0 < a.0 || err(&b.1) < err(&a.1))
                })
            })
            .map(|p| (p.0, p.1.value))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut layers: Vec<Layer> = pts
            .iter()
            .map(|(t, e, name)| Layer::ErrorBars {
                points: vec![(*t, e.value, e.lo, e.hi)],
                label: name.clone(),
            })
            .collect();
        // One row may beat every other on both axes: a front of one point, which a line
        // would not draw.
        layers.push(if front.len() == 1 {
            Layer::Points {
                points: front,
                label: "Pareto front (one row beats the rest)".into(),
            }
        } else {
            Layer::Line {
                points: front,
                label: "Pareto front".into(),
            }
        });
        let g = rows.first().map_or(0, |r| r.experiments);
        let fig = Figure {
            title: format!("speed against accuracy ({g} packings per row, 95 % intervals)"),
            x_label: "wall time per experiment (s)".into(),
            y_label: label.into(),
            log_x: true,
            log_y: false,
            flip_y: false,
            layers,
        };
        files.extend(write_figure(&fig, &out.join(format!("pareto_{stem}")))?);
    }
    Ok(files)
}
