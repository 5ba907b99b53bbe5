//! `boxfish export` and `boxfish import`, the real binary: the files they
//! write, their refusals, and a round trip through the command line.
//! (MuJoCo's check of the MJCF is runtime/python/tests/test_mujoco.py; the
//! equations' check of the round trip is runtime/exchange/tests.)

mod support;

use support::cli::{boxfish, stderr};

#[test]
fn a_model_goes_out_as_mjcf_and_urdf_and_comes_back_as_a_spec() {
    let d = tempfile::tempdir().unwrap();
    let o = boxfish(
        &[
            "export",
            "--model",
            "carangiform",
            "--format",
            "mjcf",
            "--out",
            "c.xml",
        ],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mjcf = std::fs::read_to_string(d.path().join("c.xml")).unwrap();
    assert!(mjcf.contains("<freejoint name=\"head\"/>"), "{mjcf}");
    assert!(mjcf.contains("qpos = [X, Y, Z, quaternion (w, x, y, z)"));
    assert_eq!(mjcf.matches("<joint name=\"theta_").count(), 3);
    let o = boxfish(
        &[
            "export",
            "--model",
            "carangiform",
            "--format",
            "urdf",
            "--set",
            "m_h=2.5",
            "--out",
            "c.urdf",
        ],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = boxfish(&["import", "c.urdf", "--out", "again.toml"], d.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let spec = std::fs::read_to_string(d.path().join("again.toml")).unwrap();
    assert!(spec.contains("name = \"again\""));
    // The --set value went out and came back.
    assert!(spec.contains("name = \"m_head\"\nvalue = 2.5\n"), "{spec}");
}

#[test]
fn what_cannot_go_out_or_come_in_is_refused_before_any_file_is_written() {
    let d = tempfile::tempdir().unwrap();
    let o = boxfish(
        &[
            "export", "--model", "boxfish", "--format", "mjcf", "--out", "b.xml",
        ],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`--set I_Lz="), "{}", stderr(&o));
    assert!(!d.path().join("b.xml").exists());
    std::fs::write(
        d.path().join("r.urdf"),
        "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<joint name=\"j\" type=\"planar\">\n<parent link=\"a\"/><child link=\"b\"/>\n</joint>\n</robot>\n",
    )
    .unwrap();
    let o = boxfish(&["import", "r.urdf", "--out", "r.toml"], d.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("r.urdf:4: joint `j` is Planar"),
        "{}",
        stderr(&o)
    );
    assert!(!d.path().join("r.toml").exists());
}
