//! fmi2DoStep and fmi2GetReal allocate nothing: a counting global allocator watches a whole
//! 6 s maneuver at a 1 ms step through the C functions, for a designed command (MSIC,
//! 5 modes, crossing every switch time) on the nonlinear and on the linear model, and for
//! the external input (changed every step).
//!
//! The counter is per thread: only what the calling (stepping) thread allocates counts. The
//! test harness's own threads (its main thread collecting results, a pool started earlier)
//! allocate at times of their own choosing; a process-wide counter saw them in some runs.

mod common;

use common::logged::Logged;
use crane::fmi::abi::*;
use crane::fmi::c_types::*;
use crane::fmi::variables::reference_of;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // A const-initialised Cell has no destructor: reading it never allocates, so the
    // allocator can use it without recursing.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: during thread teardown the slot may be gone; nothing to count then.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

/// Allocations made so far by the calling thread.
fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: every method forwards to the system allocator with the same arguments, so each upholds
// GlobalAlloc's contract exactly as System does; the counter beside it never allocates (a const-initialised
// thread-local Cell).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: `layout` comes from the caller of GlobalAlloc::alloc, which guarantees a non-zero size:
        // System.alloc's own precondition.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: `layout` comes from the caller of GlobalAlloc::alloc_zeroed, which guarantees a non-zero
        // size: System.alloc_zeroed's own precondition.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller of dealloc guarantees `ptr` was allocated by this allocator, which is System
        // underneath, with this `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: the caller of realloc guarantees `ptr` came from this allocator (System underneath) with
        // `layout`, and a non-zero `new_size` that does not overflow when rounded to the alignment.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn instance(command: i32, model: i32) -> Logged {
    Logged::initialized(&[("n_modes", 5), ("command", command), ("model", model)], 0.0, Some(6.0))
}

#[test]
fn do_step_and_get_real_allocate_nothing() {
    let outputs: Vec<u32> = (reference_of("x").unwrap()..reference_of("omega_n[31]").unwrap())
        .filter(|&r| Some(r) != reference_of("steps"))
        .collect();
    let mut values = vec![0.0; outputs.len()];
    let u_ext = reference_of("u_acc_ext").unwrap();
    let probe = allocations();
    std::hint::black_box(Vec::<u8>::with_capacity(8));
    assert!(allocations() > probe, "the counter counts this thread's allocations");
    // MSIC on the nonlinear model (dense output), the external input, MSIC on the linear
    // model (exact steps)
    for (command, model) in [(2, 1), (3, 1), (2, 2)] {
        let f = instance(command, model);
        let c = f.c;
        let before = allocations();
        for k in 0..6000 {
            if command == 3 {
                let u = if k < 333 {
                    0.9
                } else if (2000..2333).contains(&k) {
                    -0.9
                } else {
                    0.0
                };
                // SAFETY: `u_ext` and `u` are locals read for `nvr` = 1; `c` is the live instance `f` owns
                // until the drop below.
                assert_eq!(unsafe { fmi2SetReal(c, &u_ext, 1, &u) }, fmi2OK);
            }
            assert_eq!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, fmi2True), fmi2OK);
            // SAFETY: `outputs` and `values` are vectors of the same length `outputs.len()`, alive across
            // the call; `c` is the live instance `f` owns.
            let s = unsafe { fmi2GetReal(c, outputs.as_ptr(), outputs.len(), values.as_mut_ptr()) };
            assert_eq!(s, fmi2OK);
        }
        let after = allocations();
        assert_eq!(
            after - before,
            0,
            "command {command}, model {model}: {} allocations in 6000 steps",
            after - before
        );
        drop(f);
    }
}

/// The live commands: a step that re-plans (x_target changed, or a correction due every
/// replan_interval, here 0: none) may allocate (the linear program); the steps after it, and
/// every joystick step with its demand set, allocate nothing, nor does reading the live outputs.
#[test]
fn live_steps_without_a_new_target_allocate_nothing() {
    let reals: Vec<u32> = ["x", "v", "u_acc", "vib_amp", "x_target_used", "t_arrival"]
        .iter()
        .map(|n| reference_of(n).unwrap())
        .collect();
    let mut values = vec![0.0; reals.len()];
    let (moving, replans) = (reference_of("moving").unwrap(), reference_of("replans").unwrap());
    let (x_target, v_demand) = (reference_of("x_target").unwrap(), reference_of("v_demand").unwrap());
    for command in [14, 15] {
        // no corrections of the moving plan (each is a re-plan)
        let f = Logged::new();
        assert_eq!(f.set_integer("command", command), fmi2OK);
        assert_eq!(f.set_real("replan_interval", 0.0), fmi2OK);
        assert_eq!(f.initialize(), fmi2OK, "{}", f.last_error());
        let c = f.c;
        let mut first = 0;
        if command == 14 {
            // the step that re-plans to 0.6 m
            let before = allocations();
            // SAFETY: `x_target` and the literal 0.6 are one reference and one value for `nvr` = 1; `c` is
            // the live instance `f` owns.
            assert_eq!(unsafe { fmi2SetReal(c, &x_target, 1, &0.6) }, fmi2OK);
            assert_eq!(fmi2DoStep(c, 0.0, 1e-3, fmi2True), fmi2OK);
            assert!(allocations() > before, "a re-plan builds its linear programs");
            first = 1;
        }
        let before = allocations();
        let (mut b, mut n) = (0 as fmi2Boolean, 0 as fmi2Integer);
        for k in first..6000 {
            if command == 15 {
                let demand = if k < 2000 { 0.25 } else { 0.0 };
                // SAFETY: `v_demand` and `demand` are locals read for `nvr` = 1; `c` is the live instance
                // `f` owns.
                assert_eq!(unsafe { fmi2SetReal(c, &v_demand, 1, &demand) }, fmi2OK);
            }
            assert_eq!(fmi2DoStep(c, k as f64 * 1e-3, 1e-3, fmi2True), fmi2OK);
            // SAFETY: `reals` and `values` are vectors of the same length `reals.len()`, alive across the
            // call; `c` is the live instance `f` owns.
            let s = unsafe { fmi2GetReal(c, reals.as_ptr(), reals.len(), values.as_mut_ptr()) };
            assert_eq!(s, fmi2OK);
            // SAFETY: `moving` is one reference and `b` one writable fmi2Boolean for `nvr` = 1; `c` is the
            // live instance `f` owns.
            assert_eq!(unsafe { fmi2GetBoolean(c, &moving, 1, &mut b) }, fmi2OK);
            // SAFETY: `replans` is one reference and `n` one writable fmi2Integer for `nvr` = 1; `c` is the
            // live instance `f` owns.
            assert_eq!(unsafe { fmi2GetInteger(c, &replans, 1, &mut n) }, fmi2OK);
        }
        let after = allocations();
        assert_eq!(after - before, 0, "command {command}: {} allocations", after - before);
        // both moved and came to rest
        assert_eq!(b, fmi2False, "command {command} still moving at 6 s");
        assert!(values[0].abs() > 0.1, "command {command}: x = {}", values[0]);
        assert_eq!(n, if command == 14 { 2 } else { 0 });
        drop(f);
    }
}
