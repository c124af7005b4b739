//! The allocation-free path allocates nothing: `hoverload_law_init` (accepted and refused, its
//! message written into the caller's buffer), 20 000 `hoverload_law_step`s, refused steps and
//! `hoverload_law_outputs` on a `static` HoverloadLaw make no heap operation, shown with a
//! counting `#[global_allocator]` (counted per thread, armed only around the calls;
//! `hoverload_law_new` is the control: it allocates once).
use hoverload_law_c::*;
use std::ffi::c_char;

// The root crate's counting allocator (one copy for both no-allocation tests).
#[path = "../../tests/alloc_support/mod.rs"]
mod alloc_support;
use alloc_support::heap_ops;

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
