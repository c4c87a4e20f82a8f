//! `mesogeo compare`: the CLI over `mesogeo::analysis::compare`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use mesogeo::analysis::compare::{Ensemble, compare, figures, markdown, stats_frame, tests_frame};
use mesogeo::geo_stats::cluster::Resampling;

#[derive(clap::Args)]
pub struct CompareArgs {
    /// Two or more ensemble folders of one Case 1 scene with control rows (e.g. one per
    /// backend and preset).
    #[arg(required = true, num_args = 2..)]
    dirs: Vec<PathBuf>,
    /// Folder for compare.parquet, compare_tests.parquet, compare.md and the figures.
    #[arg(long)]
    out: PathBuf,
    /// Which folder is the reference (0-based position; default: the first DEM ensemble,
    /// else the first).
    #[arg(long)]
    reference: Option<usize>,
    /// Bootstrap replicates and permutations.
    #[arg(long, default_value_t = 999)]
    reps: usize,
    /// Seed of the resampling.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print the file list as one JSON object.
    #[arg(long)]
    json: bool,
}

pub fn run(a: CompareArgs) -> Result<()> {
    if a.reps == 0 {
        crate::exit::bad_input!("--reps = 0 is out of range: allowed at least 1");
    }
    let ens = a
        .dirs
        .iter()
        .map(|d| Ensemble::read(d).with_context(|| format!("reading {}", d.display())))
        .collect::<Result<Vec<_>>>()?;
    let reference = match a.reference {
        Some(r) if r < ens.len() => r,
        Some(r) => crate::exit::bad_input!(
            "--reference = {r} is out of range: allowed 0 to {}",
            ens.len() - 1
        ),
        None => ens
            .iter()
            .position(|e| e.label.starts_with("dem"))
            .unwrap_or(0),
    };
    let c = compare(
        &ens,
        reference,
        Resampling {
            reps: a.reps,
            seed: a.seed,
            level: 0.95,
        },
    )?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| crate::exit::Writing(a.out.display().to_string()))?;
    let write = |df: &mut polars::prelude::DataFrame, name: &str| {
        mesogeo::geo_io::write_parquet_atomic(df, &a.out.join(name))
    };
    write(&mut stats_frame(&c)?, "compare.parquet")?;
    write(&mut tests_frame(&c)?, "compare_tests.parquet")?;
    let mut md = String::from("# Ensembles compared\n\n| ensemble | folder |\n|---|---|\n");
    for (l, e) in c.labels.iter().zip(&ens) {
        md.push_str(&format!("| {l} | `{}` |\n", e.dir.display()));
    }
    md.push('\n');
    md.push_str(&markdown(&c));
    let figs = figures(&c, &a.out)?;
    md.push_str("\n## Figures\n\n");
    for f in figs
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "png"))
    {
        if let Some(n) = f.file_name() {
            let n = n.to_string_lossy();
            md.push_str(&format!("![{n}]({n})\n"));
        }
    }
    mesogeo::geo_io::write_text_atomic(&a.out.join("compare.md"), &md)?;
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "reference": c.reference,
                "ensembles": c.labels,
                "out": a.out.display().to_string(),
                "figures": figs.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
            })
        );
    } else {
        println!("{}", markdown(&c));
        println!(
            "wrote {0}/compare.parquet, compare_tests.parquet, compare.md and {1} figures",
            a.out.display(),
            figs.len() / 2
        );
    }
    Ok(())
}
