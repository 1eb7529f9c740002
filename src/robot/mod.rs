//! The arm: PUMA 560 kinematics, the VAL II serial line (dialect, client, ports) and the
//! simulated controller that serves the same dialect on a pseudo-terminal.
//!
//! Our side of the wire is the same whether a real PUMA or the simulated cell is on the other
//! end: [`client::ValClient`] speaks [`val2`] over any [`port::BytePort`].

pub mod client;
pub mod controller;
pub mod kinematics;
pub mod port;
pub mod val2;
pub mod workspace;

pub use kinematics::{
    Arm, Config, Elbow, IkError, IkSolution, JointLimits, Joints, Puma560, Wrist,
};
