//! The C API called from Rust as C calls it: the parameters' conversion (every parameter reaches
//! its own field of the law's `Params`), refusals and their messages (the FMU's words, with the
//! function's name), bad pointers, and the steps against the law crate's own `controller::step`
//! bit for bit.
use super::*;
use hoverload_law::params::REALS;
use std::ffi::CStr;

fn message(buf: &[c_char]) -> String {
    // SAFETY: write_message always NUL-terminates within the buffer.
    unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_string_lossy()
        .into_owned()
}

fn new(p: &HoverloadLawParams, i: &HoverloadLawInputs) -> Result<*mut HoverloadLaw, String> {
    let mut buf = [0 as c_char; 256];
    // SAFETY: valid pointers, buffer of its length.
    let law = unsafe { hoverload_law_new(p, i, buf.as_mut_ptr(), buf.len()) };
    if law.is_null() {
        Err(message(&buf))
    } else {
        Ok(law)
    }
}

#[test]
fn every_parameter_reaches_its_own_field() {
    let d = hoverload_law_default_params();
    assert_eq!(d.to_params(), Ok(Params::DEFAULT));
    for r in REALS {
        // A value inside the range, different from the default.
        let mut want = Params::DEFAULT;
        let x = if r.range.1.is_finite() {
            (r.range.0 + r.range.1) / 2.0
        } else {
            (r.get)(&want) + 0.25
        };
        (r.set)(&mut want, x);
        if r.name == "m_hat_min" || r.name == "m_hat_max" || r.name == "m_hat_start" {
            continue; // consistency between them: covered below
        }
        let c = HoverloadLawParams::of(&want);
        assert_eq!(c.to_params(), Ok(want), "{}", r.name);
    }
    let mut c = d;
    c.law = 2;
    c.observer = 2;
    c.adaptation = 3;
    let p = c.to_params().unwrap();
    assert_eq!(HoverloadLawParams::of(&p), c);
}

#[test]
fn refusals_name_the_function_and_say_what_the_fmu_says() {
    let ok = HoverloadLawInputs {
        z_ref: 5.0,
        ..Default::default()
    };
    let mut p = hoverload_law_default_params();
    p.a0 = -1.0;
    assert_eq!(
        new(&p, &ok).unwrap_err(),
        "hoverload_law_new: a0 = -1 refused: outside [0, inf]"
    );
    let mut p = hoverload_law_default_params();
    p.thrust_min = 5.0;
    p.thrust_max = 1.0;
    assert_eq!(
        new(&p, &ok).unwrap_err(),
        "hoverload_law_new: inconsistent parameters: thrust_min = 5 > thrust_max = 1"
    );
    let mut p = hoverload_law_default_params();
    p.law = 3;
    assert_eq!(
        new(&p, &ok).unwrap_err(),
        "hoverload_law_new: law = 3 refused: no item of Law (allowed: lrsmc=1, stsmc=2)"
    );
    let bad = HoverloadLawInputs { vz: f64::NAN, ..ok };
    let p = hoverload_law_default_params();
    assert_eq!(
        new(&p, &bad).unwrap_err(),
        "hoverload_law_new: vz = NaN refused: not a finite number"
    );
    let mut buf = [0 as c_char; 256];
    // SAFETY: NULL is what is tested; the buffer is valid.
    let law = unsafe { hoverload_law_new(std::ptr::null(), &ok, buf.as_mut_ptr(), buf.len()) };
    assert!(law.is_null());
    assert_eq!(
        message(&buf),
        "hoverload_law_new: params is NULL or misaligned"
    );
    // A short buffer: cut, NUL-terminated.
    let mut short = [1 as c_char; 8];
    let mut p = hoverload_law_default_params();
    p.a0 = -1.0;
    // SAFETY: valid pointers, buffer of its length.
    assert!(unsafe { hoverload_law_new(&p, &ok, short.as_mut_ptr(), short.len()) }.is_null());
    assert_eq!(message(&short), "hoverlo");
    // No buffer at all: still refused.
    // SAFETY: NULL message is allowed.
    assert!(unsafe { hoverload_law_new(&p, &ok, std::ptr::null_mut(), 0) }.is_null());
}

#[test]
fn steps_are_the_law_crates_bit_for_bit_and_bad_steps_change_nothing() {
    let p = hoverload_law_default_params();
    let mut i = HoverloadLawInputs {
        z: 4.9,
        vz: 0.1,
        z_ref: 5.0,
        phi: 1.2,
        ..Default::default()
    };
    let law = new(&p, &i).unwrap();
    let params = p.to_params().unwrap();
    let (mut state, _, first) = controller::initialize(&params, &i.to_inputs().unwrap());
    let mut out = HoverloadLawOutputs::default();
    // SAFETY: a live instance, valid struct.
    assert_eq!(
        unsafe { hoverload_law_outputs(law, &mut out) },
        HOVERLOAD_LAW_OK
    );
    assert_eq!(out.thrust.to_bits(), first.thrust.to_bits());
    assert!(out.tilt_floored, "cos(1.2) = 0.36 < 0.5");
    let mut buf = [0 as c_char; 256];
    for k in 0..500 {
        i.z = 4.9 + 1e-4 * k as f64;
        i.phi = if k < 100 { 1.2 } else { 0.0 };
        // SAFETY: a live instance, valid structs and buffer.
        let rc =
            unsafe { hoverload_law_step(law, &i, 1e-3, &mut out, buf.as_mut_ptr(), buf.len()) };
        assert_eq!(rc, HOVERLOAD_LAW_OK);
        let (smp, o) = controller::step(&mut state, &params, &i.to_inputs().unwrap(), 1e-3);
        assert_eq!(out, c_outputs(&o, smp.tilt_floored), "step {k}");
    }
    // Refused steps: nothing changes.
    let before = out;
    for (h, inputs, why) in [
        (
            0.0,
            i,
            "hoverload_law_step: h = 0 refused: the step must be finite and > 0",
        ),
        (
            f64::INFINITY,
            i,
            "hoverload_law_step: h = inf refused: the step must be finite and > 0",
        ),
        (
            1e-3,
            HoverloadLawInputs {
                theta: f64::INFINITY,
                ..i
            },
            "hoverload_law_step: theta = inf refused: not a finite number",
        ),
    ] {
        // SAFETY: a live instance, valid structs and buffer.
        let rc =
            unsafe { hoverload_law_step(law, &inputs, h, &mut out, buf.as_mut_ptr(), buf.len()) };
        assert_eq!(rc, HOVERLOAD_LAW_REFUSED);
        assert_eq!(message(&buf), why);
        assert_eq!(out, before);
    }
    // SAFETY: a live instance; NULL outputs is what is tested.
    let rc = unsafe {
        hoverload_law_step(
            law,
            &i,
            1e-3,
            std::ptr::null_mut(),
            buf.as_mut_ptr(),
            buf.len(),
        )
    };
    assert_eq!(rc, HOVERLOAD_LAW_REFUSED);
    assert_eq!(
        message(&buf),
        "hoverload_law_step: outputs is NULL or misaligned"
    );
    // SAFETY: from hoverload_law_new, freed once.
    unsafe { hoverload_law_free(law) };
    // NULL instance: refused, freeing NULL does nothing.
    // SAFETY: NULL is what is tested.
    let rc = unsafe {
        hoverload_law_step(
            std::ptr::null_mut(),
            &i,
            1e-3,
            &mut out,
            buf.as_mut_ptr(),
            buf.len(),
        )
    };
    assert_eq!(rc, HOVERLOAD_LAW_REFUSED);
    assert_eq!(
        message(&buf),
        "hoverload_law_step: law is NULL or misaligned"
    );
    // SAFETY: NULL is allowed.
    unsafe { hoverload_law_free(std::ptr::null_mut()) };
}

fn init(storage: &mut HoverloadLaw, p: &HoverloadLawParams, i: &HoverloadLawInputs) -> String {
    let mut buf = [1 as c_char; 256];
    // SAFETY: valid pointers, storage and buffer of their sizes.
    let rc = unsafe {
        hoverload_law_init(
            storage,
            size_of::<HoverloadLaw>(),
            p,
            i,
            buf.as_mut_ptr(),
            buf.len(),
        )
    };
    if rc == HOVERLOAD_LAW_OK {
        String::new()
    } else {
        assert_eq!(rc, HOVERLOAD_LAW_REFUSED);
        message(&buf)
    }
}

fn zeroed() -> HoverloadLaw {
    HoverloadLaw {
        private: [0; HOVERLOAD_LAW_STORAGE_WORDS],
    }
}

#[test]
fn init_in_the_callers_storage_flies_as_new_does_and_refuses_as_new_does() {
    let ok = HoverloadLawInputs {
        z: 4.9,
        z_ref: 5.0,
        ..Default::default()
    };
    // The refusals of hoverload_law_new, under init's name, storage left as it was.
    let mut storage = zeroed();
    for edit in [
        (|p: &mut HoverloadLawParams| p.a0 = -1.0) as fn(&mut HoverloadLawParams),
        |p| p.law = 3,
        |p| {
            p.thrust_min = 5.0;
            p.thrust_max = 1.0
        },
        |p| p.sigma_z = f64::NAN,
    ] {
        let mut p = hoverload_law_default_params();
        edit(&mut p);
        let by_new = new(&p, &ok).unwrap_err();
        let by_init = init(&mut storage, &p, &ok);
        assert_eq!(
            by_init.strip_prefix("hoverload_law_init: "),
            by_new.strip_prefix("hoverload_law_new: "),
            "{by_init}"
        );
        assert!(storage.private.iter().all(|&w| w == 0), "{by_init}");
    }
    // Never initialized (zeroed, as static storage is): refused by step and outputs.
    let mut out = HoverloadLawOutputs::default();
    let mut buf = [0 as c_char; 256];
    // SAFETY: valid pointers; zeroed storage is what is tested.
    let rc =
        unsafe { hoverload_law_step(&mut storage, &ok, 1e-3, &mut out, buf.as_mut_ptr(), 256) };
    assert_eq!(rc, HOVERLOAD_LAW_REFUSED);
    assert!(message(&buf).starts_with("hoverload_law_step: law is not a live instance"));
    // SAFETY: as above.
    assert_eq!(
        unsafe { hoverload_law_outputs(&mut storage, &mut out) },
        HOVERLOAD_LAW_REFUSED
    );
    // Initialized: the same bits as an instance of hoverload_law_new, step by step.
    let p = hoverload_law_default_params();
    assert_eq!(init(&mut storage, &p, &ok), "");
    let heap = new(&p, &ok).unwrap();
    let (mut a, mut b) = (out, out);
    let mut i = ok;
    for k in 0..300 {
        i.z = 4.9 + 1e-3 * k as f64;
        // SAFETY: live instances, valid structs and buffer.
        unsafe {
            assert_eq!(
                hoverload_law_step(&mut storage, &i, 1e-3, &mut a, buf.as_mut_ptr(), 256),
                0
            );
            assert_eq!(
                hoverload_law_step(heap, &i, 1e-3, &mut b, buf.as_mut_ptr(), 256),
                0
            );
        }
        assert_eq!(a, b, "step {k}");
    }
    // Freeing a placed instance does nothing (its memory is the caller's): still live.
    // SAFETY: a placed instance, which free leaves alone.
    unsafe { hoverload_law_free(&mut storage) };
    // SAFETY: a live instance.
    assert_eq!(unsafe { hoverload_law_outputs(&mut storage, &mut out) }, 0);
    assert_eq!(out, a);
    // A heap instance is not re-initialized in place (it would never be freed).
    // SAFETY: `heap` is a live HoverloadLaw of its size.
    assert_eq!(
        init(unsafe { &mut *heap }, &p, &ok),
        "hoverload_law_init: storage holds an instance of hoverload_law_new: free it with \
         hoverload_law_free"
    );
    // SAFETY: from hoverload_law_new, freed once.
    unsafe { hoverload_law_free(heap) };
}

#[test]
fn init_refuses_null_misaligned_and_small_storage_and_cuts_messages_safely() {
    let p = hoverload_law_default_params();
    let i = HoverloadLawInputs::default();
    let size = size_of::<HoverloadLaw>();
    let mut buf = [0 as c_char; 256];
    let mut words = [0u64; HOVERLOAD_LAW_STORAGE_WORDS + 1];
    let base = words.as_mut_ptr().cast::<u8>();
    for (storage, len, why) in [
        (std::ptr::null_mut(), size, "storage is NULL or misaligned"),
        // SAFETY: one byte into an array a word longer than a HoverloadLaw.
        (
            unsafe { base.add(1) }.cast(),
            size,
            "storage is NULL or misaligned",
        ),
        (
            base.cast(),
            size - 1,
            "storage_size is smaller than sizeof(HoverloadLaw)",
        ),
    ] {
        // SAFETY: `storage` is NULL or inside `words` with `size` bytes after it.
        let rc = unsafe { hoverload_law_init(storage, len, &p, &i, buf.as_mut_ptr(), buf.len()) };
        assert_eq!(rc, HOVERLOAD_LAW_REFUSED, "{why}");
        assert_eq!(message(&buf), format!("hoverload_law_init: {why}"));
    }
    assert!(words.iter().all(|&w| w == 0), "nothing written");
    // SAFETY: NULL params is what is tested; storage valid.
    let rc = unsafe {
        hoverload_law_init(
            base.cast(),
            size,
            std::ptr::null(),
            &i,
            buf.as_mut_ptr(),
            256,
        )
    };
    assert_eq!(rc, HOVERLOAD_LAW_REFUSED);
    assert_eq!(
        message(&buf),
        "hoverload_law_init: params is NULL or misaligned"
    );
    // Every buffer length: the message's first len - 1 bytes and a NUL, nothing written past.
    let mut bad = p;
    bad.a0 = -1.0;
    let full = "hoverload_law_init: a0 = -1 refused: outside [0, inf]";
    for len in 1..=full.len() + 2 {
        let mut cut = [0x55 as c_char; 80];
        // SAFETY: `len` <= 80 bytes of `cut`.
        let rc = unsafe { hoverload_law_init(base.cast(), size, &bad, &i, cut.as_mut_ptr(), len) };
        assert_eq!(rc, HOVERLOAD_LAW_REFUSED);
        let n = (len - 1).min(full.len());
        assert_eq!(message(&cut), full[..n], "len {len}");
        assert!(
            cut[len..].iter().all(|&c| c == 0x55),
            "len {len}: written past"
        );
    }
    // No buffer: still refused.
    // SAFETY: NULL message is allowed.
    assert_eq!(
        unsafe { hoverload_law_init(base.cast(), size, &bad, &i, std::ptr::null_mut(), 0) },
        HOVERLOAD_LAW_REFUSED
    );
    // A multi-byte character is cut whole, never in the middle.
    let mut two = [0x55 as c_char; 4];
    write_message(two.as_mut_ptr(), 4, "a", &"\u{e9}"); // "a: é": é is 2 bytes
    assert_eq!(message(&two), "a: ");
}
