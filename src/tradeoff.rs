//! `mesogeo bench tradeoff`: what each backend and preset costs and what it changes.
//!
//! The same packings (same scene, same seeds) are poured on every backend and preset. Per
//! row: wall time per experiment, steps, and errors (names ending in `_err`):
//! - `floor_err` = |floor reaction / weight - 1|;
//! - `unbalanced_err`: the unbalanced force ratio at rest;
//! - `overlap_err`: mean overlap over the mean radius;
//! - `sigma_err` = |mean sigma_zz over gamma z - 1| in the slabs within 15 % of H of mid-depth;
//! - `porosity_err`, `k0_err`: absolute differences from the reference row (the most
//!   accurate: dem / accurate);
//! - `szz_ks_err`: the two-sample KS distance between the S_zz of the disks of the mid-depth
//!   band and the reference row's.

use geo_sim::SceneConfig;
use geo_sim::config::{BackendKind, Preset};
use geo_stats::fit::ks_two_sample;

use crate::run_experiment;

/// One row of the table, averaged over the seeds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Row {
    pub backend: String,
    pub preset: String,
    pub experiments: usize,
    pub wall_time: f64,
    pub steps: f64,
    pub sim_time: f64,
    pub floor_err: f64,
    pub unbalanced_err: f64,
    pub overlap_err: f64,
    pub sigma_err: f64,
    pub porosity: f64,
    pub k0: f64,
    pub porosity_err: f64,
    pub k0_err: f64,
    pub szz_ks_err: f64,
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
    /// |mean sigma_zz / (gamma z) - 1| in the mid-depth band.
    pub sigma: f64,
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
        cfg.backend.preset = preset;
        let mut rs = Vec::new();
        for &seed in seeds {
            progress(kind.name(), preset.name(), seed);
            rs.push(measure(&cfg, seed)?);
        }
        raws.push(rs);
    }
    let reference = raws.last().map(|r| {
        (
            mean(r.iter().map(|x| x.porosity)),
            mean(r.iter().map(|x| x.k0)),
            r.iter()
                .flat_map(|x| x.szz.iter().copied())
                .collect::<Vec<f64>>(),
        )
    });
    Ok(combos
        .iter()
        .zip(&raws)
        .map(|((kind, preset), rs)| {
            let por = mean(rs.iter().map(|x| x.porosity));
            let k0 = mean(rs.iter().map(|x| x.k0));
            let szz: Vec<f64> = rs.iter().flat_map(|x| x.szz.iter().copied()).collect();
            let (rp, rk, rs_ref) = reference.clone().unwrap_or((por, k0, szz.clone()));
            Row {
                backend: kind.name().to_string(),
                preset: preset.name().to_string(),
                experiments: rs.len(),
                wall_time: mean(rs.iter().map(|x| x.wall)),
                steps: mean(rs.iter().map(|x| x.steps)),
                sim_time: mean(rs.iter().map(|x| x.sim)),
                floor_err: mean(rs.iter().map(|x| x.floor)),
                unbalanced_err: mean(rs.iter().map(|x| x.unbalanced)),
                overlap_err: mean(rs.iter().map(|x| x.overlap)),
                sigma_err: mean(rs.iter().map(|x| x.sigma)),
                porosity: por,
                k0,
                porosity_err: (por - rp).abs(),
                k0_err: (k0 - rk).abs(),
                szz_ks_err: ks_two_sample(&szz, &rs_ref),
            }
        })
        .collect())
}

/// The rows as a DataFrame (`tradeoff.parquet`).
pub fn frame(rows: &[Row]) -> Result<polars::prelude::DataFrame, geo_io::IoError> {
    use polars::prelude::*;
    let f = |name: &str, g: fn(&Row) -> f64| {
        Column::from(Series::new(
            name.into(),
            rows.iter().map(g).collect::<Vec<f64>>(),
        ))
    };
    let cols = vec![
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
        f("wall_time", |r| r.wall_time),
        f("steps", |r| r.steps),
        f("sim_time", |r| r.sim_time),
        f("floor_err", |r| r.floor_err),
        f("unbalanced_err", |r| r.unbalanced_err),
        f("overlap_err", |r| r.overlap_err),
        f("sigma_err", |r| r.sigma_err),
        f("porosity", |r| r.porosity),
        f("k0", |r| r.k0),
        f("porosity_err", |r| r.porosity_err),
        f("k0_err", |r| r.k0_err),
        f("szz_ks_err", |r| r.szz_ks_err),
    ];
    DataFrame::new(rows.len(), cols).map_err(|e| geo_io::IoError::Frame {
        table: "tradeoff",
        message: e.to_string(),
    })
}

/// The rows as a Markdown table.
pub fn markdown(rows: &[Row]) -> String {
    let mut s = String::from(
        "| backend | preset | wall_time s | steps | floor_err | unbalanced_err | overlap_err | \
         sigma_err | porosity | porosity_err | k0 | k0_err | szz_ks_err |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {:.2} | {:.0} | {:.2e} | {:.2e} | {:.2e} | {:.3} | {:.4} | {:.4} | {:.3} | {:.3} | {:.3} |\n",
            r.backend,
            r.preset,
            r.wall_time,
            r.steps,
            r.floor_err,
            r.unbalanced_err,
            r.overlap_err,
            r.sigma_err,
            r.porosity,
            r.porosity_err,
            r.k0,
            r.k0_err,
            r.szz_ks_err
        ));
    }
    s
}

/// The Pareto figures (`pareto_szz.svg/png`, `pareto_sigma.svg/png`): wall time per
/// experiment (log axis) against an error, one marker per backend and preset; the rows
/// that no other row beats on both axes are joined by the Pareto front.
pub fn pareto_figures(
    rows: &[Row],
    out: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>, geo_plot::PlotError> {
    use geo_plot::{Figure, Layer, write_figure};
    let mut files = Vec::new();
    /// (file stem, axis label, the error of a row)
    type Error = (&'static str, &'static str, fn(&Row) -> f64);
    let errors: [Error; 2] = [
        (
            "szz",
            "KS distance of S_zz from the reference row (-)",
            |r| r.szz_ks_err,
        ),
        (
            "sigma",
            "|mean sigma_zz / gamma z - 1| at mid-depth (-)",
            |r| r.sigma_err,
        ),
    ];
    for (stem, label, err) in errors {
        let pts: Vec<(f64, f64, String)> = rows
            .iter()
            .map(|r| (r.wall_time, err(r), format!("{} {}", r.backend, r.preset)))
            .filter(|p| p.0 > 0.0 && p.1.is_finite())
            .collect();
        let mut front: Vec<(f64, f64)> = pts
            .iter()
            .filter(|a| {
                !pts.iter()
                    .any(|b| (b.0 <= a.0 && b.1 <= a.1) && (b.0 < a.0 || b.1 < a.1))
            })
            .map(|p| (p.0, p.1))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut layers: Vec<Layer> = pts
            .iter()
            .map(|(t, e, name)| Layer::Points {
                points: vec![(*t, *e)],
                label: name.clone(),
            })
            .collect();
        layers.push(Layer::Line {
            points: front,
            label: "Pareto front".into(),
        });
        let fig = Figure {
            title: format!("speed against accuracy: {stem}"),
            x_label: "wall time per experiment (s)".into(),
            y_label: label.into(),
            log_x: true,
            log_y: false,
            layers,
        };
        files.extend(write_figure(&fig, &out.join(format!("pareto_{stem}")))?);
    }
    Ok(files)
}
