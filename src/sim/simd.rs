//! The hot loops compiled a second time for AVX, chosen at run time: the unit is built for
//! the x86-64 baseline (SSE2, 2-wide), so that it loads on every host, and a loop over the 2n + 3
//! components of the state runs with 4-wide registers where the CPU has them.
//!
//! Only the width changes: no FMA (a fused multiply–add rounds differently), and the loops run
//! their sums in the same order, so both paths give the same bits.

/// Runs `f` compiled for AVX when the CPU has it (checked once by the standard library, then a
/// cached load and a test), as it is otherwise. `f` and what it calls must be inlined into it
/// (`#[inline(always)]`) to get the wider registers.
#[inline(always)]
pub(super) fn with_avx<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX, checked just above.
        return unsafe { avx(f) };
    }
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn avx<R>(f: impl FnOnce() -> R) -> R {
    f()
}
