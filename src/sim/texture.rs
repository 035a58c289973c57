//! Procedural surface textures. They give the predictor and critic something to see (floor
//! tiles that move with the robot, stripes that identify a target) at no storage cost.

/// Integer hash to [0, 1): the basis of the value noise and of the sensor noise.
#[inline]
pub fn hash01(mut h: u32) -> f32 {
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^= h >> 16;
    (h >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// floor() without a libm call (f32::floor is not inlined without SSE4.1).
#[inline]
pub fn fast_floor(x: f32) -> f32 {
    let i = x as i32 as f32;
    if x < i {
        i - 1.0
    } else {
        i
    }
}

/// Fractional part in [0, 1), also for negative x.
#[inline]
pub fn frac(x: f32) -> f32 {
    x - fast_floor(x)
}

#[inline]
fn lattice(ix: i32, iy: i32, seed: u32) -> f32 {
    hash01((ix as u32).wrapping_mul(0x9e37_79b1) ^ (iy as u32).wrapping_mul(0x85eb_ca77) ^ seed)
}

/// Smooth 2-D value noise in [0, 1).
#[inline]
pub fn value_noise(x: f32, y: f32, seed: u32) -> f32 {
    let fx = fast_floor(x);
    let fy = fast_floor(y);
    let (ix, iy) = (fx as i32, fy as i32);
    let tx = x - fx;
    let ty = y - fy;
    let sx = tx * tx * (3.0 - 2.0 * tx);
    let sy = ty * ty * (3.0 - 2.0 * ty);
    let a = lattice(ix, iy, seed);
    let b = lattice(ix + 1, iy, seed);
    let c = lattice(ix, iy + 1, seed);
    let d = lattice(ix + 1, iy + 1, seed);
    let top = a + (b - a) * sx;
    let bot = c + (d - c) * sx;
    top + (bot - top) * sy
}

/// How a surface's two colours are laid out over its (u, v) coordinates in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pattern {
    /// One colour with a little noise.
    Plain,
    /// Blotchy mix of the two colours (foliage, cardboard, paper).
    Noise,
    /// Checkerboard of side `scale`.
    Checker,
    /// Horizontal bands of height `scale` (barrels, shelves, grilles).
    HStripes,
    /// Vertical ribs of width `scale` around or along the surface.
    VStripes,
    /// Floor or ceiling tiles of side `scale` with grout lines in the second colour.
    Tiles,
    /// Wooden planks of width `scale` with grain.
    Planks,
    /// Wall: second colour below `scale` metres (wainscot), first above, with faint noise.
    Wainscot,
    /// Coloured blocks (books on a shelf, panels on a ball).
    Blocks,
}

#[derive(Clone, Copy, Debug)]
pub struct Material {
    pub a: [f32; 3],
    pub b: [f32; 3],
    pub pattern: Pattern,
    pub scale: f32,
    pub seed: u32,
}

impl Material {
    pub fn new(a: [f32; 3], b: [f32; 3], pattern: Pattern, scale: f32) -> Self {
        Material { a, b, pattern, scale, seed: 0 }
    }

    pub fn plain(a: [f32; 3]) -> Self {
        Material::new(a, a, Pattern::Plain, 1.0)
    }

    pub fn with_seed(mut self, seed: u32) -> Self {
        self.seed = seed;
        self
    }

    /// Albedo at surface coordinates (u, v).
    #[inline]
    pub fn albedo(&self, u: f32, v: f32) -> [f32; 3] {
        self.albedo_as(self.pattern, u, v)
    }

    /// The albedo of each (u[i], v[i]), as planes r, g, b: what [`Material::albedo`] gives
    /// bit for bit, over a run of rays that hit this surface. The pattern is matched once for
    /// the run, so each pattern's loop is branch-light and the compiler vectorises it (with
    /// AVX2 where the CPU has it: the hashes need 32-bit integer products, which SSE2 lacks).
    /// The arithmetic per element is the scalar path's, so every CPU renders the same bits.
    pub fn albedo_into(&self, u: &[f32], v: &[f32], r: &mut [f32], g: &mut [f32], b: &mut [f32]) {
        assert!(u.len() == v.len() && [r.len(), g.len(), b.len()].iter().all(|&l| l == u.len()));
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.albedo_into_avx2(u, v, r, g, b) };
        }
        self.albedo_into_portable(u, v, r, g, b)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn albedo_into_avx2(&self, u: &[f32], v: &[f32], r: &mut [f32], g: &mut [f32], b: &mut [f32]) {
        self.albedo_into_portable(u, v, r, g, b)
    }

    #[inline(always)]
    fn albedo_into_portable(&self, u: &[f32], v: &[f32], r: &mut [f32], g: &mut [f32], b: &mut [f32]) {
        macro_rules! each {
            ($pattern:expr) => {
                for i in 0..u.len() {
                    let c = self.albedo_as($pattern, u[i], v[i]);
                    r[i] = c[0];
                    g[i] = c[1];
                    b[i] = c[2];
                }
            };
        }
        match self.pattern {
            Pattern::Plain => each!(Pattern::Plain),
            Pattern::Noise => each!(Pattern::Noise),
            Pattern::Checker => each!(Pattern::Checker),
            Pattern::HStripes => each!(Pattern::HStripes),
            Pattern::VStripes => each!(Pattern::VStripes),
            Pattern::Tiles => each!(Pattern::Tiles),
            Pattern::Planks => each!(Pattern::Planks),
            Pattern::Wainscot => each!(Pattern::Wainscot),
            Pattern::Blocks => each!(Pattern::Blocks),
        }
    }

    /// The albedo under `pattern` (this material's own, or a constant for a loop of one
    /// pattern, so that the match folds away).
    #[inline(always)]
    fn albedo_as(&self, pattern: Pattern, u: f32, v: f32) -> [f32; 3] {
        let s = self.scale;
        let w = match pattern {
            Pattern::Plain => {
                let n = value_noise(u * 8.0, v * 8.0, self.seed) - 0.5;
                return mul(self.a, 1.0 + 0.08 * n);
            }
            Pattern::Noise => {
                let n = 0.65 * value_noise(u / s, v / s, self.seed)
                    + 0.35 * value_noise(u / s * 3.1, v / s * 3.1, self.seed ^ 7);
                ((n - 0.5) * 2.2 + 0.5).clamp(0.0, 1.0)
            }
            Pattern::Checker => {
                let c = (fast_floor(u / s) as i32 + fast_floor(v / s) as i32) & 1;
                c as f32
            }
            Pattern::HStripes => ((fast_floor(v / s) as i32) & 1) as f32,
            Pattern::VStripes => ((fast_floor(u / s) as i32) & 1) as f32,
            Pattern::Tiles => {
                let fu = frac(u / s);
                let fv = frac(v / s);
                let edge = 0.04;
                if fu < edge || fv < edge {
                    1.0
                } else {
                    let n = value_noise(fast_floor(u / s) * 3.7, fast_floor(v / s) * 1.3, self.seed);
                    return mul(self.a, 0.92 + 0.16 * n);
                }
            }
            Pattern::Planks => {
                let row = fast_floor(v / s);
                let off = hash01(row as i32 as u32 ^ self.seed) * 3.0;
                let grain = value_noise((u + off) * 1.5, v * 40.0, self.seed);
                let joint = frac((u + off) / 1.2) < 0.01 || frac(v / s) < 0.05;
                if joint {
                    1.0
                } else {
                    grain * 0.45
                }
            }
            Pattern::Wainscot => {
                if v < s {
                    let n = value_noise(u * 3.0, v * 3.0, self.seed);
                    return mul(self.b, 0.94 + 0.12 * n);
                }
                let n = value_noise(u * 2.0, v * 2.0, self.seed);
                return mul(self.a, 0.95 + 0.1 * n);
            }
            Pattern::Blocks => {
                let col = fast_floor(u / s) as i32;
                let row = fast_floor(v / (s * 3.0)) as i32;
                let h = hash01((col as u32).wrapping_mul(31) ^ (row as u32).wrapping_mul(977) ^ self.seed);
                // Three-colour palette: a, b and their mix.
                return if h < 0.33 {
                    self.a
                } else if h < 0.66 {
                    self.b
                } else {
                    mix(self.a, self.b, 0.5)
                };
            }
        };
        mix(self.a, self.b, w)
    }
}

#[inline]
pub fn mix(a: [f32; 3], b: [f32; 3], w: f32) -> [f32; 3] {
    [a[0] + (b[0] - a[0]) * w, a[1] + (b[1] - a[1]) * w, a[2] + (b[2] - a[2]) * w]
}

#[inline]
pub fn mul(a: [f32; 3], s: f32) -> [f32; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_bounded_and_deterministic() {
        for i in 0..1000 {
            let x = i as f32 * 0.137 - 50.0;
            let n = value_noise(x, x * 0.7, 3);
            assert!((0.0..1.0).contains(&n));
            assert_eq!(n, value_noise(x, x * 0.7, 3));
        }
    }

    /// The bits of what `f` writes into three planes of `n`, per element.
    fn planes(n: usize, f: impl Fn(&mut [f32], &mut [f32], &mut [f32])) -> Vec<[u32; 3]> {
        let (mut r, mut g, mut b) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        f(&mut r, &mut g, &mut b);
        (0..n).map(|i| [r[i], g[i], b[i]].map(f32::to_bits)).collect()
    }

    /// The batched path is the scalar one bit for bit, for every pattern, on every path this
    /// CPU has (rendered frames must not depend on the machine).
    #[test]
    fn a_run_of_albedos_is_the_scalar_albedo_bit_for_bit() {
        let patterns = [
            Pattern::Plain,
            Pattern::Noise,
            Pattern::Checker,
            Pattern::HStripes,
            Pattern::VStripes,
            Pattern::Tiles,
            Pattern::Planks,
            Pattern::Wainscot,
            Pattern::Blocks,
        ];
        // Coordinates across signs, lattice edges and the walls' offsets, 37 of them so that
        // vector loops have a remainder.
        let u: Vec<f32> = (0..37).map(|i| i as f32 * 0.731 - 9.0 + if i % 5 == 0 { 150.0 } else { 0.0 }).collect();
        let v: Vec<f32> = (0..37).map(|i| (i as f32 * 0.377).sin() * 2.5 + 0.6).collect();
        for (k, &pattern) in patterns.iter().enumerate() {
            let m =
                Material::new([0.8, 0.3, 0.1], [0.1, 0.5, 0.9], pattern, 0.3 + 0.1 * k as f32).with_seed(7 + k as u32);
            let want: Vec<[u32; 3]> = u.iter().zip(&v).map(|(&a, &b)| m.albedo(a, b).map(f32::to_bits)).collect();
            assert_eq!(
                planes(u.len(), |r, g, b| m.albedo_into_portable(&u, &v, r, g, b)),
                want,
                "{pattern:?}, portable"
            );
            assert_eq!(planes(u.len(), |r, g, b| m.albedo_into(&u, &v, r, g, b)), want, "{pattern:?}, this CPU's path");
        }
    }

    #[test]
    fn stripes_alternate() {
        let m = Material::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], Pattern::HStripes, 0.1);
        assert_eq!(m.albedo(0.0, 0.05), [1.0, 0.0, 0.0]);
        assert_eq!(m.albedo(0.0, 0.15), [0.0, 0.0, 1.0]);
    }
}
