//! Every Parquet table of mesogeo: its name and its columns with their dtype and unit,
//! defined once. Writers build their frames from it (`geo_io` refuses a frame that differs),
//! readers name columns through it, and the output-format document is tested against it.

/// The dtype of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dtype {
    U32,
    U64,
    I64,
    F64,
    Str,
}

/// One column: its name, dtype and SI unit (`-` for a pure number).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    pub name: &'static str,
    pub dtype: Dtype,
    pub unit: &'static str,
}

/// One table: its name (the file is `NAME.parquet`) and its columns, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Table {
    pub name: &'static str,
    pub columns: &'static [Column],
}

impl Table {
    /// The unit of column `name`, if it is one of the table's.
    pub fn unit(&self, name: &str) -> Option<&'static str> {
        self.columns.iter().find(|c| c.name == name).map(|c| c.unit)
    }
}

/// `particles.parquet`: one row per disk.
pub mod particles {
    use super::{Column, Dtype, Table};

    pub const NAME: &str = "particles";
    pub const EXPERIMENT: &str = "experiment";
    pub const ID: &str = "id";
    pub const X: &str = "x";
    pub const Z: &str = "z";
    pub const RADIUS: &str = "radius";
    pub const MASS: &str = "mass";
    pub const VX: &str = "vx";
    pub const VZ: &str = "vz";
    pub const OMEGA: &str = "omega";

    pub const TABLE: Table = Table {
        name: NAME,
        columns: &[
            Column {
                name: EXPERIMENT,
                dtype: Dtype::U64,
                unit: "-",
            },
            Column {
                name: ID,
                dtype: Dtype::U32,
                unit: "-",
            },
            Column {
                name: X,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: Z,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: RADIUS,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: MASS,
                dtype: Dtype::F64,
                unit: "kg/m",
            },
            Column {
                name: VX,
                dtype: Dtype::F64,
                unit: "m/s",
            },
            Column {
                name: VZ,
                dtype: Dtype::F64,
                unit: "m/s",
            },
            Column {
                name: OMEGA,
                dtype: Dtype::F64,
                unit: "rad/s",
            },
        ],
    };
}

/// `contacts.parquet`: one row per force-carrying contact (a disk pair once, i < j).
pub mod contacts {
    use super::{Column, Dtype, Table};

    pub const NAME: &str = "contacts";
    pub const EXPERIMENT: &str = "experiment";
    pub const I: &str = "i";
    pub const J: &str = "j";
    pub const PX: &str = "px";
    pub const PZ: &str = "pz";
    pub const NX: &str = "nx";
    pub const NZ: &str = "nz";
    pub const FN: &str = "fn";
    pub const FT: &str = "ft";
    pub const OVERLAP: &str = "overlap";

    pub const TABLE: Table = Table {
        name: NAME,
        columns: &[
            Column {
                name: EXPERIMENT,
                dtype: Dtype::U64,
                unit: "-",
            },
            Column {
                name: I,
                dtype: Dtype::U32,
                unit: "-",
            },
            Column {
                name: J,
                dtype: Dtype::I64,
                unit: "-",
            },
            Column {
                name: PX,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: PZ,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: NX,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: NZ,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: FN,
                dtype: Dtype::F64,
                unit: "N/m",
            },
            Column {
                name: FT,
                dtype: Dtype::F64,
                unit: "N/m",
            },
            Column {
                name: OVERLAP,
                dtype: Dtype::F64,
                unit: "m",
            },
        ],
    };
}

/// `stress.parquet`: one row per disk: its extensive stress.
pub mod stress {
    use super::{Column, Dtype, Table};

    pub const NAME: &str = "stress";
    pub const EXPERIMENT: &str = "experiment";
    pub const ID: &str = "id";
    pub const X: &str = "x";
    pub const Z: &str = "z";
    pub const DEPTH: &str = "depth";
    pub const CELL_AREA: &str = "cell_area";
    pub const SXX: &str = "sxx";
    pub const SZZ: &str = "szz";
    pub const SXZ: &str = "sxz";
    pub const SZX: &str = "szx";

    pub const TABLE: Table = Table {
        name: NAME,
        columns: &[
            Column {
                name: EXPERIMENT,
                dtype: Dtype::U64,
                unit: "-",
            },
            Column {
                name: ID,
                dtype: Dtype::U32,
                unit: "-",
            },
            Column {
                name: X,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: Z,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: DEPTH,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: CELL_AREA,
                dtype: Dtype::F64,
                unit: "m^2",
            },
            Column {
                name: SXX,
                dtype: Dtype::F64,
                unit: "J/m",
            },
            Column {
                name: SZZ,
                dtype: Dtype::F64,
                unit: "J/m",
            },
            Column {
                name: SXZ,
                dtype: Dtype::F64,
                unit: "J/m",
            },
            Column {
                name: SZX,
                dtype: Dtype::F64,
                unit: "J/m",
            },
        ],
    };
}

/// `samples.parquet`: one row per control point: the extensive stress of its control volume.
pub mod samples {
    use super::{Column, Dtype, Table};

    pub const NAME: &str = "samples";
    pub const EXPERIMENT: &str = "experiment";
    pub const POINT: &str = "point";
    pub const SET: &str = "set";
    pub const ROW: &str = "row";
    pub const X: &str = "x";
    pub const DEPTH: &str = "depth";
    pub const Z: &str = "z";
    pub const ID: &str = "id";
    pub const CELL_AREA: &str = "cell_area";
    pub const CONTROL_AREA: &str = "control_area";
    pub const DISTANCE: &str = "distance";
    pub const SXX: &str = "sxx";
    pub const SZZ: &str = "szz";
    pub const SXZ: &str = "sxz";
    pub const SZX: &str = "szx";

    pub const TABLE: Table = Table {
        name: NAME,
        columns: &[
            Column {
                name: EXPERIMENT,
                dtype: Dtype::U64,
                unit: "-",
            },
            Column {
                name: POINT,
                dtype: Dtype::Str,
                unit: "-",
            },
            Column {
                name: SET,
                dtype: Dtype::Str,
                unit: "-",
            },
            Column {
                name: ROW,
                dtype: Dtype::Str,
                unit: "-",
            },
            Column {
                name: X,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: DEPTH,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: Z,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: ID,
                dtype: Dtype::U32,
                unit: "-",
            },
            Column {
                name: CELL_AREA,
                dtype: Dtype::F64,
                unit: "m^2",
            },
            Column {
                name: CONTROL_AREA,
                dtype: Dtype::F64,
                unit: "m^2",
            },
            Column {
                name: DISTANCE,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: SXX,
                dtype: Dtype::F64,
                unit: "J/m",
            },
            Column {
                name: SZZ,
                dtype: Dtype::F64,
                unit: "J/m",
            },
            Column {
                name: SXZ,
                dtype: Dtype::F64,
                unit: "J/m",
            },
            Column {
                name: SZX,
                dtype: Dtype::F64,
                unit: "J/m",
            },
        ],
    };
}

/// `profile.parquet`: one row per horizontal slab: mean stresses.
pub mod profile {
    use super::{Column, Dtype, Table};

    pub const NAME: &str = "profile";
    pub const EXPERIMENT: &str = "experiment";
    pub const Z_LO: &str = "z_lo";
    pub const Z_HI: &str = "z_hi";
    pub const DEPTH: &str = "depth";
    pub const AREA: &str = "area";
    pub const SXX: &str = "sxx";
    pub const SZZ: &str = "szz";
    pub const SXZ: &str = "sxz";
    pub const SZX: &str = "szx";
    pub const K0: &str = "k0";

    pub const TABLE: Table = Table {
        name: NAME,
        columns: &[
            Column {
                name: EXPERIMENT,
                dtype: Dtype::U64,
                unit: "-",
            },
            Column {
                name: Z_LO,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: Z_HI,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: DEPTH,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: AREA,
                dtype: Dtype::F64,
                unit: "m^2",
            },
            Column {
                name: SXX,
                dtype: Dtype::F64,
                unit: "Pa",
            },
            Column {
                name: SZZ,
                dtype: Dtype::F64,
                unit: "Pa",
            },
            Column {
                name: SXZ,
                dtype: Dtype::F64,
                unit: "Pa",
            },
            Column {
                name: SZX,
                dtype: Dtype::F64,
                unit: "Pa",
            },
            Column {
                name: K0,
                dtype: Dtype::F64,
                unit: "-",
            },
        ],
    };
}

/// `summary.parquet`: one row per experiment.
pub mod summary {
    use super::{Column, Dtype, Table};

    pub const NAME: &str = "summary";
    pub const EXPERIMENT: &str = "experiment";
    pub const SEED: &str = "seed";
    pub const SCENE: &str = "scene";
    pub const BACKEND: &str = "backend";
    pub const PRESET: &str = "preset";
    pub const PARTICLES: &str = "particles";
    pub const HEIGHT: &str = "height";
    pub const POROSITY: &str = "porosity";
    pub const STEPS: &str = "steps";
    pub const SIM_TIME: &str = "sim_time";
    pub const WALL_TIME: &str = "wall_time";
    pub const FLOOR_REACTION_OVER_WEIGHT: &str = "floor_reaction_over_weight";
    pub const UNBALANCED_FORCE_RATIO: &str = "unbalanced_force_ratio";
    pub const KINETIC_ENERGY_RATIO: &str = "kinetic_energy_ratio";
    pub const MEAN_OVERLAP_OVER_D: &str = "mean_overlap_over_d";
    pub const MAX_OVERLAP_OVER_D: &str = "max_overlap_over_d";
    pub const COORDINATION: &str = "coordination";
    pub const RATTLER_FRACTION: &str = "rattler_fraction";
    pub const DT: &str = "dt";
    pub const KN_USED: &str = "kn_used";
    pub const KN_PHYSICAL: &str = "kn_physical";
    pub const GAMMA: &str = "gamma";
    pub const GAMMA_SE: &str = "gamma_se";
    pub const HEIGHT_FIT: &str = "height_fit";
    pub const HEIGHT_FIT_SE: &str = "height_fit_se";
    pub const POROSITY_FIT: &str = "porosity_fit";
    pub const POROSITY_FIT_SE: &str = "porosity_fit_se";
    pub const K0: &str = "k0";
    pub const MOMENT_IMBALANCE: &str = "moment_imbalance";
    pub const CELL_AREA_RATIO: &str = "cell_area_ratio";
    pub const FOOTING_LOAD: &str = "footing_load";
    pub const FOOTING_TARGET_LOAD: &str = "footing_target_load";
    pub const FOOTING_PEAK_LOAD: &str = "footing_peak_load";
    pub const FOOTING_SETTLEMENT: &str = "footing_settlement";
    pub const FOOTING_BOTTOM: &str = "footing_bottom";

    pub const TABLE: Table = Table {
        name: NAME,
        columns: &[
            Column {
                name: EXPERIMENT,
                dtype: Dtype::U64,
                unit: "-",
            },
            Column {
                name: SEED,
                dtype: Dtype::U64,
                unit: "-",
            },
            Column {
                name: SCENE,
                dtype: Dtype::Str,
                unit: "-",
            },
            Column {
                name: BACKEND,
                dtype: Dtype::Str,
                unit: "-",
            },
            Column {
                name: PRESET,
                dtype: Dtype::Str,
                unit: "-",
            },
            Column {
                name: PARTICLES,
                dtype: Dtype::U32,
                unit: "-",
            },
            Column {
                name: HEIGHT,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: POROSITY,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: STEPS,
                dtype: Dtype::U64,
                unit: "-",
            },
            Column {
                name: SIM_TIME,
                dtype: Dtype::F64,
                unit: "s",
            },
            Column {
                name: WALL_TIME,
                dtype: Dtype::F64,
                unit: "s",
            },
            Column {
                name: FLOOR_REACTION_OVER_WEIGHT,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: UNBALANCED_FORCE_RATIO,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: KINETIC_ENERGY_RATIO,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: MEAN_OVERLAP_OVER_D,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: MAX_OVERLAP_OVER_D,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: COORDINATION,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: RATTLER_FRACTION,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: DT,
                dtype: Dtype::F64,
                unit: "s",
            },
            Column {
                name: KN_USED,
                dtype: Dtype::F64,
                unit: "N/m",
            },
            Column {
                name: KN_PHYSICAL,
                dtype: Dtype::F64,
                unit: "N/m",
            },
            Column {
                name: GAMMA,
                dtype: Dtype::F64,
                unit: "N/m^3",
            },
            Column {
                name: GAMMA_SE,
                dtype: Dtype::F64,
                unit: "N/m^3",
            },
            Column {
                name: HEIGHT_FIT,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: HEIGHT_FIT_SE,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: POROSITY_FIT,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: POROSITY_FIT_SE,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: K0,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: MOMENT_IMBALANCE,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: CELL_AREA_RATIO,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: FOOTING_LOAD,
                dtype: Dtype::F64,
                unit: "N/m",
            },
            Column {
                name: FOOTING_TARGET_LOAD,
                dtype: Dtype::F64,
                unit: "N/m",
            },
            Column {
                name: FOOTING_PEAK_LOAD,
                dtype: Dtype::F64,
                unit: "N/m",
            },
            Column {
                name: FOOTING_SETTLEMENT,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: FOOTING_BOTTOM,
                dtype: Dtype::F64,
                unit: "m",
            },
        ],
    };
}

/// `footing.parquet`: one row per record of the footing (Case 2).
pub mod footing {
    use super::{Column, Dtype, Table};

    pub const NAME: &str = "footing";
    pub const EXPERIMENT: &str = "experiment";
    pub const TIME: &str = "time";
    pub const BOTTOM: &str = "bottom";
    pub const SETTLEMENT: &str = "settlement";
    pub const LOAD: &str = "load";
    pub const VELOCITY: &str = "velocity";
    pub const CONTACTS: &str = "contacts";

    pub const TABLE: Table = Table {
        name: NAME,
        columns: &[
            Column {
                name: EXPERIMENT,
                dtype: Dtype::U64,
                unit: "-",
            },
            Column {
                name: TIME,
                dtype: Dtype::F64,
                unit: "s",
            },
            Column {
                name: BOTTOM,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: SETTLEMENT,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: LOAD,
                dtype: Dtype::F64,
                unit: "N/m",
            },
            Column {
                name: VELOCITY,
                dtype: Dtype::F64,
                unit: "m/s",
            },
            Column {
                name: CONTACTS,
                dtype: Dtype::U32,
                unit: "-",
            },
        ],
    };
}

/// `control.parquet`: one row per control point: homogenised stress beside theory.
pub mod control {
    use super::{Column, Dtype, Table};

    pub const NAME: &str = "control";
    pub const EXPERIMENT: &str = "experiment";
    pub const POINT: &str = "point";
    pub const X: &str = "x";
    pub const DEPTH: &str = "depth";
    pub const WINDOW: &str = "window";
    pub const SXX: &str = "sxx";
    pub const SZZ: &str = "szz";
    pub const SXZ: &str = "sxz";
    pub const S: &str = "s";
    pub const ROTATION: &str = "rotation";
    pub const THEORY_SXX: &str = "theory_sxx";
    pub const THEORY_SZZ: &str = "theory_szz";
    pub const THEORY_SXZ: &str = "theory_sxz";
    pub const THEORY_S: &str = "theory_s";
    pub const THEORY_ROTATION: &str = "theory_rotation";

    pub const TABLE: Table = Table {
        name: NAME,
        columns: &[
            Column {
                name: EXPERIMENT,
                dtype: Dtype::U64,
                unit: "-",
            },
            Column {
                name: POINT,
                dtype: Dtype::Str,
                unit: "-",
            },
            Column {
                name: X,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: DEPTH,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: WINDOW,
                dtype: Dtype::F64,
                unit: "m",
            },
            Column {
                name: SXX,
                dtype: Dtype::F64,
                unit: "Pa",
            },
            Column {
                name: SZZ,
                dtype: Dtype::F64,
                unit: "Pa",
            },
            Column {
                name: SXZ,
                dtype: Dtype::F64,
                unit: "Pa",
            },
            Column {
                name: S,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: ROTATION,
                dtype: Dtype::F64,
                unit: "deg",
            },
            Column {
                name: THEORY_SXX,
                dtype: Dtype::F64,
                unit: "Pa",
            },
            Column {
                name: THEORY_SZZ,
                dtype: Dtype::F64,
                unit: "Pa",
            },
            Column {
                name: THEORY_SXZ,
                dtype: Dtype::F64,
                unit: "Pa",
            },
            Column {
                name: THEORY_S,
                dtype: Dtype::F64,
                unit: "-",
            },
            Column {
                name: THEORY_ROTATION,
                dtype: Dtype::F64,
                unit: "deg",
            },
        ],
    };
}
