//! Small 3-D vector maths, ray intersection with the analytic primitives the worlds are built
//! from, and 2-D footprints for collision. Everything is f32: the renderer casts ~16k rays a
//! frame and precision beyond a millimetre buys nothing at 64x64.

use std::ops::{Add, Mul, Sub};

#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct V3 {
    pub x: f32,
    pub y: f32,
    pub z: f32,
}

impl V3 {
    pub const fn new(x: f32, y: f32, z: f32) -> Self {
        V3 { x, y, z }
    }
    pub fn dot(self, o: V3) -> f32 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    pub fn norm(self) -> f32 {
        self.dot(self).sqrt()
    }
    pub fn normalized(self) -> V3 {
        self * (1.0 / self.norm())
    }
}

impl Add for V3 {
    type Output = V3;
    fn add(self, o: V3) -> V3 {
        V3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl Sub for V3 {
    type Output = V3;
    fn sub(self, o: V3) -> V3 {
        V3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl Mul<f32> for V3 {
    type Output = V3;
    fn mul(self, s: f32) -> V3 {
        V3::new(self.x * s, self.y * s, self.z * s)
    }
}

/// A solid the renderer can intersect. Boxes are yawed about the vertical axis; cylinders and
/// cones stand upright (a cone's apex is at `z1`); that covers furniture and every object.
#[derive(Clone, Copy, Debug)]
pub enum Shape {
    Box {
        cx: f32,
        cy: f32,
        hx: f32,
        hy: f32,
        /// cos and sin of the yaw, precomputed for the hot loop.
        cos: f32,
        sin: f32,
        z0: f32,
        z1: f32,
    },
    Cylinder {
        cx: f32,
        cy: f32,
        r: f32,
        z0: f32,
        z1: f32,
    },
    Sphere {
        c: V3,
        r: f32,
    },
    Cone {
        cx: f32,
        cy: f32,
        r: f32,
        z0: f32,
        z1: f32,
    },
}

/// What a ray hit: distance, outward normal and surface coordinates for texturing
/// (`u` runs around or along the surface in metres, `v` is height or the second face axis).
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f32,
    pub n: V3,
    pub u: f32,
    pub v: f32,
}

impl Shape {
    pub fn new_box(cx: f32, cy: f32, hx: f32, hy: f32, yaw: f32, z0: f32, z1: f32) -> Shape {
        Shape::Box { cx, cy, hx, hy, cos: yaw.cos(), sin: yaw.sin(), z0, z1 }
    }

    /// Axis-aligned bounds (min, max) in world coordinates, for screen-space culling.
    pub fn aabb(&self) -> (V3, V3) {
        match *self {
            Shape::Box { cx, cy, hx, hy, cos, sin, z0, z1 } => {
                let ex = hx * cos.abs() + hy * sin.abs();
                let ey = hx * sin.abs() + hy * cos.abs();
                (V3::new(cx - ex, cy - ey, z0), V3::new(cx + ex, cy + ey, z1))
            }
            Shape::Cylinder { cx, cy, r, z0, z1 } | Shape::Cone { cx, cy, r, z0, z1 } => {
                (V3::new(cx - r, cy - r, z0), V3::new(cx + r, cy + r, z1))
            }
            Shape::Sphere { c, r } => (c - V3::new(r, r, r), c + V3::new(r, r, r)),
        }
    }

    /// Nearest intersection with `t` in (t_min, t_max), if any. The camera is assumed outside.
    #[inline]
    pub fn intersect(&self, o: V3, d: V3, t_min: f32, t_max: f32) -> Option<Hit> {
        let (t, part) = self.nearest(o, d, t_min, t_max)?;
        Some(self.surface(o, d, t, part))
    }

    /// The distance and part of [`Shape::intersect`]'s hit, without its normal and surface
    /// coordinates (which need `atan2` on round solids): what a visibility test needs.
    #[inline]
    pub fn nearest(&self, o: V3, d: V3, t_min: f32, t_max: f32) -> Option<(f32, Part)> {
        match *self {
            Shape::Box { cx, cy, hx, hy, cos, sin, z0, z1 } => {
                let (lox, loy, ldx, ldy) = box_frame(o, d, cx, cy, cos, sin);
                let mut t0 = t_min;
                let mut t1 = t_max;
                let mut axis = 3u8;
                let mut positive = false;
                for (k, (oo, dd, lo, hi)) in
                    [(lox, ldx, -hx, hx), (loy, ldy, -hy, hy), (o.z, d.z, z0, z1)].into_iter().enumerate()
                {
                    if dd.abs() < 1e-9 {
                        if oo < lo || oo > hi {
                            return None;
                        }
                        continue;
                    }
                    let inv = 1.0 / dd;
                    let (mut ta, mut tb) = ((lo - oo) * inv, (hi - oo) * inv);
                    let mut swapped = false;
                    if ta > tb {
                        std::mem::swap(&mut ta, &mut tb);
                        swapped = true;
                    }
                    if ta > t0 {
                        t0 = ta;
                        axis = k as u8;
                        positive = swapped;
                    }
                    if tb < t1 {
                        t1 = tb;
                    }
                    if t0 > t1 {
                        return None;
                    }
                }
                if axis == 3 {
                    return None; // origin inside the box
                }
                Some((t0, Part::Face { axis, positive }))
            }
            Shape::Cylinder { cx, cy, r, z0, z1 } => {
                let px = o.x - cx;
                let py = o.y - cy;
                let a = d.x * d.x + d.y * d.y;
                if a > 1e-12 {
                    let b = px * d.x + py * d.y;
                    let c = px * px + py * py - r * r;
                    let disc = b * b - a * c;
                    if disc >= 0.0 {
                        let t = (-b - disc.sqrt()) / a;
                        if t > t_min && t < t_max {
                            let z = o.z + d.z * t;
                            if z >= z0 && z <= z1 {
                                return Some((t, Part::Side));
                            }
                        }
                    }
                }
                // Caps: the top when looking down on it, the bottom when looking up.
                let zc = if o.z > z1 {
                    z1
                } else if o.z < z0 {
                    z0
                } else {
                    return None;
                };
                if d.z.abs() > 1e-9 {
                    return cap(px, py, r, zc - o.z, d, t_min, t_max);
                }
                None
            }
            Shape::Sphere { c, r } => {
                let p = o - c;
                let b = p.dot(d);
                let cc = p.dot(p) - r * r;
                let a = d.dot(d);
                let disc = b * b - a * cc;
                if disc < 0.0 {
                    return None;
                }
                let t = (-b - disc.sqrt()) / a;
                if t <= t_min || t >= t_max {
                    return None;
                }
                Some((t, Part::Side))
            }
            Shape::Cone { cx, cy, r, z0, z1 } => {
                // Side: x^2 + y^2 = k^2 (z1 - z)^2 with k = r / h, that is
                // (px + dx t)^2 + (py + dy t)^2 - k2 (pz - dz t)^2 = 0.
                let (k2, px, py, pz, c) = cone_terms(o, cx, cy, r, z0, z1);
                let a = d.x * d.x + d.y * d.y - k2 * d.z * d.z;
                let b = px * d.x + py * d.y + k2 * pz * d.z;
                if a.abs() > 1e-12 {
                    let disc = b * b - a * c;
                    if disc >= 0.0 {
                        let sq = disc.sqrt();
                        let (mut ta, mut tb) = ((-b - sq) / a, (-b + sq) / a);
                        if ta > tb {
                            std::mem::swap(&mut ta, &mut tb);
                        }
                        for t in [ta, tb] {
                            if t > t_min && t < t_max {
                                let z = o.z + d.z * t;
                                if z >= z0 && z <= z1 {
                                    return Some((t, Part::Side));
                                }
                            }
                        }
                    }
                }
                if o.z < z0 && d.z > 1e-9 {
                    return cap(px, py, r, z0 - o.z, d, t_min, t_max);
                }
                None
            }
        }
    }

    /// The hit at distance `t` on `part`, as [`Shape::nearest`] found them.
    #[inline]
    pub fn surface(&self, o: V3, d: V3, t: f32, part: Part) -> Hit {
        match (*self, part) {
            (Shape::Box { cx, cy, hx, hy, cos, sin, .. }, Part::Face { axis, positive }) => {
                let (lox, loy, ldx, ldy) = box_frame(o, d, cx, cy, cos, sin);
                let sign = if positive { 1.0 } else { -1.0 };
                let lx = lox + ldx * t;
                let ly = loy + ldy * t;
                let z = o.z + d.z * t;
                let (n, u, v) = match axis {
                    0 => (V3::new(sign * cos, sign * sin, 0.0), ly + hy, z),
                    1 => (V3::new(-sign * sin, sign * cos, 0.0), lx + hx, z),
                    _ => (V3::new(0.0, 0.0, sign), lx + hx, ly + hy),
                };
                Hit { t, n, u, v }
            }
            (Shape::Cylinder { cx, cy, r, .. }, Part::Side) => {
                let hx = o.x - cx + d.x * t;
                let hy = o.y - cy + d.y * t;
                let z = o.z + d.z * t;
                Hit { t, n: V3::new(hx / r, hy / r, 0.0), u: hy.atan2(hx) * r, v: z }
            }
            (Shape::Cylinder { cx, cy, z1, .. }, Part::Cap) => {
                let hx = o.x - cx + d.x * t;
                let hy = o.y - cy + d.y * t;
                Hit { t, n: V3::new(0.0, 0.0, if o.z > z1 { 1.0 } else { -1.0 }), u: hx, v: hy }
            }
            (Shape::Sphere { c, r }, _) => {
                let n = (o - c + d * t) * (1.0 / r);
                Hit { t, n, u: n.y.atan2(n.x) * r, v: n.z.asin() * r }
            }
            (Shape::Cone { cx, cy, r, z0, z1 }, Part::Side) => {
                let k = r / (z1 - z0);
                let hx = o.x - cx + d.x * t;
                let hy = o.y - cy + d.y * t;
                let z = o.z + d.z * t;
                let rho = (hx * hx + hy * hy).sqrt().max(1e-6);
                let n = V3::new(hx / rho, hy / rho, k).normalized();
                Hit { t, n, u: hy.atan2(hx) * r, v: z }
            }
            (Shape::Cone { cx, cy, .. }, _) => {
                let hx = o.x - cx + d.x * t;
                let hy = o.y - cy + d.y * t;
                Hit { t, n: V3::new(0.0, 0.0, -1.0), u: hx, v: hy }
            }
            (shape, part) => unreachable!("{part:?} is not a part of {shape:?}"),
        }
    }
}

/// Where a ray from (px, py) relative to a round solid's axis, `dz` below (or above) the plane
/// of its flat end, meets that end of radius `r`, if it does within (t_min, t_max).
#[inline]
fn cap(px: f32, py: f32, r: f32, dz: f32, d: V3, t_min: f32, t_max: f32) -> Option<(f32, Part)> {
    let t = dz / d.z;
    if t > t_min && t < t_max {
        let hx = px + d.x * t;
        let hy = py + d.y * t;
        if hx * hx + hy * hy <= r * r {
            return Some((t, Part::Cap));
        }
    }
    None
}

/// A box's frame: the origin and direction rotated by -yaw about the box's centre.
#[inline]
fn box_frame(o: V3, d: V3, cx: f32, cy: f32, cos: f32, sin: f32) -> (f32, f32, f32, f32) {
    let (lox, loy) = box_origin(o, cx, cy, cos, sin);
    (lox, loy, d.x * cos + d.y * sin, -d.x * sin + d.y * cos)
}

/// The origin in a box's frame (the part of [`box_frame`] its rays share).
#[inline]
pub(super) fn box_origin(o: V3, cx: f32, cy: f32, cos: f32, sin: f32) -> (f32, f32) {
    let px = o.x - cx;
    let py = o.y - cy;
    (px * cos + py * sin, -px * sin + py * cos)
}

/// The terms of a cone's side that do not depend on the ray: k^2 with k = r / h, the origin
/// relative to the axis (px, py) and below the apex (pz), and the quadric's constant term.
#[inline]
pub(super) fn cone_terms(o: V3, cx: f32, cy: f32, r: f32, z0: f32, z1: f32) -> (f32, f32, f32, f32, f32) {
    let k = r / (z1 - z0);
    let k2 = k * k;
    let px = o.x - cx;
    let py = o.y - cy;
    let pz = z1 - o.z;
    (k2, px, py, pz, px * px + py * py - k2 * pz * pz)
}

/// The part of a solid a ray meets: what [`Shape::surface`] needs besides the distance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// A box's face: the slab's axis in the box's frame (0: x, 1: y, 2: z) and whether the
    /// ray enters it on the slab's positive side.
    Face { axis: u8, positive: bool },
    /// The curved surface of a cylinder, sphere or cone.
    Side,
    /// A cylinder's or cone's flat end.
    Cap,
}

/// A solid's shadow on the floor, for collision and distance checks.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Footprint {
    Circle { cx: f32, cy: f32, r: f32 },
    Rect { cx: f32, cy: f32, hx: f32, hy: f32, yaw: f32 },
}

impl Footprint {
    /// Distance from point (x, y) to the footprint's boundary (0 inside it).
    pub fn distance(&self, x: f32, y: f32) -> f32 {
        match *self {
            Footprint::Circle { cx, cy, r } => (((x - cx).powi(2) + (y - cy).powi(2)).sqrt() - r).max(0.0),
            Footprint::Rect { cx, cy, hx, hy, yaw } => {
                let (s, c) = yaw.sin_cos();
                let px = x - cx;
                let py = y - cy;
                let lx = px * c + py * s;
                let ly = -px * s + py * c;
                let qx = (lx.abs() - hx).max(0.0);
                let qy = (ly.abs() - hy).max(0.0);
                (qx * qx + qy * qy).sqrt()
            }
        }
    }

    pub fn center(&self) -> (f32, f32) {
        match *self {
            Footprint::Circle { cx, cy, .. } | Footprint::Rect { cx, cy, .. } => (cx, cy),
        }
    }

    /// The closed curve `gap` metres outside the boundary, by `n` points (a map's success zone):
    /// along each ray from the centre, the point whose [`distance`](Self::distance) is `gap`,
    /// found by bisection, which is exact for the convex shapes a footprint has.
    pub fn contour(&self, gap: f32, n: usize) -> Vec<(f32, f32)> {
        let (cx, cy) = self.center();
        let reach = match *self {
            Footprint::Circle { r, .. } => r,
            Footprint::Rect { hx, hy, .. } => hx.hypot(hy),
        } + gap;
        (0..n)
            .map(|i| {
                let (s, c) = (i as f32 / n as f32 * std::f32::consts::TAU).sin_cos();
                let (mut lo, mut hi) = (0.0f32, reach);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if self.distance(cx + mid * c, cy + mid * s) < gap {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                (cx + hi * c, cy + hi * s)
            })
            .collect()
    }

    /// The boundary as a closed polygon (a circle by `n` points), for drawing maps.
    pub fn outline(&self, n: usize) -> Vec<(f32, f32)> {
        match *self {
            Footprint::Circle { cx, cy, r } => (0..n)
                .map(|i| {
                    let a = i as f32 / n as f32 * std::f32::consts::TAU;
                    (cx + r * a.cos(), cy + r * a.sin())
                })
                .collect(),
            Footprint::Rect { cx, cy, hx, hy, yaw } => {
                let (s, c) = yaw.sin_cos();
                [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
                    .into_iter()
                    .map(|(lx, ly)| (cx + lx * c - ly * s, cy + lx * s + ly * c))
                    .collect()
            }
        }
    }

    /// Radius of the smallest circle about the centre that holds the footprint.
    pub fn bounding_radius(&self) -> f32 {
        match *self {
            Footprint::Circle { r, .. } => r,
            Footprint::Rect { hx, hy, .. } => (hx * hx + hy * hy).sqrt(),
        }
    }
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f32) -> f32 {
    let mut a = a % std::f32::consts::TAU;
    if a > std::f32::consts::PI {
        a -= std::f32::consts::TAU;
    } else if a <= -std::f32::consts::PI {
        a += std::f32::consts::TAU;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A circle and a turned rectangle: one footprint of each shape.
    fn both_footprints() -> [Footprint; 2] {
        [
            Footprint::Circle { cx: 1.0, cy: 2.0, r: 0.5 },
            Footprint::Rect { cx: -1.0, cy: 0.5, hx: 0.3, hy: 0.1, yaw: 0.7 },
        ]
    }

    #[test]
    fn outlines_lie_on_the_footprint_boundary() {
        for f in both_footprints() {
            for (x, y) in f.outline(16) {
                // On the boundary: outside by nothing, and a step outward leaves it.
                assert!(f.distance(x, y) < 1e-5, "{f:?} at ({x}, {y})");
                let (cx, cy) = f.center();
                assert!(f.distance(cx + (x - cx) * 1.1, cy + (y - cy) * 1.1) > 1e-3);
            }
        }
    }

    #[test]
    fn contours_keep_their_gap_from_the_boundary() {
        for f in both_footprints() {
            let ring = f.contour(0.5, 48);
            assert_eq!(ring.len(), 48);
            for (x, y) in ring {
                assert!((f.distance(x, y) - 0.5).abs() < 1e-4, "{f:?} at ({x}, {y}): {}", f.distance(x, y));
            }
        }
    }

    fn ray_at(shape: &Shape, o: V3, d: V3) -> Option<f32> {
        shape.intersect(o, d.normalized(), 1e-4, 100.0).map(|h| h.t)
    }

    #[test]
    fn box_hits_at_its_face_for_any_yaw() {
        for yaw in [0.0f32, 0.3, 1.2, -2.0] {
            // A cube is symmetric under yaw by 90 degrees only; use the centre ray, whose entry
            // distance depends on the yaw through the face it meets.
            let b = Shape::new_box(2.0, 0.0, 0.5, 0.5, yaw, 0.0, 1.0);
            let t = ray_at(&b, V3::new(0.0, 0.0, 0.5), V3::new(1.0, 0.0, 0.0)).unwrap();
            let (c, s) = (yaw.cos().abs(), yaw.sin().abs());
            let expect = 2.0 - 0.5 / c.max(s);
            assert!((t - expect).abs() < 1e-4, "yaw {yaw}: {t} vs {expect}");
        }
        let b = Shape::new_box(2.0, 0.0, 0.5, 0.5, 0.0, 0.0, 1.0);
        assert!(ray_at(&b, V3::new(0.0, 0.0, 1.5), V3::new(1.0, 0.0, 0.0)).is_none());
        // Looking down onto the top face.
        let h = b.intersect(V3::new(2.0, 0.0, 3.0), V3::new(0.0, 0.0, -1.0), 0.0, 10.0).unwrap();
        assert!((h.t - 2.0).abs() < 1e-5 && h.n.z > 0.99);
    }

    #[test]
    fn cylinder_sphere_cone_distances() {
        let cyl = Shape::Cylinder { cx: 3.0, cy: 0.0, r: 0.5, z0: 0.0, z1: 1.0 };
        assert!((ray_at(&cyl, V3::new(0.0, 0.0, 0.5), V3::new(1.0, 0.0, 0.0)).unwrap() - 2.5).abs() < 1e-4);
        let top = cyl.intersect(V3::new(3.0, 0.0, 2.0), V3::new(0.0, 0.0, -1.0), 0.0, 10.0).unwrap();
        assert!((top.t - 1.0).abs() < 1e-5);
        let sph = Shape::Sphere { c: V3::new(3.0, 0.0, 0.5), r: 0.5 };
        assert!((ray_at(&sph, V3::new(0.0, 0.0, 0.5), V3::new(1.0, 0.0, 0.0)).unwrap() - 2.5).abs() < 1e-4);
        // A cone of base radius 0.5 and height 1: at z = 0.5 its radius is 0.25.
        let cone = Shape::Cone { cx: 3.0, cy: 0.0, r: 0.5, z0: 0.0, z1: 1.0 };
        assert!((ray_at(&cone, V3::new(0.0, 0.0, 0.5), V3::new(1.0, 0.0, 0.0)).unwrap() - 2.75).abs() < 1e-4);
        assert!(ray_at(&cone, V3::new(0.0, 0.0, 1.2), V3::new(1.0, 0.0, 0.0)).is_none());
    }

    #[test]
    fn footprint_distances() {
        let c = Footprint::Circle { cx: 0.0, cy: 0.0, r: 1.0 };
        assert!((c.distance(3.0, 0.0) - 2.0).abs() < 1e-6);
        assert_eq!(c.distance(0.5, 0.0), 0.0);
        let r = Footprint::Rect { cx: 0.0, cy: 0.0, hx: 1.0, hy: 0.5, yaw: std::f32::consts::FRAC_PI_2 };
        // Rotated by 90 degrees, the long side lies along y.
        assert!((r.distance(0.0, 2.0) - 1.0).abs() < 1e-5);
        assert!((r.distance(1.5, 0.0) - 1.0).abs() < 1e-5);
    }

    #[test]
    fn wrap_angle_range() {
        for a in [-10.0f32, -3.2, 0.0, 3.2, 7.0] {
            let w = wrap_angle(a);
            assert!(w > -std::f32::consts::PI - 1e-6 && w <= std::f32::consts::PI + 1e-6);
            assert!(((w - a) / std::f32::consts::TAU).round() * std::f32::consts::TAU - (w - a) < 1e-4);
        }
    }
}
