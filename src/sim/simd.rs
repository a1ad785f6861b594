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
fn combine_any<const N: usize>(out: &mut [f64], y: &[f64], h: f64, k: &[Vec<f64>], terms: [(usize, f64); N]) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The stage sum compiled for AVX (where the CPU has it) gives the bits of the plain one,
    /// and those the sum written out in order, for every dimension up to a 30-mode state and
    /// beyond, with as many terms as a DOP853 stage has.
    #[test]
    fn the_avx_stage_sum_gives_the_plain_bits() {
        let mut rng = fastrand::Rng::with_seed(11);
        for dim in 1..=70 {
            let mut v = || -> Vec<f64> { (0..dim).map(|_| rng.f64() * 4.0 - 2.0).collect() };
            let k: Vec<Vec<f64>> = (0..12).map(|_| v()).collect();
            let y = v();
            let h = 0.013;
            let terms = [
                (0, 0.3),
                (3, -1.7),
                (4, 2.9),
                (5, -0.11),
                (6, 5.3),
                (7, -4.1),
                (8, 0.77),
                (9, 1.3),
                (10, -0.6),
            ];
            let (mut a, mut b) = (vec![0.0; dim], vec![0.0; dim]);
            combine(&mut a, &y, h, &k, terms);
            combine_any(&mut b, &y, h, &k, terms);
            let written: Vec<f64> = (0..dim)
                .map(|i| y[i] + h * terms.iter().fold(0.0, |acc, &(j, c)| acc + c * k[j][i]))
                .collect();
            assert_eq!((&a, &b), (&written, &written), "combine, dim = {dim}");
        }
    }
}
