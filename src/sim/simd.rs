//! The hot loops compiled a second time for AVX, chosen at run time: the unit is built for
//! the x86-64 baseline (SSE2, 2-wide), so that it loads on every host, and a loop over the
//! 2n + 3 components of the state runs with 4-wide registers where the CPU has them. Each
//! integrator's step is dispatched as a whole (its stage sums and error estimate below inline
//! into it), the dense output's loops one by one.
//!
//! Only the width changes: no FMA (a fused multiply–add rounds differently), and each loop
//! runs its sums in the same order on both paths, so both give the same bits.

/// `fn name(args) = body_fn;` defines `name`, which runs `body_fn(args)` compiled for AVX
/// when the CPU has it (checked once by the standard library, then a cached load and a
/// test per call) and as it is otherwise. `body_fn` must be `#[inline(always)]` so that its
/// loops are compiled for the wider registers; the arguments stay function parameters, so
/// that the compiler knows a `&mut` slice overlaps no other and vectorizes without run-time
/// checks (a closure's captures would lose that).
///
/// `fn name<F: Bound>(self: &mut Type, args) -> Ret = body_method;` defines a method the same
/// way, for a whole integrator step: the loops it inlines (the stage sums, the error
/// estimate) and the right-hand side it is given are compiled for AVX together, with the
/// CPU checked once per step rather than once per loop, and a loop over constant
/// coefficients sees them as constants.
macro_rules! avx_dispatch {
    (
        $(#[$meta:meta])* $vis:vis fn $name:ident <$g:ident: $bound:path>
        (self: &mut $T:ty, $($arg:ident: $ty:ty),* $(,)?) -> $ret:ty = $body:ident;
    ) => {
        $(#[$meta])*
        #[inline]
        $vis fn $name<$g: $bound>(self: &mut $T, $($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx")]
                fn avx<$g: $bound>(this: &mut $T, $($arg: $ty),*) -> $ret {
                    this.$body($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx") {
                    // SAFETY: the CPU has AVX, checked just above.
                    return unsafe { avx(self, $($arg),*) };
                }
            }
            self.$body($($arg),*)
        }
    };
    ($(#[$meta:meta])* $vis:vis fn $name:ident $(<const $c:ident: usize>)? ($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? = $body:ident;) => {
        $(#[$meta])*
        #[inline(always)]
        $vis fn $name $(<const $c: usize>)? ($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx")]
                fn avx $(<const $c: usize>)? ($($arg: $ty),*) $(-> $ret)? {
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

/// A Runge–Kutta stage: `out = y + h Σ_j a_j k_j` over the `N` terms `(j, a_j)`, component by
/// component with the sum in a register (the terms are constants: the loop over them unrolls).
/// Both integrators form their stages with it, inside their steps (compiled for AVX where the
/// CPU has it, see [`avx_dispatch`]).
#[inline(always)]
pub(super) fn combine<const N: usize>(
    out: &mut [f64],
    y: &[f64],
    h: f64,
    k: &[Vec<f64>],
    terms: [(usize, f64); N],
) {
    let dim = out.len();
    let y = &y[..dim];
    let (ks, a) = stages(k, terms, dim);
    for i in 0..dim {
        let mut acc = 0.0;
        for j in 0..N {
            acc += a[j] * ks[j][i];
        }
        out[i] = y[i] + h * acc;
    }
}

/// A step's error estimate scaled by the tolerances, component by component:
/// `out_i = h Σ_j e_j k_j,i / (atol + rtol·max(|y_i|, |ref_i|))` over the `N` terms `(j, e_j)`.
/// The caller sums the squares in order, so the norm has the bits of a plain loop; in a step
/// compiled for AVX the divisions run four at a time.
#[inline(always)]
pub(super) fn scaled_errors<const N: usize>(
    out: &mut [f64],
    y: &[f64],
    reference: &[f64],
    h: f64,
    k: &[Vec<f64>],
    terms: [(usize, f64); N],
    (atol, rtol): (f64, f64),
) {
    let dim = out.len();
    let (y, reference) = (&y[..dim], &reference[..dim]);
    let (ks, a) = stages(k, terms, dim);
    for i in 0..dim {
        let mut acc = 0.0;
        for j in 0..N {
            acc += a[j] * ks[j][i];
        }
        out[i] = h * acc / (atol + rtol * y[i].abs().max(reference[i].abs()));
    }
}

/// The stages' first `dim` components and the coefficients of `terms`, for the loops above.
#[inline(always)]
fn stages<const N: usize>(k: &[Vec<f64>], terms: [(usize, f64); N], dim: usize) -> ([&[f64]; N], [f64; N]) {
    // filled in a loop, not by `map` (which is not inlined into the dispatched copy)
    let mut ks: [&[f64]; N] = [&[]; N];
    let mut a = [0.0; N];
    for (s, &(j, c)) in terms.iter().enumerate() {
        ks[s] = &k[j][..dim];
        a[s] = c;
    }
    (ks, a)
}

/// Stops a test that compares the AVX paths with the plain ones on a host without AVX: the
/// dispatch would take the plain path there, and the test would compare it with itself.
#[cfg(test)]
pub(crate) fn assert_the_host_has_avx() {
    #[cfg(target_arch = "x86_64")]
    assert!(
        std::arch::is_x86_feature_detected!("avx"),
        "this test compares the AVX code with the plain code, and this x86-64 host has no AVX: \
         run it on a host with AVX"
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    avx_dispatch! {
        fn combine_dispatched<const N: usize>(out: &mut [f64], y: &[f64], h: f64, k: &[Vec<f64>], terms: [(usize, f64); N]) =
            combine;
    }

    avx_dispatch! {
        fn scaled_errors_dispatched<const N: usize>(out: &mut [f64], y: &[f64], reference: &[f64], h: f64, k: &[Vec<f64>], terms: [(usize, f64); N], tol: (f64, f64)) =
            scaled_errors;
    }

    /// The stage sum and the scaled error estimate compiled for AVX (where the CPU has it) give
    /// the bits of the plain ones, and those the sums written out in order, for every
    /// dimension up to a 30-mode state and beyond, with as many terms as a DOP853 stage has.
    #[test]
    fn the_avx_loops_give_the_plain_bits() {
        assert_the_host_has_avx();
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
            combine_dispatched(&mut a, &y, h, &k, terms);
            combine(&mut b, &y, h, &k, terms);
            let written: Vec<f64> = (0..dim)
                .map(|i| y[i] + h * terms.iter().fold(0.0, |acc, &(j, c)| acc + c * k[j][i]))
                .collect();
            assert_eq!((&a, &b), (&written, &written), "combine, dim = {dim}");

            let reference = v();
            let tol = (1e-12, 1e-9);
            scaled_errors_dispatched(&mut a, &y, &reference, h, &k, terms, tol);
            scaled_errors(&mut b, &y, &reference, h, &k, terms, tol);
            let written: Vec<f64> = (0..dim)
                .map(|i| {
                    let e = h * terms.iter().fold(0.0, |acc, &(j, c)| acc + c * k[j][i]);
                    e / (tol.0 + tol.1 * y[i].abs().max(reference[i].abs()))
                })
                .collect();
            assert_eq!((&a, &b), (&written, &written), "scaled errors, dim = {dim}");
        }
    }
}
