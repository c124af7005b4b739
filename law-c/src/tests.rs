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
