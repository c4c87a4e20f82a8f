//! VTK output read back by VTK's own Python reader (vtkXMLPolyDataReader), an independent
//! implementation. `.ci/run` installs the `vtk` wheel; outside CI the test is skipped with a
//! message when it is missing.

mod common;

use std::process::Command;

use polars::prelude::*;

/// The test scene: 60 disks in a 0.1 m box.
fn scene_text() -> String {
    common::scene_toml("vtk", 1, 60, 0.1)
}

const CHECK: &str = r#"
import sys, vtk
def read(p):
    r = vtk.vtkXMLPolyDataReader(); r.SetFileName(p); r.Update()
    assert r.GetErrorCode() == 0, p
    return r.GetOutput()
d = read(sys.argv[1]); c = read(sys.argv[2])
n, m = int(sys.argv[3]), int(sys.argv[4])
assert d.GetNumberOfPoints() == n and d.GetNumberOfCells() == n, (d.GetNumberOfPoints(), n)
rad = d.GetPointData().GetArray("radius")
assert rad is not None and rad.GetNumberOfTuples() == n
lo, hi = rad.GetRange()
assert 0.00475 - 1e-12 <= lo and hi <= 0.00525 + 1e-12, (lo, hi)
st = d.GetPointData().GetArray("stress")
assert st is not None and st.GetNumberOfComponents() == 9 and st.GetNumberOfTuples() == n
assert d.GetPointData().GetTensors().GetName() == "stress"
for k, name in [(0, "sxx"), (4, "szz"), (1, "sxz"), (3, "szx")]:
    a = d.GetPointData().GetArray(name)
    assert a is not None and a.GetNumberOfTuples() == n, name
    assert a.GetValue(0) == st.GetComponent(0, k), name
assert d.GetPointData().GetArray("sxx").GetRange()[1] > 0
assert c.GetNumberOfCells() == m, (c.GetNumberOfCells(), m)
f = c.GetCellData().GetArray("force")
assert f is not None and f.GetNumberOfTuples() == m and f.GetRange()[0] >= 0
j = c.GetCellData().GetArray("j")
assert j.GetRange()[0] >= -3
b = read(sys.argv[5])
assert b.GetNumberOfPoints() == 4 and b.GetNumberOfLines() == 1
x0, x1, y0, y1, _, _ = b.GetBounds()
assert abs(x1 - x0 - float(sys.argv[6])) < 1e-12 and y0 == 0, b.GetBounds()
for p in sys.argv[1:3] + sys.argv[5:6]:
    assert b'format="ascii"' not in open(p, "rb").read(), p
print("ok")
"#;

fn has_vtk() -> bool {
    Command::new("python3")
        .args(["-c", "import vtk"])
        .status()
        .is_ok_and(|s| s.success())
}

/// Runs a Python check script with its arguments; it must succeed.
fn python_check(script: &str, args: &[&std::ffi::OsStr]) {
    let o = Command::new("python3")
        .args(["-c", script])
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Whether Python's vtk is there; outside CI a test without it is skipped with a message,
/// in CI it must be (`.ci/run` installs it).
fn vtk_or_skip() -> bool {
    if has_vtk() {
        return true;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "CI must have Python's vtk (.ci/run installs it)"
    );
    eprintln!("skipped: python3 -c 'import vtk' failed (pip install vtk)");
    false
}

#[test]
fn vtk_files_read_back_in_vtk() {
    if !vtk_or_skip() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("s.toml");
    std::fs::write(&scene, scene_text()).unwrap();
    let out = tmp.path().join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_mesogeo"))
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .arg("--vtk")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let contacts = ParquetReader::new(std::fs::File::open(out.join("contacts.parquet")).unwrap())
        .finish()
        .unwrap()
        .height();
    let check = |dir: &std::path::Path| {
        python_check(
            CHECK,
            &[
                dir.join("disks.vtp").as_os_str(),
                dir.join("contacts.vtp").as_os_str(),
                "60".as_ref(),
                contacts.to_string().as_ref(),
                dir.join("box.vtp").as_os_str(),
                "0.1".as_ref(),
            ],
        );
    };
    check(&out);
    // export rebuilds the same files from the Parquet tables.
    let first = std::fs::read(out.join("contacts.vtp")).unwrap();
    for f in ["disks.vtp", "contacts.vtp", "box.vtp"] {
        std::fs::remove_file(out.join(f)).unwrap();
    }
    let o = Command::new(env!("CARGO_BIN_EXE_mesogeo"))
        .arg("export")
        .arg(&out)
        .arg("--vtk")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check(&out);
    assert_eq!(std::fs::read(out.join("contacts.vtp")).unwrap(), first);
}

const CHECK_FOOTING: &str = r#"
import sys, vtk, xml.etree.ElementTree as ET, os
def read(p):
    r = vtk.vtkXMLPolyDataReader(); r.SetFileName(p); r.Update()
    assert r.GetErrorCode() == 0, p
    return r.GetOutput()
d = sys.argv[1]
f = read(os.path.join(d, "footing.vtp"))
assert f.GetNumberOfPolys() == 1 and f.GetNumberOfPoints() == 4
x0, x1, y0, y1, _, _ = f.GetBounds()
assert abs((x1 - x0) - float(sys.argv[2])) < 1e-12, f.GetBounds()
steps = [(float(e.get("timestep")), e.get("file")) for e in ET.parse(os.path.join(d, "run.pvd")).getroot().iter("DataSet")]
assert [s[1] for s in steps] == ["bed_disks.vtp", "disks.vtp"] and steps[0][0] < steps[1][0], steps
for _, name in steps:
    assert read(os.path.join(d, name)).GetNumberOfPoints() == int(sys.argv[3])
print("ok")
"#;

/// A footing run writes the footing as its own polydata and its two states (the bed, then
/// the loaded packing) as a ParaView collection.
#[test]
fn a_footing_run_writes_the_footing_and_its_states() {
    if !vtk_or_skip() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let text = common::scene_toml("vtk-footing", 5, 300, 0.2)
        + "\n[footing]\nwidth = 0.04\npressure = 3000.0\n";
    let scene = common::scene_file(tmp.path(), "s.toml", &text);
    let out = tmp.path().join("run");
    let o = common::mesogeo(&[
        "run",
        &scene,
        "--out",
        out.to_str().unwrap(),
        "--vtk",
        "--set",
        "particles.friction_angle=0.0",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    python_check(
        CHECK_FOOTING,
        &[out.as_os_str(), "0.04".as_ref(), "300".as_ref()],
    );
}
