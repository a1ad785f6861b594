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
    ($(#[$meta:meta])* $vis:vis fn $name:ident $(<const $c:ident: usize>)? ($($arg:ident: $ty:ty),* $(,)?) = $body:ident;) => {
        $(#[$meta])*
        #[inline(always)]
        $vis fn $name $(<const $c: usize>)? ($($arg: $ty),*) {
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

avx_dispatch! {
    /// A Runge–Kutta stage: `out = y + h Σ_j a_j k_j` over the `N` terms `(j, a_j)`, component
    /// by component with the sum in a register (the terms are constants: the loop over them
    /// unrolls). Both integrators form their stages with it.
    pub(super) fn combine<const N: usize>(out: &mut [f64], y: &[f64], h: f64, k: &[Vec<f64>], terms: [(usize, f64); N]) =
        combine_any;
}

#[inline(always)]
pub(super) fn combine_any<const N: usize>(
    out: &mut [f64],
    y: &[f64],
    h: f64,
    k: &[Vec<f64>],
    terms: [(usize, f64); N],
) {
    let dim = out.len();
    let y = &y[..dim];
    // filled in a loop, not by `map` (which is not inlined into the dispatched copy)
    let mut ks: [&[f64]; N] = [&[]; N];
    let mut a = [0.0; N];
    for (s, &(j, c)) in terms.iter().enumerate() {
        ks[s] = &k[j][..dim];
        a[s] = c;
    }
    for i in 0..dim {
        let mut acc = 0.0;
        for j in 0..N {
            acc += a[j] * ks[j][i];
        }
        out[i] = y[i] + h * acc;
    }
}
