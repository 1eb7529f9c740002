//! The work cell the workbench and `knotwork run` drive: a PUMA on a serial line (a real port,
//! or the simulated controller's pseudo-terminal — the same client either way), a camera (the
//! simulated world rendered, or image files from a real camera) and vision between them.

use super::puma_model::{PumaArm, cell_robot, tool_isometry};
use super::world_cell::WorldCell;
use super::{CellError, Executed, Frame, Preview, Workcell};
use crate::camera::Camera;
use crate::geometry::{P2, P3, top};
use crate::lang::parametric::{Command, Program};
use crate::motion::plan::{ArmOp, ArmPlan, ArmState, Interpolation, PlanSettings, plan};
use crate::motion::{Bound, Held, bind};
use crate::robot::client::{ClientOptions, ValClient};
use crate::robot::controller::{ControllerOptions, SimController, SimHandle};
use crate::robot::kinematics::{Config, Puma560, QR};
use crate::robot::port::open_serial;
use crate::robot::val2::Trans;
use crate::sim::{Feed, RenderOptions, Renderer, RopeSpec, StartOptions, World};
use crate::vision::{Calibration, DepthMap};
use serialport::SerialPort;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Where images come from. Private: the simulated world inside is the cell's truth, which
/// nothing but the renderer, the simulated controller and a `TruthJudge` may read.
enum Eyes {
    /// The simulated world, rendered by the simulated overhead camera (with depth).
    Simulated {
        world: Arc<Mutex<World>>,
        renderer: Renderer,
    },
    /// A real camera that writes its latest image to a file (re-read at every `create`).
    ImageFile { path: PathBuf },
}

/// Settings of the simulated cell.
#[derive(Clone, Debug)]
pub struct SimulatedOptions {
    pub seed: u64,
    pub rope: String,
    pub camera: Camera,
    pub render: RenderOptions,
    /// Baud rate the host opens the pseudo-terminal at (as it would a real port).
    pub baud: u32,
    /// Lay the rope along this centreline (standing end first, table frame) instead of a random
    /// start; it is settled and its standing end pinned where it starts.
    pub start: Option<Vec<P3>>,
    /// The reality gap: the physical world drawn around the preset and the nominal camera
    /// (None: the world is exactly the preset and the camera exactly the nominal one).
    pub gap: Option<crate::sim::PhysicalDraw>,
    /// The rope's length (m) instead of its preset's, with the preset's mass per metre (None:
    /// the preset's). The cell's description carries it: the operator knows the rope bought.
    pub rope_length: Option<f64>,
}

/// The simulated cell's truth, for judging a trial: the only handle on the simulated rope that
/// leaves `connect_simulated_judged`. The tying planner is never given one.
pub struct TruthJudge {
    world: Arc<Mutex<World>>,
}

impl TruthJudge {
    /// The knot graph of the simulated rope as it truly lies.
    pub fn true_graph(&self) -> Option<crate::knot::KnotGraph> {
        self.world.lock().ok()?.knot_graph().ok()
    }

    /// How many rope particles the simulated fingers hold, and where the gripper truly is.
    pub fn true_gripper(&self) -> (usize, P3) {
        self.world.lock().map_or((0, P3::origin()), |w| {
            (w.gripper.held.len(), w.gripper_pose().position)
        })
    }

    /// How often the simulated rope slipped from the fingers (pulled taut or jammed) and, of
    /// those, how often it was jammed rope against rope.
    pub fn true_slips(&self) -> (u64, u64) {
        self.world
            .lock()
            .map_or((0, 0), |w| (w.stats.slips, w.stats.jams))
    }

    /// The simulated rope's centreline (standing end first, table frame).
    pub fn true_centerline(&self) -> Vec<P3> {
        self.world
            .lock()
            .map(|w| w.centerline())
            .unwrap_or_default()
    }
}

impl Default for SimulatedOptions {
    fn default() -> Self {
        SimulatedOptions {
            seed: 1,
            rope: "nylon-6mm".into(),
            camera: Camera::default(),
            render: RenderOptions::default(),
            baud: crate::robot::port::DEFAULT_BAUD,
            start: None,
            gap: None,
            rope_length: None,
        }
    }
}

/// The arm, its line, its eyes, and what we know of the rope.
pub struct ArmWorkcell {
    client: ValClient<Box<dyn SerialPort>>,
    arm: PumaArm,
    settings: PlanSettings,
    state: ArmState,
    /// The configuration flags last sent (the controller resolves TRANS locations with them).
    config_sent: Option<Config>,
    /// The joints the arm was last sent to.
    joints_now: crate::motion::plan::Joints,
    eyes: Eyes,
    camera: Camera,
    calibration: Calibration,
    frame: Option<Frame>,
    /// The last image taken, even when vision could not trace it (kept for the session, so
    /// the user sees what the camera saw when `create` failed).
    last_capture: Option<image::RgbImage>,
    /// Where the standing end leaves the image, when the set-up says so (a real cell: where the
    /// rope is clamped off the table); the simulated cell knows its pin.
    standing_hint: Option<crate::geometry::P2>,
    held: Option<Held>,
    description: String,
    /// Held point, arm state and plans of the commands previewed since the last execute, so a
    /// previewed move follows a previewed grasp (Preview runs nothing in between).
    preview_chain: Option<(Option<Held>, ArmState, Vec<ArmPlan>)>,
    /// The cell's static set-up, as the planner may know it.
    set_up: Option<crate::tying::CellDescription>,
    /// Keeps the simulated controller serving while the cell lives.
    _controller: Option<SimHandle<WorldCell>>,
}

/// Binds `command` to `graph` and plans it from `held_now` and `state`: what the cell runs, and
/// what the tying planner predicts with (so both plan the same way). `next`, the following
/// command when known, guides a grasp's wrist yaw.
pub fn plan_on(
    graph: &crate::knot::KnotGraph,
    command: &Command,
    next: Option<&Command>,
    held_now: Option<Held>,
    state: &ArmState,
    arm: &PumaArm,
    settings: &PlanSettings,
) -> Result<(Bound, ArmPlan, ArmState), CellError> {
    let bound = bind(command, graph, held_now.as_ref()).map_err(cell_err)?;
    // For a grasp, look at the move that follows to pick the wrist yaw with room for it.
    let upcoming = match (&bound, next) {
        (Bound::Grasp(_), Some(n @ Command::Move { .. })) => {
            let held = bound.held_after(held_now);
            match bind(n, graph, held.as_ref()) {
                Ok(Bound::Move(m)) => Some(m.rotation),
                _ => None,
            }
        }
        _ => None,
    };
    let (p, st) = plan(&bound, upcoming, state, arm, settings).map_err(cell_err)?;
    Ok((bound, p, st))
}

fn cell_err(e: impl std::fmt::Display) -> CellError {
    CellError(e.to_string())
}

impl ArmWorkcell {
    /// The simulated cell: a random start state for the seed, the simulated controller on a
    /// pseudo-terminal, and the host's serial client opening that terminal like any port.
    pub fn connect_simulated(o: &SimulatedOptions) -> Result<ArmWorkcell, CellError> {
        Ok(Self::connect_simulated_judged(o)?.0)
    }

    /// The simulated cell and, apart from it, the judge of its truth (for `trials`).
    pub fn connect_simulated_judged(
        o: &SimulatedOptions,
    ) -> Result<(ArmWorkcell, TruthJudge), CellError> {
        let mut nominal = RopeSpec::preset(&o.rope).map_err(cell_err)?;
        if let Some(length) = o.rope_length {
            nominal = nominal.with_length(length).map_err(cell_err)?;
        }
        let spec = match &o.gap {
            Some(g) => g.apply_to(&nominal),
            None => nominal.clone(),
        };
        // The camera that renders is the true one; vision and the planner keep the nominal.
        let true_camera = match &o.gap {
            Some(g) => g.camera(&o.camera),
            None => o.camera.clone(),
        };
        let start = StartOptions {
            camera: o.camera.clone(),
            ..StartOptions::default()
        };
        let world = match &o.start {
            None => World::random_start(spec, o.seed, &start).map_err(cell_err)?,
            Some(path) => {
                let table = crate::sim::Table::for_camera(&o.camera, 0.025);
                let mut w = World::new(spec, path, None, table, true).map_err(cell_err)?;
                // Laid from a file, the standing end gives rope along its first segment.
                w.feed = Feed::along_first_segment(path);
                w.settle();
                w
            }
        };
        let mut world = world;
        // The gripper is where the arm's tool is at power-on, so the first motion starts there.
        world.gripper.pose = super::puma_model::gripper_pose(&cell_robot().fk(&QR));
        world.set_gripper_pose(world.gripper.pose);
        let description = crate::tying::CellDescription {
            clamp: world.anchor.map(P3::from),
            feed: world.feed,
            table: world.table,
            rope: nominal,
        };
        let cell = WorldCell::new(world);
        let shared = cell.world.clone();
        let robot = cell_robot();
        let options = ControllerOptions {
            robot,
            start_joints: QR,
            ..ControllerOptions::default()
        };
        let handle = SimController::new(cell, options).spawn().map_err(|e| {
            CellError(format!(
                "cannot start the simulated controller on a pseudo-terminal: {e}"
            ))
        })?;
        let port = open_serial(handle.device_path(), o.baud)
            .map_err(|e| CellError(format!("cannot open {}: {e}", handle.device_path())))?;
        let mut render = o.render.clone();
        if let Some(g) = &o.gap {
            render.noise_sigma = g.image_noise_sigma;
            render.seed = o.seed;
        }
        let renderer = Renderer::new(true_camera, render);
        let line_description = format!(
            "simulated cell (seed {}, {}) on {} at {} baud",
            o.seed,
            o.rope,
            handle.device_path(),
            o.baud
        );
        let judge = TruthJudge {
            world: shared.clone(),
        };
        let mut c = ArmWorkcell::new(
            port,
            robot,
            Eyes::Simulated {
                world: shared,
                renderer,
            },
            o.camera.clone(),
            line_description,
        );
        c.set_up = Some(description);
        c._controller = Some(handle);
        c.client.sync().map_err(cell_err)?;
        Ok((c, judge))
    }

    /// A real arm on `port`, with images read from `image` (a file a camera keeps up to date),
    /// calibrated by `camera`.
    pub fn connect_serial(
        port: &str,
        baud: u32,
        image: PathBuf,
        camera: Camera,
    ) -> Result<ArmWorkcell, CellError> {
        let p = open_serial(port, baud).map_err(|e| {
            CellError(format!("cannot open {port} at {baud} baud: {e}; check the path and that no other program holds it"))
        })?;
        let description = format!("{port} at {baud} baud, images from {}", image.display());
        let mut c = ArmWorkcell::new(
            p,
            cell_robot(),
            Eyes::ImageFile { path: image },
            camera,
            description,
        );
        c.client.sync().map_err(cell_err)?;
        // Start from where the arm is.
        if let Ok(w) = c.client.where_is() {
            c.state.joints = w.joints();
            c.joints_now = w.joints();
        }
        Ok(c)
    }

    fn new(
        port: Box<dyn SerialPort>,
        robot: Puma560,
        eyes: Eyes,
        camera: Camera,
        description: String,
    ) -> ArmWorkcell {
        let arm = PumaArm::new(robot, QR);
        let state = ArmState::at_home(&arm);
        ArmWorkcell {
            client: ValClient::new(port, ClientOptions::default()),
            arm,
            settings: PlanSettings::default(),
            joints_now: state.joints,
            state,
            config_sent: None,
            calibration: Calibration::from_camera(&camera),
            camera,
            eyes,
            frame: None,
            last_capture: None,
            standing_hint: None,
            held: None,
            description,
            preview_chain: None,
            set_up: None,
            _controller: None,
        }
    }

    /// The cell's static set-up as the planner may know it: the clamp of the standing end, the
    /// table, the rope as bought. A real cell without one gets the table under the camera and
    /// the clamp off the image border at the standing-end hint, if given.
    pub fn cell_description(&self, rope: &str) -> Result<crate::tying::CellDescription, CellError> {
        if let Some(d) = &self.set_up {
            return Ok(d.clone());
        }
        let spec = RopeSpec::preset(rope).map_err(cell_err)?;
        let clamp = self.standing_hint.map(|px| {
            let on = self.calibration.to_table(px);
            P3::new(on.x, on.y, spec.diameter / 2.0)
        });
        Ok(crate::tying::CellDescription {
            clamp,
            // A real cell's operator says how the standing end is held; unsaid, it is fast.
            feed: None,
            table: crate::sim::Table::for_camera(&self.camera, 0.4),
            rope: spec,
        })
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    pub fn plan_settings_mut(&mut self) -> &mut PlanSettings {
        &mut self.settings
    }

    /// Takes an image: the simulated rope is first let come to rest.
    fn capture(&self) -> Result<(image::RgbImage, Option<DepthMap>), CellError> {
        match &self.eyes {
            Eyes::Simulated { world, renderer } => {
                let mut w = world.lock().unwrap_or_else(|p| p.into_inner());
                w.settle_for(3.0);
                let f = renderer.render(&w);
                let depth = DepthMap {
                    width: f.width() as usize,
                    height: f.height() as usize,
                    data: f.depth,
                };
                Ok((f.rgb, Some(depth)))
            }
            Eyes::ImageFile { path } => {
                let img = crate::vision::load_image(path).map_err(cell_err)?;
                Ok((img, None))
            }
        }
    }

    /// The last image the camera took, traced or not.
    pub fn last_capture(&self) -> Option<&image::RgbImage> {
        self.last_capture.as_ref()
    }

    /// Tells vision where the standing end leaves the image (pixel): the rope may also touch
    /// the border elsewhere, or run its free end out of view.
    pub fn set_standing_hint(&mut self, px: Option<crate::geometry::P2>) {
        self.standing_hint = px;
    }

    /// The standing-end hint: the one set, or on the simulated cell the image border point
    /// nearest the pin the standing end is held at (set-up knowledge, as a real cell's clamp).
    pub fn standing_hint(&self) -> Option<crate::geometry::P2> {
        if self.standing_hint.is_some() {
            return self.standing_hint;
        }
        let pin = self.set_up.as_ref()?.clamp?;
        let px = self.camera.project(&pin)?;
        let (w, h) = (self.camera.width as f64, self.camera.height as f64);
        Some(crate::geometry::P2::new(
            px.x.clamp(0.0, w - 1.0),
            px.y.clamp(0.0, h - 1.0),
        ))
    }

    fn create(&mut self) -> Result<Executed, CellError> {
        let (image, depth) = self.capture()?;
        self.last_capture = Some(image.clone());
        let options = crate::vision::TraceOptions {
            standing_hint: self.standing_hint(),
            ..Default::default()
        };
        let traced = crate::vision::trace_with(&image, depth.as_ref(), &self.calibration, &options)
            .map_err(|e| CellError(format!("vision: {e}")))?;
        let frame = Frame {
            image,
            camera: self.camera.clone(),
            graph: traced.graph,
            vision_ms: traced.ms,
            warnings: traced.warnings,
        };
        self.frame = Some(frame.clone());
        Ok(Executed {
            bound: None,
            transcript: Vec::new(),
            frame: Some(frame),
        })
    }

    /// Binds and plans a command against the latest frame, without sending anything.
    pub fn plan_command(
        &self,
        command: &Command,
        next: Option<&Command>,
    ) -> Result<(Bound, ArmPlan, ArmState), CellError> {
        self.plan_from(command, next, self.held, &self.state)
    }

    /// Binds and plans from a given held point and arm state.
    fn plan_from(
        &self,
        command: &Command,
        next: Option<&Command>,
        held_now: Option<Held>,
        state: &ArmState,
    ) -> Result<(Bound, ArmPlan, ArmState), CellError> {
        let frame = self
            .frame
            .as_ref()
            .ok_or_else(|| CellError("no image of the rope yet: run `create` first".into()))?;
        plan_on(
            &frame.graph,
            command,
            next,
            held_now,
            state,
            &self.arm,
            &self.settings,
        )
    }

    /// The arm's state between commands (joints, pose, whether it holds the rope).
    pub fn arm_state(&self) -> ArmState {
        self.state
    }

    /// The arm model the planner solves with.
    pub fn arm_model(&self) -> &PumaArm {
        &self.arm
    }

    /// The planner's heights, limits and workspace.
    pub fn plan_settings(&self) -> &PlanSettings {
        &self.settings
    }

    /// Runs a command; `next` (the following command, when known) guides the grasp yaw.
    pub fn execute_with(
        &mut self,
        command: &Command,
        next: Option<&Command>,
    ) -> Result<Executed, CellError> {
        self.preview_chain = None;
        if *command == Command::Create {
            // The hand first leaves the camera's view (when it is empty and can).
            let (p, st) = plan(&Bound::Create, None, &self.state, &self.arm, &self.settings)
                .map_err(cell_err)?;
            let before = self.client.transcript().entries.len();
            self.send(&p)?;
            self.state = st;
            let mut ex = self.create()?;
            ex.transcript = self.transcript_since(before);
            return Ok(ex);
        }
        let (bound, p, st) = self.plan_command(command, next)?;
        let before = self.client.transcript().entries.len();
        let sent = self.send(&p);
        let transcript = self.transcript_since(before);
        sent?;
        self.held = bound.held_after(self.held);
        self.state = st;
        Ok(Executed {
            bound: Some(bound),
            transcript,
            frame: None,
        })
    }

    /// The line's traffic since entry `before`, one line an exchange.
    fn transcript_since(&self, before: usize) -> Vec<String> {
        self.client.transcript().entries[before..]
            .iter()
            .map(|e| format!("{:?} {}", e.dir, e.text.trim_end()))
            .collect()
    }

    fn send(&mut self, p: &ArmPlan) -> Result<(), CellError> {
        for op in &p.ops {
            match op {
                ArmOp::Move {
                    to,
                    joints,
                    interpolation,
                    what,
                } => {
                    let r = match interpolation {
                        Interpolation::Joint => self.client.move_joints(joints),
                        Interpolation::Straight => {
                            // VAL refuses a straight line that changes configuration, and
                            // resolves TRANS with the RIGHTY/ABOVE/FLIP flags: keep the flags on
                            // the arm's configuration, and go joint-interpolated (a short
                            // approach, nearly straight) where the configuration changes.
                            let here = Puma560::config_of(&self.joints_now);
                            if here != Puma560::config_of(joints) {
                                self.client.move_joints(joints)
                            } else {
                                if self.config_sent != Some(here) {
                                    self.client.set_config(here).map_err(cell_err)?;
                                    self.config_sent = Some(here);
                                }
                                let in_base = self.arm.robot.base.inverse() * tool_isometry(to);
                                match self.client.move_straight(&Trans::from_pose(&in_base)) {
                                    Err(crate::robot::client::ClientError::Controller {
                                        error:
                                            crate::robot::val2::ControllerError::StraightLineConfig,
                                        ..
                                    }) => self.client.move_joints(joints),
                                    r => r,
                                }
                            }
                        }
                    };
                    r.map_err(|e| CellError(format!("{what}: {e}")))?;
                    self.joints_now = *joints;
                }
                ArmOp::Close => self.client.close_gripper().map_err(cell_err)?,
                ArmOp::Open => self.client.open_gripper().map_err(cell_err)?,
            }
        }
        Ok(())
    }

    /// The tool path of a plan in the table frame: joint-interpolated moves sampled through
    /// forward kinematics, straight ones as lines.
    pub fn tool_path(&self, p: &ArmPlan) -> Vec<P3> {
        self.tool_path_from(self.state.joints, p)
    }

    fn tool_path_from(&self, start: crate::motion::plan::Joints, p: &ArmPlan) -> Vec<P3> {
        let mut q = start;
        let mut out = vec![P3::from(self.arm.robot.fk(&q).translation.vector)];
        for op in &p.ops {
            if let ArmOp::Move { joints, .. } = op {
                for k in 1..=16 {
                    let f = k as f64 / 16.0;
                    let qi: [f64; 6] = std::array::from_fn(|i| q[i] + (joints[i] - q[i]) * f);
                    out.push(P3::from(self.arm.robot.fk(&qi).translation.vector));
                }
                q = *joints;
            }
        }
        out
    }

    /// Where the rope would lie after the plan: a physics run on the planner's belief rope,
    /// built from the latest image (never from the simulator's rope: a preview on a real cell
    /// must show what the same code would show there).
    fn ghost(&self, plans: &[ArmPlan]) -> Option<Vec<P2>> {
        let frame = self.frame.as_ref()?;
        let description = self.cell_description("nylon-6mm").ok()?;
        let mut w = crate::tying::belief_world(&frame.graph, &description).ok()?;
        w.gripper.pose = super::puma_model::gripper_pose(&self.arm.robot.fk(&self.state.joints));
        w.set_gripper_pose(w.gripper.pose);
        let mut q = self.state.joints;
        for op in plans.iter().flat_map(|p| &p.ops) {
            match op {
                ArmOp::Move { joints, .. } => {
                    for k in 1..=20 {
                        let f = k as f64 / 20.0;
                        let qi: [f64; 6] = std::array::from_fn(|i| q[i] + (joints[i] - q[i]) * f);
                        let g = super::world_cell::unwrapped(
                            &self.arm.robot.fk(&qi),
                            &w.gripper_pose(),
                        );
                        w.move_gripper(g, 0.5);
                    }
                    q = *joints;
                }
                ArmOp::Close => {
                    w.close_gripper();
                }
                ArmOp::Open => w.open_gripper(),
            }
        }
        w.settle_for(1.0);
        Some(
            w.centerline()
                .iter()
                .filter_map(|c| self.camera.project(c))
                .collect(),
        )
    }
}

impl Workcell for ArmWorkcell {
    fn describe(&self) -> String {
        self.description.clone()
    }

    fn execute(&mut self, command: &Command) -> Result<Executed, CellError> {
        self.execute_with(command, None)
    }

    fn preview(&mut self, command: &Command) -> Result<Preview, CellError> {
        // A `create` is planned like any command: the empty hand leaves the camera's view
        // first, and the previews after it start from there.
        let (held0, state0, mut chain) =
            self.preview_chain
                .take()
                .unwrap_or((self.held, self.state, Vec::new()));
        let planned = self.plan_from(command, None, held0, &state0);
        let (bound, p, st) = match planned {
            Ok(x) => x,
            Err(e) => {
                self.preview_chain = Some((held0, state0, chain));
                return Err(e);
            }
        };
        let tool_path = self.tool_path_from(state0.joints, &p);
        chain.push(p.clone());
        let ghost = self.ghost(&chain);
        self.preview_chain = Some((bound.held_after(held0), st, chain));
        let px = |q: &P2| self.camera.project(&P3::new(q.x, q.y, 0.0));
        let mut pv = Preview {
            tool_path_px: tool_path
                .iter()
                .filter_map(|t| self.camera.project(t))
                .collect(),
            steps: p.describe(),
            ghost_rope_px: ghost,
            ..Preview::default()
        };
        if *command == Command::Create {
            pv.steps
                .push("take an image and rebuild the knot graph".into());
        }
        match bound {
            Bound::Grasp(r) => pv.goal_px = px(&top(&r.point)),
            Bound::Move(m) => {
                pv.start_px = px(&m.start);
                pv.via_px = px(&m.via);
                pv.goal_px = px(&m.destination);
                pv.goal_orientation = Some(m.goal_orientation);
                pv.rotation = Some(m.rotation);
            }
            Bound::Drop(at) => pv.goal_px = at.and_then(|a| px(&a)),
            Bound::Create => {}
        }
        Ok(pv)
    }

    fn where_is(&mut self) -> Result<String, CellError> {
        let w = self.client.where_is().map_err(cell_err)?;
        Ok(w.lines().join("\n"))
    }

    fn frame(&self) -> Option<&Frame> {
        self.frame.as_ref()
    }

    fn held(&self) -> Option<Held> {
        self.held
    }

    fn transcript(&self) -> Vec<String> {
        self.client
            .transcript()
            .to_text()
            .lines()
            .map(str::to_string)
            .collect()
    }
}

/// One command of a dry run: its binding (none for `create`) and its arm plan.
type PlannedStep = (Option<Bound>, ArmPlan);

impl ArmWorkcell {
    /// Plans every command of a program on the latest frame without sending anything, the held
    /// point and arm state carried from command to command as they would be (paper §5: motions
    /// projected into image space first, "without risk of damage to the robot"). Returns each
    /// command's arm steps, or the index of the first command that cannot be planned.
    pub fn dry_run(&self, program: &Program) -> Result<Vec<Vec<String>>, (usize, CellError)> {
        Ok(self
            .dry_run_plans(program)?
            .into_iter()
            .map(|(_, p)| p.describe())
            .collect())
    }

    fn dry_run_plans(&self, program: &Program) -> Result<Vec<PlannedStep>, (usize, CellError)> {
        let frame = self.frame.as_ref().ok_or((
            0,
            CellError("no image of the rope yet: run `create` first".into()),
        ))?;
        let mut held = self.held;
        let mut state = self.state;
        let mut out = Vec::new();
        let cmds: Vec<&Command> = program.commands().collect();
        for (i, c) in cmds.iter().enumerate() {
            if **c == Command::Create {
                let (p, st) = plan(&Bound::Create, None, &state, &self.arm, &self.settings)
                    .map_err(|e| (i, cell_err(e)))?;
                state = st;
                out.push((None, p));
                continue;
            }
            let b = bind(c, &frame.graph, held.as_ref()).map_err(|e| (i, cell_err(e)))?;
            let upcoming = match (&b, cmds.get(i + 1)) {
                (Bound::Grasp(_), Some(n)) => {
                    match bind(n, &frame.graph, b.held_after(held).as_ref()) {
                        Ok(Bound::Move(m)) => Some(m.rotation),
                        _ => None,
                    }
                }
                _ => None,
            };
            let (p, st) = plan(&b, upcoming, &state, &self.arm, &self.settings)
                .map_err(|e| (i, cell_err(e)))?;
            held = b.held_after(held);
            state = st;
            out.push((Some(b), p));
        }
        Ok(out)
    }

    /// The latest image with the knot graph and every command's projected motion drawn on it.
    pub fn dry_run_overlay(
        &self,
        program: &Program,
    ) -> Result<image::RgbImage, (usize, CellError)> {
        let frame = self
            .frame
            .as_ref()
            .ok_or((0, CellError("no image yet".into())))?;
        let plans = self.dry_run_plans(program)?;
        let mut img = super::overlay::draw_graph(&frame.image, &frame.graph);
        let mut q = self.state.joints;
        for (k, (b, p)) in plans.iter().enumerate() {
            let colour = super::overlay::PATH_COLOURS[k % super::overlay::PATH_COLOURS.len()];
            let mut path = Vec::new();
            for op in &p.ops {
                if let ArmOp::Move { joints, .. } = op {
                    for s in 0..=16 {
                        let f = s as f64 / 16.0;
                        let qi: [f64; 6] = std::array::from_fn(|i| q[i] + (joints[i] - q[i]) * f);
                        if let Some(px) = self
                            .camera
                            .project(&P3::from(self.arm.robot.fk(&qi).translation.vector))
                        {
                            path.push(px);
                        }
                    }
                    q = *joints;
                }
            }
            super::overlay::polyline(&mut img, &path, colour);
            if let Some(Bound::Move(m)) = b {
                let px = |q: &P2| self.camera.project(&P3::new(q.x, q.y, 0.0));
                if let (Some(v), Some(g)) = (px(&m.via), px(&m.destination)) {
                    super::overlay::open_square(&mut img, &v, 4, colour);
                    super::overlay::filled_square(&mut img, &g, 4, colour);
                    let tip = g + crate::geometry::unit(m.goal_orientation)
                        .component_mul(&crate::geometry::V2::new(1.0, -1.0))
                        * 20.0;
                    super::overlay::polyline(&mut img, &[g, tip], colour);
                }
            }
        }
        Ok(img)
    }
}
