//! Where the extensive stress is sampled: a named point, and the row it belongs to.

/// Where to sample: `x` m from the box centre, `depth` m below the local surface, control
/// volume `area` m^2.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlPointSpec {
    pub name: String,
    /// The point set and the row within it (a single point: its own name for both), so
    /// that the samples of one row can be pooled.
    pub set: String,
    pub row: String,
    pub x: f64,
    pub depth: f64,
    pub area: f64,
}

impl ControlPointSpec {
    /// A point of its own: its set and row are its name.
    pub fn single(name: &str, x: f64, depth: f64, area: f64) -> Self {
        Self {
            name: name.into(),
            set: name.into(),
            row: name.into(),
            x,
            depth,
            area,
        }
    }
}
