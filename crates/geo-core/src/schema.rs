//! Every Parquet table of mesogeo: its name and its columns with their dtype and unit,
//! defined once. Writers build their frames from it (`geo_io` refuses a frame that differs),
//! readers name columns through it, and the output-format document is tested against it.

/// The version of these tables' layout, stored in every file's key-value metadata
/// (`mesogeo:schema_version`): raised when a column is renamed, removed or changes unit.
pub const SCHEMA_VERSION: &str = "1";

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

/// One table's module: `NAME`, a constant per column holding its name, and `TABLE`.
macro_rules! table {
    ($(#[$doc:meta])* $table:ident { $($konst:ident = $name:literal: $dtype:ident, $unit:literal;)* }) => {
        $(#[$doc])*
        pub mod $table {
            use super::{Column, Dtype, Table};

            pub const NAME: &str = stringify!($table);
            $(pub const $konst: &str = $name;)*

            pub const TABLE: Table = Table {
                name: NAME,
                columns: &[$(Column { name: $konst, dtype: Dtype::$dtype, unit: $unit }),*],
            };
        }
    };
}

table! {
    /// `particles.parquet`: one row per disk.
    particles {
        EXPERIMENT = "experiment": U64, "-";
        ID = "id": U32, "-";
        X = "x": F64, "m";
        Z = "z": F64, "m";
        RADIUS = "radius": F64, "m";
        MASS = "mass": F64, "kg/m";
        VX = "vx": F64, "m/s";
        VZ = "vz": F64, "m/s";
        OMEGA = "omega": F64, "rad/s";
    }
}

table! {
    /// `contacts.parquet`: one row per force-carrying contact (a disk pair once, i < j).
    contacts {
        EXPERIMENT = "experiment": U64, "-";
        I = "i": U32, "-";
        J = "j": I64, "-";
        PX = "px": F64, "m";
        PZ = "pz": F64, "m";
        NX = "nx": F64, "-";
        NZ = "nz": F64, "-";
        FN = "fn": F64, "N/m";
        FT = "ft": F64, "N/m";
        OVERLAP = "overlap": F64, "m";
    }
}

table! {
    /// `stress.parquet`: one row per disk: its extensive stress.
    stress {
        EXPERIMENT = "experiment": U64, "-";
        ID = "id": U32, "-";
        X = "x": F64, "m";
        Z = "z": F64, "m";
        DEPTH = "depth": F64, "m";
        CELL_AREA = "cell_area": F64, "m^2";
        SXX = "sxx": F64, "J/m";
        SZZ = "szz": F64, "J/m";
        SXZ = "sxz": F64, "J/m";
        SZX = "szx": F64, "J/m";
    }
}

table! {
    /// `samples.parquet`: one row per control point: the extensive stress of its control volume.
    samples {
        EXPERIMENT = "experiment": U64, "-";
        POINT = "point": Str, "-";
        SET = "set": Str, "-";
        ROW = "row": Str, "-";
        X = "x": F64, "m";
        DEPTH = "depth": F64, "m";
        Z = "z": F64, "m";
        ID = "id": U32, "-";
        CELL_AREA = "cell_area": F64, "m^2";
        CONTROL_AREA = "control_area": F64, "m^2";
        DISTANCE = "distance": F64, "m";
        SXX = "sxx": F64, "J/m";
        SZZ = "szz": F64, "J/m";
        SXZ = "sxz": F64, "J/m";
        SZX = "szx": F64, "J/m";
    }
}

table! {
    /// `profile.parquet`: one row per horizontal slab: mean stresses.
    profile {
        EXPERIMENT = "experiment": U64, "-";
        Z_LO = "z_lo": F64, "m";
        Z_HI = "z_hi": F64, "m";
        DEPTH = "depth": F64, "m";
        AREA = "area": F64, "m^2";
        SXX = "sxx": F64, "Pa";
        SZZ = "szz": F64, "Pa";
        SXZ = "sxz": F64, "Pa";
        SZX = "szx": F64, "Pa";
        K0 = "k0": F64, "-";
    }
}

table! {
    /// `summary.parquet`: one row per experiment.
    summary {
        EXPERIMENT = "experiment": U64, "-";
        SEED = "seed": U64, "-";
        SCENE = "scene": Str, "-";
        BACKEND = "backend": Str, "-";
        PRESET = "preset": Str, "-";
        PARTICLES = "particles": U32, "-";
        HEIGHT = "height": F64, "m";
        POROSITY = "porosity": F64, "-";
        STEPS = "steps": U64, "-";
        SIM_TIME = "sim_time": F64, "s";
        WALL_TIME = "wall_time": F64, "s";
        FLOOR_REACTION_OVER_WEIGHT = "floor_reaction_over_weight": F64, "-";
        UNBALANCED_FORCE_RATIO = "unbalanced_force_ratio": F64, "-";
        KINETIC_ENERGY_RATIO = "kinetic_energy_ratio": F64, "-";
        MEAN_OVERLAP_OVER_D = "mean_overlap_over_d": F64, "-";
        MAX_OVERLAP_OVER_D = "max_overlap_over_d": F64, "-";
        COORDINATION = "coordination": F64, "-";
        RATTLER_FRACTION = "rattler_fraction": F64, "-";
        DT = "dt": F64, "s";
        KN_USED = "kn_used": F64, "N/m";
        KN_PHYSICAL = "kn_physical": F64, "N/m";
        GAMMA = "gamma": F64, "N/m^3";
        GAMMA_SE = "gamma_se": F64, "N/m^3";
        HEIGHT_FIT = "height_fit": F64, "m";
        HEIGHT_FIT_SE = "height_fit_se": F64, "m";
        POROSITY_FIT = "porosity_fit": F64, "-";
        POROSITY_FIT_SE = "porosity_fit_se": F64, "-";
        K0 = "k0": F64, "-";
        MOMENT_IMBALANCE = "moment_imbalance": F64, "-";
        CELL_AREA_RATIO = "cell_area_ratio": F64, "-";
        FOOTING_LOAD = "footing_load": F64, "N/m";
        FOOTING_TARGET_LOAD = "footing_target_load": F64, "N/m";
        FOOTING_PEAK_LOAD = "footing_peak_load": F64, "N/m";
        FOOTING_SETTLEMENT = "footing_settlement": F64, "m";
        FOOTING_BOTTOM = "footing_bottom": F64, "m";
        FOOTING_PROTOCOL = "footing_protocol": Str, "-";
        FOOTING_OUTCOME = "footing_outcome": Str, "-";
        FOOTING_TRIGGER_LOAD = "footing_trigger_load": F64, "N/m";
        FOOTING_TRAVEL = "footing_travel": F64, "m";
        FOOTING_VELOCITY = "footing_velocity": F64, "m/s";
        FOOTING_PEAK_TRAVEL = "footing_peak_travel": F64, "m";
        SURFACE_REFERENCE = "surface_reference": F64, "m";
        BED = "bed": Str, "-";
    }
}

table! {
    /// `bed.parquet`: one row per disk of the deposited packing, in the backend's storage
    /// order: what a run started with `--from` continues from.
    bed {
        SLOT = "slot": U32, "-";
        ID = "id": U32, "-";
        X = "x": F64, "m";
        Z = "z": F64, "m";
        RADIUS = "radius": F64, "m";
        MASS = "mass": F64, "kg/m";
        VX = "vx": F64, "m/s";
        VZ = "vz": F64, "m/s";
        OMEGA = "omega": F64, "rad/s";
        FLOOR_US = "floor_us": F64, "m";
        FLOOR_FN = "floor_fn": F64, "N/m";
        FLOOR_FT = "floor_ft": F64, "N/m";
        FLOOR_OVERLAP = "floor_overlap": F64, "m";
        LEFT_US = "left_us": F64, "m";
        LEFT_FN = "left_fn": F64, "N/m";
        LEFT_FT = "left_ft": F64, "N/m";
        LEFT_OVERLAP = "left_overlap": F64, "m";
        RIGHT_US = "right_us": F64, "m";
        RIGHT_FN = "right_fn": F64, "N/m";
        RIGHT_FT = "right_ft": F64, "N/m";
        RIGHT_OVERLAP = "right_overlap": F64, "m";
        FOOTING_US = "footing_us": F64, "m";
        FOOTING_FN = "footing_fn": F64, "N/m";
        FOOTING_FT = "footing_ft": F64, "N/m";
        FOOTING_OVERLAP = "footing_overlap": F64, "m";
        TOUCHING = "touching": U32, "-";
        BACKEND = "backend": Str, "-";
        SEED = "seed": U64, "-";
        STEPS = "steps": U64, "-";
        SIM_TIME = "sim_time": F64, "s";
        DT = "dt": F64, "s";
        LIST_BUILDS = "list_builds": U64, "-";
    }
}

table! {
    /// `bed_springs.parquet`: one row per tangential spring between two disks of the bed.
    bed_springs {
        I = "i": U32, "-";
        J = "j": U32, "-";
        US = "us": F64, "m";
    }
}

table! {
    /// `footing.parquet`: one row per record of the footing (Case 2).
    footing {
        EXPERIMENT = "experiment": U64, "-";
        TIME = "time": F64, "s";
        BOTTOM = "bottom": F64, "m";
        SETTLEMENT = "settlement": F64, "m";
        LOAD = "load": F64, "N/m";
        VELOCITY = "velocity": F64, "m/s";
        CONTACTS = "contacts": U32, "-";
    }
}

table! {
    /// `control.parquet`: one row per control point: homogenised stress beside theory.
    control {
        EXPERIMENT = "experiment": U64, "-";
        POINT = "point": Str, "-";
        X = "x": F64, "m";
        DEPTH = "depth": F64, "m";
        Z = "z": F64, "m";
        WINDOW = "window": F64, "m";
        SXX = "sxx": F64, "Pa";
        SZZ = "szz": F64, "Pa";
        SXZ = "sxz": F64, "Pa";
        S = "s": F64, "-";
        ROTATION = "rotation": F64, "deg";
        THEORY_SXX = "theory_sxx": F64, "Pa";
        THEORY_SZZ = "theory_szz": F64, "Pa";
        THEORY_SXZ = "theory_sxz": F64, "Pa";
        THEORY_S = "theory_s": F64, "-";
        THEORY_ROTATION = "theory_rotation": F64, "deg";
    }
}

/// Every table of a run folder.
pub const TABLES: [Table; 10] = [
    particles::TABLE,
    contacts::TABLE,
    stress::TABLE,
    samples::TABLE,
    profile::TABLE,
    control::TABLE,
    footing::TABLE,
    summary::TABLE,
    bed::TABLE,
    bed_springs::TABLE,
];

/// The table of the file `NAME.parquet`.
pub fn table_named(name: &str) -> Option<Table> {
    TABLES.iter().copied().find(|t| t.name == name)
}
