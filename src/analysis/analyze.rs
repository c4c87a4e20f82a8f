//! `mesogeo analyze`: an ensemble folder compared with theory, with its tables, report and
//! figures written into a report folder.

use std::path::{Path, PathBuf};

use crate::SceneConfig;
use geo_stats::compare::{CompareParams, FootingParams, Row, comparison_frame, comparison_rows};
use geo_stats::fit::FitOptions;

use super::AnalysisError;
use super::{correlation, figures, inventory, outcomes, report, samples, state};

/// What an analysis produced.
#[derive(Debug, Clone)]
pub struct Analysis {
    pub experiments: usize,
    /// What the folder holds: asked for, complete, failed, skipped.
    pub inventory: inventory::Inventory,
    /// Case 2: experiments left out because their load never reached 2 a p.
    pub unreached: usize,
    pub rows: Vec<Row>,
    /// The report folder and the figures written there (SVG and PNG).
    pub out: PathBuf,
    pub figures: Vec<PathBuf>,
}

/// The scene of the ensemble below `dir`: every part must hold the same one, seeds aside.
fn one_scene(dir: &Path) -> Result<SceneConfig, AnalysisError> {
    let mut scenes = geo_io::find_parts(dir, "scene.toml")?;
    if dir.join("parts").is_dir() && dir.join("scene.toml").is_file() {
        scenes.insert(0, dir.join("scene.toml"));
    }
    let Some(first) = scenes.first() else {
        return Err(AnalysisError::Table(format!(
            "{}: no scene.toml below this folder (is it a mesogeo output?)",
            dir.display()
        )));
    };
    let cfg = SceneConfig::load(first, &[])?;
    for s in &scenes[1..] {
        let (mut x, mut y) = (cfg.clone(), SceneConfig::load(s, &[])?);
        x.scene.seed = 0;
        y.scene.seed = 0;
        if x != y {
            return Err(AnalysisError::Table(format!(
                "{} and {} hold different scenes: analyze one ensemble at a time",
                first.display(),
                s.display()
            )));
        }
    }
    Ok(cfg)
}

/// Reads the ensemble below `dir` and writes into `out`: `comparison.parquet`,
/// `packing.parquet`, `correlation.parquet`, `report.md` and the figures; `bootstrap`
/// parametric-bootstrap replicates for the fits' p-values.
pub fn analyze(dir: &Path, out: &Path, bootstrap: usize) -> Result<Analysis, AnalysisError> {
    let cfg = one_scene(dir)?;
    let inventory = inventory::inventory(dir)?;
    let samples_df = geo_io::read_parts(dir, "samples.parquet")?;
    let summary = geo_io::read_parts(dir, "summary.parquet")?;
    let (failures, protocol) = match &cfg.footing {
        Some(f) => (outcomes::recorded_failures(dir)?, f.protocol.name()),
        None => (Vec::new(), ""),
    };
    let footing_outcomes = outcomes::footing_outcomes(&summary, &failures, protocol)?;
    let (samples_df, summary, unreached) = samples::reached_only(samples_df, summary)?;
    std::fs::create_dir_all(out).map_err(|source| geo_io::IoError::File {
        path: out.display().to_string(),
        source,
    })?;
    if summary.height() == 0 {
        // No footing reached its load: the outcomes are the whole answer.
        let md = format!(
            "# Ensemble report\n\n{}\n{}\n{unreached} experiments, none of whose footings \
             reached 2ap: no stresses to compare with theory.\n{}",
            inventory::provenance(&cfg, dir),
            inventory.markdown(),
            outcomes::markdown(&footing_outcomes)
        );
        geo_io::write_text_atomic(&out.join("report.md"), &md)?;
        return Ok(Analysis {
            experiments: 0,
            inventory,
            unreached,
            rows: Vec::new(),
            out: out.to_path_buf(),
            figures: Vec::new(),
        });
    }
    let rows = comparison_rows(
        &samples_df,
        &summary,
        &CompareParams {
            density: cfg.particles.density,
            g: cfg.gravity.g,
            diameter: cfg.particles.diameter,
            fit: FitOptions {
                level: 0.95,
                bootstrap,
                seed: 1,
            },
            footing: cfg.footing.as_ref().map(|f| FootingParams {
                x: f.x,
                width: f.width,
            }),
        },
    )
    .map_err(|e| AnalysisError::Table(format!("{}: {e}", dir.display())))?;
    let mut df = comparison_frame(&rows)?;
    let key = samples::group_key(&samples_df, cfg.footing.is_some());
    // Under a footing the rows' points are drawn as one field figure per set, not one
    // figure each.
    let field = cfg.footing.is_some() && !cfg.control_rows.is_empty();
    let singles: Vec<String> = cfg.control_points.iter().map(|c| c.name.clone()).collect();
    let mut figs = figures::report_figures(&samples_df, key, field.then_some(&singles[..]), out)?;
    if field {
        let points = crate::points::resolve_control_points(&cfg)
            .map_err(|e| AnalysisError::Table(e.to_string()))?;
        figs.extend(figures::field_figures(&rows, &points, out)?);
    }
    let stats = report::packing_stats(&summary);
    // The row correlation needs a horizontally homogeneous field (Case 1 only) and the
    // per-disk stresses (an ensemble may have skipped them: `[output] tables`).
    let has_stress = !geo_io::find_parts(dir, "stress.parquet")?.is_empty();
    // Beyond the exponential (Case 1: under a footing each point has too few samples).
    let laws = if cfg.footing.is_none() {
        super::laws::point_laws(&samples_df, key)?
    } else {
        Vec::new()
    };
    let (corr, reliability) = if cfg.footing.is_none() && has_stress {
        let stress = geo_io::read_parts(dir, "stress.parquet")?;
        let mut points: Vec<(String, f64)> = cfg
            .control_points
            .iter()
            .map(|c| (c.name.clone(), c.depth))
            .collect();
        for r in &cfg.control_rows {
            points.extend(r.depths.iter().map(|z| (format!("{}@{z}", r.name), *z)));
        }
        let d = cfg.particles.diameter;
        let margin = (cfg.stress.wall_margin_diameters * d).min(0.25 * cfg.domain.width);
        (
            correlation::row_correlations(&stress, &points, d, cfg.domain.width, margin)?,
            super::laws::reliability(
                &stress,
                &points,
                &laws,
                d,
                cfg.domain.width,
                margin,
                &[10, 100],
                0.2,
            )?,
        )
    } else {
        (Vec::new(), Vec::new())
    };
    for c in &corr {
        figs.extend(figures::correlation_figure(c, out)?);
    }
    if !geo_io::find_parts(dir, "profile.parquet")?.is_empty() {
        let profile = geo_io::read_parts(dir, "profile.parquet")?;
        figs.extend(figures::profile_figure(
            &profile,
            &summary,
            &cfg.scene.name,
            &out.join("profile"),
        )?);
    }
    let twice = report::exceed_twice(&samples_df, key)?;
    let provenance = inventory::provenance(&cfg, dir);
    let mut md = report::markdown(&provenance, &inventory, &rows, &twice, &stats, &corr, &figs);
    if cfg.footing.is_some() {
        md.push_str(&state::markdown(&state::point_states(
            &samples_df,
            key,
            &singles,
            &rows,
        )?));
    }
    if cfg.footing.is_none() {
        md.push_str(&super::laws::markdown(&laws, &reliability));
    }
    // K₀ is the at-rest coefficient: Case 1's (under a footing the stress state section
    // reports s and the principal rotation instead).
    if cfg.footing.is_none() {
        md.push_str(&super::k0::markdown(
            &super::k0::slab_k0(&summary)?,
            &super::k0::k0_rows(&samples_df, key)?,
        ));
    }
    md.push_str(&outcomes::markdown(&footing_outcomes));
    if unreached > 0 {
        md.push_str(&format!(
            "\n{unreached} experiments whose footing did not reach 2ap are left out of every \
             table but the outcomes.\n"
        ));
    }
    geo_io::write_parquet_atomic(
        &mut report::packing_frame(&stats)?,
        &out.join("packing.parquet"),
    )?;
    geo_io::write_parquet_atomic(
        &mut correlation::correlation_frame(&corr)?,
        &out.join("correlation.parquet"),
    )?;
    if !laws.is_empty() {
        geo_io::write_parquet_atomic(
            &mut super::laws::laws_frame(&laws)?,
            &out.join("laws.parquet"),
        )?;
    }
    geo_io::write_text_atomic(&out.join("report.md"), &md)?;
    geo_io::write_parquet_atomic(&mut df, &out.join("comparison.parquet"))?;
    Ok(Analysis {
        experiments: summary.height(),
        inventory,
        unreached,
        rows,
        out: out.to_path_buf(),
        figures: figs,
    })
}
