//! Exact stepping of the linear model (eqs. 5a, 5b) under a constant jib acceleration `u`:
//! with `x_p = −F⁻¹G` the equilibrium per unit acceleration and `v = x − u x_p`,
//! `x(τ) = u x_p + e^{Fτ} v = e^{Fτ} x + u (I − e^{Fτ}) x_p` (the second form is the one a
//! cached length steps by: its forced part is built once), and the Ψ quadrature over the step,
//! `∫₀^τ δ² ds = (u δ_p)² τ + 2 u δ_p rᵀv + vᵀ W v` with `δ = cᵀx` the wall wave height,
//! `r = ∫₀^τ e^{Fᵀs} c ds` and `W = ∫₀^τ e^{Fᵀs} c cᵀ e^{Fs} ds`. On a step short next to the
//! fastest mode (the communication step) the quadrature is instead a Gauss–Legendre rule over
//! the step of the exact `δ(s_i)²`, with as many nodes as take its error below rounding: the
//! rows `cᵀe^{F s_i}` ride along with `e^{Fτ}` in one product (a step through the modal
//! coordinates, below, sums the modes at the same nodes), and such a length has no `r` and `W`.
//!
//! All of it comes from the modal decomposition `F = V Λ V⁻¹` ([`Modal`]): per eigenvalue
//! `μ_k`, `e^{μ_k τ}`, `∫ e^{μ_k s} ds` and per pair `∫ e^{(μ_k + μ_l) s} ds`. A step length
//! met again (the communication step, the command's step length) gets its real maps
//! `e^{Fτ}`, `(I − e^{Fτ}) x_p`, `r`, `W` (or the rule's rows) built once and cached, and a
//! step costs one matrix–vector product (two in the Ψ window of a long step); any other
//! length (a piece cut at a switch time) is stepped through the modal coordinates, O(dim²).
//! Nothing is allocated after [`ExactLinear::new`].
//!
//! The rule's error on a step of length τ: `δ²` is a sum of terms `e^{zs}`, z a sum of two
//! eigenvalues or one or 0, so `|z| ≤ 2 max|μ_k|`, and m Gauss–Legendre nodes integrate each
//! to within `τ (|z|τ)^{2m} (m!)⁴ / ((2m + 1) ((2m)!)³)` of its size (times `e^{τ max Re z}`
//! where that exceeds 1). `nodes_for` takes the fewest nodes that keep this under 1/32 of
//! the double's epsilon, and none (the closed form) when six do not: at the 1 ms step of the
//! Table 1 tank, `2 max|μ| τ` is 0.015, 0.067 and 0.17 with 1, 5 and 30 modes, and 3, 4 and
//! 5 nodes leave 6e-18, 2e-19 and 8e-21 of a term.

// Index loops: each runs over several parallel arrays (stages, scales, maps) at once.
#![allow(clippy::needless_range_loop)]

use super::simd::avx_dispatch;
use crate::model::{Modal, Plant};
use nalgebra::Complex;

type C64 = Complex<f64>;

/// Step lengths whose maps are kept.
const CACHED_LENGTHS: usize = 4;

/// Most nodes of Ψ's Gauss–Legendre rule over a step (see the module docs).
const MAX_NODES: usize = 6;

/// The `m`-point Gauss–Legendre rule on [0, 1] (`m ≤ MAX_NODES`), nodes ascending: Newton's
/// iteration on the Legendre polynomial `P_m` (by its three-term recurrence) from the
/// Chebyshev points, and the weights `1 / ((1 − x²) P_m'(x)²)` of the nodes `(1 − x) / 2`.
fn gauss_legendre(m: usize) -> ([f64; MAX_NODES], [f64; MAX_NODES]) {
    let (mut nodes, mut weights) = ([0.0; MAX_NODES], [0.0; MAX_NODES]);
    for i in 0..m {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (m as f64 + 0.5)).cos();
        let mut slope = 1.0;
        // quadratic convergence from a guess this close: 2–4 iterations reach rounding
        for _ in 0..16 {
            let (mut p, mut below) = (1.0, 0.0);
            for j in 1..=m {
                let j = j as f64;
                (p, below) = (((2.0 * j - 1.0) * x * p - (j - 1.0) * below) / j, p);
            }
            slope = m as f64 * (x * p - below) / (x * x - 1.0);
            let dx = p / slope;
            x -= dx;
            if dx.abs() <= 1e-16 {
                break;
            }
        }
        nodes[i] = (1.0 - x) / 2.0;
        weights[i] = 1.0 / ((1.0 - x * x) * slope * slope);
    }
    (nodes, weights)
}

/// The `m`-point rule over a step of length `tau`: its points `s_i` in `[0, τ]` and its
/// weights times τ.
fn rule_over(m: usize, tau: f64) -> ([f64; MAX_NODES], [f64; MAX_NODES]) {
    let (nodes, weights) = gauss_legendre(m);
    (nodes.map(|x| x * tau), weights.map(|w| w * tau))
}

/// The fewest Gauss–Legendre nodes (at most [`MAX_NODES`]) that integrate every term `e^{zs}`
/// of `δ²` over a step to rounding, with `rate = 2 max|μ_k| τ` (the largest `|z|τ`) and
/// `growth = e^{τ max Re z}` or 1; 0 when none do (see the module docs).
fn nodes_for(rate: f64, growth: f64) -> usize {
    let factorial = |k: usize| (1..=k).map(|i| i as f64).product::<f64>();
    (1..=MAX_NODES)
        .find(|&m| {
            let error = rate.powi(2 * m as i32) * factorial(m).powi(4)
                / ((2 * m + 1) as f64 * factorial(2 * m).powi(3))
                * growth;
            error <= f64::EPSILON / 32.0
        })
        .unwrap_or(0)
}

/// `(e^{zτ} − 1)/z`, also for `zτ` near 0 (and z = 0: τ), where the difference cancels.
fn phi1(z: C64, tau: f64) -> C64 {
    phi1_with(z, tau, || (z * tau).exp())
}

/// [`phi1`] with `e^{zτ}` given (a product of exponentials already at hand).
fn phi1_with(z: C64, tau: f64, exp: impl FnOnce() -> C64) -> C64 {
    let x = z * tau;
    if x.norm() < 0.1 {
        // τ Σ_j x^j/(j+1)!: 14 terms leave under 1e-17 of it at |x| < 0.1
        let mut term = C64::new(tau, 0.0);
        let mut sum = term;
        for j in 1..14 {
            term *= x / (j as f64 + 1.0);
            sum += term;
        }
        sum
    } else {
        (exp() - 1.0) / z
    }
}

/// Four rows of a map's column: a map is stored by columns, each `dim` rows rounded up to
/// groups of four (the padding rows are zero), so that up to 16 rows a product is one
/// fixed-size block of sums the compiler keeps in registers and vectorizes without bounds
/// checks.
type Group = [f64; 4];

/// Groups of four rows per column of a map of dimension `dim`.
fn groups(dim: usize) -> usize {
    dim.div_ceil(4)
}

/// The entry `(i, j)` of a map stored by [`Group`]s, `stride` of them per column.
fn entry(m: &mut [Group], stride: usize, i: usize, j: usize) -> &mut f64 {
    &mut m[j * stride + i / 4][i % 4]
}

/// `out += M v` over the first `used` groups of rows of the map `M` stored by columns of
/// `stride` [`Group`]s (`v.len()` columns; `out` holds the rows, its padding rows skipped).
/// Each row's sum runs over the columns in order from zero and is then added to `out`,
/// whatever the block size or instruction set, so every path gives the same bits; on x86_64
/// with AVX the blocks use its 4-wide registers (no FMA: a fused multiply–add would round
/// differently).
#[inline(always)]
fn add_product_any(m: &[Group], stride: usize, used: usize, v: &[f64], out: &mut [f64]) {
    match used {
        // one block spans the rows used: their count is a constant
        1 => add_block(sums::<1>(m, stride, v, 0, [[0.0; 4]; 1]), out, 0),
        2 => add_block(sums::<2>(m, stride, v, 0, [[0.0; 4]; 2]), out, 0),
        3 => add_block(sums::<3>(m, stride, v, 0, [[0.0; 4]; 3]), out, 0),
        4 => add_block(sums::<4>(m, stride, v, 0, [[0.0; 4]; 4]), out, 0),
        _ => {
            // blocks of two groups, then one (out's padding rows are skipped)
            let mut g = 0;
            while g + 2 <= used {
                add_block(sums::<2>(m, stride, v, g, [[0.0; 4]; 2]), out, g);
                g += 2;
            }
            if g < used {
                add_block(sums::<1>(m, stride, v, g, [[0.0; 4]; 1]), out, g);
            }
        }
    }
}

/// The sums of a block of `L` groups from group `g` over the columns of `m` (`per_column`
/// groups each) in order, in registers (a 4-wide register per group, or two 2-wide ones),
/// from `init`.
#[inline(always)]
fn sums<const L: usize>(m: &[Group], per_column: usize, v: &[f64], g: usize, init: [Group; L]) -> [Group; L] {
    let mut acc = init;
    for (col, &d) in m.chunks_exact(per_column).zip(v) {
        let col: &[Group; L] = col[g..].first_chunk().expect("a block lies inside its column");
        for (a, c) in acc.iter_mut().zip(col) {
            for r in 0..4 {
                a[r] += c[r] * d;
            }
        }
    }
    acc
}

/// [`sums`] of the first `L` groups of a map whose columns are `S` groups: a column is an
/// array of a length the compiler knows, and the columns go two at a time (half the loop's
/// own instructions), each row adding column j before column j + 1: the same bits.
#[inline(always)]
fn sums_of<const S: usize, const L: usize>(m: &[Group], v: &[f64], init: [Group; L]) -> [Group; L] {
    #[inline(always)]
    fn add<const S: usize, const L: usize>(acc: &mut [[f64; 4]; L], col: &[Group], d: f64) {
        let col: &[Group; S] = col.try_into().expect("a column of S groups");
        for (a, c) in acc.iter_mut().zip(col) {
            for r in 0..4 {
                a[r] += c[r] * d;
            }
        }
    }
    let mut acc = init;
    for (two, d) in m.chunks_exact(2 * S).zip(v.chunks_exact(2)) {
        let (first, second) = two.split_at(S);
        add::<S, L>(&mut acc, first, d[0]);
        add::<S, L>(&mut acc, second, d[1]);
    }
    if v.len() % 2 == 1 {
        let last = v.len() - 1;
        add::<S, L>(&mut acc, &m[last * S..(last + 1) * S], v[last]);
    }
    acc
}

/// Adds the sums `acc` of a block from group `g` to `out`: a whole block at a length the
/// compiler knows (unrolled, 4-wide); the last block of a dimension that is not a multiple of
/// four skips its padding rows.
#[inline(always)]
fn add_block<const L: usize>(acc: [[f64; 4]; L], out: &mut [f64], g: usize) {
    let put = |out: &mut [f64]| {
        for (o, a) in out.iter_mut().zip(acc.as_flattened()) {
            *o += a;
        }
    };
    match out.get_mut(4 * g..4 * (g + L)) {
        Some(whole) => put(whole),
        None => put(&mut out[4 * g..]),
    }
}

/// `x ← u f + M x` over the first `used` groups of rows of the map `M` (`stride` groups per
/// column, `x.len()` columns) and of its forced column `f` (`stride` groups), the rows past
/// the state's (δ at Ψ's nodes) into `below`. One block spanning the rows works in place (its
/// sums are all in registers before one is written), several read a copy of `x` in
/// `scratch`. Each row's sum starts from `u f_i` and runs over the columns in order, on
/// every path: the same bits.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn step_product(
    m: &[Group],
    f: &[Group],
    stride: usize,
    used: usize,
    u: f64,
    x: &mut [f64],
    scratch: &mut [f64],
    below: &mut [f64],
) {
    /// `u` times `L` groups of the forced column from group `g`: the sums' first terms.
    #[inline(always)]
    fn forced<const L: usize>(f: &[Group], u: f64, g: usize) -> [Group; L] {
        let f: &[Group; L] = f[g..].first_chunk().expect("the forced column has the map's rows");
        let mut init = [[0.0; 4]; L];
        for (a, c) in init.iter_mut().zip(f) {
            for r in 0..4 {
                a[r] = u * c[r];
            }
        }
        init
    }
    macro_rules! in_place {
        ($s:literal, $l:literal) => {{
            let acc = sums_of::<$s, $l>(m, x, forced::<$l>(f, u, 0));
            put::<$l>(acc, x, below, 0)
        }};
    }
    match (used, stride) {
        (1, 1) => in_place!(1, 1),
        (1, 2) => in_place!(2, 1),
        (2, 2) => in_place!(2, 2),
        (1, 3) => in_place!(3, 1),
        (2, 3) => in_place!(3, 2),
        (3, 3) => in_place!(3, 3),
        (1, 4) => in_place!(4, 1),
        (2, 4) => in_place!(4, 2),
        (3, 4) => in_place!(4, 3),
        (4, 4) => in_place!(4, 4),
        _ => {
            // blocks of two groups, then one, each written as it is summed: they read a copy
            let v = &mut scratch[..x.len()];
            v.copy_from_slice(x);
            let mut g = 0;
            while g + 2 <= used {
                put::<2>(sums::<2>(m, stride, v, g, forced::<2>(f, u, g)), x, below, g);
                g += 2;
            }
            if g < used {
                put::<1>(sums::<1>(m, stride, v, g, forced::<1>(f, u, g)), x, below, g);
            }
        }
    }
}

/// Writes the sums `acc` of the rows from group `g` on: those of the state into `x`, those
/// past it (δ at Ψ's nodes, then padding) into `below`. A block inside the state, or one
/// whose last group is the first past it, is written at lengths the compiler knows (4-wide);
/// a block across a state that ends inside a group row by row.
#[inline(always)]
fn put<const L: usize>(acc: [Group; L], x: &mut [f64], below: &mut [f64], g: usize) {
    let dim = x.len();
    let rows = acc.as_flattened();
    if let Some(whole) = x.get_mut(4 * g..4 * (g + L)) {
        whole.copy_from_slice(rows);
    } else if 4 * (g + L - 1) == dim {
        x[4 * g..].copy_from_slice(&rows[..4 * (L - 1)]);
        for (b, r) in below.iter_mut().zip(&rows[4 * (L - 1)..]) {
            *b = *r;
        }
    } else {
        for (i, r) in rows.iter().enumerate() {
            match (x.get_mut(4 * g + i), (4 * g + i).checked_sub(dim).and_then(|k| below.get_mut(k))) {
                (Some(x), _) => *x = *r,
                (None, Some(b)) => *b = *r,
                (None, None) => {}
            }
        }
    }
}

avx_dispatch! {
    /// A step by one length's maps `m` (see [`ExactLinear::step`]): `x ← u f + e^{Fτ} x`, with
    /// `f = (I − e^{Fτ}) x_p` the step's forced part (the same as `x = u x_p + e^{Fτ} v`,
    /// `v = x − u x_p`), and in the Ψ window the step's `∫δ² ds` (else 0), with `up = u δ_p`;
    /// `dv` and `acc` are scratch of [`ExactLinear::new`]'s lengths. Compiled for AVX as a
    /// whole where the CPU has it: the loops over the state and the products, the same bits as
    /// the plain ones.
    #[allow(clippy::too_many_arguments)]
    fn step_by_maps(m: &Maps, x_p: &[f64], dv: &mut [f64], acc: &mut [f64], x: &mut [f64], u: f64, up: f64, window: bool) -> f64 =
        step_by_maps_any;
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn step_by_maps_any(
    m: &Maps,
    x_p: &[f64],
    dv: &mut [f64],
    acc: &mut [f64],
    x: &mut [f64],
    u: f64,
    up: f64,
    window: bool,
) -> f64 {
    let dim = x.len();
    if window && m.nodes > 0 {
        // the state and δ at the rule's nodes (`u` times the forced column's `δ_p − cᵀe^{F s_i}
        // x_p` and the rows `cᵀe^{F s_i}` times x) in one product
        step_product(&m.phi, &m.forcing, m.stride, m.stride, u, x, dv, acc);
        let mut sum = 0.0;
        for (delta, w) in acc[..m.nodes].iter().zip(&m.node_weights) {
            sum += w * (delta * delta);
        }
        return sum;
    }
    let added = if window {
        // the closed form reads v = x − u x_p, before the state moves on
        let (x_p, dv) = (&x_p[..dim], &mut dv[..dim]);
        for ((d, x), p) in dv.iter_mut().zip(x.iter()).zip(x_p) {
            *d = x - u * p;
        }
        let rv: f64 = m.r.iter().zip(dv.iter()).map(|(a, b)| a * b).sum();
        let wv = &mut acc[..dim];
        wv.fill(0.0);
        add_product_any(&m.w, groups(dim), groups(dim), dv, wv);
        let vwv: f64 = wv.iter().zip(dv.iter()).map(|(a, b)| a * b).sum();
        up * up * m.tau + 2.0 * up * rv + vwv
    } else {
        0.0
    };
    step_product(&m.phi, &m.forcing, m.stride, groups(dim), u, x, dv, acc);
    added
}

/// The real maps of one step length.
#[derive(Clone, Debug)]
struct Maps {
    /// The length the maps stand for (NaN: none; a restored state may empty a place).
    tau: f64,
    /// The length the maps were built for (NaN: none), kept when the place is emptied: they
    /// are a function of the length alone, so the place's next build of the same length
    /// takes them as they are.
    built: f64,
    /// `e^{Fτ}` by columns of `stride` [`Group`]s, each column's `dim` rows followed by the
    /// rows `cᵀe^{F s_i}` of the rule's nodes (δ at node i per unit state): a step adds the
    /// columns scaled by the state (a loop over the components that the compiler vectorizes,
    /// where a row's dot product is one chain of sums).
    phi: Vec<Group>,
    /// The forced column: `(I − e^{Fτ}) x_p`, then below it `δ_p − cᵀe^{F s_i} x_p` at the
    /// rule's nodes (the wave height of a unit acceleration's part), `stride` groups; a step
    /// under `u` adds `u` times it.
    forcing: Vec<Group>,
    /// Groups per column of `phi`: `groups(dim + nodes)`.
    stride: usize,
    /// Nodes of Ψ's Gauss–Legendre rule over the step (0: none reaches rounding, and the
    /// step's `∫δ² ds` comes from `r` and `W`), and their weights times τ.
    nodes: usize,
    node_weights: [f64; MAX_NODES],
    /// `r = ∫₀^τ e^{Fᵀs} c ds`.
    r: Vec<f64>,
    /// `W = ∫₀^τ e^{Fᵀs} c cᵀ e^{Fs} ds` by rows of [`Group`]s; symmetric, so the product
    /// reads its rows as columns.
    w: Vec<Group>,
}

/// The step lengths an [`ExactLinear`] has met, which decide how it steps a length: by the
/// cached maps of `cached`, or through the modal coordinates (a length met for the first
/// time; met again, in `once`, it gets maps). The two ways agree to rounding, not bit for
/// bit, so a simulation's snapshot carries these for a restored run to repeat its future bit
/// for bit; the maps themselves are rebuilt from the lengths, deterministically. NaN marks
/// an empty place.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepLengths {
    pub cached: [f64; CACHED_LENGTHS],
    pub once: [f64; CACHED_LENGTHS],
    /// The places the next length of each kind takes, round robin.
    pub next_cached: usize,
    pub next_once: usize,
}

impl StepLengths {
    /// The rules a stepper's lengths follow: each empty (NaN) or finite and > 0 \[s\], the next
    /// places within the `CACHED_LENGTHS` of each kind.
    pub fn check(&self) -> Result<(), String> {
        let lengths = self.cached.iter().chain(&self.once);
        if let Some(bad) = lengths.copied().find(|t| !(t.is_nan() || (t.is_finite() && *t > 0.0))) {
            return Err(format!(
                "the exact stepper's step length {bad} s is not allowed: each is NaN (none) or finite and > 0"
            ));
        }
        if self.next_cached >= CACHED_LENGTHS || self.next_once >= CACHED_LENGTHS {
            return Err(format!(
                "the exact stepper's next places {} and {} are not allowed: each is below {CACHED_LENGTHS}",
                self.next_cached, self.next_once
            ));
        }
        Ok(())
    }
}

/// The linear plant's exact stepper (see the module docs).
#[derive(Clone, Debug)]
pub struct ExactLinear {
    dim: usize,
    mu: Vec<C64>,
    /// `V` and `V⁻¹`, row-major.
    v: Vec<C64>,
    v_inv: Vec<C64>,
    /// `γ_k = (cᵀV)_k`: the wave height carried by mode k.
    gamma: Vec<C64>,
    /// `V⁻¹ x_p`: the equilibrium per unit acceleration in the modal coordinates.
    w_p: Vec<C64>,
    x_p: Vec<f64>,
    delta_p: f64,
    slots: Vec<Maps>,
    /// Lengths stepped once without maps (a second time builds them), round robin.
    seen: [f64; CACHED_LENGTHS],
    next_seen: usize,
    next_slot: usize,
    /// Scratch: `v`, the modal coordinates, `e^{μτ}`, `∫e^{μs}`, `γ ⊙ w`, a complex row.
    dv: Vec<f64>,
    w: Vec<C64>,
    e: Vec<C64>,
    e1: Vec<C64>,
    beta: Vec<C64>,
    row: Vec<C64>,
    /// Scratch: `∫ e^{(μ_k + μ_l)s} ds`, row-major.
    e2: Vec<C64>,
    /// Scratch: the rows of one product (the state and the nodes' δ), or `W v`.
    acc: Vec<f64>,
}

impl ExactLinear {
    /// The stepper of `plant`'s linear model (whatever its `kind`); None when the linear
    /// model has no modal decomposition or no equilibrium (then the integrator steps it).
    pub fn new(plant: &Plant) -> Option<Self> {
        Self::with_modal(plant, &Modal::new(plant).ok()?)
    }

    /// [`ExactLinear::new`] from `plant`'s modal decomposition `modal`, already at hand.
    pub fn with_modal(plant: &Plant, modal: &Modal) -> Option<Self> {
        let (mu, v, v_inv) = modal.eigensystem();
        let (f, g) = plant.linear_matrices();
        let dim = f.nrows();
        let x_p = f.lu().solve(&(-g))?;
        if x_p.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let n = plant.n();
        let is_wave = |i: usize| (1..=n).contains(&i);
        let gamma: Vec<C64> = (0..dim).map(|k| (1..=n).map(|i| v[(i, k)]).sum()).collect();
        let delta_p = (0..dim).filter(|&i| is_wave(i)).map(|i| x_p[i]).sum();
        let w_p = (0..dim).map(|k| (0..dim).map(|j| v_inv[(k, j)] * x_p[j]).sum()).collect();
        let row_major = |m: &nalgebra::DMatrix<C64>| (0..dim * dim).map(|k| m[(k / dim, k % dim)]).collect();
        let empty = Maps {
            tau: f64::NAN,
            built: f64::NAN,
            phi: vec![[0.0; 4]; groups(dim + MAX_NODES) * dim],
            forcing: vec![[0.0; 4]; groups(dim + MAX_NODES)],
            stride: groups(dim),
            nodes: 0,
            node_weights: [0.0; MAX_NODES],
            r: vec![0.0; dim],
            w: vec![[0.0; 4]; groups(dim) * dim],
        };
        Some(ExactLinear {
            dim,
            mu,
            v: row_major(v),
            v_inv: row_major(v_inv),
            gamma,
            w_p,
            x_p: x_p.as_slice().to_vec(),
            delta_p,
            slots: vec![empty; CACHED_LENGTHS],
            seen: [f64::NAN; CACHED_LENGTHS],
            next_seen: 0,
            next_slot: 0,
            dv: vec![0.0; dim],
            w: vec![C64::new(0.0, 0.0); dim],
            e: vec![C64::new(0.0, 0.0); dim],
            e1: vec![C64::new(0.0, 0.0); dim],
            beta: vec![C64::new(0.0, 0.0); dim],
            row: vec![C64::new(0.0, 0.0); dim],
            e2: vec![C64::new(0.0, 0.0); dim * dim],
            acc: vec![0.0; 4 * groups(dim + MAX_NODES)],
        })
    }

    /// The step lengths met so far (see [`StepLengths`]).
    pub fn lengths(&self) -> StepLengths {
        StepLengths {
            cached: std::array::from_fn(|k| self.slots[k].tau),
            once: self.seen,
            next_cached: self.next_slot,
            next_once: self.next_seen,
        }
    }

    /// Takes the step lengths of `met` (checked with [`StepLengths::check`]) as the ones met
    /// so far, building the maps of each cached length this stepper does not hold in its place
    /// (an emptied place keeps its maps for a later build of the same length: a run restored
    /// to its start builds nothing again).
    pub fn remember(&mut self, met: &StepLengths) {
        for (k, &tau) in met.cached.iter().enumerate() {
            if tau.is_nan() {
                self.slots[k].tau = f64::NAN;
            } else {
                self.build(k, tau);
            }
        }
        self.seen = met.once;
        (self.next_slot, self.next_seen) = (met.next_cached, met.next_once);
    }

    /// Steps the plant state `x` (2n + 2 values) over `tau` ≥ 0 under the constant
    /// acceleration `u`, adding `weight · ∫δ² ds` over the step to `quadrature`.
    ///
    /// Lengths within `slack` \[s\] of a cached one use its maps: the difference of two
    /// communication points `t_k + h − t_k` varies in its last bits with `t_k`, and a length
    /// off by the rounding of the time itself changes nothing the time's rounding does not.
    pub fn step(&mut self, x: &mut [f64], quadrature: &mut f64, u: f64, tau: f64, weight: f64, slack: f64) {
        let dim = self.dim;
        let near = |c: f64| (c - tau).abs() <= slack;
        let slot = match self.slots.iter().position(|m| near(m.tau)) {
            Some(k) => Some(k),
            None if self.seen.iter().any(|&c| near(c)) => {
                let k = self.next_slot;
                self.next_slot = (k + 1) % CACHED_LENGTHS;
                self.build(k, tau);
                Some(k)
            }
            None => {
                self.seen[self.next_seen] = tau;
                self.next_seen = (self.next_seen + 1) % CACHED_LENGTHS;
                None
            }
        };
        let up = u * self.delta_p;
        let x = &mut x[..dim];
        let added = match slot {
            // a cached length stands for this one
            Some(k) => {
                step_by_maps(&self.slots[k], &self.x_p, &mut self.dv, &mut self.acc, x, u, up, weight != 0.0)
            }
            None => self.step_modal(x, u, up, tau, weight),
        };
        *quadrature += weight * added;
    }

    /// A step through the modal coordinates (a length met for the first time; see
    /// [`ExactLinear::step`]): the state in `x`, the step's `∫δ² ds` returned in the Ψ window
    /// (`weight ≠ 0`; by the Gauss rule the maps would take for this length, else the closed
    /// form), else 0. Out of line: most steps take the maps, and this path's scratch
    /// and complex sums made every step save registers and a large frame.
    #[inline(never)]
    fn step_modal(&mut self, x: &mut [f64], u: f64, up: f64, tau: f64, weight: f64) -> f64 {
        let dim = self.dim;
        for ((d, xi), xp) in self.dv.iter_mut().zip(x.iter()).zip(&self.x_p) {
            *d = xi - u * xp;
        }
        for k in 0..dim {
            let row = &self.v_inv[k * dim..(k + 1) * dim];
            self.w[k] = row.iter().zip(&self.dv).map(|(a, b)| a * b).sum();
            self.e[k] = (self.mu[k] * tau).exp();
        }
        for (i, xi) in x.iter_mut().enumerate() {
            let row = &self.v[i * dim..(i + 1) * dim];
            let s: C64 = (0..dim).map(|k| row[k] * self.e[k] * self.w[k]).sum();
            *xi = u * self.x_p[i] + s.re;
        }
        if weight == 0.0 {
            return 0.0;
        }
        // δ(s) = uδ_p + Re Σ_k β_k e^{μ_k s}, β_k = γ_k w_k
        for k in 0..dim {
            self.beta[k] = self.gamma[k] * self.w[k];
        }
        let nodes = self.nodes_at(tau);
        if nodes > 0 {
            // the maps' rule: δ at its nodes, nodes × dim exponentials where the closed form
            // takes dim² pairs
            let (at, weights) = rule_over(nodes, tau);
            return (0..nodes)
                .map(|i| {
                    let modes: C64 = (0..dim).map(|k| self.beta[k] * (self.mu[k] * at[i]).exp()).sum();
                    let delta = up + modes.re;
                    weights[i] * (delta * delta)
                })
                .sum();
        }
        let mut lin = C64::new(0.0, 0.0);
        for k in 0..dim {
            lin += self.beta[k] * phi1(self.mu[k], tau);
        }
        let mut quad = C64::new(0.0, 0.0);
        for k in 0..dim {
            for l in 0..dim {
                let (ek, el) = (self.e[k], self.e[l]);
                quad += self.beta[k] * self.beta[l] * phi1_with(self.mu[k] + self.mu[l], tau, || ek * el);
            }
        }
        up * up * tau + 2.0 * up * lin.re + quad.re
    }

    /// The nodes of Ψ's rule over a step of length `tau` (0: the closed form; see
    /// [`nodes_for`]).
    fn nodes_at(&self, tau: f64) -> usize {
        let fastest = self.mu.iter().map(|mu| mu.norm()).fold(0.0, f64::max);
        let growth = self.mu.iter().map(|mu| mu.re).fold(0.0, f64::max);
        nodes_for(2.0 * fastest * tau, (2.0 * growth * tau).exp())
    }

    /// Fills slot `k` with the maps of length `tau` (the slot's own, when it last held them):
    /// `e^{Fτ}` and, for a step short enough for the Gauss rule, its nodes' rows; for a longer
    /// one `r` and `W` instead, which only the closed form reads (a short step's are NaN).
    ///
    /// Each complex product is formed the way its sum reads it, `(a b) c` left to right, with
    /// the factors that do not change along the sum taken out of it: `V_ik e^{μ_k τ}` once per
    /// `(i, k)`, not once per `(i, k, j)`: the same bits as the products written out, with one
    /// complex multiplication per term of a sum instead of two or three.
    fn build(&mut self, slot: usize, tau: f64) {
        if self.slots[slot].built.to_bits() == tau.to_bits() {
            self.slots[slot].tau = tau;
            return;
        }
        self.build_with(slot, tau, self.nodes_at(tau));
    }

    /// [`ExactLinear::build`] with the rule's `nodes` given (0: the closed form).
    fn build_with(&mut self, slot: usize, tau: f64, nodes: usize) {
        let dim = self.dim;
        for k in 0..dim {
            self.e[k] = (self.mu[k] * tau).exp();
        }
        let m = &mut self.slots[slot];
        (m.tau, m.built) = (tau, tau);
        (m.nodes, m.stride) = (nodes, groups(dim + nodes));
        let stride = m.stride;
        m.phi.fill([0.0; 4]);
        // e^{Fτ}_ij = Re Σ_k (V_ik e^{μ_k τ}) V⁻¹_kj, the first factor kept in `e2` (scratch)
        let ve = &mut self.e2;
        for i in 0..dim {
            for k in 0..dim {
                ve[i * dim + k] = self.v[i * dim + k] * self.e[k];
            }
        }
        for i in 0..dim {
            let ve = &ve[i * dim..(i + 1) * dim];
            for j in 0..dim {
                let s: C64 = (0..dim).map(|k| ve[k] * self.v_inv[k * dim + j]).sum();
                *entry(&mut m.phi, stride, i, j) = s.re;
            }
        }
        // the nodes' rows cᵀe^{F s_i} = Re Σ_k γ_k e^{μ_k s_i} V⁻¹_kj
        let (at, weights) = rule_over(nodes, tau);
        m.node_weights = weights;
        for i in 0..nodes {
            for k in 0..dim {
                self.row[k] = self.gamma[k] * (self.mu[k] * at[i]).exp();
            }
            for j in 0..dim {
                let s: C64 = (0..dim).map(|k| self.row[k] * self.v_inv[k * dim + j]).sum();
                *entry(&mut m.phi, stride, dim + i, j) = s.re;
            }
        }
        // the forced column −Re Σ_k V_ik (e^{μ_k τ} − 1) w_k, w = V⁻¹x_p, with e^{μτ} − 1 =
        // μ φ1(μ, τ) (no cancellation on a short step), and at the nodes
        // −Re Σ_k γ_k (e^{μ_k s_i} − 1) w_k
        m.forcing.fill([0.0; 4]);
        for k in 0..dim {
            self.row[k] = self.mu[k] * phi1(self.mu[k], tau) * self.w_p[k];
        }
        for i in 0..dim {
            let s: C64 = (0..dim).map(|k| self.v[i * dim + k] * self.row[k]).sum();
            *entry(&mut m.forcing, stride, i, 0) = -s.re;
        }
        for i in 0..nodes {
            let s: C64 =
                (0..dim).map(|k| self.gamma[k] * self.mu[k] * phi1(self.mu[k], at[i]) * self.w_p[k]).sum();
            *entry(&mut m.forcing, stride, dim + i, 0) = -s.re;
        }
        if nodes > 0 {
            // the rule stands for the closed form: nothing reads r and W
            m.r.fill(f64::NAN);
            m.w.fill([f64::NAN; 4]);
            return;
        }
        for k in 0..dim {
            self.e1[k] = self.gamma[k] * phi1(self.mu[k], tau);
        }
        for j in 0..dim {
            let s: C64 = (0..dim).map(|k| self.e1[k] * self.v_inv[k * dim + j]).sum();
            m.r[j] = s.re;
        }
        // W_ij = Re Σ_kl γ_k V⁻¹_ki E2_kl γ_l V⁻¹_lj, E2_kl = ∫ e^{(μ_k + μ_l)s} ds:
        // row(l) = Σ_k (γ_k V⁻¹_ki) E2_kl for each i, then W_ij = Re Σ_l (row(l) γ_l) V⁻¹_lj
        for k in 0..dim {
            for l in 0..dim {
                let (ek, el) = (self.e[k], self.e[l]);
                self.e2[k * dim + l] = phi1_with(self.mu[k] + self.mu[l], tau, || ek * el);
            }
        }
        for i in 0..dim {
            // γ_k V⁻¹_ki, kept in `beta` (scratch)
            for k in 0..dim {
                self.beta[k] = self.gamma[k] * self.v_inv[k * dim + i];
            }
            for l in 0..dim {
                self.row[l] =
                    (0..dim).map(|k| self.beta[k] * self.e2[k * dim + l]).sum::<C64>() * self.gamma[l];
            }
            for j in 0..dim {
                let s: C64 = (0..dim).map(|l| self.row[l] * self.v_inv[l * dim + j]).sum();
                // row i stored as column i
                *entry(&mut m.w, groups(dim), j, i) = s.re;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    avx_dispatch! {
        fn add_product(m: &[Group], stride: usize, used: usize, v: &[f64], out: &mut [f64]) = add_product_any;
    }

    /// [`step_product`] with its arguments in one tuple, for [`avx_dispatch`].
    #[inline(always)]
    fn step_product_of(
        m: &[Group],
        f: &[Group],
        shape: (usize, usize),
        u: f64,
        x: &mut [f64],
        below: &mut [f64],
    ) {
        let mut scratch = [0.0; 80];
        step_product(m, f, shape.0, shape.1, u, x, &mut scratch, below);
    }

    avx_dispatch! {
        fn step_product_avx(m: &[Group], f: &[Group], shape: (usize, usize), u: f64, x: &mut [f64], below: &mut [f64]) =
            step_product_of;
    }

    /// An m-node Gauss–Legendre rule integrates every polynomial of degree below 2m exactly
    /// (`∫₀¹ s^d ds = 1/(d + 1)`), misses `s^{2m}` by exactly its remainder, and its weights
    /// are positive.
    #[test]
    fn the_rule_integrates_polynomials_of_degree_below_twice_its_nodes() {
        for m in 1..=MAX_NODES {
            let (nodes, weights) = gauss_legendre(m);
            assert!(weights[..m].iter().all(|w| *w > 0.0), "m = {m}");
            assert!(nodes[..m].windows(2).all(|p| p[0] < p[1]), "m = {m}: ascending");
            for d in 0..2 * m {
                let sum: f64 = (0..m).map(|i| weights[i] * nodes[i].powi(d as i32)).sum();
                let exact = 1.0 / (d + 1) as f64;
                assert!((sum - exact).abs() <= 4.0 * f64::EPSILON, "m = {m}, degree {d}: {sum} vs {exact}");
            }
            // degree 2m misses by the rule's remainder, (m!)⁴ / ((2m + 1) ((2m)!)³) times the
            // (2m)-th derivative (2m)!: the rule has the order the bound of the module docs
            // takes, no more
            let d = 2 * m;
            let sum: f64 = (0..m).map(|i| weights[i] * nodes[i].powi(d as i32)).sum();
            let factorial = |k: usize| (1..=k).map(|i| i as f64).product::<f64>();
            let remainder = factorial(m).powi(4) / ((2 * m + 1) as f64 * factorial(2 * m).powi(2));
            let missed = 1.0 / (d + 1) as f64 - sum;
            assert!((missed - remainder).abs() <= 1e-9 * remainder, "m = {m}: {missed:e} vs {remainder:e}");
        }
    }

    /// Over a cached 1 ms step the rule's `∫δ² ds` is the closed form's `(uδ_p)²τ + 2uδ_p rᵀv +
    /// vᵀWv` (the same length's maps built for it) to rounding, and so is the modal path's
    /// (the same rule, from the modes' exponentials at its nodes), for n = 1, 5 and 30 (the
    /// fastest mode grows with n and so do the nodes); the state is the closed-form path's bit
    /// for bit, and a short length has no `r`. At n = 30 the closed form's terms cancel to a
    /// few parts in 10¹¹ of them (it and the modal closed form agreed only to 3e-11), so
    /// there the rule is held to 1e-10 of it.
    #[test]
    fn the_rule_over_a_short_step_is_the_closed_form_to_rounding() {
        use crate::model::{Equivalent, ModelKind, Params};
        let mut rng = fastrand::Rng::with_seed(11);
        for (n, tol) in [(1, 1e-14), (5, 1e-14), (30, 1e-10)] {
            let plant =
                Plant::new(Equivalent::new(&Params { n_modes: n, ..Params::default() }), ModelKind::Linear);
            let mut exact = ExactLinear::new(&plant).unwrap();
            let dim = exact.dim;
            let tau = 1e-3;
            let mut scratch = vec![0.0; dim];
            let mut q = 0.0;
            // met twice: the second step builds the maps
            exact.step(&mut scratch, &mut q, 0.3, tau, 1.0, 0.0);
            exact.step(&mut scratch, &mut q, 0.3, tau, 1.0, 0.0);
            let k = exact.slots.iter().position(|m| m.tau == tau).expect("cached");
            let rule = exact.slots[k].clone();
            assert!(rule.nodes >= 2 && rule.nodes <= MAX_NODES, "n = {n}: {} nodes", rule.nodes);
            assert!(rule.r.iter().all(|r| r.is_nan()), "n = {n}: a short step's r is not read");
            // the same length's maps for the closed form, r and W with them
            let mut closed_form = exact.clone();
            closed_form.build_with(k, tau, 0);
            let closed = closed_form.slots[k].clone();
            for _ in 0..20 {
                let x0: Vec<f64> = (0..dim).map(|_| (rng.f64() - 0.5) * 0.02).collect();
                let u = rng.f64() * 2.0 - 1.0;
                let up = u * exact.delta_p;
                let (mut dv, mut acc) = (vec![0.0; dim], vec![0.0; exact.acc.len()]);
                let mut by_rule = x0.clone();
                let a = step_by_maps_any(&rule, &exact.x_p, &mut dv, &mut acc, &mut by_rule, u, up, true);
                let mut by_closed = x0.clone();
                let b = step_by_maps_any(&closed, &exact.x_p, &mut dv, &mut acc, &mut by_closed, u, up, true);
                let mut by_modes = x0.clone();
                let c = exact.step_modal(&mut by_modes, u, up, tau, 1.0);
                assert_eq!(by_rule, by_closed, "n = {n}: the state");
                for (x, y) in by_rule.iter().zip(&by_modes) {
                    assert!((x - y).abs() <= 1e-14, "n = {n}: the state against the modal path");
                }
                assert!((a - b).abs() <= tol * b, "n = {n}: rule {a:e}, closed form {b:e}");
                assert!((a - c).abs() <= tol * c, "n = {n}: rule {a:e}, modal path {c:e}");
            }
        }
    }

    /// The equilibrium under a constant acceleration, `x = u x_p`, is a fixed point of the
    /// exact step (the forced column is `(I − e^{Fτ}) x_p`), and over the step the wave height
    /// stays `u δ_p`, so Ψ's quadrature grows by `(u δ_p)² τ`: by the cached maps with Ψ's
    /// rule (1 ms), by them outside the window, and by the closed form (a 0.1 s length, which
    /// no rule of six nodes integrates to rounding), for n = 1, 5 and 30. (The liquid's surface at that equilibrium is level in the tilted
    /// tank, δ_p ≈ 0, so Ψ's part is held at the state's rounding.)
    #[test]
    fn the_equilibrium_under_a_constant_acceleration_stays() {
        use crate::model::{Equivalent, ModelKind, Params};
        for n in [1, 5, 30] {
            let plant =
                Plant::new(Equivalent::new(&Params { n_modes: n, ..Params::default() }), ModelKind::Linear);
            let mut exact = ExactLinear::new(&plant).unwrap();
            let u = 0.7;
            let rest: Vec<f64> = exact.x_p.iter().map(|p| u * p).collect();
            let size = rest.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
            assert!(size > 0.0, "n = {n}");
            for (tau, weight) in [(1e-3, 1.0), (1e-3, 0.0), (0.1, 1.0)] {
                // met twice: the second step is by the maps
                for _ in 0..2 {
                    let (mut x, mut q) = (rest.clone(), 0.0);
                    exact.step(&mut x, &mut q, u, tau, weight, 0.0);
                    for (a, b) in x.iter().zip(&rest) {
                        assert!((a - b).abs() <= 1e-13 * size, "n = {n}, τ = {tau}: {a} against {b}");
                    }
                    // the RMS of δ over the step is |u δ_p| (to the state's rounding)
                    let rms = (q / tau).sqrt();
                    let expected = weight * (u * exact.delta_p).abs();
                    assert!(
                        (rms - expected).abs() <= 1e-13 * size,
                        "n = {n}, τ = {tau}: {rms:e} against {expected:e}"
                    );
                }
                let maps = exact.slots.iter().find(|m| m.tau == tau).expect("the length has maps");
                // a 1 ms step takes the rule, 0.1 s the closed form
                assert_eq!(maps.nodes == 0, tau == 0.1, "n = {n}, τ = {tau}: {} nodes", maps.nodes);
            }
        }
    }

    /// The step's product `x ← u f + M x` (in place in one block, through a copy in several,
    /// with AVX where the CPU has it and without) gives the bits of the plain sum from `u f_i`
    /// over the columns in order, for every dimension up to n = 30 and beyond, over the
    /// state's rows alone and with rows below them (Ψ's nodes, which go to `below`), whether
    /// the state ends at a group's end or inside one.
    #[test]
    fn step_product_is_the_plain_sum_bit_for_bit() {
        crate::sim::simd::assert_the_host_has_avx();
        let mut rng = fastrand::Rng::with_seed(13);
        for (dim, nodes) in (1..=66).flat_map(|dim| (0..=MAX_NODES).map(move |nodes| (dim, nodes))) {
            let stride = groups(dim + nodes);
            let rows = dim + nodes;
            let mut m = vec![[0.0; 4]; stride * dim];
            let mut f = vec![[0.0; 4]; stride];
            let mut plain_m = vec![0.0; rows * dim];
            let mut plain_f = vec![0.0; rows];
            for i in 0..rows {
                plain_f[i] = rng.f64() * 2.0 - 1.0;
                *entry(&mut f, stride, i, 0) = plain_f[i];
                for j in 0..dim {
                    let a = rng.f64() * 2.0 - 1.0;
                    *entry(&mut m, stride, i, j) = a;
                    plain_m[i * dim + j] = a;
                }
            }
            let x0: Vec<f64> = (0..dim).map(|_| rng.f64() * 10.0 - 5.0).collect();
            let u = rng.f64() * 4.0 - 2.0;
            let plain: Vec<f64> = (0..rows)
                .map(|i| {
                    let mut s = u * plain_f[i];
                    for j in 0..dim {
                        s += plain_m[i * dim + j] * x0[j];
                    }
                    s
                })
                .collect();
            for used in [groups(dim), stride] {
                let shown = if used == stride { rows } else { dim };
                for avx in [false, true] {
                    let (mut x, mut below) = (x0.clone(), vec![f64::NAN; 4 * stride]);
                    if avx {
                        step_product_avx(&m, &f, (stride, used), u, &mut x, &mut below);
                    } else {
                        step_product_of(&m, &f, (stride, used), u, &mut x, &mut below);
                    }
                    let mut got = x.clone();
                    got.extend_from_slice(&below[..shown - dim]);
                    assert_eq!(got, plain[..shown], "dim = {dim}, nodes {nodes}, used {used}, avx {avx}");
                }
            }
        }
    }

    /// The product in blocks (of each size, with AVX where the CPU has it, and without) gives
    /// the bits of the plain sum over the columns in order, for every dimension the plant can
    /// have up to n = 30 and beyond, with columns of as many groups as the rows take and of up
    /// to two more (the rows of Ψ's nodes below the state, which a step outside the Ψ window
    /// leaves out): each row's sum starts from zero, runs over the columns in order and is
    /// then added to `out`.
    #[test]
    fn blocked_product_is_the_plain_sum_bit_for_bit() {
        let mut rng = fastrand::Rng::with_seed(7);
        for (dim, extra) in (1..=66).flat_map(|dim| (0..=2).map(move |extra| (dim, extra))) {
            let stride = groups(dim) + extra;
            // the rows below the state's hold values the product must not read
            let mut m = vec![[f64::NAN; 4]; stride * dim];
            let mut plain_m = vec![0.0; dim * dim];
            for j in 0..dim {
                for i in 0..4 * groups(dim) {
                    *entry(&mut m, stride, i, j) = 0.0;
                }
                for i in 0..dim {
                    let a = rng.f64() * 2.0 - 1.0;
                    *entry(&mut m, stride, i, j) = a;
                    plain_m[i * dim + j] = a;
                }
            }
            let v: Vec<f64> = (0..dim).map(|_| rng.f64() * 10.0 - 5.0).collect();
            let out0: Vec<f64> = (0..dim).map(|_| rng.f64() - 0.5).collect();
            let plain: Vec<f64> = (0..dim)
                .map(|i| {
                    let mut s = 0.0;
                    for j in 0..dim {
                        s += plain_m[i * dim + j] * v[j];
                    }
                    out0[i] + s
                })
                .collect();
            let mut out = out0.clone();
            add_product(&m, stride, groups(dim), &v, &mut out);
            assert_eq!(out, plain, "dim = {dim}, stride {stride}");
            let mut out = out0.clone();
            add_product_any(&m, stride, groups(dim), &v, &mut out);
            assert_eq!(out, plain, "dim = {dim}, stride {stride}, portable");
        }
    }
}
