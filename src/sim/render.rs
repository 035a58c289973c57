//! Per-pixel analytic ray casting of a [`World`] from the robot's camera.
//!
//! Each output pixel averages a 2x2 grid of rays (supersampling), so a 64x64 frame casts
//! 16,384 rays. To keep that above a thousand frames a second on one core, every primitive's
//! world box is projected to the screen once per frame and a ray only tests the primitives
//! whose screen rectangle holds it. A row's rays find what they see eight at a time
//! ([`RowHits`]), and each run of rays on one surface is textured together.

use super::geom::V3;
use super::raycast::RowHits;
use super::texture::{hash01, Material};
use super::world::{MaskId, Pose, World};

/// What the camera sees: RGB, the object-id of each pixel ([`MaskId`] values) and the
/// distance along the centre ray in metres.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub size: usize,
    /// Row-major, 3 bytes a pixel.
    pub rgb: Vec<u8>,
    pub mask: Vec<u8>,
    pub depth: Vec<f32>,
}

impl Frame {
    pub fn mask_count(&self, id: MaskId) -> usize {
        self.mask.iter().filter(|&&m| m == id as u8).count()
    }
}

/// Supersampling factor per axis.
const SS: usize = 2;

/// The nearest a hit may be along a ray (rays start at the camera, outside every solid).
const T_MIN: f32 = 1e-3;

/// Camera basis for one pose.
struct Camera {
    eye: V3,
    fwd: V3,
    right: V3,
    up: V3,
    tan_half: f32,
}

impl Camera {
    fn new(world: &World, pose: Pose) -> Camera {
        let (st, ct) = pose.theta.sin_cos();
        let (sp, cp) = world.camera.pitch.sin_cos();
        Camera {
            eye: V3::new(pose.x, pose.y, world.camera.height),
            fwd: V3::new(ct * cp, st * cp, sp),
            right: V3::new(st, -ct, 0.0),
            up: V3::new(-ct * sp, -st * sp, cp),
            tan_half: (world.camera.hfov * 0.5).tan(),
        }
    }

    /// Screen rectangle (u0, u1, v0, v1) in ray coordinates covering a world box, or None
    /// when the box is entirely behind the camera or off screen.
    fn project_box(&self, lo: V3, hi: V3, n: i32) -> Option<[i32; 4]> {
        const NEAR: f32 = 0.05;
        let (mut u0, mut u1, mut v0, mut v1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
        let corner = |k: usize| {
            V3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            ) - self.eye
        };
        let mut add = |rel: V3, d: f32| {
            let sx = rel.dot(self.right) / (d * self.tan_half);
            let sy = rel.dot(self.up) / (d * self.tan_half);
            let u = (sx + 1.0) * 0.5 * n as f32;
            let v = (1.0 - sy) * 0.5 * n as f32;
            u0 = u0.min(u);
            u1 = u1.max(u);
            v0 = v0.min(v);
            v1 = v1.max(v);
        };
        let depth: [f32; 8] = std::array::from_fn(|k| corner(k).dot(self.fwd));
        if depth.iter().all(|&d| d < NEAR) {
            return None;
        }
        for k in 0..8 {
            if depth[k] >= NEAR {
                add(corner(k), depth[k]);
            }
            // Where an edge crosses the near plane, its crossing point bounds the visible part.
            for bit in [1, 2, 4] {
                let j = k | bit;
                if j != k && (depth[k] < NEAR) != (depth[j] < NEAR) {
                    let f = (NEAR - depth[k]) / (depth[j] - depth[k]);
                    let p = corner(k) + (corner(j) - corner(k)) * f;
                    add(p, NEAR);
                }
            }
        }
        let r = [u0.floor() as i32 - 1, u1.ceil() as i32 + 1, v0.floor() as i32 - 1, v1.ceil() as i32 + 1];
        if r[1] < 0 || r[0] >= n || r[3] < 0 || r[2] >= n {
            return None;
        }
        Some([r[0].max(0), r[1].min(n - 1), r[2].max(0), r[3].min(n - 1)])
    }
}

/// Reusable buffers so that rendering a sequence allocates nothing per frame.
#[derive(Default)]
pub struct Renderer {
    rects: Vec<(u16, [i32; 4])>,
    /// Primitives whose screen rectangle holds the current row: (index, u0, u1).
    row: Vec<(u16, i32, i32)>,
    /// The current row's ray directions and what they meet first.
    dirs: Vec<V3>,
    hits: RowHits,
    color: Vec<[f32; 3]>,
    ids: Vec<u8>,
    dist: Vec<f32>,
    /// The current row's hits: each ray's texture coordinates and normal, and then its albedo
    /// as planes (the surfaces' materials are kept per frame, since they borrow the world).
    tex_u: Vec<f32>,
    tex_v: Vec<f32>,
    normal: Vec<V3>,
    albedo: [Vec<f32>; 3],
    noise: SensorNoise,
}

impl Renderer {
    pub fn new() -> Self {
        Self::default()
    }

    /// Renders the view from `pose`. `frame_index` only seeds the sensor noise, so the same
    /// world, pose and index always give the same frame.
    pub fn render(&mut self, world: &World, pose: Pose, frame_index: u32) -> Frame {
        let size = world.camera.size;
        let n = size * SS;
        let cam = Camera::new(world, pose);
        self.rects.clear();
        for (i, p) in world.prims.iter().enumerate() {
            let (lo, hi) = p.shape.aabb();
            if let Some(r) = cam.project_box(lo, hi, n as i32) {
                self.rects.push((i as u16, r));
            }
        }
        self.color.resize(n * n, [0.0; 3]);
        self.ids.resize(n * n, 0);
        self.dist.resize(n * n, 0.0);
        let mut material: Vec<&Material> = vec![&world.floor; n];
        self.tex_u.resize(n, 0.0);
        self.tex_v.resize(n, 0.0);
        self.normal.resize(n, V3::new(0.0, 0.0, 0.0));
        self.albedo.iter_mut().for_each(|a| a.resize(n, 0.0));
        let light = world.light.dir;
        let inv_n = 1.0 / n as f32;
        for vi in 0..n {
            self.row.clear();
            for &(i, r) in &self.rects {
                if r[2] <= vi as i32 && vi as i32 <= r[3] {
                    self.row.push((i, r[0], r[1]));
                }
            }
            let sy = (1.0 - 2.0 * (vi as f32 + 0.5) * inv_n) * cam.tan_half;
            let base = cam.fwd + cam.up * sy;
            // Cast the row's rays, eight at a time; then what each one sees, with the surface of
            // the primitive it sees; the texture comes after, a run of rays on one surface at a
            // time.
            self.dirs.clear();
            self.dirs.extend((0..n).map(|ui| {
                let sx = (2.0 * (ui as f32 + 0.5) * inv_n - 1.0) * cam.tan_half;
                base + cam.right * sx
            }));
            self.hits.cast(world, cam.eye, &self.dirs, &self.row, T_MIN);
            for (ui, seen) in material.iter_mut().enumerate() {
                let d = self.dirs[ui];
                let (t, m, n_hit, id, u, v) = match self.hits.prim[ui] {
                    RowHits::NONE => {
                        let (t, surface) = (self.hits.t_room[ui], self.hits.room[ui]);
                        let (id, m, u, v) = world.room_texture(surface, cam.eye + d * t);
                        (t, m, surface.normal(), id, u, v)
                    }
                    pi => {
                        let prim = &world.prims[pi as usize];
                        let h = prim.shape.surface(cam.eye, d, self.hits.t[ui], self.hits.part[ui]);
                        (h.t, &prim.material, h.n, prim.id, h.u, h.v)
                    }
                };
                let k = vi * n + ui;
                (*seen, self.normal[ui], self.tex_u[ui], self.tex_v[ui]) = (m, n_hit, u, v);
                self.ids[k] = id as u8;
                self.dist[k] = t * d.norm();
            }
            let [ar, ag, ab] = &mut self.albedo;
            let mut i = 0;
            while i < n {
                let j = (i + 1..n).find(|&j| !std::ptr::eq(material[j], material[i])).unwrap_or(n);
                material[i].albedo_into(
                    &self.tex_u[i..j],
                    &self.tex_v[i..j],
                    &mut ar[i..j],
                    &mut ag[i..j],
                    &mut ab[i..j],
                );
                i = j;
            }
            for ui in 0..n {
                let lambert = self.normal[ui].dot(light).max(0.0);
                let shade = world.light.ambient + world.light.diffuse * lambert;
                self.color[vi * n + ui] = [
                    ar[ui] * shade * world.light.tint[0],
                    ag[ui] * shade * world.light.tint[1],
                    ab[ui] * shade * world.light.tint[2],
                ];
            }
        }
        self.resolve(world, size, frame_index)
    }

    /// Averages the supersamples, adds sensor noise and quantises.
    fn resolve(&mut self, world: &World, size: usize, frame_index: u32) -> Frame {
        let n = size * SS;
        let mut rgb = vec![0u8; size * size * 3];
        let mut mask = vec![0u8; size * size];
        let mut depth = vec![0f32; size * size];
        let noise = self.noise.of(world, size, frame_index);
        for y in 0..size {
            for x in 0..size {
                let mut acc = [0.0f32; 3];
                let mut d = 0.0;
                let mut ids = [0u8; SS * SS];
                for sy in 0..SS {
                    for sx in 0..SS {
                        let k = (y * SS + sy) * n + x * SS + sx;
                        let c = self.color[k];
                        acc[0] += c[0];
                        acc[1] += c[1];
                        acc[2] += c[2];
                        d += self.dist[k];
                        ids[sy * SS + sx] = self.ids[k];
                    }
                }
                let o = y * size + x;
                mask[o] = majority(&ids);
                depth[o] = d / (SS * SS) as f32;
                for c in 0..3 {
                    let v = acc[c] / (SS * SS) as f32 + noise[o * 3 + c];
                    // In [0.5, 255.5]: truncating through i32 is `as u8`, and vectorises.
                    rgb[o * 3 + c] = (v.clamp(0.0, 1.0) * 255.0 + 0.5) as i32 as u8;
                }
            }
        }
        Frame { size, rgb, mask, depth }
    }
}

/// A frame's sensor noise, per pixel and channel, kept for the next frame with the same seed:
/// a decision's candidate views share their frame index, so they share their noise.
#[derive(Default)]
struct SensorNoise {
    key: Option<(u32, u32, usize)>,
    values: Vec<f32>,
}

impl SensorNoise {
    fn of(&mut self, world: &World, size: usize, frame_index: u32) -> &[f32] {
        let seed = world.noise_seed ^ frame_index.wrapping_mul(0x27d4_eb2d);
        let sigma = world.camera.noise;
        let key = (seed, sigma.to_bits(), size);
        if self.key != Some(key) {
            self.values.clear();
            self.values.extend((0..(size * size * 3) as u32).map(|h| {
                // Triangular noise (sum of two uniforms) is close enough to Gaussian here.
                let e = hash01(h ^ seed) + hash01(h.wrapping_mul(0x1656_67b1) ^ seed) - 1.0;
                e * sigma * 1.22
            }));
            self.key = Some(key);
        }
        &self.values
    }
}

fn majority(ids: &[u8]) -> u8 {
    let mut best = ids[0];
    let mut best_n = 0;
    for &a in ids {
        let n = ids.iter().filter(|&&b| b == a).count();
        if n > best_n {
            best = a;
            best_n = n;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::world::{Preset, Scenario, ScenarioSpec};

    #[test]
    fn rendering_is_deterministic_and_noise_follows_the_frame_index() {
        let scn = Scenario::generate(Preset::Lab, 4, ScenarioSpec::default());
        let a = Renderer::new().render(&scn.world, scn.start, 3);
        let b = Renderer::new().render(&scn.world, scn.start, 3);
        assert_eq!(a, b);
        let c = Renderer::new().render(&scn.world, scn.start, 4);
        assert_eq!(a.mask, c.mask);
        assert_ne!(a.rgb, c.rgb, "sensor noise differs between frames");
        let diff: f64 =
            a.rgb.iter().zip(&c.rgb).map(|(x, y)| (*x as f64 - *y as f64).abs()).sum::<f64>() / a.rgb.len() as f64;
        assert!(diff < 8.0, "the noise is mild: mean abs difference {diff}");
    }

    /// FNV-1a over the bits of every frame along 24 scenarios' expert paths, both presets.
    fn frames_digest() -> u64 {
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut eat = |bytes: &[u8]| {
            for &b in bytes {
                h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        let mut r = Renderer::new();
        for preset in [Preset::Lab, Preset::Sim] {
            for seed in 0..12 {
                let scn = Scenario::generate(preset, 500 + seed, ScenarioSpec::default());
                let demo = crate::sim::demonstrate(&scn, seed, false);
                let step = (demo.poses.len() / 6).max(1);
                for (i, p) in demo.poses.iter().step_by(step).enumerate() {
                    let f = r.render(&scn.world, *p, i as u32);
                    eat(&f.rgb);
                    eat(&f.mask);
                    f.depth.iter().for_each(|d| eat(&d.to_bits().to_le_bytes()));
                }
            }
        }
        h
    }

    /// Every dataset, cached future and trial is made of these frames: a change to the
    /// renderer that moves one bit changes every number downstream, so it must be on purpose.
    /// Speed work keeps this digest; a deliberate change to the look updates it.
    #[test]
    fn the_renderer_gives_the_same_frames_bit_for_bit() {
        assert_eq!(frames_digest(), 4_796_483_419_939_712_044, "renderer output changed");
    }

    #[test]
    fn mask_and_depth_describe_the_view() {
        let scn = Scenario::generate(Preset::Sim, 9, ScenarioSpec::default());
        let f = Renderer::new().render(&scn.world, scn.start, 0);
        assert_eq!((f.rgb.len(), f.mask.len(), f.depth.len()), (64 * 64 * 3, 64 * 64, 64 * 64));
        // Looking straight ahead at head height: floor below, ceiling or wall above.
        assert_eq!(f.mask[63 * 64 + 32], MaskId::Floor as u8);
        assert!(f.depth.iter().all(|d| d.is_finite() && *d > 0.0));
        // The bottom row sees the floor close by: nearer than the top row.
        assert!(f.depth[63 * 64 + 32] < f.depth[32]);
        assert!(f.mask.iter().any(|&m| m == MaskId::Obstacle as u8 || m == MaskId::Target as u8));
    }
}
