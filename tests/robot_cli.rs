//! `knotwork puma fk|ik` and `knotwork sim-controller`, run as the built binary.

// Joint vectors are compared index by index on purpose: the index is the joint number.
#![allow(clippy::needless_range_loop)]

use knotwork::robot::client::{ClientOptions, ValClient};
use knotwork::robot::port::open_serial;
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;

fn knotwork(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_knotwork"))
        .args(args)
        .output()
        .expect("run knotwork");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn pose_of(v: &Value) -> Vec<Vec<f64>> {
    serde_json::from_value(v["pose"].clone()).expect("pose 4x4")
}

#[test]
fn fk_json_at_qz() {
    let (code, out, err) = knotwork(&["puma", "fk", "0", "0", "0", "0", "0", "0", "--json"]);
    assert_eq!(code, 0, "{err}");
    let p = pose_of(&serde_json::from_str(&out).expect("json"));
    let want = [
        [1.0, 0.0, 0.0, 0.4521],
        [0.0, 1.0, 0.0, -0.15005],
        [0.0, 0.0, 1.0, 1.1036],
        [0.0, 0.0, 0.0, 1.0],
    ];
    for r in 0..4 {
        for c in 0..4 {
            assert!(
                (p[r][c] - want[r][c]).abs() < 1e-12,
                "[{r}][{c}] = {}",
                p[r][c]
            );
        }
    }
}

#[test]
fn fk_takes_negative_angles_and_degrees() {
    let (code, out, err) = knotwork(&[
        "puma", "fk", "0", "0", "-90", "0", "0", "0", "--deg", "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let p = pose_of(&serde_json::from_str(&out).expect("json"));
    // qs: stretched along x, approach along +x.
    assert!((p[0][3] - 0.8636).abs() < 1e-12);
    assert!((p[2][3] - 0.6515).abs() < 1e-12);
    assert!((p[0][2] - 1.0).abs() < 1e-12);
    let (code, out, _) = knotwork(&["puma", "fk", "-0.5", "0", "0", "0", "0", "0", "--json"]);
    assert_eq!(code, 0);
    let p = pose_of(&serde_json::from_str(&out).expect("json"));
    let (s, c) = (-0.5f64).sin_cos();
    assert!((p[0][3] - (0.4521 * c + 0.15005 * s)).abs() < 1e-12);
}

#[test]
fn fk_needs_six_angles() {
    let (code, _, err) = knotwork(&["puma", "fk", "0", "0", "0", "--json"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn ik_of_fk_lists_all_configurations() {
    let (_, pose, _) = knotwork(&[
        "puma", "fk", "0", "45", "-180", "0", "45", "0", "--deg", "--json",
    ]);
    let dir = tempfile::tempdir().expect("tmp");
    let path = dir.path().join("pose.json");
    std::fs::write(&path, pose).expect("write");
    let (code, out, err) = knotwork(&[
        "puma",
        "ik",
        "--pose",
        path.to_str().expect("utf8"),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).expect("json");
    let sols = v["solutions"].as_array().expect("array");
    assert_eq!(sols.len(), 8);
    assert_eq!(sols[0]["config"], "righty-above-noflip");
    assert_eq!(sols[0]["within_limits"], true);
    let q: Vec<f64> = serde_json::from_value(sols[0]["joints"].clone()).expect("joints");
    let want = [0.0, 45.0, -180.0, 0.0, 45.0, 0.0];
    for i in 0..6 {
        assert!((q[i].to_degrees() - want[i]).abs() < 1e-9, "{q:?}");
    }
    // Joint 4 at 180° is beyond its 170° limit.
    assert_eq!(sols[1]["config"], "righty-above-flip");
    assert_eq!(sols[1]["within_limits"], false);
    let names: Vec<&str> = sols
        .iter()
        .map(|s| s["config"].as_str().unwrap_or(""))
        .collect();
    assert_eq!(names[7], "lefty-below-flip");
}

#[test]
fn ik_out_of_reach_and_bad_files() {
    let dir = tempfile::tempdir().expect("tmp");
    let far = dir.path().join("far.json");
    std::fs::write(
        &far,
        r#"{"pose":[[1,0,0,3],[0,1,0,0],[0,0,1,0.6],[0,0,0,1]]}"#,
    )
    .expect("write");
    let (code, out, _) = knotwork(&["puma", "ik", "--pose", far.to_str().expect("p"), "--json"]);
    assert_eq!(code, 0);
    let v: Value = serde_json::from_str(&out).expect("json");
    assert_eq!(v["solutions"].as_array().map(Vec::len), Some(0));

    let skew = dir.path().join("skew.json");
    std::fs::write(
        &skew,
        r#"{"pose":[[2,0,0,0.5],[0,1,0,0],[0,0,1,0.6],[0,0,0,1]]}"#,
    )
    .expect("write");
    let (code, _, err) = knotwork(&["puma", "ik", "--pose", skew.to_str().expect("p")]);
    assert_eq!(code, 1);
    assert!(err.contains("not a rotation"), "{err}");

    let short = dir.path().join("short.json");
    std::fs::write(&short, r#"{"pose":[[1,0,0]]}"#).expect("write");
    let (code, _, err) = knotwork(&["puma", "ik", "--pose", short.to_str().expect("p")]);
    assert_eq!(code, 1, "{err}");

    let (code, _, _) = knotwork(&["puma", "ik", "--pose", "/nonexistent/pose.json"]);
    assert_eq!(code, 2);
}

#[test]
fn sim_controller_serves_its_pty_until_stdin_closes() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_knotwork"))
        .arg("sim-controller")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn");
    let stdout = child.stdout.take().expect("stdout");
    let mut line = String::new();
    BufReader::new(stdout).read_line(&mut line).expect("path");
    let path = line.trim().to_string();
    assert!(path.starts_with("/dev/pts/"), "{path}");
    let port = open_serial(&path, 9600).expect("open");
    let mut client = ValClient::new(
        port,
        ClientOptions {
            reply_timeout: Duration::from_secs(2),
            motion_timeout: Duration::from_secs(10),
        },
    );
    client.sync().expect("sync");
    client
        .move_joints(&[0.2, 0.5, -2.5, 0.0, 0.5, 0.0])
        .expect("move");
    let w = client.where_is().expect("where");
    assert!((w.joints_deg[0] - 0.2f64.to_degrees()).abs() < 0.006);
    drop(client);
    drop(child.stdin.take());
    let status = child.wait().expect("wait");
    assert!(status.success());
}
