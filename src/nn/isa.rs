//! Which vector instructions the kernels use: fisx's own and gemm's. One binary serves every
//! CPU: the widest set the CPU has is chosen at run time, and `FISX_ISA` can lower it (to time
//! or test the narrower paths on a wider CPU, e.g. `FISX_ISA=avx2` on an AVX-512 machine).
//! The choice is made once per process, before the first product.
//!
//! The paths sum in different orders, so a run's numbers are reproducible on one kernel set,
//! not across them: a run records the one it used.

use std::sync::OnceLock;

/// The environment variable that caps the kernels.
pub const ENV: &str = "FISX_ISA";

/// A kernel set, narrowest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Isa {
    /// Plain Rust, whatever the compiler makes of it.
    Portable,
    /// 8-lane AVX2 with FMA.
    Avx2,
    /// 16-lane AVX-512 (F).
    Avx512,
}

impl Isa {
    pub fn name(self) -> &'static str {
        match self {
            Isa::Portable => "portable",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }

    fn parse(s: &str) -> Option<Isa> {
        [Isa::Portable, Isa::Avx2, Isa::Avx512].into_iter().find(|i| i.name() == s.trim().to_ascii_lowercase())
    }
}

/// The widest set this CPU runs.
pub fn detected() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") {
            return Isa::Avx512;
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return Isa::Avx2;
        }
    }
    Isa::Portable
}

/// The cap `FISX_ISA` asks for, if any; an unknown value is an error naming the variable.
pub fn requested() -> Result<Option<Isa>, String> {
    match std::env::var(ENV) {
        Err(_) => Ok(None),
        Ok(v) if v.trim().is_empty() => Ok(None),
        Ok(v) => Isa::parse(&v)
            .map(Some)
            .ok_or_else(|| format!("{ENV}={v:?} is not a kernel set: use avx512, avx2 or portable (or unset it)")),
    }
}

static CHOSEN: OnceLock<Isa> = OnceLock::new();

/// The kernel set in use: the detected one, capped by `FISX_ISA` (an invalid value is ignored
/// here; the binary refuses it at start through [`requested`]). The first call also caps gemm's
/// own choice, so every product goes through here before it reaches gemm.
pub fn isa() -> Isa {
    *CHOSEN.get_or_init(|| {
        let isa = match requested() {
            Ok(Some(cap)) => cap.min(detected()),
            _ => detected(),
        };
        #[cfg(target_arch = "x86_64")]
        gemm_common::cap_x86_kernels(match isa {
            Isa::Portable => 0,
            Isa::Avx2 => 1,
            Isa::Avx512 => 2,
        });
        isa
    })
}

/// Defines `fn $name(set: Isa, args) -> R`, which runs the `#[inline(always)]` function
/// `$imp(args)` compiled for the kernel set `set`: its loops then vectorise at that set's
/// width, where the crate's baseline build stops at 4 lanes. For plain float arithmetic,
/// which Rust never contracts into fused multiply-adds, every width gives the same bits.
/// `set` must not exceed the CPU's ([`isa`] never does; the function asserts it).
macro_rules! vectorized_fn {
    ($(#[$meta:meta])* $vis:vis fn $name:ident = $imp:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?) => {
        $(#[$meta])*
        $vis fn $name(set: $crate::nn::isa::Isa, $($arg: $ty),*) $(-> $ret)? {
            assert!(set <= $crate::nn::isa::detected(), "kernel set {:?} beyond this CPU's", set);
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f")]
                unsafe fn avx512($($arg: $ty),*) $(-> $ret)? {
                    $imp($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                unsafe fn avx2($($arg: $ty),*) $(-> $ret)? {
                    $imp($($arg),*)
                }
                match set {
                    // SAFETY: the CPU has the set (asserted above).
                    $crate::nn::isa::Isa::Avx512 => return unsafe { avx512($($arg),*) },
                    // SAFETY: as above.
                    $crate::nn::isa::Isa::Avx2 => return unsafe { avx2($($arg),*) },
                    $crate::nn::isa::Isa::Portable => {}
                }
            }
            $imp($($arg),*)
        }
    };
}
pub(crate) use vectorized_fn;

/// One line for benchmarks and run logs: what is in use and why.
pub fn describe() -> String {
    let (used, cpu) = (isa(), detected());
    let why = match requested() {
        Ok(Some(cap)) if cap < cpu => format!(" ({ENV}={} caps it)", cap.name()),
        _ => String::new(),
    };
    format!("kernels {} on a CPU with {}{why}", used.name(), cpu.name())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back() {
        for i in [Isa::Portable, Isa::Avx2, Isa::Avx512] {
            assert_eq!(Isa::parse(i.name()), Some(i));
        }
        assert_eq!(Isa::parse(" AVX2 "), Some(Isa::Avx2));
        assert_eq!(Isa::parse("sse"), None);
    }

    #[test]
    fn the_choice_never_exceeds_the_cpu() {
        assert!(isa() <= detected());
    }
}
