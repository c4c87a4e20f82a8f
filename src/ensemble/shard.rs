//! Which experiments a process runs: a shard `i mod N == K` of the ensemble, from
//! `--shard K/N`, or from a Slurm array task.
//!
//! The shard count N belongs to the ensemble, not to the array that happens to run it: it
//! is `--shards N`, else the count stored in the folder's `ensemble.json` by its first
//! sharded run, else (a first submission) the array's `SLURM_ARRAY_TASK_COUNT`. A task's
//! shard is then `SLURM_ARRAY_TASK_ID mod N`, so 0-based and 1-based arrays both cover
//! every shard, and any subset of indices can be resubmitted (`sbatch --array=2` reruns
//! shard 2). An array two of whose tasks would share a shard (a stepped array
//! `--array=0-6:2` over 4 shards) is refused before any work.

/// Experiments `i` with `i mod n == k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: u64,
    pub n: u64,
}

/// The whole ensemble.
pub const ALL: Shard = Shard { k: 0, n: 1 };

impl Shard {
    pub fn parse(s: &str) -> Result<Self, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("--shard {s}: expected K/N, e.g. 0/4"))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| format!("--shard {s}: K is not a number"))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("--shard {s}: N is not a number"))?;
        if n == 0 || k >= n {
            return Err(format!("--shard {s}: allowed 0 <= K < N"));
        }
        Ok(Self { k, n })
    }

    pub fn contains(&self, i: u64) -> bool {
        i % self.n == self.k
    }
}

/// Slurm's array variables as a task sees them (`SLURM_ARRAY_TASK_ID`, `_COUNT`, `_MIN`,
/// `_MAX`, `_STEP`); `None` outside an array.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SlurmArray {
    pub id: u64,
    pub count: Option<u64>,
    pub min: Option<u64>,
    pub max: Option<u64>,
    pub step: Option<u64>,
}

impl SlurmArray {
    /// Reads the variables through `var` (the process environment in the CLI).
    pub fn from_env(var: impl Fn(&str) -> Option<String>) -> Result<Option<Self>, String> {
        let num = |name: &str| -> Result<Option<u64>, String> {
            match var(name) {
                None => Ok(None),
                Some(v) => v
                    .trim()
                    .parse()
                    .map(Some)
                    .map_err(|_| format!("{name} = {v:?} is not a non-negative integer")),
            }
        };
        let Some(id) = num("SLURM_ARRAY_TASK_ID")? else {
            return Ok(None);
        };
        Ok(Some(Self {
            id,
            count: num("SLURM_ARRAY_TASK_COUNT")?,
            min: num("SLURM_ARRAY_TASK_MIN")?,
            max: num("SLURM_ARRAY_TASK_MAX")?,
            step: num("SLURM_ARRAY_TASK_STEP")?,
        }))
    }

    /// The array's task ids, when Slurm states its range (MIN, MAX and STEP, 1 if absent).
    fn ids(&self) -> Option<Vec<u64>> {
        let (min, max) = (self.min?, self.max?);
        let step = self.step.unwrap_or(1).max(1);
        (min <= max).then(|| (min..=max).step_by(step as usize).collect())
    }
}

/// The shard of this process: `--shard` (`explicit`), else a Slurm task's (`array`) over
/// `shards` (`--shards`), the ensemble's `stored` count or the array's size, else all.
pub fn resolve(
    explicit: Option<&str>,
    shards: Option<u64>,
    stored: Option<u64>,
    array: Option<&SlurmArray>,
) -> Result<Shard, String> {
    if shards == Some(0) {
        return Err("--shards 0: allowed at least 1".into());
    }
    let fixed = shards.or(stored);
    if let Some(s) = explicit {
        let shard = Shard::parse(s)?;
        return match fixed {
            Some(n) if n != shard.n && n > 1 => Err(format!(
                "--shard {s}: the ensemble has {n} shards ({}); use K/{n}",
                if shards.is_some() {
                    "--shards"
                } else {
                    "ensemble.json"
                }
            )),
            _ => Ok(shard),
        };
    }
    let Some(a) = array else {
        return Ok(match shards {
            Some(n) if n > 1 => {
                return Err(format!(
                    "--shards {n} outside a Slurm array: give the shard with --shard K/{n}"
                ));
            }
            _ => ALL,
        });
    };
    let n = match fixed.or(a.count) {
        Some(n) if n > 0 => n,
        _ => {
            return Err(
                "SLURM_ARRAY_TASK_ID is set but not the shard count: give --shards N (or \
                 --shard K/N)"
                    .into(),
            );
        }
    };
    if let Some(ids) = a.ids() {
        let mut seen = std::collections::HashMap::new();
        for id in ids {
            if let Some(other) = seen.insert(id % n, id) {
                return Err(format!(
                    "Slurm array {}-{}:{} over {n} shards gives tasks {other} and {id} the same \
                     shard {}: submit at most {n} tasks whose ids differ mod {n} (e.g. \
                     --array=0-{})",
                    a.min.unwrap_or(0),
                    a.max.unwrap_or(0),
                    a.step.unwrap_or(1),
                    id % n,
                    n - 1
                ));
            }
        }
    }
    Ok(Shard { k: a.id % n, n })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn array(id: u64, count: u64, min: u64, max: u64, step: u64) -> SlurmArray {
        SlurmArray {
            id,
            count: Some(count),
            min: Some(min),
            max: Some(max),
            step: Some(step),
        }
    }

    /// The shards the tasks of `ids` run, over `n`.
    fn union(tasks: &[SlurmArray], stored: Option<u64>) -> Vec<u64> {
        let mut ks: Vec<u64> = tasks
            .iter()
            .map(|a| resolve(None, None, stored, Some(a)).unwrap().k)
            .collect();
        ks.sort_unstable();
        ks
    }

    #[test]
    fn zero_and_one_based_arrays_cover_every_shard() {
        let zero: Vec<_> = (0..4).map(|i| array(i, 4, 0, 3, 1)).collect();
        assert_eq!(union(&zero, None), vec![0, 1, 2, 3]);
        let one: Vec<_> = (1..=4).map(|i| array(i, 4, 1, 4, 1)).collect();
        assert_eq!(union(&one, None), vec![0, 1, 2, 3]);
    }

    #[test]
    fn a_resubmitted_index_keeps_the_ensembles_shard_count() {
        // `sbatch --array=2` after a first array of 4: Slurm says count 1.
        let again = array(2, 1, 2, 2, 1);
        assert_eq!(
            resolve(None, None, Some(4), Some(&again)),
            Ok(Shard { k: 2, n: 4 })
        );
        assert_eq!(
            resolve(None, Some(4), None, Some(&again)),
            Ok(Shard { k: 2, n: 4 })
        );
    }

    #[test]
    fn a_stepped_array_that_doubles_a_shard_is_refused() {
        let e = resolve(None, None, Some(4), Some(&array(0, 4, 0, 6, 2))).unwrap_err();
        assert!(e.contains("tasks 0 and 4 the same shard 0"), "{e}");
        // A stepped array whose ids differ mod N is fine.
        assert_eq!(
            resolve(None, None, Some(4), Some(&array(3, 2, 1, 3, 2))),
            Ok(Shard { k: 3, n: 4 })
        );
    }

    #[test]
    fn explicit_shards_and_their_conflicts() {
        assert_eq!(resolve(None, None, None, None), Ok(ALL));
        assert_eq!(
            resolve(Some("1/3"), None, None, None),
            Ok(Shard { k: 1, n: 3 })
        );
        let e = resolve(Some("1/3"), None, Some(4), None).unwrap_err();
        assert!(e.contains("4 shards") && e.contains("ensemble.json"), "{e}");
        assert!(resolve(None, Some(3), None, None).is_err());
        assert!(resolve(None, Some(0), None, None).is_err());
        let bare = SlurmArray {
            id: 1,
            ..Default::default()
        };
        assert!(resolve(None, None, None, Some(&bare)).is_err());
        assert_eq!(
            resolve(None, Some(2), None, Some(&bare)),
            Ok(Shard { k: 1, n: 2 })
        );
    }

    #[test]
    fn slurm_variables_are_read_and_checked() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        assert_eq!(SlurmArray::from_env(env(&[])), Ok(None));
        let a = SlurmArray::from_env(env(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "4"),
        ]))
        .unwrap()
        .unwrap();
        assert_eq!((a.id, a.count, a.step), (3, Some(4), None));
        let e = SlurmArray::from_env(env(&[("SLURM_ARRAY_TASK_ID", "x")])).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_ID"), "{e}");
    }
}
