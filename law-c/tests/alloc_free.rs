//! The allocation-free path allocates nothing: `hoverload_law_init` (accepted and refused, its
//! message written into the caller's buffer), 20 000 `hoverload_law_step`s, refused steps and
//! `hoverload_law_outputs` on a `static` HoverloadLaw make no heap operation, shown with a
//! counting `#[global_allocator]` (counted per thread, armed only around the calls;
//! `hoverload_law_new` is the control: it allocates once).
use hoverload_law_c::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::c_char;

struct Counting;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    let _ = ARMED.try_with(|armed| {
        if armed.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

// SAFETY: every call is forwarded to the system allocator unchanged; counting touches only
// const-initialised thread-locals without destructors (no allocation, no re-entry).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note();
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Heap operations on this thread while `f` runs.
fn heap_ops<R>(f: impl FnOnce() -> R) -> (R, u64) {
    COUNT.with(|c| c.set(0));
    ARMED.with(|a| a.set(true));
    let r = f();
    ARMED.with(|a| a.set(false));
    (r, COUNT.with(|c| c.get()))
}

#[test]
fn init_step_and_refusals_on_callers_storage_allocate_nothing() {
    let p = hoverload_law_default_params();
    let mut bad = p;
    bad.a0 = -1.0;
    let mut i = HoverloadLawInputs {
        z: 4.9,
        z_ref: 5.0,
        ..Default::default()
    };
    let mut law = std::mem::MaybeUninit::<HoverloadLaw>::zeroed();
    let law = law.as_mut_ptr();
    let size = size_of::<HoverloadLaw>();
    let mut out = HoverloadLawOutputs::default();
    let mut msg = [0 as c_char; 128];
    let (m, len) = (msg.as_mut_ptr(), msg.len());
    let (rcs, n) = heap_ops(|| {
        // SAFETY: storage, structs and buffer valid and of their sizes.
        unsafe {
            let refused = hoverload_law_init(law, size, &bad, &i, m, len);
            let accepted = hoverload_law_init(law, size, &p, &i, m, len);
            let mut steps_ok = 0;
            for k in 0..20_000 {
                i.z = 4.9 + 1e-5 * k as f64;
                steps_ok += (hoverload_law_step(law, &i, 1e-3, &mut out, m, len) == 0) as u32;
            }
            let bad_step = hoverload_law_step(law, &i, f64::NAN, &mut out, m, len);
            let held = hoverload_law_outputs(law, &mut out);
            (refused, accepted, steps_ok, bad_step, held)
        }
    });
    assert_eq!(n, 0, "heap operations of the C API's allocation-free path");
    assert_eq!(
        rcs,
        (
            HOVERLOAD_LAW_REFUSED,
            HOVERLOAD_LAW_OK,
            20_000,
            HOVERLOAD_LAW_REFUSED,
            HOVERLOAD_LAW_OK
        )
    );
    assert!(out.thrust.is_finite() && out.m_hat > 0.0);
    // The control: hoverload_law_new allocates its instance (and free frees it).
    // SAFETY: valid structs and buffer.
    let (heap, n) = heap_ops(|| unsafe { hoverload_law_new(&p, &i, m, len) });
    assert!(!heap.is_null());
    assert_eq!(n, 1, "hoverload_law_new allocates its instance once");
    // SAFETY: from hoverload_law_new, freed once.
    unsafe { hoverload_law_free(heap) };
}
