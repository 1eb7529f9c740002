//! The simulated cell: one rope on a table, its standing end trailing off an edge, a gripper.
//!
//! [`World::step`] advances by `dt` in substeps of at most `max_substep` seconds, and more when
//! anything moves fast: no particle (and no held point) moves more than a quarter diameter in a
//! substep. Each substep: predict (gravity, damping), place held and pinned particles and hold
//! the ones stuck to the table by static friction, gather contact candidates from the grid, then
//! a few Gauss–Seidel iterations of bending and stretch (each a direct whole-chain solve), rope
//! contact and table contact; stuck particles whose load leaves the friction cone come loose
//! (and the rope is solved again), kinetic friction slows the sliding ones and sticks those it
//! stops; a rope pulled beyond its reach slips from the fingers; velocities, and the guard that
//! counts any segment that passed through another.

use super::contact::{Grid, V3, crossing_side, pair_friction, project_pair, segment_distance};
use super::gripper::{Gripper, GripperPose};
use super::rope::Rope;
use super::{RopeSpec, SimError};
use crate::camera::Camera;
use crate::geometry::P3;
use crate::knot::{GraphError, KnotGraph};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The table: a slab whose top is the plane z = 0 over `min_x ≤ x ≤ max_x, min_y ≤ y ≤ max_y`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Table {
    pub min_x: f64,
    pub max_x: f64,
    pub min_y: f64,
    pub max_y: f64,
    pub thickness: f64,
}

impl Table {
    /// A table whose edges lie `margin` metres outside what `camera` sees of the table plane.
    pub fn for_camera(camera: &Camera, margin: f64) -> Table {
        let a = camera.unproject(&crate::geometry::P2::new(0.0, 0.0), 0.0);
        let b = camera.unproject(
            &crate::geometry::P2::new(camera.width as f64, camera.height as f64),
            0.0,
        );
        Table {
            min_x: a.x.min(b.x) - margin,
            max_x: a.x.max(b.x) + margin,
            min_y: a.y.min(b.y) - margin,
            max_y: a.y.max(b.y) + margin,
            thickness: 0.03,
        }
    }

    /// The cell's table: its `edge` 2.5 cm outside the camera's view (the standing end runs off
    /// there, leaving the image at its border), the other three edges 40 cm out, so rope pushed
    /// out of view stays on the table as on a real bench.
    pub fn with_standing_edge(camera: &Camera, edge: Edge) -> Table {
        let near = Table::for_camera(camera, 0.025);
        let mut t = Table::for_camera(camera, 0.4);
        match edge {
            Edge::Bottom => t.min_y = near.min_y,
            Edge::Top => t.max_y = near.max_y,
            Edge::Left => t.min_x = near.min_x,
            Edge::Right => t.max_x = near.max_x,
        }
        t
    }

    /// Whether a table-frame point lies over the table top.
    pub fn over(&self, p: &V3) -> bool {
        p.x >= self.min_x && p.x <= self.max_x && p.y >= self.min_y && p.y <= self.max_y
    }

    /// The closest point of the slab to `p`.
    fn closest(&self, p: &V3) -> V3 {
        V3::new(
            p.x.clamp(self.min_x, self.max_x),
            p.y.clamp(self.min_y, self.max_y),
            p.z.clamp(-self.thickness, 0.0),
        )
    }
}

impl Default for Table {
    fn default() -> Self {
        Table::with_standing_edge(&Camera::default(), Edge::Bottom)
    }
}

/// Solver settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimParams {
    /// Longest substep (s).
    pub max_substep: f64,
    /// Gauss–Seidel iterations per substep.
    pub iterations: usize,
    /// Direct (whole-chain) stretch solves per iteration.
    pub stretch_sweeps: usize,
    /// Gravity (m/s², along −z).
    pub gravity: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            max_substep: 0.002,
            iterations: 2,
            stretch_sweeps: 1,
            gravity: 9.81,
        }
    }
}

/// A segment that passed through another, as the guard saw it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PassThrough {
    pub time: f64,
    pub segment_a: usize,
    pub segment_b: usize,
}

/// Running statistics since the world was made (or [`SimStats::reset`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SimStats {
    pub substeps: u64,
    /// Worst segment strain seen at the end of a substep.
    pub max_stretch: f64,
    /// Worst overlap of two capsules or of rope into the table (m).
    pub max_penetration: f64,
    pub pass_throughs: u64,
    /// Times the rope was pulled taut enough to slip out of the closed gripper.
    pub slips: u64,
    /// Of those, the times it was rope jammed against itself (see `slip_if_taut`).
    pub jams: u64,
    /// Times a particle stuck to the table by static friction came loose.
    pub releases: u64,
    /// When and on which segment the worst strain was seen.
    pub max_stretch_at: (f64, usize),
    /// When and where the worst penetration was seen: the two segments of a rope–rope overlap,
    /// or a particle and `usize::MAX` for rope sunk into the table.
    pub max_penetration_at: (f64, usize, usize),
    /// The first few pass-throughs, for diagnosis.
    pub events: Vec<PassThrough>,
}

impl SimStats {
    pub fn reset(&mut self) {
        *self = SimStats::default();
    }
}

/// Which table edge the standing end trails off.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Edge {
    Bottom,
    Top,
    Left,
    Right,
}

/// How to make a random starting state.
#[derive(Clone, Debug, PartialEq)]
pub struct StartOptions {
    /// The camera the workspace must stay inside (the rope is laid inside its view).
    pub camera: Camera,
    /// Segments (None: the preset's default).
    pub segments: Option<usize>,
    /// The edge the standing end leaves by (None: chosen by the seed).
    pub edge: Option<Edge>,
    /// Settle to rest after laying the rope down.
    pub settle: bool,
    /// None: the cell's table, its standing edge 2.5 cm outside the view (the standing end runs
    /// off it to the pin). Some(m): a table reaching `m` metres outside the view on every side,
    /// so the pin and the whole rope lie on it.
    pub table_margin: Option<f64>,
}

impl Default for StartOptions {
    fn default() -> Self {
        StartOptions {
            camera: Camera::default(),
            segments: None,
            edge: None,
            settle: true,
            table_margin: None,
        }
    }
}

/// The cell: rope, table, gripper, the pinned standing end and the clock.
#[derive(Clone, Debug)]
pub struct World {
    pub rope: Rope,
    pub table: Table,
    pub gripper: Gripper,
    /// Where particle 0 (the standing end) is pinned, if it is.
    pub anchor: Option<V3>,
    /// How the pinned standing end gives rope when pulled, if it does (see [`Feed`]).
    pub feed: Option<Feed>,
    pub params: SimParams,
    /// Simulated time (s).
    pub time: f64,
    pub stats: SimStats,
    target: GripperPose,
    grid: Grid,
    table_push: Vec<f64>,
    /// Particles held by static friction on the table top (see `release_overloaded`).
    stuck: Vec<bool>,
    /// Particles that came loose in this substep: they do not stick again within it.
    loose: Vec<bool>,
}

/// Rounds of contact passes and length solves in [`World::finish_contacts`]. A loop pulled
/// tight next to the pin converges slowly (contacts and length push against each other there):
/// with 4 rounds 0.6–0.7 mm of overlap was left on bench seed 3, read as a jam 83 times in
/// 1900 s (the rope made to slip) and once growing to 1.04 mm; with 12, one jam and 0.50 mm.
const FINISH_ROUNDS: usize = 12;

impl World {
    /// A world with the rope laid along `path` (standing end first), pinned there at
    /// `path[0]` when `pin_standing_end`.
    pub fn new(
        spec: RopeSpec,
        path: &[P3],
        segments: Option<usize>,
        table: Table,
        pin_standing_end: bool,
    ) -> Result<World, SimError> {
        spec.validate()?;
        if path.len() < 2 {
            return Err(SimError::InvalidSpec(format!(
                "a rope path needs at least 2 points, got {}",
                path.len()
            )));
        }
        if let Some((i, _)) = path
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()))
        {
            return Err(SimError::InvalidSpec(format!(
                "rope path point {i} is not finite"
            )));
        }
        let n = segments.unwrap_or_else(|| spec.default_segments());
        if !(3..=5000).contains(&n) {
            return Err(SimError::InvalidSpec(format!(
                "segments must be 3..=5000, got {n}"
            )));
        }
        let mut rope = Rope::along(spec, path, n);
        let anchor = if pin_standing_end {
            rope.w[0] = 0.0;
            Some(rope.x[0])
        } else {
            None
        };
        let gripper = Gripper::default();
        Ok(World {
            table_push: vec![0.0; rope.x.len()],
            stuck: vec![false; rope.x.len()],
            loose: vec![false; rope.x.len()],
            rope,
            table,
            target: gripper.pose,
            gripper,
            anchor,
            feed: None,
            params: SimParams::default(),
            time: 0.0,
            stats: SimStats::default(),
            grid: Grid::default(),
        })
    }

    /// A random unknotted starting state for `seed`: a smooth random curve inside the camera's
    /// view, the standing end running off a table edge to a pin below it, settled to rest.
    /// Deterministic for a seed on one machine.
    pub fn random_start(spec: RopeSpec, seed: u64, opts: &StartOptions) -> Result<World, SimError> {
        spec.validate()?;
        let (path, mut table) = random_path(&spec, seed, &opts.camera, opts.edge)?;
        if let Some(m) = opts.table_margin {
            table = Table::for_camera(&opts.camera, m);
        }
        let mut w = World::new(spec, &path, opts.segments, table, true)?;
        w.feed = Feed::along_first_segment(&path);
        if opts.settle {
            w.settle();
        }
        w.stats.reset();
        Ok(w)
    }

    pub fn diameter(&self) -> f64 {
        self.rope.spec.diameter
    }

    /// The centreline, standing end first (table frame, m).
    pub fn centerline(&self) -> Vec<P3> {
        self.rope.centerline()
    }

    /// The knot graph of the rope as it lies (over/under by height).
    pub fn knot_graph(&self) -> Result<KnotGraph, GraphError> {
        KnotGraph::from_centerline(&self.centerline())
    }

    /// Sets where the gripper will be at the end of the next [`World::step`]; held rope is
    /// carried along the straight line (and linear yaw) in between.
    pub fn set_gripper_pose(&mut self, pose: GripperPose) {
        self.target = pose;
    }

    /// The gripper's current pose.
    pub fn gripper_pose(&self) -> GripperPose {
        self.gripper.pose
    }

    /// Closes the fingers: holds the rope between them. Returns how many particles it took
    /// (0: it closed on nothing).
    pub fn close_gripper(&mut self) -> usize {
        if self.gripper.closed {
            return self.gripper.held.len();
        }
        let held = self
            .gripper
            .grasp_candidates(&self.rope.x, self.diameter() / 2.0);
        for (i, _) in &held {
            self.rope.w[*i] = 0.0;
        }
        self.gripper.held = held;
        self.gripper.closed = true;
        self.gripper.held.len()
    }

    /// Opens the fingers: the held rope is released with the gripper's velocity.
    pub fn open_gripper(&mut self) {
        for (i, _) in std::mem::take(&mut self.gripper.held) {
            if self.anchor.is_none() || i != 0 {
                self.rope.w[i] = self.rope.w_free;
            }
        }
        self.gripper.closed = false;
    }

    /// Moves the gripper in a straight line to `to` at `speed` m/s (and yaw at most 2 rad/s),
    /// stepping the world at 100 Hz. Returns the simulated time taken.
    pub fn move_gripper(&mut self, to: GripperPose, speed: f64) -> f64 {
        let from = self.gripper.pose;
        let dist = (to.position - from.position).norm();
        let t = (dist / speed.max(1e-6)).max((to.yaw - from.yaw).abs() / 2.0);
        let frame = 0.01;
        let steps = (t / frame).ceil().max(1.0) as usize;
        for k in 1..=steps {
            self.set_gripper_pose(from.lerp(&to, k as f64 / steps as f64));
            self.step(t / steps as f64);
        }
        t
    }

    /// Steps until the rope is at rest (every free particle slower than 2 mm/s for 0.1 s)
    /// or `max_seconds` pass. Returns the simulated time it took.
    pub fn settle_for(&mut self, max_seconds: f64) -> f64 {
        let start = self.time;
        let mut calm = 0;
        while self.time - start < max_seconds {
            self.step(0.01);
            let vmax = self
                .rope
                .v
                .iter()
                .zip(&self.rope.w)
                .filter(|(_, w)| **w > 0.0)
                .map(|(v, _)| v.norm())
                .fold(0.0, f64::max);
            calm = if vmax < 0.002 { calm + 1 } else { 0 };
            if calm >= 10 {
                break;
            }
        }
        self.time - start
    }

    /// Settles to rest, for at most 5 s of simulated time.
    pub fn settle(&mut self) -> f64 {
        self.settle_for(5.0)
    }

    /// Advances the world by `dt` seconds.
    pub fn step(&mut self, dt: f64) {
        if !(dt.is_finite() && dt > 0.0) {
            return;
        }
        let d = self.diameter();
        let vmax = self
            .rope
            .v
            .iter()
            .map(|v| v.norm_squared())
            .fold(0.0, f64::max)
            .sqrt()
            + self.params.gravity * dt;
        let from = self.gripper.pose;
        let to = self.target;
        // An open, empty hand touches nothing (the fingers do not collide with the rope), so
        // only a hand holding rope sets the pace of the substeps.
        let lever = self.gripper.finger_width / 2.0;
        let grip_move = if self.gripper.held.is_empty() {
            0.0
        } else {
            (to.position - from.position).norm() + (to.yaw - from.yaw).abs() * lever
        };
        let by_time = (dt / self.params.max_substep).ceil();
        let by_motion = ((vmax * dt + grip_move) / (0.25 * d)).ceil();
        let n = by_time.max(by_motion).clamp(1.0, 1.0e6) as usize;
        let h = dt / n as f64;
        for k in 1..=n {
            let pose = from.lerp(&to, k as f64 / n as f64);
            self.substep(h, &pose);
        }
        self.gripper.pose = to;
    }

    fn substep(&mut self, h: f64, pose: &GripperPose) {
        let spec = &self.rope.spec;
        let ei = spec.bending_stiffness;
        let mu_table = spec.friction_table;
        let r = spec.diameter / 2.0;
        let l = self.rope.rest;
        let g = self.params.gravity;
        // Bending compliance α̃ = α / h², α = l³ / EI (see rope.rs).
        let alpha_tilde = if ei > 0.0 {
            l * l * l / ei / (h * h)
        } else {
            f64::INFINITY
        };
        let rope = &mut self.rope;
        // Predict.
        for i in 0..rope.x.len() {
            rope.x_prev[i] = rope.x[i];
            if rope.w[i] > 0.0 {
                rope.v[i].z -= g * h;
                rope.x[i] += rope.v[i] * h;
            }
        }
        for (i, local) in &self.gripper.held {
            rope.x[*i] = pose.to_world(&V3::from(*local));
            self.stuck[*i] = false;
        }
        if let Some(a) = self.anchor {
            rope.x[0] = a;
            self.stuck[0] = false;
        }
        // Static friction: a particle stuck to the table top stays where it is, kinematic in
        // the solve, until the load on it leaves the friction cone (see `release_overloaded`).
        for i in 0..rope.x.len() {
            if self.stuck[i] {
                if rope.w[i] > 0.0 {
                    rope.x[i] = rope.x_prev[i];
                    rope.w[i] = 0.0;
                } else {
                    self.stuck[i] = false;
                }
            }
        }
        self.loose.iter_mut().for_each(|l| *l = false);
        gather_candidates(&mut self.grid, rope);
        rope.reset_lambdas();
        self.table_push.iter_mut().for_each(|p| *p = 0.0);
        // Rope resting on the table top: its weight's drop of this substep (g h²) is the table's
        // push, taken before the solve so bending never sees a resting particle sunk below its
        // stuck neighbours (micrometres of that read as loads of the order of the weight).
        for i in 0..rope.x.len() {
            let (p, q) = (rope.x[i], rope.x_prev[i]);
            if rope.w[i] > 0.0 && p.z < r && q.z >= 0.5 * r && self.table.over(&p) {
                self.table_push[i] += r - p.z;
                rope.x[i].z = r;
            }
        }
        let iters = self.params.iterations.max(1);
        for it in 0..iters {
            self.iterate(alpha_tilde, it + 1 == iters);
        }
        // Stuck particles pulled or pushed harder than friction holds come loose; solve again
        // with them free, so the rope they anchored follows within this substep.
        for _ in 0..4 {
            if !self.release_overloaded(h) {
                break;
            }
            self.iterate(alpha_tilde, false);
        }
        // Kinetic friction against the table at position level: the tangential motion of this
        // substep is reduced by mu times the normal push the table gave (a deceleration of
        // mu·g for rope lying under its weight, whatever the substep). Motion friction stops
        // entirely within the substep sticks the particle (static friction from then on),
        // unless it came loose in this substep.
        let rope = &mut self.rope;
        for i in 0..rope.x.len() {
            let push = self.table_push[i];
            if push <= 0.0 || rope.w[i] <= 0.0 {
                continue;
            }
            let dx = rope.x[i] - rope.x_prev[i];
            let tang = V3::new(dx.x, dx.y, 0.0);
            let tl = tang.norm();
            if tl > 1e-15 {
                rope.x[i] -= tang * (mu_table * push / tl).min(1.0);
            }
            if tl <= mu_table * push && !self.loose[i] {
                self.stuck[i] = true;
                rope.w[i] = 0.0;
            }
        }
        // Friction cancels displacement the length constraint asked for (an impact's push is
        // large), so finish with whole-chain length solves, then keep rope above the table
        // top (a correction of micrometres, with no new friction). A stuck particle the rope
        // still pulls taut after them is being dragged: it comes loose, and the length is
        // solved again.
        rope.solve_stretch_direct();
        rope.solve_stretch_direct();
        let l = rope.rest;
        let n = rope.x.len();
        let mut dragged = false;
        for i in 0..n {
            if !self.stuck[i] {
                continue;
            }
            let taut = |j: usize| !self.stuck[j] && (rope.x[j] - rope.x[i]).norm() > l * 1.0001;
            if (i > 0 && taut(i - 1)) || (i + 1 < n && taut(i + 1)) {
                self.stuck[i] = false;
                rope.w[i] = rope.w_free;
                self.stats.releases += 1;
                dragged = true;
            }
        }
        if dragged {
            rope.solve_stretch_direct();
            rope.solve_stretch_direct();
        }
        self.feed_standing_end();
        self.lift_onto_table();
        self.finish_contacts();
        if self.slip_if_taut() {
            self.finish_contacts();
        }
        let rope = &mut self.rope;
        rope.update_velocities(h);
        for i in 0..rope.x.len() {
            if self.stuck[i] {
                rope.w[i] = rope.w_free;
                rope.v[i] = V3::zeros();
            }
        }
        self.time += h;
        self.guard();
    }

    /// One Gauss–Seidel iteration: bending and stretch (each a direct whole-chain solve), rope
    /// contact (with rope–rope friction on the `last` iteration), table contact.
    fn iterate(&mut self, alpha_tilde: f64, last: bool) {
        let mu_self = self.rope.spec.friction_self;
        let rope = &mut self.rope;
        if alpha_tilde.is_finite() {
            rope.solve_bend_direct(alpha_tilde);
        }
        for _ in 0..self.params.stretch_sweeps.max(1) {
            rope.solve_stretch_direct();
        }
        self.project_contacts(last && mu_self > 0.0);
        self.project_table();
    }

    /// One Gauss–Seidel pass over the rope–rope contact candidates (with rope–rope friction
    /// when `friction`).
    fn project_contacts(&mut self, friction: bool) {
        let d = self.rope.spec.diameter;
        let mu_self = self.rope.spec.friction_self;
        let rope = &mut self.rope;
        for p in &self.grid.pairs {
            if let Some((depth, normal, s, t)) =
                project_pair(&mut rope.x, &rope.w, p, d, &mut rope.react, rope.w_free)
                && friction
            {
                pair_friction(
                    &mut rope.x,
                    &rope.x_prev,
                    &rope.w,
                    p,
                    depth,
                    &normal,
                    s,
                    t,
                    mu_self,
                );
            }
        }
    }

    /// Table contact: rope inside the slab leaves by the face it came through.
    fn project_table(&mut self) {
        let r = self.rope.spec.diameter / 2.0;
        let rope = &mut self.rope;
        for i in 0..rope.x.len() {
            if rope.w[i] <= 0.0 {
                continue;
            }
            let p = rope.x[i];
            let inside = self.table.over(&p);
            let thick = self.table.thickness;
            if inside && p.z < r && p.z > -thick - r {
                // Inside the slab (or its skin): leave by the face the particle came
                // through at the start of the substep, never by a jump through the slab.
                let q = rope.x_prev[i];
                if q.z >= -0.5 * thick && self.table.over(&q) || q.z >= r * 0.5 {
                    self.table_push[i] += r - p.z;
                    rope.x[i].z = r;
                } else if q.z <= -thick {
                    rope.x[i].z = -thick - r;
                } else {
                    // Came in through a side: back out horizontally past that side.
                    let t = &self.table;
                    if q.x < t.min_x {
                        rope.x[i].x = t.min_x - r;
                    } else if q.x > t.max_x {
                        rope.x[i].x = t.max_x + r;
                    } else if q.y < t.min_y {
                        rope.x[i].y = t.min_y - r;
                    } else if q.y > t.max_y {
                        rope.x[i].y = t.max_y + r;
                    } else {
                        rope.x[i].z = r;
                    }
                }
            } else if !inside {
                let q = self.table.closest(&p);
                let diff = p - q;
                let dist = diff.norm();
                if dist < r && dist > 1e-12 {
                    rope.x[i] = q + diff * (r / dist);
                }
            }
        }
    }

    /// Coulomb's static friction cone for the particles stuck to the table. The load on each is
    /// its weight, the bending force `−∂E/∂x` of the configuration (E = Σ |C_k|² / 2α: a force,
    /// not this substep's displacement, so what holds does not depend on the substep), and the
    /// impulses over h² of rope contact and of kinematic neighbours moving ([`Rope::react`]);
    /// it splits into the table's normal load N and a tangential part F_t, and a particle with
    /// N ≤ 0 (lifted) or |F_t| > μN comes loose. So does one that the rope pulls taut: a
    /// segment to a neighbour that is not stuck (free, held or pinned) still more than 0.01 %
    /// long after the solve — the rope is inextensible, so that pull is whatever it takes.
    /// Returns whether any came loose.
    fn release_overloaded(&mut self, h: f64) -> bool {
        let rope = &mut self.rope;
        let n = rope.x.len();
        let mu = rope.spec.friction_table;
        let weight = self.params.gravity / rope.w_free;
        let l = rope.rest;
        let ei = rope.spec.bending_stiffness;
        let inv_alpha = ei / (l * l * l);
        let c = |k: usize| {
            if k == 0 || k >= n - 1 {
                V3::zeros()
            } else {
                rope.x[k - 1] - rope.x[k] * 2.0 + rope.x[k + 1]
            }
        };
        let stuck = &self.stuck;
        let taut = |i: usize, j: usize| !stuck[j] && (rope.x[j] - rope.x[i]).norm() > l * 1.0001;
        let inv_h2 = 1.0 / (h * h);
        let mut loose = Vec::new();
        for i in 0..n {
            if !self.stuck[i] {
                continue;
            }
            let lap = c(i.wrapping_sub(1)) - c(i) * 2.0 + c(i + 1);
            let mut f = rope.react[i] * inv_h2 - lap * inv_alpha;
            f.z -= weight;
            let normal = -f.z;
            let tangential = f.x.hypot(f.y);
            let pulled = (i > 0 && taut(i, i - 1)) || (i + 1 < n && taut(i, i + 1));
            if normal <= 0.0 || tangential > mu * normal || pulled {
                loose.push(i);
            }
        }
        for &i in &loose {
            self.stats.releases += 1;
            self.stuck[i] = false;
            self.loose[i] = true;
            rope.w[i] = rope.w_free;
        }
        !loose.is_empty()
    }

    /// The standing end gives rope ([`Feed`]). A pull is rope from the pin pulled long: by the
    /// hand (any segment between the pin and the held rope 0.1 % long: rope the table's
    /// friction holds in between is then pulled off it, since the hand's pull is far beyond
    /// friction's), or by rope dragged from the pin's side (a run from the pin's first
    /// segment). The pin moves toward the table by the rope's over-length there (divided by
    /// how squarely the rope leaves the pin along the feed line, so rope leaving it at an
    /// angle is still given what it needs), at most what is left, and the length is solved
    /// again. At rest the solve leaves rope within micrometres of its length, under the
    /// thresholds, so nothing creeps out.
    fn feed_standing_end(&mut self) {
        let (Some(anchor), Some(feed)) = (self.anchor, self.feed) else {
            return;
        };
        if feed.left <= 0.0 {
            return;
        }
        let l = self.rope.rest;
        let over = |x: &[V3], k: usize| (x[k + 1] - x[k]).norm() - l;
        let hand = self.gripper.held.iter().map(|h| h.0).min().unwrap_or(0);
        let pulled_by_hand = (0..hand).any(|k| over(&self.rope.x, k) > 1e-3 * l);
        if pulled_by_hand {
            for i in 1..hand {
                if self.stuck[i] {
                    self.stuck[i] = false;
                    self.rope.w[i] = self.rope.w_free;
                    self.stats.releases += 1;
                }
            }
            self.rope.solve_stretch_direct();
        }
        let x = &self.rope.x;
        let pull: f64 = if pulled_by_hand {
            (0..hand).map(|k| over(x, k).max(0.0)).sum()
        } else if over(x, 0) > 1e-3 * l {
            (0..x.len() - 1)
                .map(|k| over(x, k))
                .take_while(|o| *o > 5e-4 * l)
                .sum()
        } else {
            return;
        };
        let dir = V3::new(feed.direction[0], feed.direction[1], 0.0);
        let leaving = (x[1] - x[0])
            .try_normalize(1e-12)
            .map_or(1.0, |d| d.dot(&dir));
        let give = (pull / leaving.max(0.3)).min(feed.left);
        let to = anchor + dir * give;
        self.anchor = Some(to);
        self.rope.x[0] = to;
        self.feed = Some(Feed {
            left: feed.left - give,
            ..feed
        });
        self.rope.solve_stretch_direct();
        self.rope.solve_stretch_direct();
    }

    /// A rope pulled taut (against the pinned end, or a knot pulled too hard) cannot stretch:
    /// it slips out of the fingers. The solve leaves a feasible rope within micrometres of its
    /// length, so a segment still 0.5 % long after it means the hand pulls the rope beyond
    /// its reach: the held rope is let go (the hand stays closed, now empty; the arm's program
    /// sees the rope dropped) and the length solved again, the rope now free at the hand.
    ///
    /// The same holds for rope pulled into itself: a loop or kink near the hand pulled closed
    /// jams, and what the hand pulls beyond that shows as overlap the contact solve cannot
    /// undo (the held rope is kinematic: the hand is infinitely strong). Overlap above 6 %
    /// of the diameter after [`World::finish_contacts`] while holding rope is such a jam: the
    /// rope slips from the fingers as when pulled taut (counted in `slips` and `jams`), and
    /// stops: the rope moving with the hand would otherwise fly on into the knot it had
    /// pulled tight.
    fn slip_if_taut(&mut self) -> bool {
        if !self.gripper.closed || self.gripper.held.is_empty() {
            return false;
        }
        let l = self.rope.rest;
        let taut = self
            .rope
            .x
            .windows(2)
            .any(|e| (e[1] - e[0]).norm() > 1.005 * l);
        let jammed = !taut && self.worst_overlap() > 0.06 * self.diameter();
        if jammed {
            self.stats.jams += 1;
        }
        let taut = taut || jammed;
        if taut {
            self.stats.slips += 1;
            self.open_gripper();
            self.gripper.closed = true;
            if jammed {
                // Free rope flying on after the slip pulled a knot from 0.6 to 1.2 mm overlap
                // in the benchmark (seed 4), and each substep of it was another jam.
                let rope = &mut self.rope;
                rope.x_prev.clone_from(&rope.x);
            }
            self.rope.solve_stretch_direct();
            self.rope.solve_stretch_direct();
        }
        taut
    }

    /// Friction and the final length solves move rope without looking at the contacts, and in
    /// a tight coil, a fold pulled tight or a stack pressed by the hand that can undo what the
    /// iterations achieved. So when two capsules still overlap by more than 5 % of the
    /// diameter, contacts are solved (repeated Gauss–Seidel passes until the overlap is under
    /// 2 %: a coil of many touching pieces needs several) and then the length, in turn, up to
    /// [`FINISH_ROUNDS`] rounds, ending with the length, the harder constraint. Rare: it costs
    /// nothing measurable in the benchmark. Rope that friction holds to the table is
    /// kinematic here, so a third of the way through, rope still pressed into rope that way
    /// comes loose ([`World::unstick_pressed`]): a loop pulled tight next to the pin against
    /// stuck rope was left 0.6–1.0 mm overlapping and jammed the hand 85 times in the
    /// benchmark's seed 1.
    ///
    /// These corrections only undo overlap the solve left; they are not motion, so they move
    /// the start-of-substep positions too and leave the velocities alone (made into velocity,
    /// pushing a tight coil apart whipped it at metres per second).
    fn finish_contacts(&mut self) {
        let d = self.diameter();
        if self.worst_overlap() <= 0.05 * d {
            return;
        }
        let before = self.rope.x.clone();
        for round in 0..FINISH_ROUNDS {
            if self.worst_overlap() <= 0.05 * d {
                break;
            }
            if round == FINISH_ROUNDS / 3 {
                self.unstick_pressed(0.05 * d);
            }
            for _ in 0..12 {
                self.project_contacts(false);
                if self.worst_overlap() <= 0.02 * d {
                    break;
                }
            }
            self.project_table();
            self.rope.solve_stretch_direct();
            self.rope.solve_stretch_direct();
            self.lift_onto_table();
        }
        let rope = &mut self.rope;
        for (i, was) in before.iter().enumerate() {
            if rope.w[i] > 0.0 {
                rope.x_prev[i] += rope.x[i] - was;
            }
        }
    }

    /// Rope pressed into rope so hard that contact cannot separate it is pushed harder than
    /// friction holds: the stuck particles of every pair still overlapping by more than
    /// `over`, and of the segments next to them, come loose for the rest of the solve.
    fn unstick_pressed(&mut self, over: f64) {
        let n = self.rope.x.len();
        let mut loose = Vec::new();
        for (i, j, overlap) in self.pair_overlaps() {
            if overlap > over {
                for k in [i, j] {
                    loose.extend(k.saturating_sub(1)..(k + 3).min(n));
                }
            }
        }
        for k in loose {
            if self.stuck[k] {
                self.stuck[k] = false;
                self.loose[k] = true;
                self.rope.w[k] = self.rope.w_free;
                self.stats.releases += 1;
            }
        }
    }

    /// The deepest overlap of two capsules among the contact candidates (m; 0 when none).
    fn worst_overlap(&self) -> f64 {
        self.pair_overlaps().map(|(_, _, o)| o).fold(0.0, f64::max)
    }

    /// Each contact candidate's segments and overlap (m; negative when apart).
    fn pair_overlaps(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let d = self.diameter();
        let x = &self.rope.x;
        self.grid.pairs.iter().map(move |p| {
            let (i, j) = (p.a as usize, p.b as usize);
            (
                i,
                j,
                d - segment_distance(&x[i], &x[i + 1], &x[j], &x[j + 1]),
            )
        })
    }

    /// Free rope a little below the table top (a correction of micrometres after a length
    /// solve) is put back on it, with no friction.
    fn lift_onto_table(&mut self) {
        let r = self.rope.spec.diameter / 2.0;
        let rope = &mut self.rope;
        for i in 0..rope.x.len() {
            let p = rope.x[i];
            if rope.w[i] > 0.0
                && p.z < r
                && p.z > -0.5 * self.table.thickness
                && self.table.over(&p)
            {
                rope.x[i].z = r;
            }
        }
    }

    /// End-of-substep checks: pass-throughs, penetration, stretch.
    fn guard(&mut self) {
        let d = self.diameter();
        let r = d / 2.0;
        let x = &self.rope.x;
        let mut pen: f64 = 0.0;
        let mut pen_at = (0, 0);
        for p in &self.grid.pairs {
            let (i, j) = (p.a as usize, p.b as usize);
            let dist = segment_distance(&x[i], &x[i + 1], &x[j], &x[j + 1]);
            if d - dist > pen {
                pen = d - dist;
                pen_at = (i, j);
            }
            if p.side != 0
                && let Some(now) = crossing_side(&x[i], &x[i + 1], &x[j], &x[j + 1], 1.5 * d)
                && now != p.side
            {
                self.stats.pass_throughs += 1;
                if self.stats.events.len() < 16 {
                    self.stats.events.push(PassThrough {
                        time: self.time,
                        segment_a: i,
                        segment_b: j,
                    });
                }
            }
        }
        for (i, p) in x.iter().enumerate() {
            if self.table.over(p) && p.z > -0.01 && r - p.z > pen {
                pen = r - p.z;
                pen_at = (i, usize::MAX);
            }
        }
        if pen > self.stats.max_penetration {
            self.stats.max_penetration = pen;
            self.stats.max_penetration_at = (self.time, pen_at.0, pen_at.1);
        }
        let l = self.rope.rest;
        for (i, e) in self.rope.x.windows(2).enumerate() {
            let st = ((e[1] - e[0]).norm() - l) / l;
            if st > self.stats.max_stretch {
                self.stats.max_stretch = st;
                self.stats.max_stretch_at = (self.time, i);
            }
        }
        self.stats.substeps += 1;
    }
}

/// Contact candidates: the capsules that can touch within this substep, from where they were
/// at its start (`x_prev`) to where they are predicted (`x`).
fn gather_candidates(grid: &mut Grid, rope: &Rope) {
    let (d, l) = (rope.spec.diameter, rope.rest);
    let min_gap = ((1.6 * d / l).ceil() as usize + 1).max(2);
    grid.gather(&rope.x, &rope.x_prev, min_gap, l + 1.5 * d, 1.5 * d);
}

/// A random smooth path for the rope: from a pin 2 cm outside a table edge, onto the table and in along a curve of random, smoothly varying curvature that stays inside
/// the camera's view with a margin and never comes near itself.
fn random_path(
    spec: &RopeSpec,
    seed: u64,
    camera: &Camera,
    edge: Option<Edge>,
) -> Result<(Vec<P3>, Table), SimError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let edge = edge.unwrap_or(match rng.random_range(0..4) {
        0 => Edge::Bottom,
        1 => Edge::Top,
        2 => Edge::Left,
        _ => Edge::Right,
    });
    let table = Table::with_standing_edge(camera, edge);
    let r = spec.diameter / 2.0;
    let view = Table::for_camera(camera, 0.0);
    let near = Table::for_camera(camera, 0.025);
    let margin = 0.03 + spec.diameter;
    let (vx, vy) = (view.max_x - margin, view.max_y - margin);
    let ds = 0.002;
    for _attempt in 0..2000 {
        let along: f64 = rng.random_range(-0.6..0.6);
        // Edge point, outward normal.
        let (e, out) = match edge {
            Edge::Bottom => (
                V3::new(along * near.max_x, near.min_y, 0.0),
                V3::new(0.0, -1.0, 0.0),
            ),
            Edge::Top => (
                V3::new(along * near.max_x, near.max_y, 0.0),
                V3::new(0.0, 1.0, 0.0),
            ),
            Edge::Left => (
                V3::new(near.min_x, along * near.max_y, 0.0),
                V3::new(-1.0, 0.0, 0.0),
            ),
            Edge::Right => (
                V3::new(near.max_x, along * near.max_y, 0.0),
                V3::new(1.0, 0.0, 0.0),
            ),
        };
        // Pinned 2 cm beyond the edge, level with the table top: the rope runs off the table
        // and out of the image there.
        let pin = e + out * 0.02 + V3::new(0.0, 0.0, r);
        let lip = e + V3::new(0.0, 0.0, r);
        let mut pts = vec![pin, lip];
        let mut used = (lip - pin).norm();
        let inward = -out;
        let mut heading = inward.y.atan2(inward.x) + rng.random_range(-0.5..0.5);
        let k0: f64 = rng.random_range(-3.0..3.0);
        let amps: Vec<(f64, f64, f64)> = (1..=3)
            .map(|k| {
                (
                    rng.random_range(-1.0..1.0) * 12.0 / k as f64,
                    k as f64,
                    rng.random_range(0.0..std::f64::consts::TAU),
                )
            })
            .collect();
        let rest = spec.length - used;
        let mut p = lip;
        let mut s = 0.0;
        let mut ok = true;
        while s < rest {
            let kappa = k0
                + amps
                    .iter()
                    .map(|(a, k, ph)| a * (std::f64::consts::TAU * k * s / rest + ph).sin())
                    .sum::<f64>();
            heading += kappa * ds;
            p += V3::new(heading.cos(), heading.sin(), 0.0) * ds;
            s += ds;
            used += ds;
            // Past the first few cm the rope must be well inside the view.
            if s > 0.12 && (p.x.abs() > vx || p.y.abs() > vy) {
                ok = false;
                break;
            }
            pts.push(p);
        }
        if !ok {
            continue;
        }
        // Clearance: points more than 4 d apart along the rope stay 3 d apart in space.
        let gap = ((4.0 * spec.diameter) / ds).ceil() as usize + 1;
        let clear2 = (3.0 * spec.diameter).powi(2);
        let step = 2;
        let mut clear = true;
        'outer: for i in (1..pts.len()).step_by(step) {
            for j in ((i + gap)..pts.len()).step_by(step) {
                if (pts[i] - pts[j]).norm_squared() < clear2 {
                    clear = false;
                    break 'outer;
                }
            }
        }
        if clear {
            let _ = used;
            return Ok((pts.into_iter().map(P3::from).collect(), table));
        }
    }
    Err(SimError::NoStartState { seed })
}

/// How the standing end gives rope: as the paper's rope trailed off the table and out of
/// view, the cell's rope runs off the table's edge from a reserve below it, and rope pulled
/// taut from the table is drawn over the edge (the hanging rope weighs a few grams: a pull
/// that lifts or drags rope on the table draws it). Modelled by the pin, out of view, moving
/// along the line the rope leaves the table by, toward the table, by what the rope from it is
/// pulled long, until the reserve is used up.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Feed {
    /// Unit vector in the table plane, from the pin toward the table (x, y).
    pub direction: [f64; 2],
    /// Rope still to give (m).
    pub left: f64,
}

impl Feed {
    /// The cell's feed for a rope laid along `path` from its pin: drawn in along the path's
    /// first segment, with the whole reserve ([`FEED_RESERVE_M`]). None for a path whose first
    /// two points coincide in the table plane.
    pub fn along_first_segment(path: &[P3]) -> Option<Feed> {
        let d = (path.get(1)? - path.first()?).xy().try_normalize(1e-9)?;
        Some(Feed {
            direction: [d.x, d.y],
            left: FEED_RESERVE_M,
        })
    }
}

/// The rope the standing end gives (m): the pin starts 4.5 cm outside the camera's view and
/// stops 1.5 cm outside it, so the standing end never comes into view (the camera drawn by the
/// reality gap is off by up to a centimetre) and vision still finds the rope at the border.
pub const FEED_RESERVE_M: f64 = 0.03;

#[cfg(test)]
mod tests {
    use super::*;

    /// Rope that friction holds to the table is kinematic in the solve; pressed into rope
    /// held the same way, no contact pass can move either. Both come loose and are pushed
    /// apart instead of being left overlapping.
    #[test]
    fn rope_pressed_into_rope_stuck_on_the_table_comes_loose_and_is_pushed_apart() {
        let spec = RopeSpec::preset("bench").unwrap();
        let (d, r) = (spec.diameter, spec.diameter / 2.0);
        // A hairpin on the table whose legs lie 0.7 diameters apart: 30 % overlap.
        let gap = 0.7 * d;
        let path = [
            P3::new(-0.25, 0.0, r),
            P3::new(0.25, 0.0, r),
            P3::new(0.25, gap, r),
            P3::new(-0.30, gap, r),
        ];
        let table = Table::for_camera(&Camera::default(), 0.5);
        let mut world = World::new(spec, &path, Some(100), table, false).unwrap();
        for i in 0..world.rope.x.len() {
            world.stuck[i] = true;
            world.rope.w[i] = 0.0;
        }
        gather_candidates(&mut world.grid, &world.rope);
        assert!(world.worst_overlap() > 0.25 * d);
        world.finish_contacts();
        assert!(
            world.worst_overlap() <= 0.05 * d,
            "left overlapping {:.2} mm",
            world.worst_overlap() * 1e3
        );
        assert!(world.stats.releases > 0);
    }
}
