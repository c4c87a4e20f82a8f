//! How the footings of a Case 2 ensemble ended: how often the load reached 2ap, at what
//! travel, how far from rest the packing was then, and how far the others got. One value
//! per experiment, so experiments are the independent units here.

use std::fmt::Write as _;
use std::path::Path;

use geo_core::schema::summary as su;
use geo_stats::cluster::{Clustered, Estimate, proportion};
use polars::prelude::DataFrame;

use super::samples::ReportError;

/// The outcomes of one protocol's experiments.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcomes {
    pub protocol: String,
    pub experiments: usize,
    /// Experiments per outcome (`held`, `triggered`, `travel_limit`, ...), in name order.
    pub counts: Vec<(String, usize)>,
    /// Fraction whose load reached 2ap, with its 95 % Wilson interval.
    pub reached: Estimate,
    /// Means with 95 % t intervals over the experiments that reached 2ap: the travel there
    /// (m), the packing's kinetic energy and unbalanced force ratios there, the final load
    /// over 2ap.
    pub travel: Estimate,
    pub kinetic_energy_ratio: Estimate,
    pub unbalanced_force_ratio: Estimate,
    pub load_ratio: Estimate,
    /// Over those that did not: the largest load over 2ap and the travel where it came (m).
    pub peak_ratio: Estimate,
    pub peak_travel: Estimate,
}

/// A `footing_outcome` whose load reached 2ap (`held`, `triggered`): the experiments the
/// study's statistics are made of.
pub fn reached(outcome: &str) -> bool {
    geo_sim::scene::footing::FootingEnd::named(outcome)
        .is_some_and(geo_sim::scene::footing::FootingEnd::reached)
}

fn mean_of(v: &[f64]) -> Estimate {
    let ids: Vec<u64> = (0..v.len() as u64).collect();
    Clustered::new(v, &ids).mean_interval(0.95)
}

/// The footing failures an ensemble recorded under `dir` (`failed/eNNNNNN.txt`, removed
/// when a rerun succeeds), each as an outcome name: `punched_through`, `floor` or
/// `not_held`. A failure before the footing (a pour that did not settle) is no footing
/// outcome and is left out; so is a failure whose message is not the footing's.
pub fn recorded_failures(dir: &Path) -> Result<Vec<String>, ReportError> {
    let files = super::inventory::failure_files(dir)?;
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).map_err(|source| geo_io::IoError::File {
            path: f.display().to_string(),
            source,
        })?;
        if let Some(name) = geo_sim::error::footing_failure_in(&text) {
            out.push(name.to_string());
        }
    }
    Ok(out)
}

/// The outcomes of `summary` (the concatenated `summary.parquet` of an ensemble) and of the
/// footing `failures` it recorded (`recorded_failures`, all of the scene's `protocol`), one
/// entry per protocol; empty for Case 1 or files without the footing columns. A failure is
/// an experiment whose load was not carried: it counts in the fraction that reached 2ap.
pub fn footing_outcomes(
    summary: &DataFrame,
    failures: &[String],
    protocol_of_failures: &str,
) -> Result<Vec<Outcomes>, ReportError> {
    let file = Path::new("summary.parquet");
    let (Ok(protocol), Ok(outcome)) = (
        geo_io::column_str(summary, su::FOOTING_PROTOCOL, file),
        geo_io::column_str(summary, su::FOOTING_OUTCOME, file),
    ) else {
        return Ok(Vec::new());
    };
    let f = |name| geo_io::column_f64(summary, name, file);
    let target = f(su::FOOTING_TARGET_LOAD)?;
    let (load, peak) = (f(su::FOOTING_LOAD)?, f(su::FOOTING_PEAK_LOAD)?);
    let (travel, peak_travel) = (f(su::FOOTING_TRAVEL)?, f(su::FOOTING_PEAK_TRAVEL)?);
    let ke = f(su::KINETIC_ENERGY_RATIO)?;
    let unbalanced = f(su::UNBALANCED_FORCE_RATIO)?;
    let mut names: Vec<&str> = protocol
        .iter()
        .map(String::as_str)
        .filter(|p| !p.is_empty())
        .collect();
    if !failures.is_empty() {
        names.push(protocol_of_failures);
    }
    names.sort();
    names.dedup();
    let mut out = Vec::new();
    for name in names {
        let rows: Vec<usize> = (0..protocol.len())
            .filter(|&k| protocol[k] == name)
            .collect();
        let failed: &[String] = if name == protocol_of_failures {
            failures
        } else {
            &[]
        };
        let mut counts: Vec<(String, usize)> = Vec::new();
        for o in rows.iter().map(|&k| &outcome[k]).chain(failed) {
            match counts.iter_mut().find(|(c, _)| c == o) {
                Some(c) => c.1 += 1,
                None => counts.push((o.clone(), 1)),
            }
        }
        counts.sort();
        let (hit, miss): (Vec<usize>, Vec<usize>) =
            rows.iter().partition(|&&k| reached(&outcome[k]));
        let pick = |v: &[f64], set: &[usize]| set.iter().map(|&k| v[k]).collect::<Vec<f64>>();
        let ratio =
            |v: &[f64], set: &[usize]| set.iter().map(|&k| v[k] / target[k]).collect::<Vec<f64>>();
        let experiments = rows.len() + failed.len();
        out.push(Outcomes {
            protocol: name.to_string(),
            experiments,
            counts,
            reached: proportion(hit.len(), experiments, 0.95),
            travel: mean_of(&pick(&travel, &hit)),
            kinetic_energy_ratio: mean_of(&pick(&ke, &hit)),
            unbalanced_force_ratio: mean_of(&pick(&unbalanced, &hit)),
            load_ratio: mean_of(&ratio(&load, &hit)),
            peak_ratio: mean_of(&ratio(&peak, &miss)),
            peak_travel: mean_of(&pick(&peak_travel, &miss)),
        });
    }
    Ok(out)
}

fn est(e: &Estimate, scale: f64, digits: usize) -> String {
    if !e.value.is_finite() {
        return "-".into();
    }
    let v = |x: f64| {
        if x.is_finite() {
            format!("{:.*}", digits, x * scale)
        } else {
            "?".into()
        }
    };
    format!("{} [{}, {}]", v(e.value), v(e.lo), v(e.hi))
}

/// The outcomes as a Markdown section (empty for Case 1).
pub fn markdown(outcomes: &[Outcomes]) -> String {
    let mut s = String::new();
    if outcomes.is_empty() {
        return s;
    }
    let _ = writeln!(
        s,
        "\n## Footing outcomes\n\nOne row per protocol; intervals 95 % over experiments (Wilson \
         for the fraction, t for means). \"At 2ap\": over the experiments whose load reached it \
         (held at rest, or a push triggered); \"short of 2ap\": over the others, the largest \
         load and where it came (failed loadings, which the ensemble keeps in `failed/`, count \
         among the experiments and outcomes only). Only experiments that reached 2ap enter the \
         tables above.\n\n\
         | protocol | experiments | outcomes | reached 2ap | travel at 2ap (mm) | kinetic energy ratio at 2ap | unbalanced force ratio at 2ap | load / 2ap at the end | short of 2ap: peak / 2ap | short of 2ap: travel at the peak (mm) |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    for o in outcomes {
        let counts: Vec<String> = o.counts.iter().map(|(n, c)| format!("{n} {c}")).collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            o.protocol,
            o.experiments,
            counts.join(", "),
            est(&o.reached, 1.0, 3),
            est(&o.travel, 1e3, 2),
            est(&o.kinetic_energy_ratio, 1.0, 6),
            est(&o.unbalanced_force_ratio, 1.0, 4),
            est(&o.load_ratio, 1.0, 3),
            est(&o.peak_ratio, 1.0, 3),
            est(&o.peak_travel, 1e3, 2),
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use polars::prelude::{Column, NamedFrom, Series};

    /// Four pushes, three of them triggered: the fraction and its Wilson interval, the
    /// means over the triggered ones, the peak over the one that fell short.
    #[test]
    fn outcomes_count_and_summarise_by_protocol() {
        let s = |name: &str, v: Vec<&str>| Column::from(Series::new(name.into(), v));
        let f = |name: &str, v: Vec<f64>| Column::from(Series::new(name.into(), v));
        let df = DataFrame::new(
            4,
            vec![
                s(su::FOOTING_PROTOCOL, vec!["push"; 4]),
                s(
                    su::FOOTING_OUTCOME,
                    vec!["triggered", "triggered", "travel_limit", "triggered"],
                ),
                f(su::FOOTING_TARGET_LOAD, vec![100.0; 4]),
                f(su::FOOTING_LOAD, vec![90.0, 110.0, 20.0, 100.0]),
                f(su::FOOTING_PEAK_LOAD, vec![101.0, 102.0, 40.0, 103.0]),
                f(su::FOOTING_TRAVEL, vec![0.01, 0.02, 0.045, 0.03]),
                f(su::FOOTING_PEAK_TRAVEL, vec![0.01, 0.02, 0.03, 0.03]),
                f(su::KINETIC_ENERGY_RATIO, vec![1e-3; 4]),
                f(su::UNBALANCED_FORCE_RATIO, vec![0.1, 0.2, 0.3, 0.3]),
            ],
        )
        .unwrap();
        let o = footing_outcomes(&df, &[], "push").unwrap();
        assert_eq!(o.len(), 1);
        let o = &o[0];
        assert_eq!(
            o.counts,
            [
                ("travel_limit".to_string(), 1),
                ("triggered".to_string(), 3)
            ]
        );
        assert_eq!(o.reached.value, 0.75);
        assert!(o.reached.lo > 0.2 && o.reached.hi < 1.0, "{:?}", o.reached);
        assert!((o.travel.value - 0.02).abs() < 1e-12);
        assert!((o.load_ratio.value - 1.0).abs() < 1e-12);
        assert!((o.peak_ratio.value - 0.4).abs() < 1e-12);
        assert!((o.peak_travel.value - 0.03).abs() < 1e-12);
        let md = markdown(std::slice::from_ref(o));
        assert!(
            md.contains("| push | 4 | travel_limit 1, triggered 3 | 0.750 ["),
            "{md}"
        );
    }

    /// Failed loadings count among the experiments of the scene's protocol: two held and
    /// one recorded as not held reach 2ap two times in three; messages that are not the
    /// footing's are no footing outcome.
    #[test]
    fn recorded_failures_count_against_the_fraction_held() {
        let dir = tempfile::tempdir().unwrap();
        let failed = dir.path().join("e").join("failed");
        std::fs::create_dir_all(&failed).unwrap();
        let write = |name: &str, text: &str| std::fs::write(failed.join(name), text).unwrap();
        write(
            "e000001.txt",
            "experiment 1 (seed 7): footing load not held: after 10.000 s ...\n",
        );
        write(
            "e000004.txt",
            "experiment 4 (seed 9): did not settle: after 10 s ...\n",
        );
        write("notes.md", "footing punched through");
        let failures = recorded_failures(dir.path()).unwrap();
        assert_eq!(failures, ["not_held"]);
        let s = |name: &str, v: Vec<&str>| Column::from(Series::new(name.into(), v));
        let f = |name: &str, v: Vec<f64>| Column::from(Series::new(name.into(), v));
        let df = DataFrame::new(
            2,
            vec![
                s(su::FOOTING_PROTOCOL, vec!["dead_load"; 2]),
                s(su::FOOTING_OUTCOME, vec!["held"; 2]),
                f(su::FOOTING_TARGET_LOAD, vec![100.0; 2]),
                f(su::FOOTING_LOAD, vec![100.0; 2]),
                f(su::FOOTING_PEAK_LOAD, vec![101.0; 2]),
                f(su::FOOTING_TRAVEL, vec![0.01; 2]),
                f(su::FOOTING_PEAK_TRAVEL, vec![0.01; 2]),
                f(su::KINETIC_ENERGY_RATIO, vec![1e-6; 2]),
                f(su::UNBALANCED_FORCE_RATIO, vec![1e-3; 2]),
            ],
        )
        .unwrap();
        let o = footing_outcomes(&df, &failures, "dead_load").unwrap();
        assert_eq!(o.len(), 1);
        assert_eq!(o[0].experiments, 3);
        assert_eq!(
            o[0].counts,
            [("held".to_string(), 2), ("not_held".to_string(), 1)]
        );
        assert!((o[0].reached.value - 2.0 / 3.0).abs() < 1e-12);
    }
}
