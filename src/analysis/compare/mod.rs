//! Several ensembles of one Case 1 scene side by side (`mesogeo compare`): per row of
//! control points and per ensemble, the packing and stress statistics with experiment-level
//! intervals, each ensemble's difference from a reference ensemble with its interval, and
//! permutation tests of the whole distributions that shuffle whole experiments.
//!
//! The statistics (all with 95 % intervals over experiments, `geo_stats::cluster`):
//! - per ensemble: porosity, coordination, rattler fraction, wall time per pour (one value
//!   per experiment: t intervals);
//! - per row (depth z) and ensemble: sigma_zz / (gamma z) with each experiment's regression
//!   gamma (eq. 3), the slab K0 at z (the depth profile's slab nearest z), and for S_zz and
//!   S_xx the mean, CV, quantiles 0.5 / 0.9 / 0.99, P(S > 2 mean), P(S > 3 mean);
//! - against the reference: differences (cluster-robust for means, independent experiment
//!   bootstraps otherwise) and two permutation tests per component: the KS distance of the
//!   raw samples and of the samples over their own ensemble's mean (the shape).

use std::path::{Path, PathBuf};

use crate::SceneConfig;
use geo_core::schema::{profile, samples, summary};
use geo_stats::cluster::{
    Clustered, DISTRIBUTION, Estimate, Resampling, bootstrap_difference_many, bootstrap_many,
    distribution, ks_distance, ks_distance_scaled, mean_difference, permutation_test,
};
use polars::prelude::*;

use crate::analysis::AnalysisError;

mod output;

pub use output::{figures, markdown, stats_frame, tests_frame};

/// The summary columns compared per experiment.
const PACKING: [&str; 5] = [
    summary::POROSITY,
    summary::COORDINATION,
    summary::RATTLER_FRACTION,
    summary::K0,
    summary::WALL_TIME,
];

/// One ensemble folder, read.
#[derive(Debug, Clone)]
pub struct Ensemble {
    pub label: String,
    pub dir: PathBuf,
    pub scene: SceneConfig,
    pub samples: DataFrame,
    pub summary: DataFrame,
    pub profile: Option<DataFrame>,
    /// What the folder holds: asked for, complete, failed, skipped.
    pub inventory: super::inventory::Inventory,
}

fn strings(df: &DataFrame, name: &str, what: &str) -> Result<Vec<String>, AnalysisError> {
    Ok(geo_io::column_str(df, name, Path::new(what))?)
}

fn f64s(df: &DataFrame, name: &str, what: &str) -> Result<Vec<f64>, AnalysisError> {
    Ok(geo_io::column_f64(df, name, Path::new(what))?)
}

fn experiments(df: &DataFrame, what: &str) -> Result<Vec<u64>, AnalysisError> {
    Ok(f64s(df, samples::EXPERIMENT, what)?
        .into_iter()
        .map(|v| v as u64)
        .collect())
}

impl Ensemble {
    /// Reads the scene, samples, summaries and (if written) depth profiles below `dir`.
    pub fn read(dir: &Path) -> Result<Self, AnalysisError> {
        let scenes = geo_io::find_parts(dir, "scene.toml")?;
        let first = scenes.first().ok_or_else(|| {
            AnalysisError::Table(format!(
                "{}: no scene.toml below this folder (is it a mesogeo ensemble?)",
                dir.display()
            ))
        })?;
        let scene = SceneConfig::load(first, &[])?;
        if scene.footing.is_some() {
            return Err(AnalysisError::Table(format!(
                "{}: a footing scene; compare pools the rows of Case 1 scenes",
                dir.display()
            )));
        }
        let samples = geo_io::read_parts(dir, "samples.parquet")?;
        let summary = geo_io::read_parts(dir, "summary.parquet")?;
        let profile = if geo_io::find_parts(dir, "profile.parquet")?.is_empty() {
            None
        } else {
            Some(geo_io::read_parts(dir, "profile.parquet")?)
        };
        let backend = strings(&summary, summary::BACKEND, summary::NAME)?;
        let preset = strings(&summary, summary::PRESET, summary::NAME)?;
        let label = format!(
            "{} {}",
            backend.first().map_or("?", String::as_str),
            preset.first().map_or("?", String::as_str)
        );
        Ok(Self {
            label,
            dir: dir.to_path_buf(),
            scene,
            samples,
            summary,
            profile,
            inventory: super::inventory::inventory(dir)?,
        })
    }
}

/// One statistic of one ensemble (at one row, or of the packing when `row` is empty), with
/// its difference from the reference ensemble (NaN for the reference itself).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StatRow {
    pub ensemble: String,
    pub row: String,
    pub depth: f64,
    /// `porosity`, `szz_q90`, `szz_over_gamma_z`, ...
    pub statistic: String,
    pub estimate: Estimate,
    pub difference: Estimate,
    pub experiments: usize,
    pub samples: usize,
    pub effective_size: f64,
}

/// The permutation tests of one row and component against the reference.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TestRow {
    pub ensemble: String,
    pub reference: String,
    pub row: String,
    pub component: String,
    pub ks: f64,
    pub p_value: f64,
    pub ks_shape: f64,
    pub p_value_shape: f64,
    pub permutations: usize,
}

/// The whole comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    pub labels: Vec<String>,
    /// Per label: its folder and what the folder holds.
    pub folders: Vec<(PathBuf, super::inventory::Inventory)>,
    pub reference: String,
    pub stats: Vec<StatRow>,
    pub tests: Vec<TestRow>,
    /// Per row: (row, depth), and per ensemble the S_zz and S_xx samples over their mean,
    /// for the figures.
    pub rows: Vec<(String, f64)>,
    pub scaled: Vec<Vec<[Vec<f64>; 2]>>,
}

/// The samples of one row of one ensemble.
struct RowSamples {
    szz: Clustered,
    sxx: Clustered,
    ratio: Clustered,
    k0: Clustered,
}

/// The columns the comparison reads from one ensemble, read once.
struct Columns {
    /// Per sample: its row (the `row` column, or the point's name in samples written
    /// without one), depth (m), experiment, S_zz and S_xx (J/m), control area (m^2), and
    /// the unit weight of its experiment (N/m^3).
    row: Vec<String>,
    depth: Vec<f64>,
    experiment: Vec<u64>,
    szz: Vec<f64>,
    sxx: Vec<f64>,
    area: Vec<f64>,
    gamma: Vec<f64>,
    /// Per profile slab: experiment, depth of its middle (m), K0.
    slabs: Option<(Vec<u64>, Vec<f64>, Vec<f64>)>,
}

impl Columns {
    fn of(e: &Ensemble) -> Result<Self, AnalysisError> {
        let s = &e.samples;
        let what = samples::NAME;
        let row = strings(s, samples::ROW, what).or_else(|_| strings(s, samples::POINT, what))?;
        let experiment = experiments(s, what)?;
        // gamma of each experiment: its gravity regression, else (1 - n) rho_s g.
        let sx = experiments(&e.summary, summary::NAME)?;
        let g = f64s(&e.summary, summary::GAMMA, summary::NAME)?;
        let n = f64s(&e.summary, summary::POROSITY, summary::NAME)?;
        let (rho, grav) = (e.scene.particles.density, e.scene.gravity.g);
        let by_experiment: std::collections::HashMap<u64, f64> = sx
            .iter()
            .zip(g.iter().zip(&n))
            .map(|(&x, (&g, &n))| {
                let gamma = if g.is_finite() {
                    g
                } else {
                    geo_stats::theory::unit_weight(n, rho, grav)
                };
                (x, gamma)
            })
            .collect();
        let gamma = experiment
            .iter()
            .map(|x| by_experiment.get(x).copied().unwrap_or(f64::NAN))
            .collect();
        let slabs = match &e.profile {
            None => None,
            Some(pr) => Some((
                experiments(pr, profile::NAME)?,
                f64s(pr, profile::DEPTH, profile::NAME)?,
                f64s(pr, profile::K0, profile::NAME)?,
            )),
        };
        Ok(Self {
            row,
            depth: f64s(s, samples::DEPTH, what)?,
            experiment,
            szz: f64s(s, samples::SZZ, what)?,
            sxx: f64s(s, samples::SXX, what)?,
            area: f64s(s, samples::CONTROL_AREA, what)?,
            gamma,
            slabs,
        })
    }

    /// The rows with their depths, in depth order.
    fn rows(&self) -> Vec<(String, f64)> {
        let mut out: Vec<(String, f64)> = Vec::new();
        for (r, d) in self.row.iter().zip(&self.depth) {
            if !out.iter().any(|(n, _)| n == r) {
                out.push((r.clone(), *d));
            }
        }
        out.sort_by(|a, b| a.1.total_cmp(&b.1));
        out
    }

    /// The samples at `depth`: the row at that depth (rows of different ensembles are
    /// matched by depth, so the study's single point C pairs with a row at C's depth).
    fn at(&self, depth: f64) -> RowSamples {
        let row = self
            .rows()
            .into_iter()
            .find(|(_, d)| (d - depth).abs() < 1e-9)
            .map(|(r, _)| r)
            .unwrap_or_default();
        let idx: Vec<usize> = (0..self.row.len())
            .filter(|&k| self.row[k] == row)
            .collect();
        let pick = |v: &[f64]| idx.iter().map(|&k| v[k]).collect::<Vec<f64>>();
        let exs: Vec<u64> = idx.iter().map(|&k| self.experiment[k]).collect();
        let ratio: Vec<f64> = idx
            .iter()
            .map(|&k| self.szz[k] / self.area[k] / (self.gamma[k] * self.depth[k]))
            .collect();
        // Slab K0 at the row's depth: the profile's slab whose middle is nearest.
        let k0 = match &self.slabs {
            None => Clustered::default(),
            Some((pe, pd, pk)) => {
                let mut best: std::collections::BTreeMap<u64, (f64, f64)> = Default::default();
                for k in 0..pe.len() {
                    let dist = (pd[k] - depth).abs();
                    let b = best.entry(pe[k]).or_insert((f64::INFINITY, f64::NAN));
                    if dist < b.0 {
                        *b = (dist, pk[k]);
                    }
                }
                let (xs, vs): (Vec<u64>, Vec<f64>) =
                    best.into_iter().map(|(x, (_, v))| (x, v)).unzip();
                Clustered::new(&vs, &xs)
            }
        };
        RowSamples {
            szz: Clustered::new(&pick(&self.szz), &exs),
            sxx: Clustered::new(&pick(&self.sxx), &exs),
            ratio: Clustered::new(&ratio, &exs),
            k0,
        }
    }
}

/// One value per experiment from the summary.
fn per_experiment(e: &Ensemble, column: &str) -> Result<Clustered, AnalysisError> {
    let v = f64s(&e.summary, column, summary::NAME)?;
    Ok(Clustered::new(&v, &experiments(&e.summary, summary::NAME)?))
}

fn nan_estimate() -> Estimate {
    Estimate {
        value: f64::NAN,
        lo: f64::NAN,
        hi: f64::NAN,
    }
}

/// Compares `ensembles` with `ensembles[reference]`.
pub fn compare(
    ensembles: &[Ensemble],
    reference: usize,
    opt: Resampling,
) -> Result<Comparison, AnalysisError> {
    let refe = ensembles
        .get(reference)
        .ok_or_else(|| AnalysisError::Table("no reference ensemble".into()))?;
    // Backends and presets may differ, the physical scene may not.
    let physics = |e: &Ensemble| {
        let s = &e.scene;
        (
            s.particles.clone(),
            s.domain.clone(),
            s.gravity.g,
            s.pour.area_fraction,
        )
    };
    for e in ensembles {
        if physics(e) != physics(refe) {
            return Err(AnalysisError::Table(format!(
                "{} and {} hold different physical scenes (particles, domain, gravity or pour \
                 differ): compare ensembles of one scene on different backends or presets",
                e.dir.display(),
                refe.dir.display()
            )));
        }
    }
    let mut labels: Vec<String> = Vec::new();
    for e in ensembles {
        // Two ensembles of one backend and preset: tell them apart by their folders.
        let folder = e
            .dir
            .file_name()
            .map_or(String::new(), |f| f.to_string_lossy().into());
        let mut l = if ensembles.iter().filter(|o| o.label == e.label).count() > 1 {
            format!("{} ({folder})", e.label)
        } else {
            e.label.clone()
        };
        let mut k = 2;
        while labels.contains(&l) {
            l = format!("{} ({folder} {k})", e.label);
            k += 1;
        }
        labels.push(l);
    }
    let mut stats = Vec::new();
    let mut tests = Vec::new();
    let stat_row = |i: usize, row: &str, depth: f64, name: String, c: &Clustered| StatRow {
        ensemble: labels[i].clone(),
        row: row.into(),
        depth,
        statistic: name,
        estimate: c.mean_interval(opt.level),
        difference: nan_estimate(),
        experiments: c.experiments(),
        samples: c.samples(),
        effective_size: c.effective_size(),
    };
    // The packing: one value per experiment.
    for col in PACKING {
        let r = per_experiment(refe, col)?;
        for (i, e) in ensembles.iter().enumerate() {
            let c = per_experiment(e, col)?;
            let mut s = stat_row(i, "", f64::NAN, col.to_string(), &c);
            if i != reference {
                s.difference = mean_difference(&c, &r, opt.level);
            }
            stats.push(s);
        }
    }
    let columns = ensembles
        .iter()
        .map(Columns::of)
        .collect::<Result<Vec<_>, _>>()?;
    let rows = columns[reference].rows();
    let mut scaled = Vec::new();
    for (row, depth) in &rows {
        let at: Vec<RowSamples> = columns.iter().map(|c| c.at(*depth)).collect();
        let r = &at[reference];
        let mut per_ensemble = Vec::new();
        for (i, s) in at.iter().enumerate() {
            if s.szz.experiments() == 0 {
                per_ensemble.push([Vec::new(), Vec::new()]);
                continue;
            }
            for (name, c, rc) in [
                ("szz_over_gamma_z", &s.ratio, &r.ratio),
                ("k0_slab", &s.k0, &r.k0),
            ] {
                if c.experiments() == 0 {
                    continue;
                }
                let mut st = stat_row(i, row, *depth, name.into(), c);
                if i != reference && rc.experiments() > 1 {
                    st.difference = mean_difference(c, rc, opt.level);
                }
                stats.push(st);
            }
            let mut figs: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
            for (k, (comp, c, rc)) in [("szz", &s.szz, &r.szz), ("sxx", &s.sxx, &r.sxx)]
                .into_iter()
                .enumerate()
            {
                let est = bootstrap_many(c, &distribution, opt)?;
                let diff = if i != reference {
                    Some(bootstrap_difference_many(c, rc, &distribution, opt)?)
                } else {
                    None
                };
                for (j, name) in DISTRIBUTION.iter().enumerate() {
                    let mut st = stat_row(i, row, *depth, format!("{comp}_{name}"), c);
                    st.estimate = if j == 0 {
                        c.mean_interval(opt.level)
                    } else {
                        est[j]
                    };
                    if let Some(d) = &diff {
                        st.difference = if j == 0 {
                            mean_difference(c, rc, opt.level)
                        } else {
                            d[j]
                        };
                    }
                    stats.push(st);
                }
                if i != reference {
                    let (ks, p) = permutation_test(c, rc, &ks_distance, opt)?;
                    let (kss, ps) = permutation_test(c, rc, &ks_distance_scaled, opt)?;
                    tests.push(TestRow {
                        ensemble: labels[i].clone(),
                        reference: labels[reference].clone(),
                        row: row.clone(),
                        component: comp.into(),
                        ks,
                        p_value: p,
                        ks_shape: kss,
                        p_value_shape: ps,
                        permutations: opt.reps,
                    });
                }
                let pooled = c.pooled();
                let m = geo_stats::cluster::mean(&pooled);
                figs[k] = pooled.iter().map(|v| v / m).collect();
            }
            per_ensemble.push(figs);
        }
        scaled.push(per_ensemble);
    }
    Ok(Comparison {
        reference: labels[reference].clone(),
        folders: ensembles
            .iter()
            .map(|e| (e.dir.clone(), e.inventory))
            .collect(),
        labels,
        stats,
        tests,
        rows,
        scaled,
    })
}
