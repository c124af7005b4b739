//! The one panic boundary. Every `extern "C"` entry point runs its body through [`boundary`]
//! (or, for calls on an instance, [`enter`]): a panic never unwinds into C; the function
//! returns its type's [`PanicDefault`] instead (Fatal for a status, NULL for a pointer).

use crate::core::Status;
use crate::ffi::handle::{Handle, HandleKind};
use crate::ffi::panic_hook;
use std::ffi::{c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The value an entry point returns when its body panicked.
pub trait PanicDefault {
    fn on_panic() -> Self;
}

/// `fmi2Status` and `fmi3Status` (both `int`): Fatal, the instance is unusable.
impl PanicDefault for c_int {
    fn on_panic() -> Self {
        Status::Fatal as c_int
    }
}

/// An instance pointer: NULL, instantiation failed.
impl PanicDefault for *mut c_void {
    fn on_panic() -> Self {
        std::ptr::null_mut()
    }
}

/// A C string (`fmi2GetVersion`, ...): NULL.
impl<T> PanicDefault for *const T {
    fn on_panic() -> Self {
        std::ptr::null()
    }
}

/// `fmi2FreeInstance`, `fmi3FreeInstance`: nothing to return.
impl PanicDefault for () {
    fn on_panic() -> Self {}
}

/// Run `body`; on a panic call `on_panic` with its message (itself guarded) and return
/// `R::on_panic()`.
#[inline(always)]
pub fn boundary<S, R: PanicDefault>(
    state: &mut S,
    body: impl FnOnce(&mut S) -> R,
    on_panic: impl FnOnce(&mut S, &str),
) -> R {
    match catch_unwind(AssertUnwindSafe(|| body(&mut *state))) {
        Ok(r) => r,
        Err(payload) => caught(state, &*payload, on_panic),
    }
}

#[cold]
#[inline(never)]
fn caught<S, R: PanicDefault>(
    state: &mut S,
    payload: &(dyn std::any::Any + Send),
    on_panic: impl FnOnce(&mut S, &str),
) -> R {
    let what = panic_hook::message(payload);
    let _ = catch_unwind(AssertUnwindSafe(|| on_panic(state, &what)));
    R::on_panic()
}

/// The path of every call on an instance, written once: the handle check (`invalid` when
/// the pointer is not a live instance of this model and version), the call guard (`busy`
/// when another call is running on it; `barrier_failed` when revoking the guard's bias found
/// the process-wide barrier broken, and the call goes on), then `body` inside the panic boundary
/// (`panicked` tells the instance, which then refuses everything but being freed).
///
/// SAFETY: `c` must be NULL or a pointer this library handed out (the standard's contract).
#[inline(always)]
pub unsafe fn enter<S, I: HandleKind, R: PanicDefault>(
    c: *mut c_void,
    invalid: impl FnOnce() -> R,
    busy: impl FnOnce(&S) -> R,
    barrier_failed: impl FnOnce(&S, &std::io::Error),
    body: impl FnOnce(&mut I) -> R,
    panicked: impl FnOnce(&mut I, &str),
) -> R {
    // SAFETY: forwarded caller contract.
    let Some(h) = (unsafe { Handle::<S, I>::from_ptr(c) }) else {
        return invalid();
    };
    let Some(guard) = h.lock(barrier_failed) else {
        return busy(h.shared());
    };
    // SAFETY: `guard` is this handle's and outlives `inner`.
    let inner = unsafe { h.inner(&guard) };
    boundary(inner, body, panicked)
}
