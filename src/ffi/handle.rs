//! C handles: an instance (`fmi2Component`, `fmi3Instance`) or an FMU state is a pointer to a
//! `repr(C)` struct whose first field is a magic number. [`checked_ptr`] is the one check
//! every handle passes before it is dereferenced; [`Handle`] adds the per-instance call guard.

pub use crate::ffi::guard::CallGuard;
use crate::ffi::guard::Guard;
use std::cell::UnsafeCell;
use std::ffi::c_void;

/// A `repr(C)` struct whose first field is a `u64` equal to `MAGIC` while it is alive.
///
/// SAFETY (for implementors): the type is `repr(C)`, its first field is that `u64`, and the
/// field is cleared before the memory is released.
pub unsafe trait Tagged {
    const MAGIC: u64;
}

/// The one handle check: `p` as a `T` if it is non-NULL, aligned for `T` and carries `T`'s
/// magic; `None` otherwise.
///
/// SAFETY: `p` must be NULL or point to at least 8 readable bytes (a pointer this library
/// handed out and did not free, as the standard requires of the importer).
#[inline(always)]
pub unsafe fn checked_ptr<T: Tagged>(p: *mut c_void) -> Option<*mut T> {
    if p.is_null() || !(p as usize).is_multiple_of(std::mem::align_of::<T>()) {
        return None;
    }
    // SAFETY: caller contract; the magic is the first field (`Tagged`).
    if unsafe { *(p as *const u64) } != T::MAGIC {
        return None;
    }
    Some(p.cast())
}

/// The per-instance data behind a [`Handle`]: its magic (per model and version).
pub trait HandleKind {
    const MAGIC: u64;
}

/// What an instance pointer points to: the magic, the call guard, `shared` (readable while
/// another call runs: the logger that reports the refusal) and the instance `inner`.
#[repr(C)]
pub struct Handle<S, I: HandleKind> {
    magic: u64,
    guard: Guard,
    shared: S,
    inner: UnsafeCell<I>,
}

// SAFETY: `repr(C)`, `magic` first, cleared in `free`.
unsafe impl<S, I: HandleKind> Tagged for Handle<S, I> {
    const MAGIC: u64 = I::MAGIC;
}

impl<S, I: HandleKind> Handle<S, I> {
    /// A new handle on the heap, as the pointer handed to the importer.
    pub fn into_raw(shared: S, inner: I) -> *mut c_void {
        Box::into_raw(Box::new(Handle {
            magic: I::MAGIC,
            guard: Guard::new(),
            shared,
            inner: UnsafeCell::new(inner),
        }))
        .cast()
    }

    /// SAFETY: as [`checked_ptr`].
    #[inline(always)]
    pub unsafe fn from_ptr<'a>(p: *mut c_void) -> Option<&'a Self> {
        // SAFETY: caller contract; a recognised handle is a live `Handle<S, I>`.
        unsafe { checked_ptr::<Self>(p).map(|h| &*h) }
    }

    pub fn shared(&self) -> &S {
        &self.shared
    }

    /// The per-instance call guard ([`Guard`]: biased to the thread that created the
    /// instance, a compare-exchange for any other). `barrier_failed` is told, with `shared`,
    /// when revoking the bias found the process-wide barrier broken (the call goes on).
    #[inline(always)]
    pub fn lock(&self, barrier_failed: impl FnOnce(&S, &std::io::Error)) -> Option<CallGuard<'_>> {
        self.guard.enter(|e| barrier_failed(&self.shared, e))
    }

    /// The instance, exclusively: the guard proves no other call runs on it.
    ///
    /// SAFETY: `guard` must be this handle's guard, and the reference must not outlive it.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn inner<'a>(&'a self, guard: &CallGuard<'a>) -> &'a mut I {
        debug_assert!(self.guard.issued(guard));
        // SAFETY: the guard gives this call exclusive access to `inner`.
        unsafe { &mut *self.inner.get() }
    }

    /// Free the handle `p` unless a call is running on it (then `Err` with the handle, so the
    /// caller can report it). A stale second free is refused by [`checked_ptr`] as long as the
    /// memory is not reused.
    ///
    /// What no guard can close: the standard forbids any call on an instance during or after
    /// its `FreeInstance`, and a call that breaks that rule reads the handle (its magic, its
    /// guard, the logger in `shared`) to find out. [`Handle::retire`] narrows the window to
    /// calls already past the magic check when it is cleared: those meet a guard that is never
    /// released and are refused, but their refusal still reads memory that is about to be freed.
    ///
    /// SAFETY: as [`checked_ptr`]; `p` must not be used again after `Ok`.
    pub unsafe fn free<'a>(
        p: *mut c_void,
        barrier_failed: impl FnOnce(&S, &std::io::Error),
    ) -> Result<(), Option<&'a Self>> {
        // SAFETY: caller contract.
        let raw = unsafe { Self::retire(p, barrier_failed) }?;
        // SAFETY: the pointer came from `into_raw`, and `retire` left no call able to enter.
        drop(unsafe { Box::from_raw(raw) });
        Ok(())
    }

    /// The first half of [`Handle::free`]: take the guard for good (forgotten, never released:
    /// a racing call that already passed the magic check is refused), then clear the magic (a
    /// later call is refused by [`checked_ptr`]). The handle is then ready to be deallocated.
    ///
    /// SAFETY: as [`checked_ptr`].
    unsafe fn retire<'a>(
        p: *mut c_void,
        barrier_failed: impl FnOnce(&S, &std::io::Error),
    ) -> Result<*mut Self, Option<&'a Self>> {
        // SAFETY: caller contract.
        let Some(h) = (unsafe { Self::from_ptr(p) }) else {
            return Err(None);
        };
        let Some(guard) = h.lock(barrier_failed) else {
            return Err(Some(h));
        };
        std::mem::forget(guard);
        let raw = p as *mut Self;
        // SAFETY: `raw` is a live handle. Volatile: a plain store to memory freed right after
        // is a dead store the optimizer may drop, and then a stale pointer would still pass.
        unsafe { std::ptr::write_volatile(&raw mut (*raw).magic, 0) };
        Ok(raw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    struct Kind;
    impl HandleKind for Kind {
        const MAGIC: u64 = 0x5eed_f00d_0000_0001;
    }

    static DROPS: AtomicUsize = AtomicUsize::new(0);
    struct Counted;
    impl Drop for Counted {
        fn drop(&mut self) {
            DROPS.fetch_add(1, Ordering::SeqCst);
        }
    }

    fn no_failure(_: &Counted, e: &std::io::Error) {
        panic!("the barrier failed: {e}");
    }

    /// Issue 20 point 3: between taking the guard and the deallocation, a racing call is
    /// refused by both checks: the magic is cleared and the guard is never released.
    #[test]
    fn a_retired_handle_refuses_both_checks_until_it_is_freed() {
        let p = Handle::<Counted, Kind>::into_raw(Counted, Kind);
        // SAFETY: `p` is a live handle.
        let raw = unsafe { Handle::<Counted, Kind>::retire(p, no_failure) }
            .unwrap_or_else(|_| panic!("not retired"));
        // SAFETY: retired, not yet freed: the memory is still the handle.
        unsafe {
            assert!(
                Handle::<Counted, Kind>::from_ptr(p).is_none(),
                "magic still set"
            );
            assert!((*raw).lock(no_failure).is_none(), "the guard was released");
            assert!(Handle::<Counted, Kind>::free(p, no_failure).is_err());
        }
        let before = DROPS.load(Ordering::SeqCst);
        // SAFETY: from `into_raw`, retired.
        drop(unsafe { Box::from_raw(raw) });
        assert_eq!(DROPS.load(Ordering::SeqCst), before + 1);
    }

    #[test]
    fn a_handle_with_a_call_running_is_not_freed() {
        let p = Handle::<Counted, Kind>::into_raw(Counted, Kind);
        // SAFETY: `p` is live until the `free` that succeeds.
        unsafe {
            let h = Handle::<Counted, Kind>::from_ptr(p).unwrap();
            let call = h.lock(no_failure).unwrap();
            assert!(matches!(
                Handle::<Counted, Kind>::free(p, no_failure),
                Err(Some(_))
            ));
            drop(call);
            assert!(Handle::<Counted, Kind>::free(p, no_failure).is_ok());
        }
    }
}
