//! The fuzz harness of Model Exchange (FMI 2.0 and FMI 3.0) of a model that offers it: decodes
//! a byte string into a sequence of ME calls and makes them through the generic functions of
//! `hoverload::fmi2::abi` and `hoverload::fmi3::abi` (the ones `export_fmi2!(M, ModelExchange)`
//! and `export_fmi3!(M, ModelExchange)` export), as an integrator would, and as a broken one
//! would: any call in any state, any time (NaN, inf, backwards), any state vector (NaN, inf,
//! 1e308), arrays of the wrong length or NULL, parameters and inputs in Event and
//! Continuous-Time Mode, FMU states got, set and serialized in every mode, a CS step on an ME
//! instance.
//!
//! Oracles (a violation aborts, which libFuzzer reports as a crash):
//! * no panic anywhere; no ASan/LSan report; every status is one of OK..Fatal, never Fatal;
//! * an array of the wrong length or NULL (with a non-zero length) is refused with Error;
//! * a state vector that is not all finite is refused with Discard and changes no state; an
//!   accepted one reads back bit for bit from GetContinuousStates;
//! * GetFMUState + SetFMUState leave the states bit for bit; a serialized state deserializes;
//! * the discrete update never asks for another iteration or for termination, and a next event
//!   time it announces is later than the time;
//! * fmi2DoStep / fmi3DoStep on an ME instance is refused with Error.
//!
//! # Input format
//!
//! The first byte picks the version (even: FMI 2.0, odd: FMI 3.0); then operations: an opcode
//! byte (`% OPS`) and its operands; a missing byte reads as 0 and ends the sequence.

#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::Cur;
use hoverload::core::ModelExchange;
use hoverload::fmi2::abi as a2;
use hoverload::fmi3::abi as a3;
use std::ffi::{CString, c_char, c_int, c_void};
use std::ptr;

const OK: c_int = 0;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;
const FATAL: c_int = 4;
const OPS: u8 = 20;

macro_rules! oracle {
    ($cond:expr, $($msg:tt)+) => {
        if !$cond {
            eprintln!("Model Exchange oracle violated: {}", format!($($msg)+));
            std::process::abort();
        }
    };
}

fn status(st: c_int, what: &str) -> c_int {
    oracle!((OK..FATAL).contains(&st), "{what} returned status {st}");
    st
}

unsafe extern "C" fn log2(
    _env: *mut c_void,
    _instance: *const c_char,
    status: c_int,
    _category: *const c_char,
    _message: *const c_char,
) {
    oracle!((OK..=FATAL).contains(&status), "logger got status {status}");
}

unsafe extern "C" fn log3(
    _env: *mut c_void,
    status: c_int,
    _category: *const c_char,
    _message: *const c_char,
) {
    oracle!(
        (OK..=FATAL).contains(&status),
        "log callback got status {status}"
    );
}

unsafe extern "C" fn cb_alloc(n: usize, size: usize) -> *mut c_void {
    unsafe { libc_calloc(n, size) }
}
unsafe extern "C" fn cb_free(p: *mut c_void) {
    unsafe { libc_free(p) }
}
unsafe extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

/// An f64 from the input: raw bits, a special value, or a small decimal.
fn real(c: &mut Cur) -> f64 {
    const SPECIAL: [f64; 10] = [
        0.0,
        -0.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        1e308,
        -1.0,
        9.8,
        1e-300,
    ];
    match c.u8() % 4 {
        0 => f64::from_bits(c.u64()),
        1 => SPECIAL[c.u8() as usize % SPECIAL.len()],
        _ => c.u8() as i8 as f64 / 4.0,
    }
}

/// A length near `n` (n - 1, n, n + 1, 0 or any), and whether the array is passed as NULL.
fn length(c: &mut Cur, n: usize) -> (usize, bool) {
    let b = c.u8();
    let len = match b % 8 {
        0 => n.saturating_sub(1),
        1 => n + 1,
        2 => 0,
        3 => c.u8() as usize,
        _ => n,
    };
    (len, b & 0x80 != 0 && len > 0)
}

/// The version-neutral calls of one ME instance.
struct Me<M: ModelExchange> {
    v3: bool,
    c: *mut c_void,
    _name: CString,
    _cb: Box<a2::fmi2CallbackFunctions>,
    _m: std::marker::PhantomData<M>,
}

impl<M: ModelExchange> Me<M> {
    fn new(v3: bool) -> Me<M> {
        let name = CString::new("fuzz-me").unwrap();
        let guid = CString::new(M::INFO.guid).unwrap();
        let fixed: unsafe extern "C" fn(
            *mut c_void,
            *const c_char,
            c_int,
            *const c_char,
            *const c_char,
        ) = log2;
        let cb = Box::new(a2::fmi2CallbackFunctions {
            // SAFETY: called without variadic arguments (as the root harness does).
            logger: Some(unsafe {
                std::mem::transmute::<
                    unsafe extern "C" fn(
                        *mut c_void,
                        *const c_char,
                        c_int,
                        *const c_char,
                        *const c_char,
                    ),
                    a2::fmi2CallbackLogger,
                >(fixed)
            }),
            allocate_memory: Some(cb_alloc),
            free_memory: Some(cb_free),
            step_finished: None,
            component_environment: ptr::null_mut(),
        });
        // SAFETY: valid strings and callbacks.
        let c = unsafe {
            if v3 {
                a3::instantiate_model_exchange_offered::<M>(
                    name.as_ptr(),
                    guid.as_ptr(),
                    ptr::null(),
                    0,
                    1,
                    ptr::null_mut(),
                    Some(log3),
                )
            } else {
                a2::instantiate_exported_me::<M>(
                    name.as_ptr(),
                    a2::FMI2_MODEL_EXCHANGE,
                    guid.as_ptr(),
                    c"file:///tmp".as_ptr(),
                    &*cb,
                    0,
                    1,
                )
            }
        };
        oracle!(!c.is_null(), "ME instantiation refused valid arguments");
        Me {
            v3,
            c,
            _name: name,
            _cb: cb,
            _m: std::marker::PhantomData,
        }
    }

    fn unit(&self, which: u8) -> c_int {
        // SAFETY: a live instance.
        let st = unsafe {
            match (self.v3, which % 7) {
                (false, 0) => {
                    a2::setup_experiment::<M>(self.c, 0, 0.0, 0.0, 0, 0.0);
                    a2::enter_initialization_mode::<M>(self.c)
                }
                (true, 0) => a3::enter_initialization_mode::<M>(self.c, 0, 0.0, 0.0, 0, 0.0),
                (false, 1) => a2::exit_initialization_mode::<M>(self.c),
                (true, 1) => a3::exit_initialization_mode::<M>(self.c),
                (false, 2) => a2::enter_continuous_time_mode::<M>(self.c),
                (true, 2) => a3::enter_continuous_time_mode::<M>(self.c),
                (false, 3) => a2::enter_event_mode::<M>(self.c),
                (true, 3) => a3::enter_event_mode::<M>(self.c),
                (false, 4) => a2::terminate::<M>(self.c),
                (true, 4) => a3::terminate::<M>(self.c),
                (false, 5) => a2::reset::<M>(self.c),
                (true, 5) => a3::reset::<M>(self.c),
                (false, _) => {
                    let (mut e, mut t) = (0, 0);
                    a2::completed_integrator_step::<M>(self.c, 1, &mut e, &mut t)
                }
                (true, _) => {
                    let (mut e, mut t) = (0, 0);
                    a3::completed_integrator_step::<M>(self.c, 1, &mut e, &mut t)
                }
            }
        };
        status(st, "a mode change")
    }

    fn update(&self) -> c_int {
        let time = self.time();
        // SAFETY: a live instance and writable outputs.
        let (st, again, stop, next) = unsafe {
            if self.v3 {
                let mut b = [0u8; 5];
                let mut t = 0.0;
                let [x0, x1, x2, x3, x4] = &mut b;
                let st = a3::update_discrete_states::<M>(self.c, x0, x1, x2, x3, x4, &mut t);
                (st, b[0] != 0, b[1] != 0, (b[4] != 0).then_some(t))
            } else {
                let mut info = a2::fmi2EventInfo::default();
                let st = a2::new_discrete_states::<M>(self.c, &mut info);
                (
                    st,
                    info.new_discrete_states_needed != 0,
                    info.terminate_simulation != 0,
                    (info.next_event_time_defined != 0).then_some(info.next_event_time),
                )
            }
        };
        status(st, "the discrete update");
        if st == OK {
            oracle!(
                !again && !stop,
                "the update asked for more ({again}, {stop})"
            );
            if let (Some(next), Some(t)) = (next, time) {
                oracle!(next > t, "next event time {next} is not after {t}");
            }
        }
        st
    }

    /// The time as the FMU reports it (FMI 3.0 `time`; FMI 2.0: not readable).
    fn time(&self) -> Option<f64> {
        if !self.v3 {
            return None;
        }
        let vr = hoverload::core::time_value_reference::<M>();
        let mut t = f64::NAN;
        // SAFETY: one value reference and one value.
        let st = unsafe { a3::get_float64::<M>(self.c, &vr, 1, &mut t, 1) };
        (st == OK).then_some(t)
    }

    fn set_time(&self, t: f64) -> c_int {
        // SAFETY: a live instance.
        let st = unsafe {
            if self.v3 {
                a3::set_time::<M>(self.c, t)
            } else {
                a2::set_time::<M>(self.c, t)
            }
        };
        status(st, "SetTime")
    }

    /// `which`: 0 states, 1 derivatives, 2 event indicators, 3 nominals.
    fn get(&self, which: u8, buf: &mut [f64], null: bool) -> c_int {
        let p = if null {
            ptr::null_mut()
        } else {
            buf.as_mut_ptr()
        };
        let n = buf.len();
        // SAFETY: `p` is NULL or points to `n` doubles.
        let st = unsafe {
            match (self.v3, which % 4) {
                (false, 0) => a2::get_continuous_states::<M>(self.c, p, n),
                (false, 1) => a2::get_derivatives::<M>(self.c, p, n),
                (false, 2) => a2::get_event_indicators::<M>(self.c, p, n),
                (false, _) => a2::get_nominals_of_continuous_states::<M>(self.c, p, n),
                (true, 0) => a3::get_continuous_states::<M>(self.c, p, n),
                (true, 1) => a3::get_continuous_state_derivatives::<M>(self.c, p, n),
                (true, 2) => a3::get_event_indicators::<M>(self.c, p, n),
                (true, _) => a3::get_nominals_of_continuous_states::<M>(self.c, p, n),
            }
        };
        status(st, "an ME getter")
    }

    fn set_states(&self, x: &[f64], null: bool) -> c_int {
        let p = if null { ptr::null() } else { x.as_ptr() };
        // SAFETY: `p` is NULL or points to `x.len()` doubles.
        let st = unsafe {
            if self.v3 {
                a3::set_continuous_states::<M>(self.c, p, x.len())
            } else {
                a2::set_continuous_states::<M>(self.c, p, x.len())
            }
        };
        status(st, "SetContinuousStates")
    }

    fn states(&self) -> Option<Vec<f64>> {
        let mut x = vec![0.0; M::NX];
        (self.get(0, &mut x, false) == OK).then_some(x)
    }

    fn set_real(&self, vr: u32, x: f64) -> c_int {
        // SAFETY: one value reference and one value.
        let st = unsafe {
            if self.v3 {
                a3::set_float64::<M>(self.c, &vr, 1, &x, 1)
            } else {
                a2::set_real::<M>(self.c, &vr, 1, &x)
            }
        };
        status(st, "SetReal/SetFloat64")
    }

    fn do_step(&self) -> c_int {
        // SAFETY: a live instance and writable outputs.
        let st = unsafe {
            if self.v3 {
                let (mut a, mut b, mut c, mut t) = (0, 0, 0, 0.0);
                a3::do_step::<M>(self.c, 0.0, 1e-3, 1, &mut a, &mut b, &mut c, &mut t)
            } else {
                a2::do_step::<M>(self.c, 0.0, 1e-3, 1)
            }
        };
        status(st, "DoStep")
    }

    /// Get a state, move the states, set the state back: the states are as before.
    fn state_round_trip(&self, c: &mut Cur) {
        let before = self.states();
        let mut s: *mut c_void = ptr::null_mut();
        // SAFETY: a live instance and a state pointer slot.
        let st = unsafe {
            if self.v3 {
                a3::get_fmu_state::<M>(self.c, &mut s)
            } else {
                a2::get_fmu_state::<M>(self.c, &mut s)
            }
        };
        if status(st, "GetFMUState") != OK {
            return;
        }
        let mut x = vec![0.0; M::NX];
        for v in &mut x {
            *v = real(c);
        }
        self.set_states(&x, false);
        let serialize = c.u8() & 1 == 1;
        // SAFETY: `s` is a live state of this instance; freed below, not used after.
        unsafe {
            let st = if serialize {
                // Through the bytes: size, serialize, deserialize into a new state.
                let mut n = 0usize;
                let st = if self.v3 {
                    a3::serialized_fmu_state_size::<M>(self.c, s, &mut n)
                } else {
                    a2::serialized_fmu_state_size::<M>(self.c, s, &mut n)
                };
                oracle!(st == OK, "SerializedFMUStateSize of a live state: {st}");
                let mut bytes = vec![0u8; n];
                let st = if self.v3 {
                    a3::serialize_fmu_state::<M>(self.c, s, bytes.as_mut_ptr(), n)
                } else {
                    a2::serialize_fmu_state::<M>(self.c, s, bytes.as_mut_ptr().cast(), n)
                };
                oracle!(st == OK, "SerializeFMUState of a live state: {st}");
                let mut d: *mut c_void = ptr::null_mut();
                let st = if self.v3 {
                    a3::deserialize_fmu_state::<M>(self.c, bytes.as_ptr(), n, &mut d)
                } else {
                    a2::deserialize_fmu_state::<M>(self.c, bytes.as_ptr().cast(), n, &mut d)
                };
                oracle!(st == OK, "DeserializeFMUState of its own bytes: {st}");
                let st = if self.v3 {
                    a3::set_fmu_state::<M>(self.c, d)
                } else {
                    a2::set_fmu_state::<M>(self.c, d)
                };
                if self.v3 {
                    a3::free_fmu_state::<M>(self.c, &mut d);
                } else {
                    a2::free_fmu_state::<M>(self.c, &mut d);
                }
                st
            } else if self.v3 {
                a3::set_fmu_state::<M>(self.c, s)
            } else {
                a2::set_fmu_state::<M>(self.c, s)
            };
            if status(st, "SetFMUState") == OK {
                let after = self.states();
                if let (Some(b), Some(a)) = (&before, &after) {
                    let same = b.iter().zip(a).all(|(p, q)| p.to_bits() == q.to_bits());
                    oracle!(
                        same,
                        "SetFMUState did not restore the states: {b:?} -> {a:?}"
                    );
                }
            }
            if self.v3 {
                a3::free_fmu_state::<M>(self.c, &mut s);
            } else {
                a2::free_fmu_state::<M>(self.c, &mut s);
            }
        }
    }
}

impl<M: ModelExchange> Drop for Me<M> {
    fn drop(&mut self) {
        // SAFETY: a live instance, not used again.
        unsafe {
            if self.v3 {
                a3::free_instance::<M>(self.c)
            } else {
                a2::free_instance::<M>(self.c)
            }
        }
    }
}

/// Run one fuzz input against model `M`'s Model Exchange.
pub fn run<M: ModelExchange>(data: &[u8]) {
    let mut c = Cur::new(data);
    let v3 = c.u8() & 1 == 1;
    let mut me = Me::<M>::new(v3);
    let reals: Vec<u32> = M::variables()
        .iter()
        .filter(|v| matches!(v.kind, hoverload::core::Kind::Real { .. }))
        .map(|v| v.vr)
        .collect();
    let mut ops = 0;
    while !c.done() && ops < 2_000 {
        ops += 1;
        match c.u8() % OPS {
            0..=5 => {
                me.unit(c.u8());
            }
            6 | 7 => {
                me.update();
            }
            8 | 9 => {
                me.set_time(real(&mut c));
            }
            10..=12 => {
                let (len, null) = length(&mut c, M::NX);
                let mut x = vec![0.0; len];
                for v in &mut x {
                    *v = real(&mut c);
                }
                let before = me.states();
                let st = me.set_states(&x, null);
                if len != M::NX || null {
                    oracle!(
                        st == ERROR,
                        "a state vector of {len} (NULL {null}) got {st}"
                    );
                } else if x.iter().any(|v| !v.is_finite()) {
                    oracle!(st == DISCARD || st == ERROR, "non-finite states got {st}");
                    if st == DISCARD {
                        let after = me.states();
                        oracle!(
                            before.map(|b| b.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
                                == after.map(|a| a.iter().map(|v| v.to_bits()).collect()),
                            "a refused state vector changed the states"
                        );
                    }
                } else if st == OK {
                    let back = me.states().unwrap_or_default();
                    let same = back.iter().zip(&x).all(|(p, q)| p.to_bits() == q.to_bits());
                    oracle!(same && back.len() == M::NX, "states read back differ");
                }
            }
            13..=15 => {
                let which = c.u8();
                let n = if which % 4 == 2 { M::NZ } else { M::NX };
                let (len, null) = length(&mut c, n);
                let mut buf = vec![0.0; len];
                let st = me.get(which, &mut buf, null);
                if len != n || null {
                    oracle!(
                        st == ERROR,
                        "an array of {len} (NULL {null}) for {n} got {st}"
                    );
                }
            }
            16 => {
                let vr = reals[c.u8() as usize % reals.len()];
                me.set_real(vr, real(&mut c));
            }
            17 => me.state_round_trip(&mut c),
            18 => {
                let st = me.do_step();
                oracle!(st == ERROR, "DoStep on a Model Exchange instance got {st}");
            }
            _ => {
                // Start again with a fresh instance (of the same version).
                drop(me);
                me = Me::<M>::new(v3);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    /// The committed seeds run without an oracle violation (a replay on the stable toolchain,
    /// without sanitizers; `scripts/fuzz_smoke.sh` fuzzes from them).
    #[test]
    fn seeds_replay() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/corpus/me_plant");
        let mut n = 0;
        for e in std::fs::read_dir(dir).unwrap() {
            let data = std::fs::read(e.unwrap().path()).unwrap();
            super::run::<hoverload::models::plant::QuadrotorPlant>(&data);
            n += 1;
        }
        assert!(n >= 8, "{n} seeds");
    }
}
