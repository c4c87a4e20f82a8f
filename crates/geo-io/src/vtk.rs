//! VTK XML files for ParaView: PolyData (`.vtp`) of the disks as points (radius, velocity
//! and the extensive stress tensor as point data), of the contact network as lines (forces
//! as cell data), of the box and of the footing, and a `.pvd` collection of a run's states.
//!
//! Data are binary, in one raw appended block (VTK's `format="appended"`, `encoding="raw"`,
//! a UInt64 byte count before each array), little-endian: a tenth of the ASCII size and read
//! without parsing. ParaView's screen plane is x-y, so the project's (x, z) is written as VTK
//! (x, y = z, 0): up on the screen is up in the box. Render the disks with the "Point
//! Gaussian" or glyph filter scaled by `radius`.
//!
//! No crate was used: `vtkio` (the one Rust VTK crate) has had no release since 2021 and
//! writes inline base64; the format needs fifty lines. Verified by VTK's own reader
//! (`tests/vtk.rs`).

use std::fmt::Write as _;
use std::path::Path;

use geo_core::{Contact, Disk, Footing, Partner};
use geo_stress::ExtensiveStress;

use crate::IoError;
use crate::write::{write_bytes_atomic, write_text_atomic};

/// One PolyData piece being built: its XML and its appended binary block.
struct Vtp {
    xml: String,
    blob: Vec<u8>,
}

impl Vtp {
    fn new(points: usize, verts: usize, lines: usize, polys: usize) -> Self {
        Self {
            xml: format!(
                "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" \
                 byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PolyData>\n    <Piece \
                 NumberOfPoints=\"{points}\" NumberOfVerts=\"{verts}\" NumberOfLines=\"{lines}\" \
                 NumberOfStrips=\"0\" NumberOfPolys=\"{polys}\">\n"
            ),
            blob: Vec::new(),
        }
    }

    fn open(&mut self, tag: &str) {
        let _ = writeln!(self.xml, "      <{tag}>");
    }

    fn close(&mut self, tag: &str) {
        let _ = writeln!(self.xml, "      </{tag}>");
    }

    /// A data array: its header in the XML (with `attrs`), its bytes in the block.
    fn array(&mut self, name: &str, ty: &str, comps: usize, attrs: &str, bytes: Vec<u8>) {
        let _ = writeln!(
            self.xml,
            "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" \
             format=\"appended\" offset=\"{}\"{attrs}/>",
            self.blob.len()
        );
        self.blob
            .extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        self.blob.extend_from_slice(&bytes);
    }

    fn f64s(&mut self, name: &str, comps: usize, v: impl Iterator<Item = f64>) {
        self.array(
            name,
            "Float64",
            comps,
            "",
            v.flat_map(f64::to_le_bytes).collect(),
        );
    }

    fn i64s(&mut self, name: &str, v: impl Iterator<Item = i64>) {
        self.array(name, "Int64", 1, "", v.flat_map(i64::to_le_bytes).collect());
    }

    /// Points at (x, z) of the project, as VTK (x, y = z, 0).
    fn points(&mut self, xz: impl Iterator<Item = (f64, f64)>) {
        self.open("Points");
        self.f64s("Points", 3, xz.flat_map(|(x, z)| [x, z, 0.0]));
        self.close("Points");
    }

    /// Cells of `tag` (`Verts`, `Lines`, `Polys`): point indices and each cell's end.
    fn cells(&mut self, tag: &str, connectivity: &[usize], ends: impl Iterator<Item = usize>) {
        self.open(tag);
        self.i64s("connectivity", connectivity.iter().map(|&k| k as i64));
        self.i64s("offsets", ends.map(|k| k as i64));
        self.close(tag);
    }

    fn write(mut self, path: &Path) -> Result<(), IoError> {
        self.xml
            .push_str("    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _");
        let mut bytes = self.xml.into_bytes();
        bytes.extend_from_slice(&self.blob);
        bytes.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
        write_bytes_atomic(path, &bytes)
    }
}

/// The disks: one vertex each; point data `id`, `radius` (m), `velocity` (m/s, 3 comps),
/// `omega` (rad/s) and, when given, the extensive stress (J/m) as the tensor `stress` (9
/// comps in VTK's x-y frame: XX = sxx, XY = sxz, YX = szx, YY = szz; ParaView's tensor
/// filters read it) and as the named scalars `sxx`, `szz`, `sxz`, `szx`.
pub fn write_disks_vtp(
    path: &Path,
    disks: &[Disk],
    stresses: Option<&[ExtensiveStress]>,
) -> Result<(), IoError> {
    let n = disks.len();
    let mut v = Vtp::new(n, n, 0, 0);
    v.xml
        .push_str("      <PointData Scalars=\"radius\" Tensors=\"stress\">\n");
    v.i64s("id", disks.iter().map(|d| i64::from(d.id)));
    v.f64s("radius", 1, disks.iter().map(|d| d.radius));
    v.f64s("velocity", 3, disks.iter().flat_map(|d| [d.vx, d.vz, 0.0]));
    v.f64s("omega", 1, disks.iter().map(|d| d.omega));
    if let Some(st) = stresses {
        v.f64s(
            "stress",
            9,
            st.iter()
                .flat_map(|t| [t.sxx, t.sxz, 0.0, t.szx, t.szz, 0.0, 0.0, 0.0, 0.0]),
        );
        type Get = fn(&ExtensiveStress) -> f64;
        let parts: [(&str, Get); 4] = [
            ("sxx", |t| t.sxx),
            ("szz", |t| t.szz),
            ("sxz", |t| t.sxz),
            ("szx", |t| t.szx),
        ];
        for (name, get) in parts {
            v.f64s(name, 1, st.iter().map(get));
        }
    }
    v.close("PointData");
    v.points(disks.iter().map(|d| (d.x, d.z)));
    v.cells("Verts", &(0..n).collect::<Vec<_>>(), 1..=n);
    v.write(path)
}

/// The contact network: a line from each disk centre to its partner's centre (to the
/// contact point for a wall, floor or footing); cell data `i`, `j` (DESIGN codes), `fn`,
/// `ft`, `force` (magnitude, N/m) and `overlap` (m).
pub fn write_contacts_vtp(
    path: &Path,
    disks: &[Disk],
    contacts: &[Contact],
) -> Result<(), IoError> {
    let n = disks.len();
    // Points: the disk centres, then one point per boundary contact.
    let mut extra = Vec::new();
    let mut conn = Vec::with_capacity(2 * contacts.len());
    for c in contacts {
        conn.push(c.i as usize);
        match c.j {
            Partner::Disk(j) => conn.push(j as usize),
            Partner::Boundary(_) => {
                conn.push(n + extra.len());
                extra.push((c.px, c.pz));
            }
        }
    }
    let mut v = Vtp::new(n + extra.len(), 0, contacts.len(), 0);
    v.xml.push_str("      <CellData Scalars=\"force\">\n");
    v.i64s("i", contacts.iter().map(|c| i64::from(c.i)));
    v.i64s("j", contacts.iter().map(|c| c.j.code()));
    v.f64s("fn", 1, contacts.iter().map(|c| c.fn_));
    v.f64s("ft", 1, contacts.iter().map(|c| c.ft));
    v.f64s("force", 1, contacts.iter().map(Contact::force_magnitude));
    v.f64s("overlap", 1, contacts.iter().map(|c| c.overlap));
    v.close("CellData");
    v.points(
        disks
            .iter()
            .map(|d| (d.x, d.z))
            .chain(extra.iter().copied()),
    );
    v.cells("Lines", &conn, (1..=contacts.len()).map(|k| 2 * k));
    v.write(path)
}

/// The box: floor and walls as one polyline, from the top of the left wall down, along
/// the floor and up the right wall; the walls drawn `height` m tall.
pub fn write_box_vtp(path: &Path, width: f64, height: f64) -> Result<(), IoError> {
    let h = 0.5 * width;
    let mut v = Vtp::new(4, 0, 1, 0);
    v.points([(-h, height), (-h, 0.0), (h, 0.0), (h, height)].into_iter());
    v.cells("Lines", &[0, 1, 2, 3], std::iter::once(4));
    v.write(path)
}

/// The footing: its rectangle as one polygon.
pub fn write_footing_vtp(path: &Path, f: &Footing) -> Result<(), IoError> {
    let (l, r) = (f.x - f.half_width, f.x + f.half_width);
    let (b, t) = (f.bottom, f.bottom + f.height);
    let mut v = Vtp::new(4, 0, 0, 1);
    v.points([(l, b), (r, b), (r, t), (l, t)].into_iter());
    v.cells("Polys", &[0, 1, 2, 3], std::iter::once(4));
    v.write(path)
}

/// A ParaView collection of a run's states: per `(time, file)` one time step (files named
/// relative to the `.pvd`'s folder).
pub fn write_pvd(path: &Path, states: &[(f64, &str)]) -> Result<(), IoError> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" \
         byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, file) in states {
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{file}\"/>"
        );
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    write_text_atomic(path, &s)
}
