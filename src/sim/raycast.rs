//! Which surface each ray of a row meets first, eight rays at a time.
//!
//! This is the renderer's visibility pass: the room's distance and face, then, per primitive
//! whose screen rectangle holds the ray, the distance and part [`Shape::nearest`] returns. No
//! normals or texture coordinates (no `atan2`) here: the renderer asks the one primitive each
//! ray sees for them ([`Shape::surface`]), which is what [`Shape::intersect`] gives.
//!
//! Frames must not depend on the CPU. On AVX2 eight rays go at a time, each lane repeating the
//! scalar code's operations in its order (no fused multiply-adds; IEEE division and square
//! root); elsewhere the rays go one by one through that scalar code. Both give the same bits.

#[cfg(doc)]
use super::geom::Shape;
use super::geom::{Part, V3};
use super::world::{RoomSurface, World};

/// Rays cast together on AVX2.
pub const LANES: usize = 8;

/// What a row's visibility pass found for each ray.
#[derive(Debug, Default, PartialEq)]
pub struct RowHits {
    /// Distance to the room and the face it meets.
    pub t_room: Vec<f32>,
    pub room: Vec<RoomSurface>,
    /// The nearest primitive (`NONE` for the room), the distance to what the ray sees, and
    /// the primitive's part it sees.
    pub prim: Vec<u16>,
    pub t: Vec<f32>,
    pub part: Vec<Part>,
}

impl RowHits {
    pub const NONE: u16 = u16::MAX;

    /// Casts the `dirs.len()` rays of a row from `eye`. `row` lists the primitives to test,
    /// as (index into `world.prims`, first ray, last ray); a ray tests those whose range holds
    /// it, in the list's order, each under the nearest distance found before it.
    pub fn cast(&mut self, world: &World, eye: V3, dirs: &[V3], row: &[(u16, i32, i32)], t_min: f32) {
        self.resize(dirs.len());
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { avx2::cast(self, world, eye, dirs, row, t_min) };
        }
        self.cast_one_by_one(world, eye, dirs, row, t_min)
    }

    fn resize(&mut self, n: usize) {
        for v in [&mut self.t_room, &mut self.t] {
            v.resize(n, 0.0);
        }
        self.room.resize(n, RoomSurface::Floor);
        self.part.resize(n, Part::Side);
        self.prim.resize(n, Self::NONE);
    }

    /// The same pass a ray at a time, with [`World::room_hit`] and [`Shape::nearest`]: the
    /// path of CPUs without AVX2 and the reference the vector path is tested against.
    fn cast_one_by_one(&mut self, world: &World, eye: V3, dirs: &[V3], row: &[(u16, i32, i32)], t_min: f32) {
        self.resize(dirs.len());
        for (ui, &d) in dirs.iter().enumerate() {
            let (t_room, _, face) = world.room_hit(eye, d);
            let (mut t, mut part, mut prim) = (t_room, Part::Side, Self::NONE);
            for &(pi, u0, u1) in row {
                if (ui as i32) < u0 || (ui as i32) > u1 {
                    continue;
                }
                if let Some(hit) = world.prims[pi as usize].shape.nearest(eye, d, t_min, t) {
                    ((t, part), prim) = (hit, pi);
                }
            }
            (self.t_room[ui], self.room[ui], self.prim[ui], self.t[ui], self.part[ui]) = (t_room, face, prim, t, part);
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    //! Each function repeats its scalar counterpart's operations lane by lane, in its order.
    //! Comparisons are ordered (false on NaN, as Rust's `<`), and a negated comparison is the
    //! complement of the scalar one, so a lane takes the branch the scalar code takes.

    use super::{RowHits, LANES};
    use crate::sim::geom::{box_origin, cone_terms, Part, Shape, V3};
    use crate::sim::world::{RoomSurface, World};
    use std::arch::x86_64::*;

    /// Eight f32 lanes.
    #[derive(Clone, Copy)]
    struct F(__m256);
    /// Eight lane masks (all bits set where true).
    #[derive(Clone, Copy)]
    struct M(__m256);

    #[target_feature(enable = "avx2")]
    #[inline]
    fn splat(x: f32) -> F {
        F(_mm256_set1_ps(x))
    }

    #[target_feature(enable = "avx2")]
    #[inline]
    fn load(x: &[f32; LANES]) -> F {
        // SAFETY: reads eight f32 from an array of eight.
        F(unsafe { _mm256_loadu_ps(x.as_ptr()) })
    }

    #[target_feature(enable = "avx2")]
    #[inline]
    fn store(x: F) -> [f32; LANES] {
        let mut o = [0.0; LANES];
        // SAFETY: writes eight f32 into an array of eight.
        unsafe { _mm256_storeu_ps(o.as_mut_ptr(), x.0) };
        o
    }

    impl F {
        #[target_feature(enable = "avx2")]
        #[inline]
        fn add(self, o: F) -> F {
            F(_mm256_add_ps(self.0, o.0))
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn sub(self, o: F) -> F {
            F(_mm256_sub_ps(self.0, o.0))
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn mul(self, o: F) -> F {
            F(_mm256_mul_ps(self.0, o.0))
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn div(self, o: F) -> F {
            F(_mm256_div_ps(self.0, o.0))
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn sqrt(self) -> F {
            F(_mm256_sqrt_ps(self.0))
        }
        /// `-x`: the sign bit flipped, as scalar negation.
        #[target_feature(enable = "avx2")]
        #[inline]
        fn neg(self) -> F {
            F(_mm256_xor_ps(self.0, _mm256_set1_ps(-0.0)))
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn abs(self) -> F {
            F(_mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0))
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn lt(self, o: F) -> M {
            M(_mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0))
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn le(self, o: F) -> M {
            M(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, o.0))
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn gt(self, o: F) -> M {
            M(_mm256_cmp_ps::<_CMP_GT_OQ>(self.0, o.0))
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn ge(self, o: F) -> M {
            M(_mm256_cmp_ps::<_CMP_GE_OQ>(self.0, o.0))
        }
    }

    impl M {
        #[target_feature(enable = "avx2")]
        #[inline]
        fn all(x: bool) -> M {
            M(if x { _mm256_castsi256_ps(_mm256_set1_epi32(-1)) } else { _mm256_setzero_ps() })
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn and(self, o: M) -> M {
            M(_mm256_and_ps(self.0, o.0))
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn or(self, o: M) -> M {
            M(_mm256_or_ps(self.0, o.0))
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn not(self) -> M {
            M(_mm256_xor_ps(self.0, M::all(true).0))
        }
        /// `if self { a } else { b }` per lane.
        #[target_feature(enable = "avx2")]
        #[inline]
        fn pick(self, a: F, b: F) -> F {
            F(_mm256_blendv_ps(b.0, a.0, self.0))
        }
        /// The mask whose lane i is bit i of `bits` ([`M::bits`]'s inverse).
        #[target_feature(enable = "avx2")]
        #[inline]
        fn of_bits(bits: u32) -> M {
            let lane = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
            let on = _mm256_and_si256(_mm256_set1_epi32(bits as i32), lane);
            M(_mm256_castsi256_ps(_mm256_cmpeq_epi32(on, lane)))
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn bits(self) -> u32 {
            _mm256_movemask_ps(self.0) as u32
        }
    }

    /// [`RowHits::cast`], eight rays at a time. Lanes past the row's end repeat its last ray;
    /// they are cast but not kept.
    #[target_feature(enable = "avx2")]
    pub(super) fn cast(hits: &mut RowHits, world: &World, eye: V3, dirs: &[V3], row: &[(u16, i32, i32)], t_min: f32) {
        let n = dirs.len();
        for start in (0..n).step_by(LANES) {
            let live = (n - start).min(LANES);
            let lane = |i: usize| dirs[start + i.min(live - 1)];
            let dx = load(&std::array::from_fn(|i| lane(i).x));
            let dy = load(&std::array::from_fn(|i| lane(i).y));
            let dz = load(&std::array::from_fn(|i| lane(i).z));
            let (t_room, face) = room(world, eye, dx, dy, dz);
            let (mut t, mut part) = (t_room, splat(SIDE));
            let mut prim = [RowHits::NONE; LANES];
            let (first, last) = (start as i32, (start + live - 1) as i32);
            for &(pi, u0, u1) in row {
                if u1 < first || u0 > last {
                    continue;
                }
                let inside: u32 = (0..live).filter(|&i| (u0..=u1).contains(&(first + i as i32))).map(|i| 1 << i).sum();
                let (hit, t_hit, part_hit) = shape(&world.prims[pi as usize].shape, eye, dx, dy, dz, t_min, t);
                let take = hit.bits() & inside;
                if take == 0 {
                    continue;
                }
                let m = M::of_bits(take);
                t = m.pick(t_hit, t);
                part = m.pick(part_hit, part);
                for (i, p) in prim.iter_mut().enumerate() {
                    if take >> i & 1 == 1 {
                        *p = pi;
                    }
                }
            }
            let (t_room, t, part) = (store(t_room), store(t), store(part));
            for i in 0..live {
                let k = start + i;
                (hits.t_room[k], hits.room[k], hits.prim[k], hits.t[k], hits.part[k]) =
                    (t_room[i], face[i], prim[i], t[i], part_of(part[i]));
            }
        }
    }

    /// [`World::room_hit`]'s distance and face per lane.
    #[target_feature(enable = "avx2")]
    fn room(w: &World, o: V3, dx: F, dy: F, dz: F) -> (F, [RoomSurface; LANES]) {
        let zero = splat(0.0);
        let (tx, ty, tz) = (room_axis(dx, o.x, w.width), room_axis(dy, o.y, w.depth), room_axis(dz, o.z, w.height));
        let vertical = tz.le(tx).and(tz.le(ty));
        let along_x = vertical.not().and(tx.le(ty));
        let t = vertical.pick(tz, along_x.pick(tx, ty));
        let (vertical, along_x) = (vertical.bits(), along_x.bits());
        let (down, east, north) = (dz.lt(zero).bits(), dx.gt(zero).bits(), dy.gt(zero).bits());
        let face = std::array::from_fn(|i| {
            let on = |bits: u32| bits >> i & 1 == 1;
            match (on(vertical), on(along_x)) {
                (true, _) if on(down) => RoomSurface::Floor,
                (true, _) => RoomSurface::Ceiling,
                (false, true) if on(east) => RoomSurface::WallEast,
                (false, true) => RoomSurface::WallWest,
                (false, false) if on(north) => RoomSurface::WallNorth,
                (false, false) => RoomSurface::WallSouth,
            }
        });
        (t, face)
    }

    /// One axis of [`World::room_hit`]: `if dd > 0 { (size - o) / dd } else if dd < 0 { -o / dd }
    /// else { MAX }`.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn room_axis(dd: F, o: f32, size: f32) -> F {
        let zero = splat(0.0);
        let below = dd.lt(zero).pick(splat(-o).div(dd), splat(f32::MAX));
        dd.gt(zero).pick(splat(size - o).div(dd), below)
    }

    /// `t > t_min && t < t_max` per lane.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn within(t: F, t_min: f32, t_max: F) -> M {
        t.gt(splat(t_min)).and(t.lt(t_max))
    }

    /// A lane's part as a number: 0-5 a box's face (axis * 2, plus 1 on the slab's positive
    /// side), then a side or a cap.
    const SIDE: f32 = 6.0;
    const CAP: f32 = 7.0;

    fn part_of(code: f32) -> Part {
        match code as u8 {
            c @ 0..=5 => Part::Face { axis: c / 2, positive: c % 2 == 1 },
            6 => Part::Side,
            _ => Part::Cap,
        }
    }

    /// Per lane, whether [`Shape::nearest`]`(o, d, t_min, t_max)` hits, and the distance and
    /// part (as a number, see [`SIDE`]) it returns.
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    fn shape(shape: &Shape, o: V3, dx: F, dy: F, dz: F, t_min: f32, t_max: F) -> (M, F, F) {
        let within = |t: F| within(t, t_min, t_max);
        match *shape {
            Shape::Box { cx, cy, hx, hy, cos, sin, z0, z1 } => {
                let (lox, loy) = box_origin(o, cx, cy, cos, sin);
                let ldx = dx.mul(splat(cos)).add(dy.mul(splat(sin)));
                let ldy = dx.neg().mul(splat(sin)).add(dy.mul(splat(cos)));
                let (mut t0, mut t1) = (splat(t_min), t_max);
                let mut alive = M::all(true);
                let mut entered = M::all(false);
                let mut face = splat(0.0);
                for (k, (oo, dd, lo, hi)) in
                    [(lox, ldx, -hx, hx), (loy, ldy, -hy, hy), (o.z, dz, z0, z1)].into_iter().enumerate()
                {
                    let parallel = dd.abs().lt(splat(1e-9));
                    // Parallel to the slab: out if the origin is outside it, else unchanged.
                    if oo < lo || oo > hi {
                        alive = alive.and(parallel.not());
                    }
                    let inv = splat(1.0).div(dd);
                    let ta = splat(lo - oo).mul(inv);
                    let tb = splat(hi - oo).mul(inv);
                    let swap = ta.gt(tb);
                    let (ta, tb) = (swap.pick(tb, ta), swap.pick(ta, tb));
                    let slab = parallel.not();
                    let enter = slab.and(ta.gt(t0));
                    t0 = enter.pick(ta, t0);
                    face = enter.pick(swap.pick(splat((2 * k + 1) as f32), splat((2 * k) as f32)), face);
                    entered = entered.or(enter);
                    t1 = slab.and(tb.lt(t1)).pick(tb, t1);
                    // t0 > t1 ends the scalar test; its complement keeps a lane.
                    alive = alive.and(slab.and(t0.gt(t1)).not());
                }
                (alive.and(entered), t0, face)
            }
            Shape::Cylinder { cx, cy, r, z0, z1 } => {
                let px = o.x - cx;
                let py = o.y - cy;
                let a = dx.mul(dx).add(dy.mul(dy));
                let b = splat(px).mul(dx).add(splat(py).mul(dy));
                let c = px * px + py * py - r * r;
                let disc = b.mul(b).sub(a.mul(splat(c)));
                let t_side = b.neg().sub(disc.sqrt()).div(a);
                let z = splat(o.z).add(dz.mul(t_side));
                let side = a
                    .gt(splat(1e-12))
                    .and(disc.ge(splat(0.0)))
                    .and(within(t_side))
                    .and(z.ge(splat(z0)))
                    .and(z.le(splat(z1)));
                // Caps: the top when looking down on it, the bottom when looking up.
                let zc = if o.z > z1 {
                    z1
                } else if o.z < z0 {
                    z0
                } else {
                    return (side, t_side, splat(SIDE));
                };
                let t_cap = splat(zc - o.z).div(dz);
                let hx = splat(px).add(dx.mul(t_cap));
                let hy = splat(py).add(dy.mul(t_cap));
                let cap = side
                    .not()
                    .and(dz.abs().gt(splat(1e-9)))
                    .and(within(t_cap))
                    .and(hx.mul(hx).add(hy.mul(hy)).le(splat(r * r)));
                (side.or(cap), side.pick(t_side, t_cap), side.pick(splat(SIDE), splat(CAP)))
            }
            Shape::Sphere { c, r } => {
                let p = o - c;
                let b = splat(p.x).mul(dx).add(splat(p.y).mul(dy)).add(splat(p.z).mul(dz));
                let cc = p.dot(p) - r * r;
                let a = dx.mul(dx).add(dy.mul(dy)).add(dz.mul(dz));
                let disc = b.mul(b).sub(a.mul(splat(cc)));
                let t = b.neg().sub(disc.sqrt()).div(a);
                // Scalar: None if disc < 0, or if t <= t_min || t >= t_max.
                let out = disc.lt(splat(0.0)).or(t.le(splat(t_min))).or(t.ge(t_max));
                (out.not(), t, splat(SIDE))
            }
            Shape::Cone { cx, cy, r, z0, z1 } => {
                let (k2, px, py, pz, c) = cone_terms(o, cx, cy, r, z0, z1);
                let a = dx.mul(dx).add(dy.mul(dy)).sub(splat(k2).mul(dz).mul(dz));
                let b = splat(px).mul(dx).add(splat(py).mul(dy)).add(splat(k2 * pz).mul(dz));
                let disc = b.mul(b).sub(a.mul(splat(c)));
                let sq = disc.sqrt();
                let ta = b.neg().sub(sq).div(a);
                let tb = b.neg().add(sq).div(a);
                let swap = ta.gt(tb);
                let (near, far) = (swap.pick(tb, ta), swap.pick(ta, tb));
                let on_side = |t: F| {
                    let z = splat(o.z).add(dz.mul(t));
                    within(t).and(z.ge(splat(z0))).and(z.le(splat(z1)))
                };
                let quadric = a.abs().gt(splat(1e-12)).and(disc.ge(splat(0.0)));
                let hit_near = on_side(near);
                let side = quadric.and(hit_near.or(on_side(far)));
                let t_side = hit_near.pick(near, far);
                if o.z >= z0 {
                    return (side, t_side, splat(SIDE));
                }
                let t_cap = splat(z0 - o.z).div(dz);
                let hx = splat(px).add(dx.mul(t_cap));
                let hy = splat(py).add(dy.mul(t_cap));
                let cap = side
                    .not()
                    .and(dz.gt(splat(1e-9)))
                    .and(within(t_cap))
                    .and(hx.mul(hx).add(hy.mul(hy)).le(splat(r * r)));
                (side.or(cap), side.pick(t_side, t_cap), side.pick(splat(SIDE), splat(CAP)))
            }
        }
    }

    /// For the tests: [`shape`] on eight rays, as arrays.
    #[cfg(test)]
    #[target_feature(enable = "avx2")]
    pub(super) fn shape_lanes(
        s: &Shape,
        o: V3,
        dirs: &[V3; LANES],
        t_min: f32,
        t_max: &[f32; LANES],
    ) -> ([bool; LANES], [f32; LANES], [Part; LANES]) {
        let (dx, dy, dz) = (load(&dirs.map(|d| d.x)), load(&dirs.map(|d| d.y)), load(&dirs.map(|d| d.z)));
        let (hit, t, part) = shape(s, o, dx, dy, dz, t_min, load(t_max));
        let (bits, part) = (hit.bits(), store(part));
        (std::array::from_fn(|i| bits >> i & 1 == 1), store(t), part.map(part_of))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::geom::Shape;
    use rand::{Rng, SeedableRng};

    fn shapes() -> Vec<Shape> {
        vec![
            Shape::new_box(2.0, 1.5, 0.4, 0.25, 0.6, 0.0, 0.8),
            Shape::new_box(1.0, -1.0, 0.3, 0.3, 0.0, 0.2, 0.6),
            Shape::Cylinder { cx: 2.5, cy: 0.3, r: 0.2, z0: 0.0, z1: 0.5 },
            Shape::Cylinder { cx: 1.5, cy: -0.2, r: 0.3, z0: 0.6, z1: 0.9 },
            Shape::Sphere { c: V3::new(1.8, 0.4, 0.3), r: 0.3 },
            Shape::Cone { cx: 2.2, cy: -0.4, r: 0.25, z0: 0.0, z1: 0.6 },
            Shape::Cone { cx: 1.2, cy: 0.6, r: 0.2, z0: 0.5, z1: 0.8 },
        ]
    }

    /// Every lane gives what [`Shape::nearest`] gives for its ray, to the bit, over rays in
    /// every direction (also along the axes, where a box's slab test takes its parallel branch
    /// and a cap is seen edge on), from eyes below, within and above each solid's height, with
    /// bounds that cut hits off.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn eight_lanes_find_what_one_ray_finds() {
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: the vector path is not used here");
            return;
        }
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let mut checked = 0;
        let mut hits = 0;
        for eye_z in [0.1f32, 0.45, 0.7, 1.2] {
            let o = V3::new(0.0, 0.1, eye_z);
            for shape in shapes() {
                for round in 0..400 {
                    // Towards a point near the solid, with a component zeroed now and then
                    // (the parallel branches).
                    let (lo, hi) = shape.aabb();
                    let dir = |rng: &mut rand::rngs::StdRng| {
                        let mut p = |a: f32, b: f32| rng.gen_range(a - 0.2 * (b - a)..b + 0.2 * (b - a));
                        let d = V3::new(p(lo.x, hi.x), p(lo.y, hi.y), p(lo.z, hi.z)) - o;
                        match round % 7 {
                            0 => V3::new(d.x, d.y, 0.0),
                            1 => V3::new(d.x, 0.0, d.z),
                            _ => d,
                        }
                    };
                    let dirs: [V3; LANES] = std::array::from_fn(|_| dir(&mut rng));
                    let t_max: [f32; LANES] =
                        std::array::from_fn(|_| if round % 3 == 0 { rng.gen_range(0.5..3.0) } else { 50.0 });
                    // SAFETY: the CPU has AVX2 (checked above).
                    let (hit, t, part) = unsafe { avx2::shape_lanes(&shape, o, &dirs, 1e-3, &t_max) };
                    for i in 0..LANES {
                        let want = shape.nearest(o, dirs[i], 1e-3, t_max[i]);
                        assert_eq!(hit[i], want.is_some(), "{shape:?} from {o:?} along {:?}", dirs[i]);
                        if let Some((want_t, want_part)) = want {
                            let got = (t[i].to_bits(), part[i]);
                            assert_eq!(got, (want_t.to_bits(), want_part), "{shape:?} along {:?}", dirs[i]);
                            hits += 1;
                        }
                        checked += 1;
                    }
                }
            }
        }
        assert!(hits > checked / 3, "the rays miss too often to test anything: {hits} of {checked}");
    }

    /// Whole rows of rendered views, cast by this CPU's path and one ray at a time: the same
    /// hits, faces, distances and parts (rows of 128 rays, and of 13 so that the last bundle
    /// is partial).
    #[test]
    fn a_row_cast_together_is_the_row_cast_one_by_one() {
        use crate::sim::world::{Preset, Scenario, ScenarioSpec};
        let mut tested = 0;
        for preset in [Preset::Lab, Preset::Sim] {
            for seed in 0..4 {
                let scn = Scenario::generate(preset, 40 + seed, ScenarioSpec::default());
                let world = &scn.world;
                let eye = V3::new(scn.start.x, scn.start.y, world.camera.height);
                for (n, yaw) in [(128usize, 0.0f32), (13, 0.4), (128, -0.7)] {
                    let (s, c) = (scn.start.theta + yaw).sin_cos();
                    for vi in (0..n).step_by(5) {
                        let up = 0.5 - vi as f32 / n as f32;
                        let dirs: Vec<V3> = (0..n)
                            .map(|ui| {
                                let side = ui as f32 / n as f32 - 0.5;
                                V3::new(c + s * side, s - c * side, up * 0.6)
                            })
                            .collect();
                        let row: Vec<(u16, i32, i32)> = (0..world.prims.len() as u16)
                            .map(|i| (i, (i as i32 * 7) % n as i32 / 2, n as i32 - 1 - (i as i32 * 3) % 5))
                            .collect();
                        let (mut together, mut one) = (RowHits::default(), RowHits::default());
                        together.cast(world, eye, &dirs, &row, 1e-3);
                        one.cast_one_by_one(world, eye, &dirs, &row, 1e-3);
                        // Compare the bits (a NaN would equal nothing).
                        let bits = |h: &RowHits| {
                            (
                                h.t_room.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                                h.t.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                            )
                        };
                        assert_eq!(bits(&together), bits(&one), "{preset:?} seed {seed}, row {vi} of {n}");
                        assert_eq!((&together.room, &together.prim, &together.part), (&one.room, &one.prim, &one.part));
                        tested += one.prim.iter().filter(|&&p| p != RowHits::NONE).count();
                    }
                }
            }
        }
        assert!(tested > 1000, "the rows hit few primitives: {tested}");
    }
}
