//! The C API of `hoverload-law` for a C/C++ flight stack (PX4- or ArduPilot-style): a static
//! library (`libhoverload_law_c.a`) and its header `include/hoverload_law.h`, generated from this
//! file by cbindgen (tests/c_header.rs fails when it drifts). The law it runs is the crate the
//! controller FMU adapts, so a stack linking it flies the bits verified in co-simulation (L14:
//! the same hash as the FMU, tests/c_example.rs).
//!
//! Life cycle: `hoverload_law_default_params` → set fields → `hoverload_law_init(storage,
//! sizeof storage, params, initial inputs)` into the caller's `HoverloadLaw` (static, stack or
//! pool memory: no heap at all; refuses bad parameters with the FMU's message, written into the
//! caller's buffer) → per sample `hoverload_law_step(law, inputs, h, outputs)`. Or
//! `hoverload_law_new` (the same on the heap) … `hoverload_law_free`. An instance is plain
//! memory: no locks, nothing allocated by init, step or a refusal; one thread at a time.
//!
//! This is a C-ABI module: the only `unsafe` of the law's code (pointer arguments), every entry
//! point inside `catch_unwind` (the law does not panic; should it, the call fails with a
//! message instead of unwinding into C). Refusals name the function and the problem, as the
//! FMU's log does.

use hoverload_law::controller::{self, Outputs, State};
use hoverload_law::law::{Inputs, Params};
use hoverload_law::params::{self, Codes, Refusal};
use std::ffi::c_char;
use std::fmt::{self, Display};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The parameters (SPEC section 3: names, units, ranges and meaning as in the README's
/// AltitudeController table; switches as the FMU's enumeration codes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoverloadLawParams {
    /// law: 1 lrsmc, 2 stsmc.
    pub law: i32,
    /// a0 [1/s].
    pub a0: f64,
    /// b [-].
    pub b: f64,
    /// beta [1/s].
    pub beta: f64,
    /// p [-].
    pub p: f64,
    /// q [-].
    pub q: f64,
    /// delta [m/s].
    pub delta: f64,
    /// k1 [m0.5/s1.5].
    pub k1: f64,
    /// k2 [m/s2].
    pub k2: f64,
    /// gamma1 [N.s/m].
    pub gamma1: f64,
    /// gamma2 [kg.s/m2].
    pub gamma2: f64,
    /// g [m/s2].
    pub g: f64,
    /// m_hat_start [kg].
    pub m_hat_start: f64,
    /// d_hat_start [N].
    pub d_hat_start: f64,
    /// m_hat_min [kg].
    pub m_hat_min: f64,
    /// m_hat_max [kg].
    pub m_hat_max: f64,
    /// derivative_form: 1 exact, 2 printed.
    pub derivative_form: i32,
    /// adaptation: 1 boundary_layer, 2 always, 3 off.
    pub adaptation: i32,
    /// singularity_floor [m].
    pub singularity_floor: f64,
    /// beta_st [1/s].
    pub beta_st: f64,
    /// k3 [m0.5/s1.5].
    pub k3: f64,
    /// k4 [m/s3].
    pub k4: f64,
    /// m_nominal [kg].
    pub m_nominal: f64,
    /// thrust_min [N].
    pub thrust_min: f64,
    /// thrust_max [N].
    pub thrust_max: f64,
    /// cos_tilt_min [-].
    pub cos_tilt_min: f64,
    /// anti_windup: 1 freeze, 2 off.
    pub anti_windup: i32,
    /// regressor: 1 desired, 2 command.
    pub regressor: i32,
    /// observer: 1 kalman, 2 off.
    pub observer: i32,
    /// sigma_z [m].
    pub sigma_z: f64,
    /// sigma_vz [m/s].
    pub sigma_vz: f64,
    /// q_accel [m/s1.5].
    pub q_accel: f64,
    /// q_bias [m/s2.5].
    pub q_bias: f64,
}

/// The inputs of one sample (SI units; up positive).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HoverloadLawInputs {
    /// z [m]: measured altitude.
    pub z: f64,
    /// vz [m/s]: measured vertical velocity.
    pub vz: f64,
    /// z_ref [m]: reference altitude.
    pub z_ref: f64,
    /// vz_ref [m/s]: reference vertical velocity.
    pub vz_ref: f64,
    /// az_ref [m/s2]: reference vertical acceleration (feed-forward).
    pub az_ref: f64,
    /// phi [rad]: roll angle.
    pub phi: f64,
    /// theta [rad]: pitch angle.
    pub theta: f64,
}

/// What a sample holds until the next one (the FMU's outputs, plus the tilt-floor flag the FMU
/// logs as a warning).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HoverloadLawOutputs {
    /// thrust [N]: commanded total thrust, tilt-compensated and limited.
    pub thrust: f64,
    /// m_hat [kg]: mass estimate used for the thrust (m_nominal under stsmc).
    pub m_hat: f64,
    /// d_hat [N]: disturbance estimate used for the thrust (0 under stsmc).
    pub d_hat: f64,
    /// s [m/s]: sliding variable.
    pub s: f64,
    /// e [m]: altitude error z_hat - z_ref.
    pub e: f64,
    /// z_hat [m]: the altitude the law ran on (the observer's estimate; z with observer off).
    pub z_hat: f64,
    /// vz_hat [m/s]: the vertical velocity the law ran on.
    pub vz_hat: f64,
    /// The unlimited command was outside [thrust_min, thrust_max].
    pub saturated: bool,
    /// cos(phi)*cos(theta) was below cos_tilt_min: the thrust used the floor.
    pub tilt_floored: bool,
}

/// Words (8 bytes each) of a `HoverloadLaw`: `sizeof(HoverloadLaw)` is what the law's state
/// needs, a const assertion in law-c/src/lib.rs checks it against the state's size when the
/// library is compiled (never too small; on 64-bit targets never a word too large).
pub const HOVERLOAD_LAW_STORAGE_WORDS: usize = 57;

/// An instance: memory whose contents are private to the library, of a size and alignment C
/// knows, so the caller can place it (static, stack, a pool; no heap):
/// `static HoverloadLaw law;` then `hoverload_law_init(&law, sizeof law, ...)`. Or
/// `hoverload_law_new` allocates one.
#[repr(C)]
pub struct HoverloadLaw {
    private: [u64; HOVERLOAD_LAW_STORAGE_WORDS],
}

/// What a [`HoverloadLaw`] holds once initialized (repr(C): `magic` is its first word, read
/// before anything else).
#[repr(C)]
struct Live {
    /// [`HEAP`] or [`PLACED`] while alive; anything else (0 in static storage, once freed) is
    /// refused as not initialized.
    magic: u64,
    params: Params,
    state: State,
    outputs: HoverloadLawOutputs,
}

// The C storage holds the state, aligned for it; and on 64-bit targets it is not larger than the
// state rounded up to a word (so the constant follows the state, both ways).
const _: () = {
    assert!(size_of::<Live>() <= size_of::<HoverloadLaw>());
    assert!(align_of::<Live>() <= align_of::<HoverloadLaw>());
    #[cfg(target_pointer_width = "64")]
    assert!(size_of::<HoverloadLaw>() < size_of::<Live>() + 8);
};

/// The magic of an instance of `hoverload_law_new` ("hoverlaw").
const HEAP: u64 = 0x686f_7665_726c_6177;
/// The magic of an instance of `hoverload_law_init` in the caller's memory ("hovrinit").
const PLACED: u64 = 0x686f_7672_696e_6974;

/// The return codes of the functions that can refuse.
pub const HOVERLOAD_LAW_OK: i32 = 0;
/// Refused (an argument, a parameter or an input): nothing changed, the message says why.
pub const HOVERLOAD_LAW_REFUSED: i32 = -1;
/// An internal error (a caught panic): the instance must not be used any more.
pub const HOVERLOAD_LAW_FAILED: i32 = -2;

impl HoverloadLawParams {
    /// The C parameters of `p` (for Rust tests that build C parameters from the law's).
    pub fn of(p: &Params) -> HoverloadLawParams {
        let c = Codes::of(p);
        let t = &p.tuning;
        HoverloadLawParams {
            law: c.law,
            a0: p.a0,
            b: p.b,
            beta: p.beta,
            p: p.p,
            q: p.q,
            delta: p.delta,
            k1: p.k1,
            k2: p.k2,
            gamma1: p.gamma1,
            gamma2: p.gamma2,
            g: p.g,
            m_hat_start: p.m_hat_start,
            d_hat_start: p.d_hat_start,
            m_hat_min: p.m_hat_min,
            m_hat_max: p.m_hat_max,
            derivative_form: c.derivative_form,
            adaptation: c.adaptation,
            singularity_floor: p.singularity_floor,
            beta_st: p.beta_st,
            k3: p.k3,
            k4: p.k4,
            m_nominal: p.m_nominal,
            thrust_min: p.thrust_min,
            thrust_max: p.thrust_max,
            cos_tilt_min: p.cos_tilt_min,
            anti_windup: c.anti_windup,
            regressor: c.regressor,
            observer: c.observer,
            sigma_z: t.sigma_z,
            sigma_vz: t.sigma_vz,
            q_accel: t.q_accel,
            q_bias: t.q_bias,
        }
    }

    /// The law's parameters, checked as the FMU checks them before initialization (codes,
    /// ranges, consistency).
    fn to_params(self) -> Result<Params, Refusal> {
        let mut p = Params {
            a0: self.a0,
            b: self.b,
            beta: self.beta,
            p: self.p,
            q: self.q,
            delta: self.delta,
            k1: self.k1,
            k2: self.k2,
            gamma1: self.gamma1,
            gamma2: self.gamma2,
            g: self.g,
            m_hat_start: self.m_hat_start,
            d_hat_start: self.d_hat_start,
            m_hat_min: self.m_hat_min,
            m_hat_max: self.m_hat_max,
            singularity_floor: self.singularity_floor,
            beta_st: self.beta_st,
            k3: self.k3,
            k4: self.k4,
            m_nominal: self.m_nominal,
            thrust_min: self.thrust_min,
            thrust_max: self.thrust_max,
            cos_tilt_min: self.cos_tilt_min,
            tuning: hoverload_law::observer::Tuning {
                sigma_z: self.sigma_z,
                sigma_vz: self.sigma_vz,
                q_accel: self.q_accel,
                q_bias: self.q_bias,
            },
            ..Params::DEFAULT
        };
        Codes {
            law: self.law,
            derivative_form: self.derivative_form,
            adaptation: self.adaptation,
            anti_windup: self.anti_windup,
            regressor: self.regressor,
            observer: self.observer,
        }
        .apply(&mut p)?;
        params::check(&p)?;
        Ok(p)
    }
}

impl HoverloadLawInputs {
    fn to_inputs(self) -> Result<Inputs, Refusal> {
        let i = Inputs {
            z: self.z,
            vz: self.vz,
            z_ref: self.z_ref,
            vz_ref: self.vz_ref,
            az_ref: self.az_ref,
            phi: self.phi,
            theta: self.theta,
        };
        params::check_inputs(&i)?;
        Ok(i)
    }
}

fn c_outputs(o: &Outputs, tilt_floored: bool) -> HoverloadLawOutputs {
    HoverloadLawOutputs {
        thrust: o.thrust,
        m_hat: o.m_hat,
        d_hat: o.d_hat,
        s: o.s,
        e: o.e,
        z_hat: o.z_hat,
        vz_hat: o.vz_hat,
        saturated: o.saturated,
        tilt_floored,
    }
}

// ----- the C boundary: the only unsafe code -----------------------------------------------

/// A caller's message buffer as a `fmt::Write`: whole characters while they fit in `len - 1`
/// bytes, the rest cut; [`Cut::finish`] writes the NUL. No allocation.
struct Cut {
    buf: *mut c_char,
    len: usize,
    at: usize,
}

impl fmt::Write for Cut {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = self.len - 1 - self.at;
        let mut n = s.len().min(room);
        while !s.is_char_boundary(n) {
            n -= 1;
        }
        // SAFETY: `buf` has `len` writable bytes (the caller's promise); at + n <= len - 1.
        unsafe {
            std::ptr::copy_nonoverlapping(s.as_ptr().cast::<c_char>(), self.buf.add(self.at), n);
        }
        self.at += n;
        Ok(())
    }
}

impl Cut {
    fn finish(self) {
        // SAFETY: at <= len - 1, inside the caller's buffer.
        unsafe { *self.buf.add(self.at) = 0 };
    }
}

/// Writes `function: what` into `buf` (`len` bytes with the terminating NUL; cut at a
/// character if longer, always terminated; nothing when `buf` is NULL or `len` is 0). Does not
/// allocate.
fn write_message(buf: *mut c_char, len: usize, function: &str, what: &dyn Display) {
    if buf.is_null() || len == 0 {
        return;
    }
    let mut out = Cut { buf, len, at: 0 };
    let _ = fmt::Write::write_fmt(&mut out, format_args!("{function}: {what}"));
    out.finish();
}

/// Why a call was refused: a bad argument (the boundary's own words) or the law's refusal.
enum Why {
    Argument(&'static str),
    Refused(Refusal),
}

impl Display for Why {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Why::Argument(what) => f.write_str(what),
            Why::Refused(r) => r.fmt(f),
        }
    }
}

impl From<Refusal> for Why {
    fn from(r: Refusal) -> Self {
        Why::Refused(r)
    }
}

/// The message of a caught panic.
const PANICKED: Why = Why::Argument("internal error (panic)");

/// `*ptr` for a pointer argument: refused when NULL or misaligned.
///
/// # Safety
/// A non-NULL aligned `ptr` must point to a valid `T` for the call.
unsafe fn arg<'a, T>(ptr: *const T, refusal: &'static str) -> Result<&'a T, Why> {
    if ptr.is_null() || !ptr.is_aligned() {
        return Err(Why::Argument(refusal));
    }
    // SAFETY: non-NULL and aligned; validity is the caller's promise.
    Ok(unsafe { &*ptr })
}

/// The magic word of `law` (NULL or misaligned: refused). Reads one `u64`, so storage that was
/// never initialized is looked at, not taken for a state.
///
/// # Safety
/// A non-NULL aligned `law` must point to `sizeof(HoverloadLaw)` readable bytes.
unsafe fn magic(law: *const HoverloadLaw) -> Result<u64, Why> {
    if law.is_null() || !law.is_aligned() {
        return Err(Why::Argument("law is NULL or misaligned"));
    }
    // SAFETY: as documented; `magic` is the first word of a `Live` (repr(C)).
    Ok(unsafe { law.cast::<u64>().read() })
}

/// The instance behind `law`: refused when NULL, misaligned or not initialized.
///
/// # Safety
/// A non-NULL aligned `law` must point to a `HoverloadLaw` (the magic only catches storage
/// never initialized or freed, not every foreign pointer).
unsafe fn instance<'a>(law: *mut HoverloadLaw) -> Result<&'a mut Live, Why> {
    // SAFETY: as documented.
    let m = unsafe { magic(law) }?;
    if m != HEAP && m != PLACED {
        return Err(Why::Argument(
            "law is not a live instance (not initialized by hoverload_law_init or \
             hoverload_law_new, or freed)",
        ));
    }
    // SAFETY: a live magic: hoverload_law_init or _new wrote a `Live` there.
    Ok(unsafe { &mut *law.cast::<Live>() })
}

/// The state of a new instance: the parameters and initial inputs checked, the law
/// initialized on them (no allocation).
fn live(
    magic: u64,
    params: &HoverloadLawParams,
    initial: &HoverloadLawInputs,
) -> Result<Live, Why> {
    let p = params.to_params()?;
    let inputs = initial.to_inputs()?;
    let (state, smp, out) = controller::initialize(&p, &inputs);
    Ok(Live {
        magic,
        params: p,
        state,
        outputs: c_outputs(&out, smp.tilt_floored),
    })
}

/// Runs `body` inside the panic boundary: [`HOVERLOAD_LAW_OK`], or the refusal (or the caught
/// panic) written into `message` as `function: why`.
fn boundary(
    function: &str,
    message: *mut c_char,
    message_len: usize,
    body: impl FnOnce() -> Result<(), Why>,
) -> i32 {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => HOVERLOAD_LAW_OK,
        Ok(Err(why)) => {
            write_message(message, message_len, function, &why);
            HOVERLOAD_LAW_REFUSED
        }
        Err(_) => {
            write_message(message, message_len, function, &PANICKED);
            HOVERLOAD_LAW_FAILED
        }
    }
}

/// The parameters of SPEC section 3 at their defaults (the FMU's start values).
#[unsafe(no_mangle)]
pub extern "C" fn hoverload_law_default_params() -> HoverloadLawParams {
    catch_unwind(|| HoverloadLawParams::of(&Params::DEFAULT))
        .unwrap_or_else(|_| HoverloadLawParams::of(&Params::DEFAULT))
}

/// Initializes a controller in the caller's memory, without allocating: `storage` points to
/// `storage_size` bytes (at least `sizeof(HoverloadLaw)`, aligned as a `HoverloadLaw`; a
/// `static HoverloadLaw` is), `params` and `initial` as for `hoverload_law_new`. Returns
/// HOVERLOAD_LAW_OK, then `storage` is the instance for `hoverload_law_step` and
/// `hoverload_law_outputs` (initializing it again restarts it; there is nothing to free).
/// Returns HOVERLOAD_LAW_REFUSED, `storage` unchanged, when a parameter or an input is refused
/// or `storage` is NULL, misaligned, too small or holds an instance of `hoverload_law_new`, and
/// writes why into `message` (`message_len` bytes with the NUL, cut if longer; may be NULL), in
/// the FMU's words, e.g. "hoverload_law_init: a0 = -1 refused: outside [0, inf]".
///
/// # Safety
/// `storage` points to `storage_size` writable bytes; `params` and `initial` to valid structs;
/// `message` to `message_len` writable bytes or is NULL.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hoverload_law_init(
    storage: *mut HoverloadLaw,
    storage_size: usize,
    params: *const HoverloadLawParams,
    initial: *const HoverloadLawInputs,
    message: *mut c_char,
    message_len: usize,
) -> i32 {
    boundary("hoverload_law_init", message, message_len, || {
        if storage.is_null() || !storage.is_aligned() {
            return Err(Why::Argument("storage is NULL or misaligned"));
        }
        if storage_size < size_of::<HoverloadLaw>() {
            return Err(Why::Argument(
                "storage_size is smaller than sizeof(HoverloadLaw)",
            ));
        }
        // SAFETY: non-NULL, aligned, at least a HoverloadLaw (the caller's promise).
        if unsafe { magic(storage) }? == HEAP {
            return Err(Why::Argument(
                "storage holds an instance of hoverload_law_new: free it with hoverload_law_free",
            ));
        }
        // SAFETY: the caller's promise above.
        let c = unsafe { arg(params, "params is NULL or misaligned") }?;
        // SAFETY: the caller's promise above.
        let i = unsafe { arg(initial, "initial is NULL or misaligned") }?;
        let l = live(PLACED, c, i)?;
        // SAFETY: `storage` is writable, aligned and large enough for a Live (the const
        // assertion on HoverloadLaw).
        unsafe { storage.cast::<Live>().write(l) };
        Ok(())
    })
}

/// A controller with `params`, initialized at the inputs `initial` (what the FMU does at
/// fmi2ExitInitializationMode: the estimates at m_hat_start, d_hat_start, the observer at
/// (z, vz, 0) unsampled, the outputs those of the law on `initial`; the first step samples),
/// allocated on the heap (`hoverload_law_init` is the same in the caller's memory). Returns
/// NULL when a parameter or an input is refused, and writes why into `message`
/// (`message_len` bytes with the NUL; may be NULL), e.g.
/// "hoverload_law_new: a0 = -1 refused: outside [0, inf]".
///
/// # Safety
/// `params` and `initial` point to valid structs; `message` to `message_len` writable bytes or
/// is NULL.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hoverload_law_new(
    params: *const HoverloadLawParams,
    initial: *const HoverloadLawInputs,
    message: *mut c_char,
    message_len: usize,
) -> *mut HoverloadLaw {
    let mut law = std::ptr::null_mut();
    boundary("hoverload_law_new", message, message_len, || {
        // SAFETY: the caller's promise above.
        let c = unsafe { arg(params, "params is NULL or misaligned") }?;
        // SAFETY: the caller's promise above.
        let i = unsafe { arg(initial, "initial is NULL or misaligned") }?;
        let l = live(HEAP, c, i)?;
        let storage = Box::into_raw(Box::new(HoverloadLaw {
            private: [0; HOVERLOAD_LAW_STORAGE_WORDS],
        }));
        // SAFETY: a fresh HoverloadLaw, large enough and aligned for a Live (const assertion).
        unsafe { storage.cast::<Live>().write(l) };
        law = storage;
        Ok(())
    });
    law
}

/// One sample at the start of a step of `h` seconds: the observer, the law, then the
/// estimators advanced to the end of the step (the FMU's fmi2DoStep). Writes the outputs to
/// hold over the step into `outputs` and returns HOVERLOAD_LAW_OK; HOVERLOAD_LAW_REFUSED with
/// nothing changed and why in `message` for a non-finite input ("z = NaN refused: not a finite
/// number"), a step h that is not finite and > 0, a bad pointer or an instance never
/// initialized. Does not allocate.
///
/// # Safety
/// `law` is a `HoverloadLaw` (of `hoverload_law_init`, or `hoverload_law_new` and not freed);
/// `inputs` and `outputs` point to valid structs; `message` to `message_len` writable bytes or
/// is NULL.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hoverload_law_step(
    law: *mut HoverloadLaw,
    inputs: *const HoverloadLawInputs,
    h: f64,
    outputs: *mut HoverloadLawOutputs,
    message: *mut c_char,
    message_len: usize,
) -> i32 {
    boundary("hoverload_law_step", message, message_len, || {
        // SAFETY: the caller's promise above.
        let l = unsafe { instance(law) }?;
        // SAFETY: the caller's promise above.
        let i = unsafe { arg(inputs, "inputs is NULL or misaligned") }?;
        if outputs.is_null() || !outputs.is_aligned() {
            return Err(Why::Argument("outputs is NULL or misaligned"));
        }
        let inp = i.to_inputs()?;
        params::check_step(h)?;
        let (smp, out) = controller::step(&mut l.state, &l.params, &inp, h);
        l.outputs = c_outputs(&out, smp.tilt_floored);
        // SAFETY: checked non-NULL and aligned; valid per the caller's promise.
        unsafe { *outputs = l.outputs };
        Ok(())
    })
}

/// The outputs held since the last step (after initialization: those of the law on the
/// initial inputs). HOVERLOAD_LAW_OK, or HOVERLOAD_LAW_REFUSED for a bad pointer or an
/// instance never initialized.
///
/// # Safety
/// `law` is a `HoverloadLaw` (of `hoverload_law_init`, or `hoverload_law_new` and not freed);
/// `outputs` points to a valid struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hoverload_law_outputs(
    law: *mut HoverloadLaw,
    outputs: *mut HoverloadLawOutputs,
) -> i32 {
    let run = AssertUnwindSafe(|| {
        // SAFETY: the caller's promise above.
        let Ok(l) = (unsafe { instance(law) }) else {
            return HOVERLOAD_LAW_REFUSED;
        };
        if outputs.is_null() || !outputs.is_aligned() {
            return HOVERLOAD_LAW_REFUSED;
        }
        // SAFETY: checked non-NULL and aligned; valid per the caller's promise.
        unsafe { *outputs = l.outputs };
        HOVERLOAD_LAW_OK
    });
    catch_unwind(run).unwrap_or(HOVERLOAD_LAW_FAILED)
}

/// Frees an instance of `hoverload_law_new` (NULL, or an instance of `hoverload_law_init`,
/// whose memory is the caller's: nothing happens).
///
/// # Safety
/// `law` is NULL, a `HoverloadLaw` of `hoverload_law_init`, or from `hoverload_law_new` and
/// not freed yet.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hoverload_law_free(law: *mut HoverloadLaw) {
    let run = AssertUnwindSafe(|| {
        // SAFETY: the caller's promise above.
        if let Ok(HEAP) = unsafe { magic(law) } {
            // SAFETY: a live heap instance: from Box::into_raw in hoverload_law_new.
            unsafe { law.cast::<u64>().write(0) };
            // SAFETY: as above, not freed (the magic was live).
            drop(unsafe { Box::from_raw(law) });
        }
    });
    let _ = catch_unwind(run);
}

#[cfg(test)]
mod tests;
