//! `knotwork puma fk J1..J6 [--deg] [--json]` and `knotwork puma ik --pose POSE.json [--json]`,
//! on the bare DH model (base at the origin, no tool): the pose of DH frame 6, metres, radians.
//! Formats in docs/formats.md.

use super::{CliError, print_json};
use crate::robot::{Joints, Puma560};
use nalgebra::{Isometry3, Matrix4, Rotation3, Translation3, UnitQuaternion};
use serde_json::json;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct PumaArgs {
    #[command(subcommand)]
    pub command: PumaCommand,
}

#[derive(clap::Subcommand, Debug)]
pub enum PumaCommand {
    /// Forward kinematics: the pose of DH frame 6 for six joint angles.
    #[command(allow_negative_numbers = true)]
    Fk {
        /// Six joint angles, joint 1 first (radians, or degrees with --deg).
        #[arg(num_args = 6, required = true, value_name = "J")]
        joints: Vec<f64>,
        /// The angles are in degrees.
        #[arg(long)]
        deg: bool,
        /// Print `{"pose": [[4x4 row-major]]}`.
        #[arg(long)]
        json: bool,
    },
    /// Inverse kinematics: all configurations reaching a pose of DH frame 6.
    Ik {
        /// JSON file `{"pose": [[4x4 row-major]]}` (metres), as `fk --json` prints.
        #[arg(long)]
        pose: PathBuf,
        /// Print `{"solutions": [...]}`.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(a: PumaArgs) -> Result<(), CliError> {
    match a.command {
        PumaCommand::Fk { joints, deg, json } => fk(&joints, deg, json),
        PumaCommand::Ik { pose, json } => ik(&pose, json),
    }
}

fn rows(m: &Matrix4<f64>) -> Vec<Vec<f64>> {
    (0..4)
        .map(|r| (0..4).map(|c| m[(r, c)]).collect())
        .collect()
}

fn fk(joints: &[f64], deg: bool, json: bool) -> Result<(), CliError> {
    let q: Joints = <[f64; 6]>::try_from(joints)
        .map_err(|_| CliError::rejected("fk needs exactly six joint angles"))?;
    if q.iter().any(|v| !v.is_finite()) {
        return Err(CliError::rejected("joint angles must be finite numbers"));
    }
    let q = if deg { q.map(f64::to_radians) } else { q };
    let m = Puma560::fk_flange(&q).to_homogeneous();
    if json {
        print_json(&json!({ "pose": rows(&m) }));
    } else {
        for r in rows(&m) {
            println!(
                "{}",
                r.iter().map(|v| format!("{v:>10.6}")).collect::<String>()
            );
        }
    }
    Ok(())
}

/// Reads `{"pose": [[4x4]]}` and checks the rotation part is a rotation.
fn read_pose(path: &PathBuf) -> Result<Isometry3<f64>, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::io(format!("{}: {e}", path.display())))?;
    let bad = |why: String| CliError::rejected(format!("{}: {why}", path.display()));
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.get("pose").cloned().unwrap_or_default())
        .map_err(|_| bad("expected {\"pose\": [[4x4 numbers]]}".into()))?;
    if rows.len() != 4 || rows.iter().any(|r| r.len() != 4) {
        return Err(bad("pose must be 4 rows of 4 numbers".into()));
    }
    let m = Matrix4::from_fn(|r, c| rows[r][c]);
    if m.iter().any(|v| !v.is_finite()) {
        return Err(bad("pose has a non-finite number".into()));
    }
    let r = m.fixed_view::<3, 3>(0, 0).into_owned();
    let ortho = (r.transpose() * r - nalgebra::Matrix3::identity())
        .abs()
        .max();
    if ortho > 1e-6 || r.determinant() < 0.0 {
        return Err(bad(format!(
            "the upper-left 3x3 is not a rotation (|RᵀR − I| = {ortho:.2e})"
        )));
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        rot,
    ))
}

fn ik(path: &PathBuf, json: bool) -> Result<(), CliError> {
    let pose = read_pose(path)?;
    let sols = Puma560::bare().ik(&pose);
    if json {
        let list: Vec<_> = sols
            .iter()
            .map(|s| {
                json!({
                    "config": s.config.to_string(),
                    "joints": s.joints,
                    "within_limits": s.within_limits,
                })
            })
            .collect();
        print_json(&json!({ "solutions": list }));
    } else if sols.is_empty() {
        println!("out of reach");
    } else {
        for s in &sols {
            let deg: Vec<String> = s
                .joints
                .iter()
                .map(|v| format!("{:>9.3}", v.to_degrees()))
                .collect();
            println!(
                "{:<20} {} deg{}",
                s.config.to_string(),
                deg.join(""),
                if s.within_limits {
                    ""
                } else {
                    "  (outside limits)"
                }
            );
        }
    }
    Ok(())
}
