//! Worlds: a room, its furniture, the task's objects, and the per-episode appearance
//! (light, textures, colour bias, camera). A [`World`] is pure data; rendering and collision
//! read it, nothing mutates it during an episode.

use super::geom::{Footprint, Shape, V3};
use super::texture::{Material, Pattern};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::f32::consts::PI;

/// Robot radius in metres (a TurtleBot 2 base).
pub const ROBOT_RADIUS: f32 = 0.18;

/// Robot pose in the world frame: x, y in metres, theta counter-clockwise from +x in radians.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    pub x: f32,
    pub y: f32,
    pub theta: f32,
}

impl Pose {
    pub fn new(x: f32, y: f32, theta: f32) -> Self {
        Pose { x, y, theta }
    }

    /// The heading change (radians, wrapped to +-pi) that faces `point` from this pose: where
    /// the expert, the privileged policy and the steering diagnostic steer.
    pub fn bearing_to(self, point: (f32, f32)) -> f32 {
        super::geom::wrap_angle((point.1 - self.y).atan2(point.0 - self.x) - self.theta)
    }

    /// The pose after an action (dx forward, dy left, dtheta) expressed in this pose's frame.
    pub fn apply(self, a: [f32; 3]) -> Pose {
        let (s, c) = self.theta.sin_cos();
        Pose::new(
            self.x + a[0] * c - a[1] * s,
            self.y + a[0] * s + a[1] * c,
            super::geom::wrap_angle(self.theta + a[2]),
        )
    }

    /// The action that takes this pose to `next`, in this pose's frame.
    pub fn action_to(self, next: Pose) -> [f32; 3] {
        let (s, c) = self.theta.sin_cos();
        let wx = next.x - self.x;
        let wy = next.y - self.y;
        [wx * c + wy * s, -wx * s + wy * c, super::geom::wrap_angle(next.theta - self.theta)]
    }
}

/// Object classes in the id mask.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum MaskId {
    None = 0,
    Floor = 1,
    Wall = 2,
    Ceiling = 3,
    Furniture = 4,
    Target = 5,
    Distractor = 6,
    Obstacle = 7,
    Clutter = 8,
}

/// The task presets of the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// Office approach task: drive to one of seven target objects and stop facing it.
    Lab,
    /// Gazebo-style obstacle task: go around an obstacle to a construction barrel.
    Sim,
}

impl Preset {
    pub fn name(self) -> &'static str {
        match self {
            Preset::Lab => "lab",
            Preset::Sim => "sim",
        }
    }
    pub fn parse(s: &str) -> Option<Preset> {
        match s {
            "lab" => Some(Preset::Lab),
            "sim" => Some(Preset::Sim),
            _ => None,
        }
    }
}

/// The objects a robot may be asked to approach.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TargetKind {
    AirFilter,
    GroceryBag,
    Volleyball,
    TrashCan,
    Cone,
    CardboardBox,
    Plant,
    /// The `sim` preset's orange-and-white construction barrel.
    Barrel,
}

impl TargetKind {
    pub const LAB: [TargetKind; 7] = [
        TargetKind::AirFilter,
        TargetKind::GroceryBag,
        TargetKind::Volleyball,
        TargetKind::TrashCan,
        TargetKind::Cone,
        TargetKind::CardboardBox,
        TargetKind::Plant,
    ];
    pub fn name(self) -> &'static str {
        match self {
            TargetKind::AirFilter => "air-filter",
            TargetKind::GroceryBag => "grocery-bag",
            TargetKind::Volleyball => "volleyball",
            TargetKind::TrashCan => "trash-can",
            TargetKind::Cone => "cone",
            TargetKind::CardboardBox => "cardboard-box",
            TargetKind::Plant => "plant",
            TargetKind::Barrel => "barrel",
        }
    }
    pub fn parse(s: &str) -> Option<TargetKind> {
        TargetKind::LAB.into_iter().chain([TargetKind::Barrel]).find(|k| k.name() == s)
    }
}

/// The `sim` preset's obstacles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObstacleKind {
    BlueCylinder,
    /// A wooden crate: square, brown, planked; different from the cylinder in shape and colour.
    Crate,
}

impl ObstacleKind {
    pub const ALL: [ObstacleKind; 2] = [ObstacleKind::BlueCylinder, ObstacleKind::Crate];
    pub fn name(self) -> &'static str {
        match self {
            ObstacleKind::BlueCylinder => "blue-cylinder",
            ObstacleKind::Crate => "crate",
        }
    }
    pub fn parse(s: &str) -> Option<ObstacleKind> {
        ObstacleKind::ALL.into_iter().find(|k| k.name() == s)
    }
}

/// The six inner faces of the room.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoomSurface {
    Floor,
    Ceiling,
    WallEast,
    WallWest,
    WallNorth,
    WallSouth,
}

impl RoomSurface {
    /// The face's normal, into the room.
    pub fn normal(self) -> V3 {
        match self {
            RoomSurface::Floor => V3::new(0.0, 0.0, 1.0),
            RoomSurface::Ceiling => V3::new(0.0, 0.0, -1.0),
            RoomSurface::WallEast => V3::new(-1.0, 0.0, 0.0),
            RoomSurface::WallWest => V3::new(1.0, 0.0, 0.0),
            RoomSurface::WallNorth => V3::new(0.0, -1.0, 0.0),
            RoomSurface::WallSouth => V3::new(0.0, 1.0, 0.0),
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub struct Primitive {
    pub shape: Shape,
    pub material: Material,
    pub id: MaskId,
}

/// Camera intrinsics and mounting. Square images, so one field of view serves both axes.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct CameraSpec {
    pub size: usize,
    /// Field of view in radians.
    pub hfov: f32,
    /// Height of the optical centre above the floor, metres.
    pub height: f32,
    /// Pitch in radians, positive up.
    pub pitch: f32,
    /// Standard deviation of the additive sensor noise, in [0, 1] intensity units.
    pub noise: f32,
}

impl CameraSpec {
    /// Nominal TurtleBot 2 camera: 64x64, 60 degrees, 0.45 m.
    pub fn nominal() -> Self {
        CameraSpec { size: 64, hfov: 60f32.to_radians(), height: 0.45, pitch: -3f32.to_radians(), noise: 0.012 }
    }
}

#[derive(Clone, Copy, Debug)]
pub struct Light {
    /// Unit vector towards the light.
    pub dir: V3,
    pub ambient: f32,
    pub diffuse: f32,
    pub tint: [f32; 3],
}

/// A room with everything in it and how it looks in this episode.
#[derive(Clone, Debug)]
pub struct World {
    pub width: f32,
    pub depth: f32,
    pub height: f32,
    pub floor: Material,
    pub wall: Material,
    pub ceiling: Material,
    pub prims: Vec<Primitive>,
    /// Every solid the robot can touch, apart from the walls.
    pub solids: Vec<(MaskId, Footprint)>,
    pub light: Light,
    pub camera: CameraSpec,
    pub noise_seed: u32,
}

impl World {
    /// Where a ray from inside the room meets the floor, ceiling or a wall: (t, normal, surface).
    #[inline]
    pub fn room_hit(&self, o: V3, d: V3) -> (f32, V3, RoomSurface) {
        let tx = if d.x > 0.0 {
            (self.width - o.x) / d.x
        } else if d.x < 0.0 {
            -o.x / d.x
        } else {
            f32::MAX
        };
        let ty = if d.y > 0.0 {
            (self.depth - o.y) / d.y
        } else if d.y < 0.0 {
            -o.y / d.y
        } else {
            f32::MAX
        };
        let tz = if d.z > 0.0 {
            (self.height - o.z) / d.z
        } else if d.z < 0.0 {
            -o.z / d.z
        } else {
            f32::MAX
        };
        let (t, surface) = if tz <= tx && tz <= ty {
            (tz, if d.z < 0.0 { RoomSurface::Floor } else { RoomSurface::Ceiling })
        } else if tx <= ty {
            (tx, if d.x > 0.0 { RoomSurface::WallEast } else { RoomSurface::WallWest })
        } else {
            (ty, if d.y > 0.0 { RoomSurface::WallNorth } else { RoomSurface::WallSouth })
        };
        (t, surface.normal(), surface)
    }

    pub fn room_albedo(&self, surface: RoomSurface, p: V3) -> (MaskId, [f32; 3]) {
        let (id, material, u, v) = self.room_texture(surface, p);
        (id, material.albedo(u, v))
    }

    /// What a room surface is, its material and the texture coordinates of its point `p`
    /// (each wall's offset keeps the walls' patterns from lining up at the corners).
    #[inline]
    pub fn room_texture(&self, surface: RoomSurface, p: V3) -> (MaskId, &Material, f32, f32) {
        match surface {
            RoomSurface::Floor => (MaskId::Floor, &self.floor, p.x, p.y),
            RoomSurface::Ceiling => (MaskId::Ceiling, &self.ceiling, p.x, p.y),
            RoomSurface::WallEast => (MaskId::Wall, &self.wall, p.y + 50.0, p.z),
            RoomSurface::WallWest => (MaskId::Wall, &self.wall, p.y, p.z),
            RoomSurface::WallNorth => (MaskId::Wall, &self.wall, p.x + 100.0, p.z),
            RoomSurface::WallSouth => (MaskId::Wall, &self.wall, p.x + 150.0, p.z),
        }
    }

    /// Free distance from (x, y) to the nearest wall or solid, ignoring solids of class `skip`.
    pub fn clearance(&self, x: f32, y: f32, skip: &[MaskId]) -> f32 {
        let mut c = x.min(y).min(self.width - x).min(self.depth - y);
        for (id, f) in &self.solids {
            if !skip.contains(id) {
                c = c.min(f.distance(x, y));
            }
        }
        c
    }

    pub fn inside(&self, x: f32, y: f32) -> bool {
        x > 0.0 && y > 0.0 && x < self.width && y < self.depth
    }
}

/// How the expert demonstrates. The paper's demonstrations are a person teleoperating the
/// robot toward the target, so `human` is the default: a smooth pursuit with mild correlated
/// heading noise, speed variation and over- or under-steering. `recovering` adds swerves
/// (22-45 degrees on lab, about every two seconds) and the recoveries from them: recovery data
/// of the kind DART injects on purpose, which is known to cure behavioral cloning's
/// compounding errors, so it is a sweep axis, not a given.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ExpertStyle {
    #[default]
    Human,
    Recovering,
}

impl ExpertStyle {
    pub const ALL: [ExpertStyle; 2] = [ExpertStyle::Human, ExpertStyle::Recovering];

    pub fn name(self) -> &'static str {
        match self {
            ExpertStyle::Human => "human",
            ExpertStyle::Recovering => "recovering",
        }
    }

    pub fn parse(s: &str) -> Option<ExpertStyle> {
        Self::ALL.into_iter().find(|e| e.name() == s)
    }

    /// The style of data and configs written before the style was a choice.
    pub fn recovering() -> ExpertStyle {
        ExpertStyle::Recovering
    }
}

/// Options that choose a scenario's task objects; `None` draws them from the seed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ScenarioSpec {
    pub target: Option<TargetKind>,
    pub obstacle: Option<ObstacleKind>,
    /// Lab only: add a look-alike of the target about as far from the robot.
    pub distractor: bool,
    /// How the scenario's expert drives (its world does not depend on it).
    pub expert: ExpertStyle,
    /// How hard the placement and the robot's actuation are (datasets: always standard).
    #[serde(default)]
    pub protocol: TrialProtocol,
}

/// How hard a closed-loop trial is. `standard` is the placement the demonstrations come from
/// (lab: the target 1.6-3.2 m away within 18 degrees of the start heading on a path kept
/// clear of clutter; sim: 3.0-4.2 m within 10 degrees) with actions executed exactly. `hard`
/// (a fisx extension) widens the bearing to [`HARD_BEARING_DEG`] (still inside the initial
/// 60 degree view), lab distances to [`HARD_LAB_MAX_DIST_M`], lets lab clutter stand near
/// the path, and perturbs every executed step ([`ActuationNoise::HARD`]): what a real robot
/// meets and the demonstrations never showed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrialProtocol {
    #[default]
    Standard,
    Hard,
}

impl TrialProtocol {
    pub const ALL: [TrialProtocol; 2] = [TrialProtocol::Standard, TrialProtocol::Hard];

    pub fn name(self) -> &'static str {
        match self {
            TrialProtocol::Standard => "standard",
            TrialProtocol::Hard => "hard",
        }
    }

    /// What each step of a trial under this protocol does to the commanded action.
    pub fn actuation(self) -> Option<ActuationNoise> {
        (self == TrialProtocol::Hard).then_some(ActuationNoise::HARD)
    }
}

/// `hard`: the largest bearing from the start heading to the target.
pub const HARD_BEARING_DEG: f32 = 27.0;
/// `hard`: the farthest lab target.
pub const HARD_LAB_MAX_DIST_M: f32 = 4.0;
/// `hard`: lab clutter may stand this close to the straight approach (centre to the line; the
/// robot's radius plus a target's half-width is about 0.36 m, so the approach stays passable).
pub const HARD_CLUTTER_PATH_M: f32 = 0.5;

/// Uniform, seeded errors of an executed step: the distance travelled scales by up to
/// `step_frac` either way, the heading change gains up to `heading_deg` degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuationNoise {
    pub step_frac: f32,
    pub heading_deg: f32,
}

impl ActuationNoise {
    /// The `hard` protocol's: step length +-10%, heading +-3 degrees.
    pub const HARD: ActuationNoise = ActuationNoise { step_frac: 0.1, heading_deg: 3.0 };
}

/// Where a trial may drive before it is out of bounds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TaskArea {
    /// The room: the paper counts as out of bounds "hitting a wall or running into a table",
    /// which the collision check already catches.
    #[default]
    Room,
    /// `sim` only: an invisible fence [`FENCE_PAD_M`] past the box around start and target,
    /// which ends a wide pass around the obstacle (lab trials keep the room).
    Fenced,
}

/// How far past the start-target box the `fenced` task area ends.
pub const FENCE_PAD_M: f32 = 1.5;

/// One episode's world and task, built deterministically from (preset, seed, spec).
#[derive(Clone, Debug)]
pub struct Scenario {
    pub preset: Preset,
    pub seed: u64,
    pub world: World,
    pub start: Pose,
    pub target: TargetKind,
    pub target_footprint: Footprint,
    pub obstacle: Option<(ObstacleKind, Footprint)>,
    pub distractor: Option<Footprint>,
    /// Task area (x0, y0, x1, y1): leaving it is out of bounds. The room unless fenced.
    pub arena: [f32; 4],
    /// How the expert demonstrates this scenario.
    pub expert: ExpertStyle,
    /// How hard the placement is and whether steps execute exactly.
    pub protocol: TrialProtocol,
}

fn jitter(rng: &mut StdRng, c: [f32; 3], bias: [f32; 3], amount: f32) -> [f32; 3] {
    let mut o = [0.0; 3];
    for k in 0..3 {
        o[k] = (c[k] * bias[k] * (1.0 + rng.gen_range(-amount..=amount))).clamp(0.0, 1.0);
    }
    o
}

/// Builds primitives for an object standing at (x, y).
struct Builder<'a> {
    prims: &'a mut Vec<Primitive>,
    rng: &'a mut StdRng,
    bias: [f32; 3],
}

impl Builder<'_> {
    fn mat(&mut self, a: [f32; 3], b: [f32; 3], p: Pattern, s: f32) -> Material {
        let a = jitter(self.rng, a, self.bias, 0.04);
        let b = jitter(self.rng, b, self.bias, 0.04);
        Material::new(a, b, p, s).with_seed(self.rng.gen())
    }

    fn push(&mut self, shape: Shape, material: Material, id: MaskId) {
        self.prims.push(Primitive { shape, material, id });
    }

    /// A target-like object; returns its footprint.
    fn target(&mut self, kind: TargetKind, x: f32, y: f32, yaw: f32, scale: f32, id: MaskId) -> Footprint {
        let s = scale;
        match kind {
            TargetKind::AirFilter => {
                let m = self.mat([0.86, 0.87, 0.9], [0.22, 0.23, 0.26], Pattern::HStripes, 0.03);
                self.push(Shape::new_box(x, y, 0.16 * s, 0.16 * s, yaw, 0.0, 0.42 * s), m, id);
                let top = self.mat([0.3, 0.32, 0.36], [0.3, 0.32, 0.36], Pattern::Plain, 1.0);
                self.push(Shape::new_box(x, y, 0.16 * s, 0.16 * s, yaw, 0.42 * s, 0.56 * s), top, id);
                Footprint::Rect { cx: x, cy: y, hx: 0.16 * s, hy: 0.16 * s, yaw }
            }
            TargetKind::GroceryBag => {
                let m = self.mat([0.66, 0.48, 0.3], [0.5, 0.35, 0.2], Pattern::Noise, 0.05);
                self.push(Shape::new_box(x, y, 0.17 * s, 0.11 * s, yaw, 0.0, 0.38 * s), m, id);
                let greens = self.mat([0.2, 0.7, 0.15], [0.1, 0.45, 0.1], Pattern::Noise, 0.03);
                self.push(Shape::Sphere { c: V3::new(x, y, 0.4 * s), r: 0.1 * s }, greens, id);
                Footprint::Rect { cx: x, cy: y, hx: 0.17 * s, hy: 0.11 * s, yaw }
            }
            TargetKind::Volleyball => {
                let m = self.mat([0.95, 0.9, 0.3], [0.15, 0.3, 0.85], Pattern::Blocks, 0.05);
                self.push(Shape::Sphere { c: V3::new(x, y, 0.12 * s), r: 0.12 * s }, m, id);
                Footprint::Circle { cx: x, cy: y, r: 0.12 * s }
            }
            TargetKind::TrashCan => {
                let m = self.mat([0.16, 0.38, 0.22], [0.1, 0.26, 0.15], Pattern::VStripes, 0.045);
                self.push(Shape::Cylinder { cx: x, cy: y, r: 0.18 * s, z0: 0.0, z1: 0.6 * s }, m, id);
                let rim = self.mat([0.08, 0.08, 0.08], [0.08, 0.08, 0.08], Pattern::Plain, 1.0);
                self.push(Shape::Cylinder { cx: x, cy: y, r: 0.195 * s, z0: 0.6 * s, z1: 0.65 * s }, rim, id);
                Footprint::Circle { cx: x, cy: y, r: 0.195 * s }
            }
            TargetKind::Cone => {
                let m = self.mat([0.98, 0.42, 0.05], [0.95, 0.95, 0.95], Pattern::HStripes, 0.12);
                self.push(Shape::Cone { cx: x, cy: y, r: 0.16 * s, z0: 0.03, z1: 0.6 * s }, m, id);
                let base = self.mat([0.1, 0.1, 0.1], [0.1, 0.1, 0.1], Pattern::Plain, 1.0);
                self.push(Shape::new_box(x, y, 0.19 * s, 0.19 * s, yaw, 0.0, 0.03), base, id);
                Footprint::Rect { cx: x, cy: y, hx: 0.19 * s, hy: 0.19 * s, yaw }
            }
            TargetKind::CardboardBox => {
                let m = self.mat([0.76, 0.58, 0.36], [0.66, 0.5, 0.3], Pattern::Noise, 0.1);
                self.push(Shape::new_box(x, y, 0.22 * s, 0.2 * s, yaw, 0.0, 0.36 * s), m, id);
                let tape = self.mat([0.85, 0.8, 0.65], [0.85, 0.8, 0.65], Pattern::Plain, 1.0);
                self.push(Shape::new_box(x, y, 0.225 * s, 0.03 * s, yaw, 0.36 * s - 0.2 * s, 0.365 * s), tape, id);
                Footprint::Rect { cx: x, cy: y, hx: 0.22 * s, hy: 0.2 * s, yaw }
            }
            TargetKind::Plant => {
                let pot = self.mat([0.72, 0.34, 0.2], [0.6, 0.28, 0.16], Pattern::HStripes, 0.2);
                self.push(Shape::Cylinder { cx: x, cy: y, r: 0.14 * s, z0: 0.0, z1: 0.28 * s }, pot, id);
                let leaves = self.mat([0.2, 0.55, 0.16], [0.04, 0.25, 0.06], Pattern::Noise, 0.05);
                self.push(Shape::Sphere { c: V3::new(x, y, 0.5 * s), r: 0.25 * s }, leaves, id);
                Footprint::Circle { cx: x, cy: y, r: 0.25 * s }
            }
            TargetKind::Barrel => {
                let m = self.mat([0.98, 0.45, 0.06], [0.96, 0.96, 0.94], Pattern::HStripes, 0.15);
                self.push(Shape::Cylinder { cx: x, cy: y, r: 0.29 * s, z0: 0.0, z1: 0.9 * s }, m, id);
                Footprint::Circle { cx: x, cy: y, r: 0.29 * s }
            }
        }
    }

    fn obstacle(&mut self, kind: ObstacleKind, x: f32, y: f32, yaw: f32) -> Footprint {
        match kind {
            ObstacleKind::BlueCylinder => {
                let m = self.mat([0.12, 0.25, 0.85], [0.12, 0.25, 0.85], Pattern::Plain, 1.0);
                self.push(Shape::Cylinder { cx: x, cy: y, r: 0.25, z0: 0.0, z1: 0.8 }, m, MaskId::Obstacle);
                Footprint::Circle { cx: x, cy: y, r: 0.25 }
            }
            ObstacleKind::Crate => {
                let m = self.mat([0.58, 0.4, 0.2], [0.3, 0.2, 0.1], Pattern::Planks, 0.12);
                self.push(Shape::new_box(x, y, 0.24, 0.24, yaw, 0.0, 0.55), m, MaskId::Obstacle);
                Footprint::Rect { cx: x, cy: y, hx: 0.24, hy: 0.24, yaw }
            }
        }
    }
}

/// Furniture against a wall, described in the wall's frame and then placed.
fn furnish_wall(b: &mut Builder, solids: &mut Vec<(MaskId, Footprint)>, room: (f32, f32), wall: usize, density: f32) {
    let (w, d) = room;
    let len = if wall.is_multiple_of(2) { w } else { d };
    // Wall frame: s runs along the wall, n points into the room.
    let place = |s: f32, n: f32| -> (f32, f32) {
        match wall {
            0 => (s, n),         // y = 0 wall
            1 => (w - n, s),     // x = w wall
            2 => (w - s, d - n), // y = d wall
            _ => (n, d - s),     // x = 0 wall
        }
    };
    let yaw = wall as f32 * PI / 2.0; // local x along the wall
    let mut s = b.rng.gen_range(0.2..0.8);
    while s < len - 0.6 {
        if b.rng.gen::<f32>() > density {
            s += b.rng.gen_range(0.5..1.5);
            continue;
        }
        let kind = b.rng.gen_range(0..3);
        let (width, depth) = match kind {
            0 => (b.rng.gen_range(1.2..1.6), 0.7),
            1 => (b.rng.gen_range(0.8..1.2), 0.36),
            _ => (0.5, 0.5),
        };
        if s + width > len - 0.2 {
            break;
        }
        let (cx, cy) = place(s + width / 2.0, depth / 2.0 + 0.02);
        let fp = Footprint::Rect { cx, cy, hx: width / 2.0, hy: depth / 2.0, yaw };
        match kind {
            0 => {
                // Desk: top, four legs, a monitor, and a chair in front.
                let wood = b.mat([0.55, 0.42, 0.3], [0.42, 0.3, 0.2], Pattern::Planks, 0.2);
                let metal = b.mat([0.25, 0.25, 0.27], [0.25, 0.25, 0.27], Pattern::Plain, 1.0);
                b.push(Shape::new_box(cx, cy, width / 2.0, depth / 2.0, yaw, 0.72, 0.76), wood, MaskId::Furniture);
                for (ls, ln) in [(0.05, 0.05), (width - 0.05, 0.05), (0.05, depth - 0.05), (width - 0.05, depth - 0.05)]
                {
                    let (lx, ly) = place(s + ls, ln + 0.02);
                    b.push(Shape::new_box(lx, ly, 0.025, 0.025, yaw, 0.0, 0.72), metal, MaskId::Furniture);
                }
                let screen = b.mat([0.05, 0.06, 0.08], [0.2, 0.35, 0.55], Pattern::Noise, 0.1);
                let (mx, my) = place(s + width / 2.0 + b.rng.gen_range(-0.2..0.2), 0.15);
                b.push(Shape::new_box(mx, my, 0.27, 0.025, yaw, 0.8, 1.12), screen, MaskId::Furniture);
                b.push(Shape::new_box(mx, my, 0.04, 0.04, yaw, 0.76, 0.8), metal, MaskId::Furniture);
                solids.push((MaskId::Furniture, fp));
                if b.rng.gen::<f32>() < 0.8 {
                    let cs = s + width / 2.0 + b.rng.gen_range(-0.25..0.25);
                    let (chx, chy) = place(cs, depth + 0.3);
                    let cyaw = yaw + b.rng.gen_range(-0.3..0.3);
                    let fabric = b.mat([0.15, 0.18, 0.35], [0.1, 0.1, 0.2], Pattern::Noise, 0.04);
                    b.push(Shape::new_box(chx, chy, 0.23, 0.23, cyaw, 0.42, 0.5), fabric, MaskId::Furniture);
                    b.push(Shape::Cylinder { cx: chx, cy: chy, r: 0.03, z0: 0.05, z1: 0.42 }, metal, MaskId::Furniture);
                    b.push(Shape::Cylinder { cx: chx, cy: chy, r: 0.25, z0: 0.0, z1: 0.05 }, metal, MaskId::Furniture);
                    // Back rest on the side away from the desk.
                    let (bx, by) = place(cs, depth + 0.51);
                    b.push(Shape::new_box(bx, by, 0.22, 0.03, cyaw, 0.5, 0.95), fabric, MaskId::Furniture);
                    solids.push((MaskId::Furniture, Footprint::Circle { cx: chx, cy: chy, r: 0.3 }));
                }
            }
            1 => {
                // Shelf with books.
                let height = b.rng.gen_range(1.5..2.0);
                let books = b.mat([0.6, 0.15, 0.12], [0.15, 0.3, 0.55], Pattern::Blocks, 0.06);
                b.push(Shape::new_box(cx, cy, width / 2.0, depth / 2.0, yaw, 0.0, height), books, MaskId::Furniture);
                solids.push((MaskId::Furniture, fp));
            }
            _ => {
                // Filing cabinet.
                let height = b.rng.gen_range(0.7..1.1);
                let grey = b.mat([0.6, 0.62, 0.62], [0.45, 0.47, 0.48], Pattern::HStripes, 0.25);
                b.push(Shape::new_box(cx, cy, width / 2.0, depth / 2.0, yaw, 0.0, height), grey, MaskId::Furniture);
                solids.push((MaskId::Furniture, fp));
            }
        }
        s += width + b.rng.gen_range(0.1..0.6);
    }
}

/// Distance from point p to segment ab.
pub fn point_segment_distance(p: (f32, f32), a: (f32, f32), b: (f32, f32)) -> f32 {
    let (abx, aby) = (b.0 - a.0, b.1 - a.1);
    let l2 = abx * abx + aby * aby;
    let t = if l2 > 0.0 { (((p.0 - a.0) * abx + (p.1 - a.1) * aby) / l2).clamp(0.0, 1.0) } else { 0.0 };
    let (qx, qy) = (a.0 + abx * t, a.1 + aby * t);
    ((p.0 - qx).powi(2) + (p.1 - qy).powi(2)).sqrt()
}

/// Smallest clearance along a segment, sampled every 5 cm.
fn segment_clearance(world: &World, a: (f32, f32), b: (f32, f32), skip: &[MaskId]) -> f32 {
    let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
    let n = (len / 0.05).ceil().max(1.0) as usize;
    (0..=n)
        .map(|i| {
            let t = i as f32 / n as f32;
            world.clearance(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t, skip)
        })
        .fold(f32::MAX, f32::min)
}

impl Scenario {
    /// Builds the scenario for `seed`. Deterministic: the same arguments give the same world.
    pub fn generate(preset: Preset, seed: u64, spec: ScenarioSpec) -> Scenario {
        // Rejection sampling of placements; a fresh attempt re-derives everything so that
        // the result depends only on (preset, seed, spec).
        for attempt in 0..1000u64 {
            let mut rng = StdRng::seed_from_u64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ attempt);
            if let Some(s) = Self::try_generate(preset, seed, spec, &mut rng) {
                return s;
            }
        }
        panic!("could not place a {preset:?} scenario for seed {seed} in 1000 attempts");
    }

    /// The scenario with trials bounded by `area` (the room as generated, or on `sim` the fence).
    pub fn within(mut self, area: TaskArea) -> Scenario {
        if area == TaskArea::Fenced && self.preset == Preset::Sim {
            let (s, (tx, ty)) = (self.start, self.target_footprint.center());
            let (w, d) = (self.world.width, self.world.depth);
            self.arena = [
                (s.x.min(tx) - FENCE_PAD_M).max(0.0),
                (s.y.min(ty) - FENCE_PAD_M).max(0.0),
                (s.x.max(tx) + FENCE_PAD_M).min(w),
                (s.y.max(ty) + FENCE_PAD_M).min(d),
            ];
        }
        self
    }

    fn try_generate(preset: Preset, seed: u64, spec: ScenarioSpec, rng: &mut StdRng) -> Option<Scenario> {
        let (w, d, h, density) = match preset {
            Preset::Lab => (rng.gen_range(7.0..9.0), rng.gen_range(6.0..8.0), rng.gen_range(2.6..2.9), 0.75),
            Preset::Sim => (rng.gen_range(9.0..11.0), rng.gen_range(9.0..11.0), 3.0, 0.3),
        };
        let floor = match rng.gen_range(0..3) {
            0 => Material::new([0.62, 0.6, 0.56], [0.35, 0.34, 0.32], Pattern::Tiles, rng.gen_range(0.4..0.6)),
            1 => Material::new([0.55, 0.4, 0.26], [0.3, 0.2, 0.12], Pattern::Planks, rng.gen_range(0.12..0.2)),
            _ => Material::new([0.45, 0.47, 0.5], [0.3, 0.31, 0.34], Pattern::Checker, rng.gen_range(0.3..0.5)),
        }
        .with_seed(rng.gen());
        let wall_tone = [rng.gen_range(0.7..0.9), rng.gen_range(0.7..0.88), rng.gen_range(0.65..0.85)];
        let wainscot = [rng.gen_range(0.3..0.6), rng.gen_range(0.3..0.55), rng.gen_range(0.3..0.6)];
        let wall = Material::new(wall_tone, wainscot, Pattern::Wainscot, rng.gen_range(0.8..1.1)).with_seed(rng.gen());
        let ceiling = Material::new([0.88, 0.88, 0.86], [0.6, 0.6, 0.6], Pattern::Tiles, 0.6).with_seed(rng.gen());
        let elev = rng.gen_range(35f32..75.0).to_radians();
        let azim = rng.gen_range(0.0..2.0 * PI);
        let light = Light {
            dir: V3::new(elev.cos() * azim.cos(), elev.cos() * azim.sin(), elev.sin()),
            ambient: rng.gen_range(0.35..0.5),
            diffuse: rng.gen_range(0.45..0.7),
            tint: [rng.gen_range(0.95..1.05), 1.0, rng.gen_range(0.92..1.05)],
        };
        let camera = CameraSpec {
            height: rng.gen_range(0.4..0.5),
            pitch: rng.gen_range(-6f32..0.0).to_radians(),
            noise: rng.gen_range(0.008..0.016),
            ..CameraSpec::nominal()
        };
        let bias = [rng.gen_range(0.94..1.06), rng.gen_range(0.94..1.06), rng.gen_range(0.94..1.06)];
        let mut prims = Vec::new();
        let mut solids = Vec::new();
        let noise_seed: u32 = rng.gen();
        let mut b = Builder { prims: &mut prims, rng, bias };
        for wall_i in 0..4 {
            furnish_wall(&mut b, &mut solids, (w, d), wall_i, density);
        }
        let mut world = World {
            width: w,
            depth: d,
            height: h,
            floor,
            wall,
            ceiling,
            prims: Vec::new(),
            solids,
            light,
            camera,
            noise_seed,
        };
        // Start pose in the open.
        let margin = 0.8;
        let start = Pose::new(
            b.rng.gen_range(margin..w - margin),
            b.rng.gen_range(margin..d - margin),
            b.rng.gen_range(-PI..PI),
        );
        if world.clearance(start.x, start.y, &[]) < 0.6 {
            return None;
        }
        let hard = spec.protocol == TrialProtocol::Hard;
        let max_bearing = match (preset, hard) {
            (_, true) => HARD_BEARING_DEG,
            (Preset::Lab, false) => 18.0,
            (Preset::Sim, false) => 10.0,
        };
        let max_dist = match (preset, hard) {
            (Preset::Lab, true) => HARD_LAB_MAX_DIST_M,
            (Preset::Lab, false) => 3.2,
            (Preset::Sim, _) => 4.2,
        };
        let min_dist = if preset == Preset::Lab { 1.6 } else { 3.0 };
        let (dist, bearing) =
            (b.rng.gen_range(min_dist..max_dist), b.rng.gen_range(-max_bearing..max_bearing).to_radians());
        let heading = start.theta + bearing;
        let (tx, ty) = (start.x + dist * heading.cos(), start.y + dist * heading.sin());
        if !world.inside(tx, ty) || world.clearance(tx, ty, &[]) < 0.9 {
            return None;
        }
        let target = match (preset, spec.target) {
            (_, Some(t)) => t,
            (Preset::Lab, None) => TargetKind::LAB[b.rng.gen_range(0..7)],
            (Preset::Sim, None) => TargetKind::Barrel,
        };
        let yaw = b.rng.gen_range(-PI..PI);
        let target_fp = b.target(target, tx, ty, yaw, 1.0, MaskId::Target);
        // The straight approach must be free of furniture (the lab expert drives straight).
        if segment_clearance(&world, (start.x, start.y), (tx, ty), &[]) < ROBOT_RADIUS + 0.3 {
            return None;
        }
        world.solids.push((MaskId::Target, target_fp));
        let mut obstacle = None;
        let mut distractor = None;
        let ux = (tx - start.x) / dist;
        let uy = (ty - start.y) / dist;
        match preset {
            Preset::Sim => {
                let kind = spec.obstacle.unwrap_or(ObstacleKind::ALL[b.rng.gen_range(0..2)]);
                let f = b.rng.gen_range(0.42..0.58);
                let lat = b.rng.gen_range(-0.15..0.15);
                let (ox, oy) = (start.x + ux * dist * f - uy * lat, start.y + uy * dist * f + ux * lat);
                let yaw = b.rng.gen_range(-PI..PI);
                let fp = b.obstacle(kind, ox, oy, yaw);
                // Both detours must be free of furniture.
                let clear = fp.bounding_radius() + ROBOT_RADIUS + 0.65;
                for side in [-1.0f32, 1.0] {
                    let wx = ox - uy * clear * side;
                    let wy = oy + ux * clear * side;
                    let c1 = segment_clearance(&world, (start.x, start.y), (wx, wy), &[MaskId::Target]);
                    let c2 = segment_clearance(&world, (wx, wy), (tx, ty), &[MaskId::Target]);
                    if c1.min(c2) < ROBOT_RADIUS + 0.25 {
                        return None;
                    }
                }
                world.solids.push((MaskId::Obstacle, fp));
                obstacle = Some((kind, fp));
            }
            Preset::Lab => {
                if spec.distractor {
                    // A look-alike about as far away, off to one side but inside the view.
                    let side = if b.rng.gen::<bool>() { 1.0 } else { -1.0 };
                    let db = heading + side * b.rng.gen_range(14f32..22.0).to_radians();
                    let dd = dist + b.rng.gen_range(-0.25..0.25);
                    let rel = super::geom::wrap_angle(db - start.theta);
                    if rel.abs() > 27f32.to_radians() {
                        return None;
                    }
                    let (dx, dy) = (start.x + dd * db.cos(), start.y + dd * db.sin());
                    if !world.inside(dx, dy) || world.clearance(dx, dy, &[]) < 0.6 {
                        return None;
                    }
                    let save = b.bias;
                    b.bias = [
                        save[0] * b.rng.gen_range(0.85..1.15),
                        save[1] * b.rng.gen_range(0.85..1.15),
                        save[2] * b.rng.gen_range(0.85..1.15),
                    ];
                    let (yaw, scale) = (b.rng.gen_range(-PI..PI), b.rng.gen_range(0.9..1.1));
                    let fp = b.target(target, dx, dy, yaw, scale, MaskId::Distractor);
                    b.bias = save;
                    world.solids.push((MaskId::Distractor, fp));
                    distractor = Some(fp);
                }
                // Clutter: other targets away from the approach (hard: more of them, and near it).
                let (count, path_gap) = if hard { (1..5, HARD_CLUTTER_PATH_M) } else { (0..3, 1.0) };
                for _ in 0..b.rng.gen_range(count) {
                    let kind = TargetKind::LAB[b.rng.gen_range(0..7)];
                    if kind == target {
                        continue;
                    }
                    let (cx, cy) = (b.rng.gen_range(0.8..w - 0.8), b.rng.gen_range(0.8..d - 0.8));
                    let far_from_path = point_segment_distance((cx, cy), (start.x, start.y), (tx, ty)) > path_gap;
                    if far_from_path && world.clearance(cx, cy, &[]) > 0.6 {
                        let yaw = b.rng.gen_range(-PI..PI);
                        let fp = b.target(kind, cx, cy, yaw, 1.0, MaskId::Clutter);
                        world.solids.push((MaskId::Clutter, fp));
                    }
                }
            }
        }
        let arena = [0.0, 0.0, w, d];
        world.prims = prims;
        Some(Scenario {
            preset,
            seed,
            world,
            start,
            target,
            target_footprint: target_fp,
            obstacle,
            distractor,
            arena,
            expert: spec.expert,
            protocol: spec.protocol,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_action_round_trip() {
        let p = Pose::new(1.0, 2.0, 0.7);
        let a = [0.2, -0.05, 0.3];
        let q = p.apply(a);
        let b = p.action_to(q);
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() < 1e-5, "{a:?} vs {b:?}");
        }
        // dx moves along the heading, dy to the left of it.
        let r = Pose::new(0.0, 0.0, std::f32::consts::FRAC_PI_2).apply([1.0, 1.0, 0.0]);
        assert!((r.x + 1.0).abs() < 1e-5 && (r.y - 1.0).abs() < 1e-5);
    }

    #[test]
    fn trials_are_bounded_by_the_room_unless_fenced() {
        let scn = Scenario::generate(Preset::Sim, 3, ScenarioSpec::default());
        let (w, d) = (scn.world.width, scn.world.depth);
        assert_eq!(scn.arena, [0.0, 0.0, w, d]);
        let fenced = scn.clone().within(TaskArea::Fenced);
        let [x0, y0, x1, y1] = fenced.arena;
        let (s, t) = (scn.start, scn.target_footprint.center());
        assert!(x0 <= s.x.min(t.0) && x1 >= s.x.max(t.0) && y0 <= s.y.min(t.1) && y1 >= s.y.max(t.1));
        assert!((x1 - x0) * (y1 - y0) < w * d, "the fence encloses less than the room");
        let lab = Scenario::generate(Preset::Lab, 3, ScenarioSpec::default());
        assert_eq!(lab.clone().within(TaskArea::Fenced).arena, lab.arena, "lab trials keep the room");
    }

    /// `hard` widens what `standard` places (bearing, lab distance, clutter by the path) and
    /// stays within its stated bounds; the standard placements are the datasets' own.
    #[test]
    fn the_hard_protocol_places_wider_farther_and_closer_to_clutter() {
        let hard = ScenarioSpec { protocol: TrialProtocol::Hard, ..Default::default() };
        let geometry = |scn: &Scenario| {
            let (tx, ty) = scn.target_footprint.center();
            let (dx, dy) = (tx - scn.start.x, ty - scn.start.y);
            let bearing = super::super::geom::wrap_angle(dy.atan2(dx) - scn.start.theta).to_degrees().abs();
            let near = scn
                .world
                .solids
                .iter()
                .filter(|(id, _)| *id == MaskId::Clutter)
                .map(|(_, f)| point_segment_distance(f.center(), (scn.start.x, scn.start.y), (tx, ty)))
                .fold(f32::MAX, f32::min);
            (bearing, (dx * dx + dy * dy).sqrt(), near)
        };
        for preset in [Preset::Lab, Preset::Sim] {
            let (mut wide, mut far, mut near) = (0, 0, 0);
            for seed in 0..60 {
                let (b, d, c) = geometry(&Scenario::generate(preset, seed, ScenarioSpec::default()));
                let standard_max = if preset == Preset::Lab { 18.0 } else { 10.0 };
                assert!(b <= standard_max + 0.01 && d <= 4.2 + 0.01, "standard {preset:?} {seed}: {b} deg, {d} m");
                assert!(c > 1.0, "standard clutter keeps 1 m from the approach: {c}");
                let scn = Scenario::generate(preset, seed, hard);
                assert_eq!(scn.protocol, TrialProtocol::Hard);
                let (b, d, c) = geometry(&scn);
                assert!(b <= HARD_BEARING_DEG + 0.01 && d <= HARD_LAB_MAX_DIST_M.max(4.2) + 0.01, "{b} deg, {d} m");
                assert!(c > HARD_CLUTTER_PATH_M, "{c}");
                wide += usize::from(b > standard_max);
                far += usize::from(d > 3.2);
                near += usize::from(c < 1.0);
            }
            assert!(wide >= 10, "{preset:?}: {wide} of 60 hard placements beyond the standard bearing");
            if preset == Preset::Lab {
                assert!(far >= 5 && near >= 5, "lab: {far} farther than 3.2 m, {near} with clutter within 1 m");
            }
        }
    }

    #[test]
    fn scenarios_are_deterministic_and_valid() {
        for preset in [Preset::Lab, Preset::Sim] {
            for seed in 0..20 {
                let a = Scenario::generate(preset, seed, ScenarioSpec::default());
                let b = Scenario::generate(preset, seed, ScenarioSpec::default());
                assert_eq!(a.start, b.start);
                assert_eq!(a.world.prims.len(), b.world.prims.len());
                assert!(a.world.clearance(a.start.x, a.start.y, &[]) >= 0.6);
                assert_eq!(preset == Preset::Sim, a.obstacle.is_some());
            }
        }
    }
}
