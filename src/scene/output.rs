//! `[output]`: which tables an experiment writes.

use serde::{Deserialize, Serialize};

/// What each experiment writes (an extension of the output contract, docs/output-format.md). The summary is always written
/// (it marks a complete experiment); an ensemble that needs only its control-point samples
/// can skip the per-disk tables, which are 99 % of its bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    #[serde(default = "all_tables")]
    pub tables: Vec<Table>,
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            tables: all_tables(),
        }
    }
}

impl OutputConfig {
    pub fn writes(&self, t: Table) -> bool {
        self.tables.contains(&t)
    }
}

/// A Parquet table of an experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Table {
    Particles,
    Contacts,
    Stress,
    Samples,
    Profile,
    Control,
    Footing,
    /// `bed.parquet` and `bed_springs.parquet`: the deposited packing's checkpoint, which
    /// `--from` loads.
    Bed,
}

fn all_tables() -> Vec<Table> {
    vec![
        Table::Particles,
        Table::Contacts,
        Table::Stress,
        Table::Samples,
        Table::Profile,
        Table::Control,
        Table::Footing,
        Table::Bed,
    ]
}
