//! The hot loops compiled a second time for AVX, chosen at run time: the unit is built for
//! the x86-64 baseline (SSE2, 2-wide), so that it loads on every host, and a loop over the
//! 2n + 3 components of the state runs with 4-wide registers where the CPU has them.
//!
//! Only the width changes: no FMA (a fused multiply–add rounds differently), and each loop
//! runs its sums in the same order on both paths, so both give the same bits.

/// `fn name(args) = body_fn;` defines `name`, which runs `body_fn(args)` compiled for AVX
/// when the CPU has it (checked once by the standard library, then a cached load and a
/// test per call) and as it is otherwise. `body_fn` must be `#[inline(always)]` so that its
/// loops are compiled for the wider registers; the arguments stay function parameters, so
/// that the compiler knows a `&mut` slice overlaps no other and vectorizes without run-time
/// checks (a closure's captures would lose that).
macro_rules! avx_dispatch {
    ($(#[$meta:meta])* fn $name:ident $(<const $c:ident: usize>)? ($($arg:ident: $ty:ty),* $(,)?) = $body:ident;) => {
        $(#[$meta])*
        #[inline(always)]
        fn $name $(<const $c: usize>)? ($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx")]
                fn avx $(<const $c: usize>)? ($($arg: $ty),*) {
                    $body $(::<$c>)? ($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx") {
                    // SAFETY: the CPU has AVX, checked just above.
                    return unsafe { avx $(::<$c>)? ($($arg),*) };
                }
            }
            $body $(::<$c>)? ($($arg),*)
        }
    };
}

pub(super) use avx_dispatch;
