//! The C API's refusals are the FMU's: every Real parameter of the controller set out of its
//! range (below, above, NaN) and an enumeration code that is no item, once through the
//! controller FMU (`fmi2SetReal` / `fmi2SetInteger` in initialization mode, the message its
//! logger receives) and once through `hoverload_law_init` (the message written into the
//! caller's buffer): the same words after the function's name, the FMU adding only what it
//! does about it ("; nothing was set").
use hoverload::core::{Category, LogSink, Model, Status};
use hoverload::fmi2::Instance;
use hoverload::models::controller::AltitudeController as Ctl;
use hoverload_law::law::Params;
use hoverload_law::params::REALS;
use hoverload_law_c::*;
use std::ffi::{CStr, c_char};
use std::sync::{Arc, Mutex};

#[derive(Clone, Default)]
struct Captured(Arc<Mutex<Vec<String>>>);

impl LogSink for Captured {
    fn log(&self, _: Status, _: Category, message: &str) {
        self.0.lock().unwrap().push(message.to_owned());
    }
}

fn vr(name: &str) -> u32 {
    Ctl::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

/// The last message the FMU logs for `set` in initialization mode.
fn fmu_message(set: impl FnOnce(&mut Instance<Ctl>)) -> String {
    let log = Captured::default();
    let mut inst = Instance::<Ctl>::new("messages".into(), Box::new(log.clone()), true);
    assert!(inst.setup_experiment(0.0, None).is_ok());
    assert!(inst.enter_initialization_mode().is_ok());
    set(&mut inst);
    let messages = log.0.lock().unwrap();
    messages
        .last()
        .cloned()
        .expect("the FMU logged the refusal")
}

/// The message `hoverload_law_init` writes for `p`, without its "hoverload_law_init: ".
fn c_message(p: &HoverloadLawParams) -> String {
    let mut storage = std::mem::MaybeUninit::<HoverloadLaw>::zeroed();
    let mut buf = [0 as c_char; 256];
    let initial = HoverloadLawInputs::default();
    // SAFETY: storage, structs and buffer valid and of their sizes.
    let rc = unsafe {
        hoverload_law_init(
            storage.as_mut_ptr(),
            size_of::<HoverloadLaw>(),
            p,
            &initial,
            buf.as_mut_ptr(),
            buf.len(),
        )
    };
    assert_eq!(rc, HOVERLOAD_LAW_REFUSED);
    // SAFETY: NUL-terminated within the buffer.
    let text = unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap();
    text.strip_prefix("hoverload_law_init: ")
        .unwrap_or_else(|| panic!("{text}"))
        .to_owned()
}

fn same(fmu: &str, c: &str) {
    assert!(
        fmu.ends_with(&format!(": {c}; nothing was set"))
            || fmu.ends_with(&format!(": {c}; law keeps 1, nothing was set")),
        "FMU: {fmu:?}\nC:   {c:?}"
    );
}

#[test]
fn a_refused_parameter_reads_the_same_through_the_c_buffer_as_through_the_fmu() {
    let mut checked = 0;
    for r in REALS {
        let (lo, hi) = r.range;
        let mut bad = vec![f64::NAN];
        if lo.is_finite() {
            bad.push(lo - 1.0);
        }
        if hi.is_finite() {
            bad.push(hi + 1.0);
        }
        for x in bad {
            let mut p = Params::DEFAULT;
            (r.set)(&mut p, x);
            let c = c_message(&HoverloadLawParams::of(&p));
            let fmu = fmu_message(|inst| {
                assert_ne!(
                    inst.set_real(&[vr(r.name)], &[x]),
                    Ok(Status::Ok),
                    "{} = {x}",
                    r.name
                );
            });
            same(&fmu, &c);
            checked += 1;
        }
    }
    assert!(checked > 2 * REALS.len(), "{checked}");
    let mut p = hoverload_law_default_params();
    p.law = 3;
    let c = c_message(&p);
    let fmu = fmu_message(|inst| assert_ne!(inst.set_integer(&[vr("law")], &[3]), Ok(Status::Ok)));
    same(&fmu, &c);
}
