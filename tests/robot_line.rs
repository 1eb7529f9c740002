//! The client and the simulated controller over a real pseudo-terminal: motions complete,
//! controller errors become typed errors, a silent controller times out, garbage is reported,
//! and the transcript keeps everything up to a fault.

// Joint vectors are compared index by index on purpose: the index is the joint number.
#![allow(clippy::needless_range_loop)]

use knotwork::robot::client::{ClientError, ClientOptions, Direction, ValClient};
use knotwork::robot::controller::{
    CellEvent, ControllerOptions, Fault, MotionKind, NullCell, RecordingCell, SimController,
};
use knotwork::robot::kinematics::{QN, QR};
use knotwork::robot::port::{open_serial, pty_pair};
use knotwork::robot::val2::{ControllerError, Hand, ReplyError, Trans};
use knotwork::robot::{Config, Puma560};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::io::Write;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

fn quick() -> ClientOptions {
    ClientOptions {
        reply_timeout: Duration::from_millis(400),
        motion_timeout: Duration::from_secs(5),
    }
}

fn tool_robot() -> Puma560 {
    Puma560 {
        base: Isometry3::from_parts(
            Translation3::new(-0.5, 0.0, -0.6),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.3),
        ),
        tool: Isometry3::translation(0.0, 0.0, 0.1),
        ..Puma560::bare()
    }
}

#[test]
fn motions_complete_and_drive_the_cell() {
    let robot = tool_robot();
    let cell = Arc::new(Mutex::new(RecordingCell::default()));
    let options = ControllerOptions {
        robot,
        ..ControllerOptions::default()
    };
    let mut handle = SimController::new(cell.clone(), options)
        .spawn()
        .expect("pty");
    assert!(handle.device_path().starts_with("/dev/"));
    let device = handle.take_device().expect("device end");
    let mut client = ValClient::new(device, quick());

    client.sync().expect("sync");
    client.speed(50).expect("speed");
    client.set_config(Config::DEFAULT).expect("config");
    // Where the tool is at qn, in the controller's (robot base) frame.
    let target = Trans::from_pose(&(Puma560::fk_flange(&QN) * robot.tool));
    client.move_to(&target).expect("move");
    let w = client.where_is().expect("where");
    for i in 0..6 {
        assert!((w.joints_deg[i] - QN[i].to_degrees()).abs() < 0.02, "{w:?}");
    }
    assert!((w.location.x - target.x).abs() < 0.011);
    assert_eq!(w.hand, Hand::Open);

    // 50 mm straight down along base −z, then grasp, lift, release, ready.
    let mut down = target;
    down.z -= 50.0;
    client.move_straight(&down).expect("moves");
    client.close_gripper().expect("close");
    client.move_straight(&target).expect("moves back");
    client.open_gripper().expect("open");
    client
        .move_joints(&[0.1, 0.8, -2.9, 0.2, 0.6, -0.3])
        .expect("ppoint");
    client.ready().expect("ready");
    let w = client.where_is().expect("where");
    assert_eq!(w.joints_deg, [0.0, 90.0, -90.0, 0.0, 0.0, 0.0]);

    let sent = client.transcript().sent();
    assert!(
        sent.starts_with("\rSPEED 50\rRIGHTY\rABOVE\rNOFLIP\rDO MOVE TRANS("),
        "{sent}"
    );
    drop(client);
    let ctrl = handle.stop().expect("stop");
    assert_eq!(ctrl.joints(), QR);

    let events = cell.lock().expect("cell").events.clone();
    assert_eq!(events.len(), 7, "{events:#?}");
    // QR → QN at SPEED 50: joint 3 turns 90° at 45°/s: 2 s.
    let CellEvent::Motion {
        kind,
        from,
        to,
        start_s,
        duration_s,
        end_pose,
        ..
    } = &events[0]
    else {
        panic!("{:?}", events[0])
    };
    assert_eq!(*kind, MotionKind::Joint);
    assert_eq!(*from, QR);
    assert!((to[2] - QN[2]).abs() < 1e-3);
    assert_eq!(*start_s, 0.0);
    assert!((duration_s - 2.0).abs() < 1e-3, "{duration_s}");
    // The cell sees table-frame tool poses: base · flange · tool.
    let expected = robot.fk(&QN);
    assert!((end_pose.translation.vector - expected.translation.vector).norm() < 1e-4);
    // The straight line's midpoint is 25 mm below the start, along the table z (base z).
    let CellEvent::Motion {
        kind,
        start_pose,
        mid_pose,
        end_pose,
        duration_s,
        ..
    } = &events[1]
    else {
        panic!("{:?}", events[1])
    };
    assert_eq!(*kind, MotionKind::Straight);
    let drop = start_pose.translation.vector - mid_pose.translation.vector;
    assert!(
        (drop - Vector3::new(0.0, 0.0, 0.025)).norm() < 1e-4,
        "{drop:?}"
    );
    assert!((start_pose.translation.z - end_pose.translation.z - 0.05).abs() < 1e-4);
    // 50 mm at 0.5 m/s × 50 %.
    assert!((duration_s - 0.2).abs() < 1e-6);
    let CellEvent::Gripper { close, pose, .. } = &events[2] else {
        panic!("{:?}", events[2])
    };
    assert!(*close);
    assert!((pose.translation.vector - end_pose.translation.vector).norm() < 1e-9);
    assert!(matches!(events[4], CellEvent::Gripper { close: false, .. }));
    assert!(ctrl.clock_s() > 2.4);
}

#[test]
fn controller_errors_become_typed_errors_and_the_line_stays_usable() {
    let mut handle = SimController::new(NullCell, ControllerOptions::default())
        .spawn()
        .expect("pty");
    let mut client = ValClient::new(handle.take_device().expect("device"), quick());
    client.sync().expect("sync");
    let far = Trans {
        x: 3000.0,
        y: 0.0,
        z: 500.0,
        o: 0.0,
        a: 90.0,
        t: 0.0,
    };
    match client.move_to(&far) {
        Err(ClientError::Controller { command, error }) => {
            assert_eq!(
                command,
                "DO MOVE TRANS(3000.00,0.00,500.00,0.00,90.00,0.00)"
            );
            assert_eq!(error, ControllerError::LocationOutOfRange);
        }
        other => panic!("{other:?}"),
    }
    match client.move_joints(&[0.0, 0.0, 0.0, 0.0, 2.0, 0.0]) {
        Err(ClientError::Controller { error, .. }) => {
            assert_eq!(error, ControllerError::JointLimit(5))
        }
        other => panic!("{other:?}"),
    }
    // MOVES with a configuration request the arm is not in.
    client
        .set_config(Config {
            arm: knotwork::robot::Arm::Lefty,
            ..Config::DEFAULT
        })
        .expect("lefty");
    let here = client.where_is().expect("where").location;
    match client.move_straight(&here) {
        Err(ClientError::Controller { error, .. }) => {
            assert_eq!(error, ControllerError::StraightLineConfig)
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(client.where_is().expect("where").joints_deg[1], 90.0);
    handle.stop().expect("stop");
}

#[test]
fn a_silent_controller_times_out_and_the_transcript_keeps_everything() {
    let options = ControllerOptions {
        fault: Some(Fault::SilentAfter(2)),
        ..ControllerOptions::default()
    };
    let mut handle = SimController::new(NullCell, options).spawn().expect("pty");
    let mut client = ValClient::new(handle.take_device().expect("device"), quick());
    client.sync().expect("sync");
    client.speed(30).expect("speed");
    let t0 = Instant::now();
    match client.where_is() {
        Err(ClientError::Timeout {
            command,
            after,
            received,
        }) => {
            assert_eq!(command, "WHERE");
            assert_eq!(after, Duration::from_millis(400));
            assert_eq!(received, "");
        }
        other => panic!("{other:?}"),
    }
    let waited = t0.elapsed();
    assert!(waited >= Duration::from_millis(400) && waited < Duration::from_secs(2));
    let t = client.transcript();
    assert_eq!(t.sent(), "\rSPEED 30\rWHERE\r");
    assert_eq!(t.received(), "\r\n.SPEED 30\r\n.");
    let last = t.entries.last().expect("entries");
    assert_eq!(last.dir, Direction::Note);
    assert!(last.text.contains("timeout"), "{}", last.text);
    assert!(t.to_text().contains("> WHERE\\r"));
    handle.stop().expect("stop");
}

#[test]
fn garbage_is_reported() {
    let options = ControllerOptions {
        fault: Some(Fault::GarbageAfter(1)),
        ..ControllerOptions::default()
    };
    let mut handle = SimController::new(NullCell, options).spawn().expect("pty");
    let mut client = ValClient::new(handle.take_device().expect("device"), quick());
    client.sync().expect("sync");
    match client.speed(40) {
        Err(ClientError::BadReply { command, error }) => {
            assert_eq!(command, "SPEED 40");
            assert_eq!(
                error,
                ReplyError::Garbage {
                    line: "\u{fffd}\u{fffd}#@!~".into()
                }
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(
        client
            .transcript()
            .received()
            .ends_with("SPEED 40\r\n\u{fffd}\u{fffd}#@!~\r\n.")
    );
    handle.stop().expect("stop");
}

#[test]
fn a_reply_cut_off_midway_times_out_with_what_arrived() {
    let (mut controller_end, device) = pty_pair().expect("pty");
    let mut client = ValClient::new(device, quick());
    let writer = std::thread::spawn(move || {
        // Wait for the command, then answer half of a WHERE report and fall silent while
        // keeping the line open.
        let mut buf = [0u8; 64];
        let mut got = Vec::new();
        while !got.ends_with(b"\r") {
            if let Ok(n) = std::io::Read::read(&mut controller_end, &mut buf) {
                got.extend_from_slice(&buf[..n]);
            }
        }
        controller_end
            .write_all(b"WHERE\r\n         X         Y")
            .expect("write");
        std::thread::sleep(Duration::from_millis(800));
        got
    });
    match client.where_is() {
        Err(ClientError::Timeout { received, .. }) => {
            assert_eq!(received, "WHERE\r\n         X         Y")
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        client.transcript().received(),
        "WHERE\r\n         X         Y"
    );
    assert_eq!(writer.join().expect("writer"), b"WHERE\r");
}

#[test]
fn a_host_opening_the_device_path_is_served() {
    let handle = SimController::new(NullCell, ControllerOptions::default())
        .spawn()
        .expect("pty");
    let port = open_serial(handle.device_path(), 9600).expect("open by path");
    let mut client = ValClient::new(port, quick());
    client.sync().expect("sync");
    client.close_gripper().expect("close");
    assert_eq!(client.where_is().expect("where").hand, Hand::Closed);
    drop(client);
    // A second host after the first hung up.
    let port = open_serial(handle.device_path(), 9600).expect("reopen");
    let mut client = ValClient::new(port, quick());
    client.sync().expect("sync again");
    assert_eq!(client.where_is().expect("where").hand, Hand::Closed);
    drop(client);
    handle.stop().expect("stop");
}
