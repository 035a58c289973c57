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
        let s = self.scale;
        let w = match self.pattern {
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

    #[test]
    fn stripes_alternate() {
        let m = Material::new([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], Pattern::HStripes, 0.1);
        assert_eq!(m.albedo(0.0, 0.05), [1.0, 0.0, 0.0]);
        assert_eq!(m.albedo(0.0, 0.15), [0.0, 0.0, 1.0]);
    }
}
