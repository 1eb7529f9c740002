//! The arm: PUMA 560 kinematics, the VAL II serial line and its client.
