//! PUMA 560 kinematics: the standard Denavit–Hartenberg model of Corke's Robotics Toolbox
//! `Puma560` (Paul's link twists, so the zero pose is a righty arm), forward kinematics, and the
//! closed-form inverse with all eight configurations.
//!
//! Frames: DH frame 0 is the robot base (z up along joint 1, at floor level of the model, d1 below
//! the shoulder); DH frame 6 is the flange, z6 the approach direction. [`Puma560::base`] places
//! frame 0 in the table frame and [`Puma560::tool`] places the tool point (between the finger
//! tips) in frame 6, so `fk` answers in the table frame, which is what the planner and the
//! preview need. Metres and radians throughout.
//!
//! Configurations are defined geometrically (the same words a VAL controller uses):
//! * **righty / lefty** — the wrist centre lies in front of / behind the shoulder along the arm
//!   plane's horizontal axis x1, i.e. the signed reach `r = a2 cos θ2 + a3 cos θ23 − d4 sin θ23`
//!   is ≥ 0 / < 0;
//! * **above / below** — the elbow (joint 3 axis) lies above / below the line from the shoulder
//!   (joint 2 axis) to the wrist centre;
//! * **noflip / flip** — joint 5 is ≥ 0 / < 0.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};
use std::fmt;
use std::str::FromStr;

/// Six joint angles (rad), joint 1 first, in the DH convention of this module.
pub type Joints = [f64; 6];

/// Link offset d1 (m): base to shoulder height.
pub const D1: f64 = 0.6718;
/// Upper arm length a2 (m).
pub const A2: f64 = 0.4318;
/// Shoulder offset d3 (m).
pub const D3: f64 = 0.15005;
/// Elbow offset a3 (m).
pub const A3: f64 = 0.0203;
/// Forearm length d4 (m).
pub const D4: f64 = 0.4318;

/// DH rows `(d, a, alpha)` for joints 1–6 (θ is the joint variable, no offsets).
pub const DH: [(f64, f64, f64); 6] = [
    (D1, 0.0, PI / 2.0),
    (0.0, A2, 0.0),
    (D3, A3, -PI / 2.0),
    (D4, 0.0, PI / 2.0),
    (0.0, 0.0, -PI / 2.0),
    (0.0, 0.0, 0.0),
];

/// The toolbox's named poses (rad).
pub const QZ: Joints = [0.0; 6];
/// Ready: arm straight up (what VAL's `READY` moves to).
pub const QR: Joints = [0.0, PI / 2.0, -PI / 2.0, 0.0, 0.0, 0.0];
/// Stretched out along x.
pub const QS: Joints = [0.0, 0.0, -PI / 2.0, 0.0, 0.0, 0.0];
/// Nominal, away from singularities.
pub const QN: Joints = [0.0, PI / 4.0, -PI, 0.0, PI / 4.0, 0.0];

/// Slack allowed on a joint limit so round-off on a pose at the limit is not refused (rad).
const LIMIT_SLACK: f64 = 1e-9;

/// `q` with each joint moved by whole turns to lie within π of `reference` — the continuous
/// branch when following a path sample by sample (check the limits afterwards: the continuous
/// branch may cross a limit that a 2π jump would dodge, and the arm cannot jump).
pub fn unwrap_toward(q: &Joints, reference: &Joints) -> Joints {
    std::array::from_fn(|i| reference[i] + wrap(q[i] - reference[i]))
}

/// Shoulder: which side of the shoulder the wrist centre lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Arm {
    Righty,
    Lefty,
}

/// Elbow above or below the shoulder–wrist line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Elbow {
    Above,
    Below,
}

/// Wrist: sign of joint 5.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Wrist {
    NoFlip,
    Flip,
}

/// One of the eight arm configurations, named like `righty-above-noflip`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Config {
    pub arm: Arm,
    pub elbow: Elbow,
    pub wrist: Wrist,
}

impl Config {
    /// VAL's power-on configuration.
    pub const DEFAULT: Config = Config {
        arm: Arm::Righty,
        elbow: Elbow::Above,
        wrist: Wrist::NoFlip,
    };

    /// All eight, in the order `ik` reports them (righty before lefty, above before below,
    /// noflip before flip).
    pub fn all() -> [Config; 8] {
        let mut out = [Config::DEFAULT; 8];
        let mut i = 0;
        for arm in [Arm::Righty, Arm::Lefty] {
            for elbow in [Elbow::Above, Elbow::Below] {
                for wrist in [Wrist::NoFlip, Wrist::Flip] {
                    out[i] = Config { arm, elbow, wrist };
                    i += 1;
                }
            }
        }
        out
    }
}

impl Default for Config {
    fn default() -> Self {
        Config::DEFAULT
    }
}

impl fmt::Display for Config {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let arm = match self.arm {
            Arm::Righty => "righty",
            Arm::Lefty => "lefty",
        };
        let elbow = match self.elbow {
            Elbow::Above => "above",
            Elbow::Below => "below",
        };
        let wrist = match self.wrist {
            Wrist::NoFlip => "noflip",
            Wrist::Flip => "flip",
        };
        write!(f, "{arm}-{elbow}-{wrist}")
    }
}

impl FromStr for Config {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Config::all()
            .into_iter()
            .find(|c| c.to_string().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| format!("unknown configuration `{s}` (e.g. righty-above-noflip)"))
    }
}

/// Joint limits (rad), inclusive.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    pub lower: Joints,
    pub upper: Joints,
}

impl JointLimits {
    /// The PUMA 560 limits of design.md (deg): ±160, −45…225, −225…45, −110…170, ±100, ±266.
    pub fn puma560() -> JointLimits {
        let lo = [-160.0, -45.0, -225.0, -110.0, -100.0, -266.0];
        let hi = [160.0, 225.0, 45.0, 170.0, 100.0, 266.0];
        JointLimits {
            lower: lo.map(f64::to_radians),
            upper: hi.map(f64::to_radians),
        }
    }

    /// Whether joint `i` (0-based) at `theta` is within its limits.
    pub fn joint_ok(&self, i: usize, theta: f64) -> bool {
        theta >= self.lower[i] - LIMIT_SLACK && theta <= self.upper[i] + LIMIT_SLACK
    }

    /// The first joint (0-based) outside its limits, if any.
    pub fn first_violation(&self, q: &Joints) -> Option<usize> {
        (0..6).find(|&i| !self.joint_ok(i, q[i]))
    }

    /// Whether every joint is within its limits.
    pub fn contains(&self, q: &Joints) -> bool {
        self.first_violation(q).is_none()
    }
}

impl Default for JointLimits {
    fn default() -> Self {
        JointLimits::puma560()
    }
}

/// One inverse-kinematics answer.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IkSolution {
    pub config: Config,
    /// Joint angles (rad); each joint uses the representation (θ + 2πk) that lies within its
    /// limits when there is one, preferring the one nearest the reference joints.
    pub joints: Joints,
    pub within_limits: bool,
}

/// Why a pose has no solution in a configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum IkError {
    /// The wrist centre is inside the shoulder-offset cylinder (|p_xy| < d3) or beyond the
    /// arm's reach: no configuration reaches it.
    #[error("pose out of reach")]
    OutOfReach,
}

/// The arm: the DH model placed in the table frame, with a tool and joint limits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Puma560 {
    /// Pose of DH frame 0 in the table frame.
    pub base: Isometry3<f64>,
    /// Pose of the tool point in DH frame 6 (the flange).
    pub tool: Isometry3<f64>,
    pub limits: JointLimits,
}

impl Default for Puma560 {
    fn default() -> Self {
        Puma560::bare()
    }
}

/// The transform of one standard DH link: Rz(θ) Tz(d) Tx(a) Rx(α).
fn dh_link(theta: f64, d: f64, a: f64, alpha: f64) -> Isometry3<f64> {
    let (s, c) = theta.sin_cos();
    let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha);
    Isometry3::from_parts(Translation3::new(a * c, a * s, d), rot)
}

/// Wraps to (−π, π].
fn wrap(a: f64) -> f64 {
    crate::geometry::wrap_angle(a)
}

impl Puma560 {
    /// The bare DH model: base at the origin, no tool, PUMA limits.
    pub fn bare() -> Puma560 {
        Puma560 {
            base: Isometry3::identity(),
            tool: Isometry3::identity(),
            limits: JointLimits::puma560(),
        }
    }

    /// Pose of DH frame 6 in DH frame 0.
    pub fn fk_flange(q: &Joints) -> Isometry3<f64> {
        let mut t = Isometry3::identity();
        for (i, &(d, a, alpha)) in DH.iter().enumerate() {
            t *= dh_link(q[i], d, a, alpha);
        }
        t
    }

    /// Tool pose in the table frame.
    pub fn fk(&self, q: &Joints) -> Isometry3<f64> {
        self.base * Puma560::fk_flange(q) * self.tool
    }

    /// Origins of DH frames 0..=6 and the tool point, in the table frame — for drawing the arm.
    pub fn link_points(&self, q: &Joints) -> [Point3<f64>; 8] {
        let mut out = [Point3::origin(); 8];
        let mut t = self.base;
        out[0] = t * Point3::origin();
        for (i, &(d, a, alpha)) in DH.iter().enumerate() {
            t *= dh_link(q[i], d, a, alpha);
            out[i + 1] = t * Point3::origin();
        }
        out[7] = (t * self.tool) * Point3::origin();
        out
    }

    /// Tool points (table frame) along the joint-interpolated path `from → to`, `n + 1` points
    /// evenly spaced in the path parameter — what a controller's MOVE sweeps, for previews and
    /// clearance checks.
    pub fn joint_path_points(&self, from: &Joints, to: &Joints, n: usize) -> Vec<Point3<f64>> {
        let n = n.max(1);
        (0..=n)
            .map(|k| {
                let s = k as f64 / n as f64;
                let q: Joints = std::array::from_fn(|i| from[i] + s * (to[i] - from[i]));
                self.fk(&q) * Point3::origin()
            })
            .collect()
    }

    /// The flange pose in DH frame 0 that puts the tool at `pose` (table frame).
    pub fn flange_target(&self, pose: &Isometry3<f64>) -> Isometry3<f64> {
        self.base.inverse() * pose * self.tool.inverse()
    }

    /// The configuration a joint vector is in (see the module docs).
    pub fn config_of(q: &Joints) -> Config {
        let q23 = q[1] + q[2];
        let r = A2 * q[1].cos() + A3 * q23.cos() - D4 * q23.sin();
        let arm = if r >= 0.0 { Arm::Righty } else { Arm::Lefty };
        // Relative forearm angle γ = θ3 + β, β the forearm's own angle in frame 2.
        let gamma = q[2] + D4.atan2(A3);
        let righty = arm == Arm::Righty;
        let above = (gamma.sin() < 0.0) == righty;
        Config {
            arm,
            elbow: if above { Elbow::Above } else { Elbow::Below },
            wrist: if q[4] >= 0.0 {
                Wrist::NoFlip
            } else {
                Wrist::Flip
            },
        }
    }

    /// All solutions for a tool pose (table frame): one per configuration that reaches it,
    /// in [`Config::all`] order, each marked within or outside the limits. Empty when the pose is
    /// out of reach for every configuration.
    pub fn ik(&self, pose: &Isometry3<f64>) -> Vec<IkSolution> {
        let target = self.flange_target(pose);
        Config::all()
            .into_iter()
            .filter_map(|c| self.solve_flange(&target, c, None).ok())
            .collect()
    }

    /// The solution in one configuration. Joint 6 (whose range exceeds a turn) and a wrist
    /// singularity (joint 5 ≈ 0, where only θ4 + θ6 is fixed) are resolved toward `near`, so a
    /// controller moving from `near` takes the short way.
    pub fn ik_config(
        &self,
        pose: &Isometry3<f64>,
        config: Config,
        near: Option<&Joints>,
    ) -> Result<IkSolution, IkError> {
        let target = self.flange_target(pose);
        self.solve_flange(&target, config, near)
    }

    /// Closed-form IK for a flange pose in DH frame 0.
    fn solve_flange(
        &self,
        t: &Isometry3<f64>,
        config: Config,
        near: Option<&Joints>,
    ) -> Result<IkSolution, IkError> {
        let reference = near.copied().unwrap_or([0.0; 6]);
        // Wrist centre = flange origin (d5 = d6 = 0).
        let p = t.translation.vector;
        let rho2 = p.x * p.x + p.y * p.y;
        let h2 = rho2 - D3 * D3;
        if h2 < -1e-12 {
            return Err(IkError::OutOfReach);
        }
        let h = h2.max(0.0).sqrt();
        let r = match config.arm {
            Arm::Righty => h,
            Arm::Lefty => -h,
        };
        // p_xy = (r − i d3) e^{iθ1}
        let q1 = p.y.atan2(p.x) - (-D3).atan2(r);

        // Planar two-link problem in the arm plane: shoulder at (0, d1).
        let z = p.z - D1;
        let l3 = A3.hypot(D4);
        let beta = D4.atan2(A3);
        let dd = (r * r + z * z - A2 * A2 - l3 * l3) / (2.0 * A2 * l3);
        if dd.abs() > 1.0 + 1e-12 {
            return Err(IkError::OutOfReach);
        }
        let dd = dd.clamp(-1.0, 1.0);
        let above = config.elbow == Elbow::Above;
        let righty = config.arm == Arm::Righty;
        // Above with righty ⇔ sin γ < 0 (see config_of).
        let sign = if above == righty { -1.0 } else { 1.0 };
        let gamma = sign * (1.0 - dd * dd).max(0.0).sqrt().atan2(dd);
        let q3 = gamma - beta;
        let q2 = z.atan2(r) - (l3 * gamma.sin()).atan2(A2 + l3 * gamma.cos());

        // Wrist: R36 = R03ᵀ R06 = Rz(θ4) Ry(−θ5) Rz(θ6).
        let mut t03 = Isometry3::identity();
        for (i, &qi) in [q1, q2, q3].iter().enumerate() {
            let (d, a, alpha) = DH[i];
            t03 *= dh_link(qi, d, a, alpha);
        }
        let m = (t03.rotation.inverse() * t.rotation).to_rotation_matrix();
        let m = m.matrix();
        let s5 = m[(0, 2)].hypot(m[(1, 2)]);
        let (q4, q5, q6);
        if s5 < 1e-12 {
            // Wrist singular: only θ4 ± θ6 is determined; keep θ4 where it was.
            q5 = if m[(2, 2)] > 0.0 { 0.0 } else { PI };
            q4 = reference[3];
            let total = m[(1, 0)].atan2(m[(0, 0)]);
            q6 = if q5 == 0.0 {
                total - q4
            } else {
                q4 + PI - total
            };
        } else {
            let sigma = match config.wrist {
                Wrist::NoFlip => 1.0,
                Wrist::Flip => -1.0,
            };
            q5 = sigma * s5.atan2(m[(2, 2)]);
            q4 = (-sigma * m[(1, 2)]).atan2(-sigma * m[(0, 2)]);
            q6 = (-sigma * m[(2, 1)]).atan2(sigma * m[(2, 0)]);
        }

        let raw = [q1, q2, q3, q4, q5, q6];
        let mut joints = [0.0; 6];
        let mut within = true;
        for i in 0..6 {
            let (v, ok) = self.representation(i, raw[i], reference[i]);
            joints[i] = v;
            within &= ok;
        }
        Ok(IkSolution {
            config,
            joints,
            within_limits: within,
        })
    }

    /// Picks θ + 2πk for joint `i`: within limits if possible, nearest `near` among those.
    fn representation(&self, i: usize, theta: f64, near: f64) -> (f64, bool) {
        let base = wrap(theta);
        let mut best: Option<f64> = None;
        for k in -2..=2 {
            let v = base + k as f64 * TAU;
            if self.limits.joint_ok(i, v)
                && best.is_none_or(|b| (v - near).abs() < (b - near).abs())
            {
                best = Some(v);
            }
        }
        match best {
            Some(v) => (v, true),
            None => (base, false),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qz_matches_the_toolbox_with_d1() {
        // Corke's fkine(qz) with d1 = 0 is [I | (0.4521, -0.15005, 0.4318)]; ours adds d1.
        let t = Puma560::fk_flange(&QZ);
        let p = t.translation.vector;
        assert!((p - Vector3::new(0.4521, -0.15005, 0.4318 + D1)).norm() < 1e-12);
        assert!(t.rotation.angle() < 1e-12);
    }

    #[test]
    fn config_names_round_trip() {
        for c in Config::all() {
            assert_eq!(c.to_string().parse::<Config>(), Ok(c));
        }
        assert_eq!(Config::DEFAULT.to_string(), "righty-above-noflip");
    }
}
