//! The statistics verbs: `theory`, `reliability`, `fit`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use mesogeo::geo_stats::fit::{Family, FitOptions, fit_report};
use mesogeo::geo_stats::{reliability, theory};
use polars::prelude::BooleanChunked;
use serde_json::json;

#[derive(clap::Args)]
pub struct TheoryArgs {
    /// Width 2a of the strip load, m (needed with --pressure).
    #[arg(long, allow_hyphen_values = true)]
    load_width: Option<f64>,
    /// Pressure p on the strip, Pa (without it: gravity only).
    #[arg(long, allow_hyphen_values = true)]
    pressure: Option<f64>,
    /// Unit weight gamma, N/m^3.
    #[arg(long, allow_hyphen_values = true)]
    gamma: f64,
    /// At-rest coefficient K0.
    #[arg(long, allow_hyphen_values = true)]
    k0: f64,
    /// Horizontal position from the strip's centre, m (needed with --pressure: gravity
    /// alone does not vary along x).
    #[arg(long, allow_hyphen_values = true)]
    x: Option<f64>,
    /// Depth below the surface, m.
    #[arg(long, allow_hyphen_values = true)]
    depth: f64,
    /// Print the stresses as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

fn need(name: &str, v: f64, ok: bool, allowed: &str) -> Result<()> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        crate::exit::bad_input!("--{name} = {v} is out of range: allowed {allowed}")
    }
}

pub fn theory(a: TheoryArgs) -> Result<()> {
    need("gamma", a.gamma, a.gamma >= 0.0, ">= 0 N/m^3")?;
    need("k0", a.k0, a.k0 >= 0.0, ">= 0")?;
    need("depth", a.depth, a.depth >= 0.0, ">= 0 m")?;
    if let Some(x) = a.x {
        need("x", x, true, "a finite position in m")?;
    }
    let s = match a.pressure {
        None => theory::gravity(a.gamma, a.depth, a.k0),
        Some(p) => {
            need("pressure", p, p >= 0.0, ">= 0 Pa")?;
            let Some(w) = a.load_width else {
                crate::exit::usage!("--pressure needs --load-width (the strip width 2a, m)");
            };
            need("load-width", w, w > 0.0, "> 0 m")?;
            let Some(x) = a.x else {
                crate::exit::usage!(
                    "--pressure needs --x (the position from the strip's centre, m)"
                );
            };
            theory::gravity_and_strip(a.gamma, a.k0, p, w, x, a.depth)
        }
    };
    let pr = s.principal();
    // -0.0 is 0.
    let (s, pr) = (
        theory::Stress2 {
            sxx: s.sxx + 0.0,
            szz: s.szz + 0.0,
            sxz: s.sxz + 0.0,
        },
        theory::Principal {
            s1: pr.s1 + 0.0,
            s3: pr.s3 + 0.0,
            shear_ratio: pr.shear_ratio + 0.0,
            rotation_deg: pr.rotation_deg + 0.0,
        },
    );
    if a.json {
        println!(
            "{}",
            json!({
                "sxx": s.sxx, "szz": s.szz, "sxz": s.sxz,
                "s1": pr.s1, "s3": pr.s3,
                "shear_ratio": pr.shear_ratio, "rotation_deg": pr.rotation_deg,
            })
        );
    } else {
        println!(
            "sxx = {:.6e} Pa, szz = {:.6e} Pa, sxz = {:.6e} Pa (z up, compression positive)\n\
             s1 = {:.6e} Pa, s3 = {:.6e} Pa, shear ratio s = {:.4}, rotation = {:.2} deg",
            s.sxx, s.szz, s.sxz, pr.s1, pr.s3, pr.shear_ratio, pr.rotation_deg
        );
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct ReliabilityArgs {
    /// Number of grains N touching the structure (N = B / D).
    #[arg(long)]
    particles: u64,
    /// Relative excess e: prints the probability that the total exceeds (1 + e) x its mean.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "probability")]
    exceed: Option<f64>,
    /// Probability q: prints the excess e exceeded with probability q.
    #[arg(long)]
    probability: Option<f64>,
    /// Print the result as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

pub fn reliability(a: ReliabilityArgs) -> Result<()> {
    let n = a.particles;
    match (a.exceed, a.probability) {
        (Some(e), None) => {
            let p = reliability::exceedance_probability(n, e)?;
            if a.json {
                println!("{}", json!({"particles": n, "exceed": e, "probability": p}));
            } else {
                println!("P(total > {:.4} x mean) = {p:.6e} for N = {n}", 1.0 + e);
            }
        }
        (None, Some(q)) => {
            let e = reliability::exceedance_factor(n, q)?;
            if a.json {
                println!("{}", json!({"particles": n, "probability": q, "exceed": e}));
            } else {
                println!(
                    "exceeded with probability {q}: {:.6} x mean (e = {e:.6}) for N = {n}",
                    1.0 + e
                );
            }
        }
        _ => crate::exit::usage!("give one of --exceed E or --probability Q"),
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct FitArgs {
    /// A Parquet file (e.g. samples.parquet of a run).
    file: PathBuf,
    /// The column to fit, e.g. szz.
    #[arg(long, required_unless_present = "ratio", conflicts_with = "ratio")]
    column: Option<String>,
    /// Fit the ratio of two columns, NUM/DEN (e.g. sxx/szz, the K0 ratio at a point: rows
    /// with NUM >= 0 and DEN > 0); the only input `--dist k0ratio` takes.
    #[arg(long, value_name = "NUM/DEN")]
    ratio: Option<String>,
    /// What a law on [0, inf) (exponential, k0ratio) does with negative values.
    #[arg(long, value_enum, default_value = "drop")]
    negatives: crate::values::NegativesArg,
    /// The law to fit.
    #[arg(long, value_enum)]
    dist: crate::values::DistArg,
    /// Keep only the rows whose `point` column equals this name.
    #[arg(long)]
    point: Option<String>,
    /// Parametric-bootstrap replicates for the p-values (0: none).
    #[arg(long, default_value_t = 200)]
    bootstrap: usize,
    /// Seed of the bootstrap.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Confidence level of the mean's interval.
    #[arg(long, default_value_t = 0.95)]
    level: f64,
    /// Print the fit as one JSON object on stdout (else a table).
    #[arg(long)]
    json: bool,
}

pub fn fit(a: FitArgs) -> Result<()> {
    let family = match a.dist {
        crate::values::DistArg::Exponential => Family::Exponential,
        crate::values::DistArg::Normal => Family::Normal,
        crate::values::DistArg::Laplace => Family::Laplace,
        crate::values::DistArg::K0ratio => Family::K0Ratio,
    };
    let path = a.file.display().to_string();
    let mut df = mesogeo::geo_io::read_parquet(&a.file)?;
    if let Some(point) = &a.point {
        let pts = df
            .column("point")
            .with_context(|| format!("--point needs a `point` column in {path}"))?
            .str()
            .context("column `point` is not text")?
            .clone();
        let mask: BooleanChunked = pts.iter().map(|p| p == Some(point.as_str())).collect();
        df = df.filter(&mask).context("filtering rows")?;
        if df.height() == 0 {
            crate::exit::bad_input!("{path}: no row with point = {point:?}");
        }
    }
    let (what, raw) = match (&a.column, &a.ratio) {
        (Some(c), _) => {
            if family == Family::K0Ratio {
                crate::exit::usage!(
                    "--dist k0ratio is the law of a ratio of two stresses (eq. 9), not of the \
                     column {c:?}: give --ratio sxx/szz"
                );
            }
            (c.clone(), mesogeo::geo_io::column_f64(&df, c, &a.file)?)
        }
        (None, Some(r)) => {
            let Some((num, den)) = r.split_once('/') else {
                crate::exit::usage!("--ratio {r}: expected NUM/DEN, e.g. sxx/szz");
            };
            let (num, den) = (num.trim(), den.trim());
            let (n, d) = (
                mesogeo::geo_io::column_f64(&df, num, &a.file)?,
                mesogeo::geo_io::column_f64(&df, den, &a.file)?,
            );
            let k: Vec<f64> = n
                .iter()
                .zip(&d)
                .filter(|(x, y)| **x >= 0.0 && **y > 0.0)
                .map(|(x, y)| x / y)
                .collect();
            eprintln!(
                "mesogeo: --ratio {num}/{den}: {} of {} rows with {num} >= 0 and {den} > 0",
                k.len(),
                n.len()
            );
            (format!("{num}/{den}"), k)
        }
        (None, None) => crate::exit::usage!("give --column C or --ratio NUM/DEN"),
    };
    let positive_law = matches!(family, Family::Exponential | Family::K0Ratio);
    let below = raw.iter().filter(|v| **v < 0.0).count();
    let x: Vec<f64> = if positive_law && below > 0 {
        match a.negatives {
            crate::values::NegativesArg::Drop => {
                eprintln!(
                    "mesogeo: {below} negative values of {what} left out of the {} fit (--negatives)",
                    family.name()
                );
                raw.iter().copied().filter(|v| *v >= 0.0).collect()
            }
            crate::values::NegativesArg::Clip => {
                eprintln!(
                    "mesogeo: {below} negative values of {what} set to 0 for the {} fit (--negatives)",
                    family.name()
                );
                raw.iter().map(|v| v.max(0.0)).collect()
            }
            crate::values::NegativesArg::Refuse => crate::exit::bad_input!(
                "{path}: {below} negative values of {what}, which the {} law cannot take \
                 (--negatives drop or clip)",
                family.name()
            ),
        }
    } else {
        raw
    };
    let r = fit_report(
        family,
        &x,
        FitOptions {
            level: a.level,
            bootstrap: a.bootstrap,
            seed: a.seed,
        },
    )
    .with_context(|| format!("{path}, {what}"))?;
    let m = r.model;
    let params = match family {
        Family::Exponential => json!({"mean": m.a}),
        Family::Normal => json!({"mean": m.a, "sd": m.b}),
        Family::Laplace => json!({"location": m.a, "scale": m.b}),
        Family::K0Ratio => json!({"c": m.a}),
    };
    let finite = |v: f64| if v.is_finite() { json!(v) } else { json!(null) };
    let v = json!({
        "file": path, "column": what, "negatives": below, "dist": family.name(), "n": r.n,
        "mean": finite(r.mean), "mean_ci": [finite(r.mean_ci.0), finite(r.mean_ci.1)],
        "median": r.median, "params": params,
        "log_likelihood": r.log_likelihood, "aic": r.aic,
        "ks_statistic": r.ks_statistic, "ks_pvalue": r.ks_pvalue,
        "ks_pvalue_bootstrap": finite(r.ks_pvalue_bootstrap),
        "ad_statistic": finite(r.ad_statistic), "ad_pvalue_bootstrap": finite(r.ad_pvalue_bootstrap),
        "chi2_statistic": r.chi2_statistic, "chi2_dof": r.chi2_dof, "chi2_pvalue": r.chi2_pvalue,
    });
    if a.json {
        println!("{v}");
        return Ok(());
    }
    let g = |v: f64| {
        if v.is_finite() {
            format!("{v:.4e}")
        } else {
            "-".into()
        }
    };
    let p = |v: f64| {
        if v.is_finite() {
            format!("{v:.3}")
        } else {
            "-".into()
        }
    };
    let param_text = params
        .as_object()
        .map(|o| {
            o.iter()
                .map(|(k, x)| format!("{k} = {}", x.as_f64().map_or("-".into(), g)))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default();
    println!(
        "{path}, column {}: n = {}, {} law: {param_text}
         mean {} [{}, {}] ({:.0} % interval), median {}
         log-likelihood {:.4}, AIC {:.4}
         {:<18} {:>10} {:>10}
         {:<18} {:>10} {:>10}
         {:<18} {:>10} {:>10}
         {:<18} {:>10} {:>10}",
        what,
        r.n,
        family.name(),
        g(r.mean),
        g(r.mean_ci.0),
        g(r.mean_ci.1),
        100.0 * a.level,
        g(r.median),
        r.log_likelihood,
        r.aic,
        "test",
        "statistic",
        "p-value",
        "Kolmogorov-Smirnov",
        format!("{:.4}", r.ks_statistic),
        p(r.ks_pvalue),
        "KS (bootstrap)",
        "",
        p(r.ks_pvalue_bootstrap),
        "Anderson-Darling",
        g(r.ad_statistic),
        p(r.ad_pvalue_bootstrap),
    );
    println!(
        "{:<18} {:>10} {:>10} ({} dof)",
        "chi-square",
        format!("{:.3}", r.chi2_statistic),
        p(r.chi2_pvalue),
        r.chi2_dof
    );
    Ok(())
}

#[derive(clap::Args)]
pub struct AnalyzeArgs {
    /// A folder of experiments: every samples.parquet / summary.parquet below it is read.
    dir: PathBuf,
    /// Where to write comparison.parquet (default DIR/report).
    #[arg(long)]
    report: Option<PathBuf>,
    /// Parametric-bootstrap replicates for the p-values.
    #[arg(long, default_value_t = 200)]
    bootstrap: usize,
    /// Print the rows, counts and figure list as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// `mesogeo analyze`: the library's analysis, printed.
pub fn analyze(a: AnalyzeArgs) -> Result<()> {
    let out = a.report.clone().unwrap_or_else(|| a.dir.join("report"));
    let r = mesogeo::analysis::analyze::analyze(&a.dir, &out, a.bootstrap)?;
    let (rows, figures) = (&r.rows, &r.figures);
    let inv = &r.inventory;
    if inv.failed > 0 || inv.missing() > 0 || inv.census.skipped() > 0 {
        eprint!("mesogeo: {}: {}", a.dir.display(), inv.markdown());
    }
    if a.json {
        let finite = |v: f64| if v.is_finite() { json!(v) } else { json!(null) };
        let list: Vec<_> = rows
            .iter()
            .map(|r| {
                json!({
                    "point": r.point, "component": r.component, "n": r.n,
                    "experiments": r.experiments,
                    "effective_size": finite(r.effective_size),
                    "expected_mean": finite(r.expected_mean),
                    "expected_interval": [finite(r.expected_lo), finite(r.expected_hi)],
                    "sample_mean": finite(r.sample_mean),
                    "sample_ci": [finite(r.sample_lo), finite(r.sample_hi)],
                    "within": r.within, "dist": r.fit.family.name(),
                    "ks_statistic": r.fit.ks_statistic, "ks_pvalue": r.fit.ks_pvalue,
                    "ks_pvalue_bootstrap": finite(r.fit.ks_pvalue_bootstrap),
                    "ad_pvalue_bootstrap": finite(r.fit.ad_pvalue_bootstrap),
                    "negatives": r.negatives,
                    "ks_pvalue_clustered": finite(r.ks_pvalue_clustered),
                })
            })
            .collect();
        println!(
            "{}",
            json!({
                "experiments": r.experiments,
                "asked": r.inventory.asked,
                "complete": r.inventory.census.complete,
                "failed": r.inventory.failed,
                "missing": r.inventory.missing(),
                "skipped_temporary": r.inventory.census.temporary,
                "skipped_incomplete": r.inventory.census.incomplete,
                "unreached": r.unreached,
                "report": out.display().to_string(),
                "rows": list,
                "figures": figures.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
            })
        );
    } else if r.experiments == 0 {
        println!(
            "{} experiments, none of whose footings reached 2ap: their outcomes are in {}",
            r.unreached,
            out.join("report.md").display()
        );
    } else {
        println!(
            "{} experiments; extensive stresses in J/m; intervals over experiments\n{:<8} {:<4} {:>4} {:>5} {:>6}  {:<34} {:<34} {:<6} {:<11} {:>8} {:>8}",
            r.experiments,
            "point",
            "comp",
            "G",
            "n",
            "n_eff",
            "expected mean [interval]",
            "sample mean [95% CI]",
            "within",
            "dist",
            "KS p",
            "KS p eff"
        );
        for r in rows {
            println!(
                "{:<8} {:<4} {:>4} {:>5} {:>6.0}  {:<34} {:<34} {:<6} {:<11} {:>8.3} {:>8.3}",
                r.point,
                r.component,
                r.experiments,
                r.n,
                r.effective_size,
                format!(
                    "{:.4e} [{:.4e}, {:.4e}]",
                    r.expected_mean, r.expected_lo, r.expected_hi
                ),
                format!(
                    "{:.4e} [{:.4e}, {:.4e}]",
                    r.sample_mean, r.sample_lo, r.sample_hi
                ),
                if r.within { "yes" } else { "no" },
                r.fit.family.name(),
                r.fit.ks_pvalue,
                r.ks_pvalue_clustered
            );
        }
        println!(
            "wrote {} and {} figures (SVG + PNG) in {}",
            out.join("comparison.parquet").display(),
            figures.len() / 2,
            out.display()
        );
    }
    Ok(())
}
