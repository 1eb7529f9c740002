//! The VAL II dialect byte for byte: every command we send, every reply kind we parse, and the
//! simulated controller's answers.

use knotwork::robot::controller::{ControllerOptions, NullCell, SimController};
use knotwork::robot::kinematics::QR;
use knotwork::robot::val2::{
    ConfigFlag, ControllerError, Hand, Reply, ReplyError, Trans, ValCommand, WhereReport, num,
    parse_reply, reply_complete,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

fn trans(x: f64, y: f64, z: f64, o: f64, a: f64, t: f64) -> Trans {
    Trans { x, y, z, o, a, t }
}

#[test]
fn numbers_have_two_decimals_and_no_negative_zero() {
    assert_eq!(num(452.1), "452.10");
    assert_eq!(num(-150.05), "-150.05");
    assert_eq!(num(-0.004), "0.00");
    assert_eq!(num(0.0), "0.00");
    assert_eq!(num(1.0e4), "10000.00");
    assert_eq!(num(-0.006), "-0.01");
}

#[test]
fn every_command_byte_for_byte() {
    let cases: Vec<(ValCommand, &[u8])> = vec![
        (ValCommand::Speed(50), b"SPEED 50\r"),
        (ValCommand::Speed(100), b"SPEED 100\r"),
        (
            ValCommand::Move(trans(452.1, -150.05, 1103.6, 0.0, 90.0, -0.0)),
            b"DO MOVE TRANS(452.10,-150.05,1103.60,0.00,90.00,0.00)\r",
        ),
        (
            ValCommand::MoveStraight(trans(500.0, -0.004, 20.25, -90.0, 180.0, 45.5)),
            b"DO MOVES TRANS(500.00,0.00,20.25,-90.00,180.00,45.50)\r",
        ),
        (
            ValCommand::MoveJoints([0.0, PI / 2.0, -PI / 2.0, 0.0, PI / 4.0, -PI]),
            b"DO MOVE #PPOINT(0.00,90.00,-90.00,0.00,45.00,-180.00)\r",
        ),
        (ValCommand::OpenI, b"DO OPENI\r"),
        (ValCommand::CloseI, b"DO CLOSEI\r"),
        (ValCommand::Ready, b"DO READY\r"),
        (ValCommand::Where, b"WHERE\r"),
        (ValCommand::Configure(ConfigFlag::Righty), b"RIGHTY\r"),
        (ValCommand::Configure(ConfigFlag::Lefty), b"LEFTY\r"),
        (ValCommand::Configure(ConfigFlag::Above), b"ABOVE\r"),
        (ValCommand::Configure(ConfigFlag::Below), b"BELOW\r"),
        (ValCommand::Configure(ConfigFlag::Flip), b"FLIP\r"),
        (ValCommand::Configure(ConfigFlag::NoFlip), b"NOFLIP\r"),
    ];
    for (cmd, bytes) in cases {
        assert_eq!(cmd.to_bytes(), bytes, "{}", String::from_utf8_lossy(bytes));
        // And the controller reads each line back as the same command.
        let line = std::str::from_utf8(&bytes[..bytes.len() - 1]).expect("ascii");
        let back = ValCommand::parse(line).expect("parses").expect("not empty");
        assert_eq!(back.line(), line);
    }
}

#[test]
fn controller_parsing_is_lenient_but_checks_arguments() {
    assert_eq!(
        ValCommand::parse("do move trans( 1, 2 ,3,4,5,6 )"),
        Ok(Some(ValCommand::Move(trans(1.0, 2.0, 3.0, 4.0, 5.0, 6.0))))
    );
    assert_eq!(
        ValCommand::parse("DO RIGHTY"),
        Ok(Some(ValCommand::Configure(ConfigFlag::Righty)))
    );
    assert_eq!(ValCommand::parse("   "), Ok(None));
    assert_eq!(
        ValCommand::parse("SPEED 0"),
        Err(ControllerError::InvalidArgument)
    );
    assert_eq!(
        ValCommand::parse("SPEED 101"),
        Err(ControllerError::InvalidArgument)
    );
    assert_eq!(
        ValCommand::parse("DO MOVE TRANS(1,2,3)"),
        Err(ControllerError::InvalidArgument)
    );
    assert_eq!(
        ValCommand::parse("DO MOVE TRANS(1,2,3,4,5,x)"),
        Err(ControllerError::InvalidArgument)
    );
    assert_eq!(
        ValCommand::parse("DO MOVES #PPOINT(1,2,3,4,5,6)"),
        Err(ControllerError::InvalidArgument)
    );
    assert_eq!(
        ValCommand::parse("WHERE NOW"),
        Err(ControllerError::InvalidArgument)
    );
    assert_eq!(
        ValCommand::parse("EXECUTE KNOT"),
        Err(ControllerError::UnknownCommand)
    );
}

#[test]
fn trans_round_trips_poses_including_straight_down() {
    let poses = [
        Isometry3::from_parts(
            Translation3::new(0.45, -0.15, 0.2),
            UnitQuaternion::from_euler_angles(0.3, -0.8, 1.9),
        ),
        // Approach straight down, the usual grasp: a = 180 and the yaw goes into t.
        Isometry3::from_parts(
            Translation3::new(0.5, 0.1, 0.05),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.6)
                * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), PI),
        ),
        Isometry3::from_parts(
            Translation3::new(0.0, 0.6, 0.9),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -2.0),
        ),
    ];
    for p in poses {
        let t = Trans::from_pose(&p);
        let back = t.to_pose();
        assert!((back.translation.vector - p.translation.vector).norm() < 1e-12);
        assert!(back.rotation.angle_to(&p.rotation) < 1e-9, "{t:?}");
        assert!((0.0..=180.0).contains(&t.a));
        // Rounded to the line's two decimals, still within 0.01 mm and 0.02°.
        let line = ValCommand::Move(t).line();
        let Ok(Some(ValCommand::Move(r))) = ValCommand::parse(&line) else {
            panic!("{line}")
        };
        let q = r.to_pose();
        assert!((q.translation.vector - p.translation.vector).norm() < 1e-5);
        assert!(q.rotation.angle_to(&p.rotation) < 0.02f64.to_radians());
    }
    let down = Trans::from_pose(&poses[1]);
    assert_eq!((num(down.o), num(down.a)), ("0.00".into(), "180.00".into()));
    // R = Rz(0.6)·Ry(π) = Ry(π)·Rz(−0.6): t = −0.6 rad.
    assert!((down.t - (-0.6f64).to_degrees()).abs() < 1e-9);
}

const WHERE_AT_READY: &str = "WHERE\r\n\
\x20        X         Y         Z         O         A         T\r\n\
\x20    20.30   -150.05   1535.40      0.00      0.00      0.00\r\n\
\x20       J1        J2        J3        J4        J5        J6\r\n\
\x20     0.00     90.00    -90.00      0.00      0.00      0.00\r\n\
HAND OPEN\r\n.";

#[test]
fn controller_where_at_ready_byte_for_byte() {
    let mut c = SimController::new(NullCell, ControllerOptions::default());
    assert_eq!(c.joints(), QR);
    let out = c.handle_line("WHERE");
    assert_eq!(String::from_utf8_lossy(&out), WHERE_AT_READY);
}

#[test]
fn controller_answers_byte_for_byte() {
    let mut c = SimController::new(NullCell, ControllerOptions::default());
    let mut say = |l: &str| String::from_utf8_lossy(&c.handle_line(l)).into_owned();
    assert_eq!(say("SPEED 50"), "SPEED 50\r\n.");
    assert_eq!(say(""), "\r\n.");
    assert_eq!(say("LEFTY"), "LEFTY\r\n.");
    assert_eq!(say("RIGHTY"), "RIGHTY\r\n.");
    assert_eq!(say("DO CLOSEI"), "DO CLOSEI\r\n.");
    assert_eq!(
        say("DO MOVE TRANS(3000.00,0.00,500.00,0.00,90.00,0.00)"),
        "DO MOVE TRANS(3000.00,0.00,500.00,0.00,90.00,0.00)\r\n*Location out of range*\r\n."
    );
    assert_eq!(
        say("DO MOVE #PPOINT(170.00,0.00,0.00,0.00,0.00,0.00)"),
        "DO MOVE #PPOINT(170.00,0.00,0.00,0.00,0.00,0.00)\r\n*Joint 1 limit stop*\r\n."
    );
    assert_eq!(say("SPEED 0"), "SPEED 0\r\n*Invalid argument*\r\n.");
    assert_eq!(say("JUMP"), "JUMP\r\n*Unknown command*\r\n.");
    assert_eq!(say("DO READY"), "DO READY\r\n.");
    let w = say("WHERE");
    assert!(w.ends_with("HAND CLOSED\r\n."), "{w}");
}

#[test]
fn reply_done() {
    assert!(reply_complete("SPEED 50\r\n."));
    assert_eq!(
        parse_reply(&ValCommand::Speed(50), "SPEED 50\r\n."),
        Ok(Ok(Reply::Done))
    );
    // A bare LF is tolerated.
    assert_eq!(
        parse_reply(&ValCommand::OpenI, "DO OPENI\n."),
        Ok(Ok(Reply::Done))
    );
}

#[test]
fn reply_prompt_missing() {
    assert!(!reply_complete("SPEED 50\r\n"));
    assert!(!reply_complete("WHERE\r\n     20.30"));
    assert_eq!(
        parse_reply(&ValCommand::Speed(50), "SPEED 50\r\n"),
        Err(ReplyError::MissingPrompt)
    );
}

#[test]
fn reply_echo_mismatch() {
    assert_eq!(
        parse_reply(&ValCommand::Speed(50), "SPEED 5\r\n."),
        Err(ReplyError::EchoMismatch {
            expected: "SPEED 50".into(),
            got: "SPEED 5".into()
        })
    );
}

#[test]
fn reply_errors_are_typed() {
    let cmd = ValCommand::Move(trans(3000.0, 0.0, 500.0, 0.0, 90.0, 0.0));
    let head = format!("{}\r\n", cmd.line());
    let cases = [
        (
            "*Location out of range*",
            ControllerError::LocationOutOfRange,
        ),
        ("*Joint 4 limit stop*", ControllerError::JointLimit(4)),
        (
            "*Straight-line motion can't alter configuration*",
            ControllerError::StraightLineConfig,
        ),
        ("*Invalid argument*", ControllerError::InvalidArgument),
        ("*Unknown command*", ControllerError::UnknownCommand),
        (
            "*Arm power off*",
            ControllerError::Other("Arm power off".into()),
        ),
    ];
    for (line, err) in cases {
        let raw = format!("{head}{line}\r\n.");
        assert_eq!(parse_reply(&cmd, &raw), Ok(Err(err.clone())), "{line}");
        assert_eq!(err.line(), line);
    }
}

#[test]
fn reply_where_is_parsed() {
    let Ok(Ok(Reply::Where(w))) = parse_reply(&ValCommand::Where, WHERE_AT_READY) else {
        panic!("not a WHERE report")
    };
    assert_eq!(
        w,
        WhereReport {
            location: trans(20.3, -150.05, 1535.4, 0.0, 0.0, 0.0),
            joints_deg: [0.0, 90.0, -90.0, 0.0, 0.0, 0.0],
            hand: Hand::Open,
        }
    );
    // Formatting the parsed report gives the same lines back.
    let lines: Vec<String> = WHERE_AT_READY
        .trim_end_matches('.')
        .split("\r\n")
        .skip(1)
        .take(5)
        .map(String::from)
        .collect();
    assert_eq!(w.lines().to_vec(), lines);
    // Spacing is free when parsing.
    let loose = "WHERE\r\nX Y Z O A T\r\n1 2 3 4 5 6\r\nJ1 J2 J3 J4 J5 J6\r\n-1 -2 -3 -4 -5 -6\r\nHAND CLOSED\r\n.";
    let Ok(Ok(Reply::Where(w))) = parse_reply(&ValCommand::Where, loose) else {
        panic!("loose WHERE")
    };
    assert_eq!(w.joints_deg, [-1.0, -2.0, -3.0, -4.0, -5.0, -6.0]);
    assert_eq!(w.hand, Hand::Closed);
}

#[test]
fn reply_where_malformed() {
    let raw = "WHERE\r\n         X         Y         Z         O         A         T\r\n  1 2 3 4 5\r\n        J1        J2        J3        J4        J5        J6\r\n1 2 3 4 5 6\r\nHAND OPEN\r\n.";
    assert!(matches!(
        parse_reply(&ValCommand::Where, raw),
        Err(ReplyError::MalformedWhere(_))
    ));
}

#[test]
fn reply_garbage_is_reported() {
    let raw = "SPEED 50\r\n\u{fffd}\u{fffd}#@!~\r\n.";
    assert_eq!(
        parse_reply(&ValCommand::Speed(50), raw),
        Err(ReplyError::Garbage {
            line: "\u{fffd}\u{fffd}#@!~".into()
        })
    );
    assert_eq!(
        parse_reply(&ValCommand::Where, "WHERE\r\nnoise\r\n."),
        Err(ReplyError::Garbage {
            line: "noise".into()
        })
    );
}

#[test]
fn table_poses_convert_through_the_robot_base() {
    use knotwork::robot::Puma560;
    let robot = Puma560 {
        base: Isometry3::from_parts(
            Translation3::new(-0.5, 0.1, -0.6),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), PI / 2.0),
        ),
        ..Puma560::bare()
    };
    // A table point 0.5 m in front of the base along table −y… is base +x after the base's
    // 90° yaw: table (−0.5, 0.6, 0.0) ↔ base (500, 0, 600) mm.
    let pose = Isometry3::translation(-0.5, 0.6, 0.0);
    let t = Trans::from_table_pose(&robot, &pose);
    assert!((t.x - 500.0).abs() < 1e-9 && t.y.abs() < 1e-9 && (t.z - 600.0).abs() < 1e-9);
    // The table's axes are the base's yawed by −90°: a = 0, so o = 0 and t = −90.
    assert_eq!(
        (num(t.o), num(t.a), num(t.t)),
        ("0.00".into(), "0.00".into(), "-90.00".into())
    );
    let back = t.to_table_pose(&robot);
    assert!((back.translation.vector - pose.translation.vector).norm() < 1e-12);
}

mod properties {
    use super::*;
    use knotwork::robot::val2::parse_reply_line;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// Whatever arrives on the line, the controller's parser and the client's reply parser
        /// answer (with an error at worst) and never panic.
        #[test]
        fn parsers_never_panic(s in "\\PC{0,80}", where_ in any::<bool>()) {
            let _ = ValCommand::parse(&s);
            let _ = parse_reply_line("WHERE", where_, &s);
            let _ = parse_reply_line("WHERE", where_, &format!("WHERE\r\n{s}\r\n."));
            let mut c = SimController::new(NullCell, ControllerOptions::default());
            let out = c.handle_line(&s);
            prop_assert!(out.ends_with(b"."));
        }

        /// Any location we format parses back to itself within the line's rounding.
        #[test]
        fn formatted_locations_parse_back(
            v in proptest::array::uniform6(-2000.0f64..2000.0),
        ) {
            let t = trans(v[0], v[1], v[2], v[3] / 10.0, v[4] / 10.0, v[5] / 10.0);
            for cmd in [ValCommand::Move(t), ValCommand::MoveStraight(t)] {
                let line = cmd.line();
                let back = ValCommand::parse(&line).expect("parses").expect("command");
                prop_assert_eq!(back.line(), line);
                let (ValCommand::Move(b) | ValCommand::MoveStraight(b)) = back else {
                    panic!("{back:?}")
                };
                for (x, y) in [(b.x, t.x), (b.y, t.y), (b.z, t.z), (b.o, t.o), (b.a, t.a), (b.t, t.t)] {
                    prop_assert!((x - y).abs() <= 0.005 + 1e-9);
                }
            }
        }
    }
}
