//! The one boundary every `extern "C"` body goes through (after rustls-ffi's
//! `ffi_panic_boundary!`): null-check the instance, check the call is allowed
//! in the instance's state, run the body under `catch_unwind`, map its
//! `Result<_, FmuError>` to an `fmi2Status`, log the error through the
//! importer's logger and move the instance to the error state.
//!
//! No panic crosses into the importer: a panic leaving an `extern "C"`
//! function aborts the host process (FMPy's Python dies with status 134).
//! The release profile keeps `panic = "unwind"` so that it can be caught.
//! On the success path nothing here allocates (fmi2DoStep relies on it).

use super::c_types::{fmi2Component, fmi2Discard, fmi2Error, fmi2OK, fmi2Status, fmi2Warning};
use super::error::FmuError;
use super::instance::Instance;
use super::logger::Category;
use super::state_machine::{Call, Mode};
use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_string()
    }
}

/// Logs `e` as the reason `call` failed and returns the status to give back.
fn fail(inst: &mut Instance, call: Call, e: &FmuError) -> fmi2Status {
    match e {
        FmuError::Discard(_) => {
            inst.logger.log(Category::StatusDiscard, &format!("{call}: {e}"));
            fmi2Discard
        }
        _ => {
            inst.logger.log(Category::StatusError, &format!("{call}: {e}"));
            inst.mode = Mode::Error;
            fmi2Error
        }
    }
}

/// Runs `body` on the instance behind `c` for `call`; see the module docs.
pub(crate) fn guard(
    c: fmi2Component,
    call: Call,
    body: impl FnOnce(&mut Instance) -> Result<(), FmuError>,
) -> fmi2Status {
    if c.is_null() {
        // No instance, so no logger to tell: the status is all the importer gets.
        return fmi2Error;
    }
    // SAFETY: a non-null fmi2Component is, per the FMI contract, a pointer this FMU returned from
    // fmi2Instantiate and has not freed; the importer calls one instance from one thread at a time.
    let inst = unsafe { &mut *(c as *mut Instance) };
    inst.warned = false;
    // the body's result becomes the status inside: the status, not the whole result, comes
    // out of catch_unwind (moved out, the result was read back by loads that spanned the
    // body's stores of other sizes, which the CPU cannot forward: at every DoStep and GetReal)
    let status = catch_unwind(AssertUnwindSafe(|| {
        let allowed = call.allowed();
        let result = if !allowed.contains(inst.mode) {
            Err(FmuError::NotAllowed { call, mode: inst.mode, allowed: allowed.describe() })
        } else {
            if !call.reads_reals() {
                // the outputs a read forms once are formed again after any other call
                inst.changing();
            }
            body(inst)
        };
        match result {
            // a call that logged a warning (a re-plan that failed) succeeded with it
            Ok(()) if inst.warned => fmi2Warning,
            Ok(()) => fmi2OK,
            Err(e) => fail(inst, call, &e),
        }
    }));
    status.unwrap_or_else(|payload| fail(inst, call, &FmuError::Panic(panic_message(&*payload))))
}

/// fmi2FreeInstance: the last call on `c`, which is dropped afterwards (with its FMU states).
pub(crate) fn release(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = guard(c, Call::FreeInstance, |inst| {
        inst.logger.event(|| "freed".to_string());
        Ok(())
    });
    // SAFETY: `c` came from Box::into_raw in fmi2Instantiate and is freed exactly once, here.
    let boxed = unsafe { Box::from_raw(c as *mut Instance) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

/// Runs a body that has no instance (fmi2Instantiate, fmi2GetVersion, …), `fallback` on a panic.
pub(crate) fn outside<T>(fallback: T, body: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(fallback)
}
