//! Unit tests of the safe `Instance<M>` (no C ABI), with the Probe model and the controller.
//!
//! The FMI 2.0 Co-Simulation state table used here is transcribed independently from the
//! standard (section 4.2.4), not from `state_machine.rs`.
// `x * -1.0` spells out sat(s) = -1 in the hand arithmetic; the tables are tuples of closures.
#![allow(clippy::neg_multiply, clippy::type_complexity)]

use super::*;
use crate::core::{Category, Kind, LogSink, Model, Status};
use crate::fmi2::snapshot::{self, Snapshot};
use crate::fmi2::state_machine::{Func, Phase};
use crate::models::controller::AltitudeController as Ctl;
use crate::models::probe::Probe;
use std::sync::{Arc, Mutex};

// ----- fixtures ------------------------------------------------------------------------------

type Records = Arc<Mutex<Vec<(Status, Category, String)>>>;

struct Recorder(Records);

impl LogSink for Recorder {
    fn log(&self, status: Status, category: Category, message: &str) {
        self.0
            .lock()
            .unwrap()
            .push((status, category, message.to_owned()));
    }
}

fn new_inst<M: Model>(logging_on: bool) -> (Instance<M>, Records) {
    let rec: Records = Arc::default();
    let inst = Instance::<M>::new("test".into(), Box::new(Recorder(rec.clone())), logging_on);
    (inst, rec)
}

/// An instance in stepComplete at t = 0 (setupExperiment, enter/exit initialization).
fn initialized<M: Model>(logging_on: bool) -> (Instance<M>, Records) {
    let (mut inst, rec) = new_inst::<M>(logging_on);
    assert_eq!(inst.setup_experiment(0.0, None), Ok(Status::Ok));
    assert_eq!(inst.enter_initialization_mode(), Ok(Status::Ok));
    assert_eq!(inst.exit_initialization_mode(), Ok(Status::Ok));
    assert_eq!(inst.phase(), Phase::StepComplete);
    rec.lock().unwrap().clear();
    (inst, rec)
}

fn take(rec: &Records) -> Vec<(Status, Category, String)> {
    std::mem::take(&mut *rec.lock().unwrap())
}

fn vr<M: Model>(name: &str) -> u32 {
    M::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

fn get1<M: Model>(inst: &mut Instance<M>, name: &str) -> f64 {
    let mut v = [f64::NAN];
    inst.get_real(&[vr::<M>(name)], &mut v).expect("get_real");
    v[0]
}

fn set1<M: Model>(inst: &mut Instance<M>, name: &str, x: f64) -> CallResult {
    inst.set_real(&[vr::<M>(name)], &[x])
}

#[track_caller]
fn close(actual: f64, expected: f64) {
    let err = (actual - expected).abs() / expected.abs();
    assert!(err <= 1e-12, "actual {actual:e}, expected {expected:e}");
}

/// Every table variable of `m` that differs from its start value (Reals compared by bits).
fn differing_from_start<M: Model>(m: &M) -> Vec<&'static str> {
    let mut m = m.clone();
    let mut out = Vec::new();
    for v in M::variables() {
        let same = match &v.kind {
            Kind::Real { start, access, .. } => access(&mut m).to_bits() == start.to_bits(),
            Kind::Integer { start, access, .. } | Kind::Enumeration { start, access, .. } => {
                *access(&mut m) == *start
            }
            Kind::Boolean { start, access } => *access(&mut m) == *start,
            Kind::String { start, access } => access(&mut m).as_str() == *start,
        };
        if !same {
            out.push(v.name);
        }
    }
    out
}

// ----- an independent transcription of the FMI 2.0 CS state table ----------------------------

use Phase::*;

const FUNCS: [Func; 31] = [
    Func::SetDebugLogging,
    Func::FreeInstance,
    Func::SetupExperiment,
    Func::EnterInitializationMode,
    Func::ExitInitializationMode,
    Func::Terminate,
    Func::Reset,
    Func::GetReal,
    Func::GetInteger,
    Func::GetBoolean,
    Func::GetString,
    Func::SetReal,
    Func::SetInteger,
    Func::SetBoolean,
    Func::SetString,
    Func::GetFMUstate,
    Func::SetFMUstate,
    Func::FreeFMUstate,
    Func::SerializedFMUstateSize,
    Func::SerializeFMUstate,
    Func::DeSerializeFMUstate,
    Func::GetDirectionalDerivative,
    Func::SetRealInputDerivatives,
    Func::GetRealOutputDerivatives,
    Func::DoStep,
    Func::CancelStep,
    Func::GetStatus,
    Func::GetRealStatus,
    Func::GetIntegerStatus,
    Func::GetBooleanStatus,
    Func::GetStringStatus,
];

/// Row by row from the standard's table (CS columns instantiated, initializationMode,
/// stepComplete, stepInProgress, stepFailed, stepCanceled, terminated, error, fatal).
/// One documented deviation: fmi2FreeInstance is also accepted in fatal, so that an importer
/// can always release the memory.
fn standard(f: Func) -> &'static [Phase] {
    match f {
        // No instance: not in the table.
        Func::GetTypesPlatform | Func::GetVersion | Func::Instantiate => &[],
        Func::SetDebugLogging => &[
            Instantiated,
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            StepComplete,
            StepInProgress,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
        ],
        Func::FreeInstance => &[
            Instantiated,
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
            Fatal, // deviation, see above
        ],
        Func::SetupExperiment => &[Instantiated],
        Func::EnterInitializationMode => &[Instantiated],
        Func::ExitInitializationMode => &[InitializationMode],
        Func::Terminate => &[StepComplete, StepFailed, EventMode, ContinuousTimeMode],
        Func::Reset => &[
            Instantiated,
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
        ],
        Func::GetReal | Func::GetInteger | Func::GetBoolean | Func::GetString => &[
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
        ],
        // continuousTimeMode: continuous inputs only (checked per variable, not by the mask).
        Func::SetReal | Func::SetInteger | Func::SetBoolean | Func::SetString => &[
            Instantiated,
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            StepComplete,
        ],
        Func::GetFMUstate
        | Func::SetFMUstate
        | Func::FreeFMUstate
        | Func::SerializedFMUstateSize
        | Func::SerializeFMUstate
        | Func::DeSerializeFMUstate => &[
            Instantiated,
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
        ],
        Func::GetDirectionalDerivative => &[
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
        ],
        Func::SetRealInputDerivatives => &[Instantiated, InitializationMode, StepComplete],
        Func::GetRealOutputDerivatives => {
            &[StepComplete, StepFailed, StepCanceled, Terminated, Error]
        }
        Func::DoStep => &[StepComplete],
        Func::CancelStep => &[StepInProgress],
        Func::GetStatus
        | Func::GetRealStatus
        | Func::GetIntegerStatus
        | Func::GetBooleanStatus
        | Func::GetStringStatus => &[StepComplete, StepInProgress, StepFailed, Terminated],
        // Model Exchange (FMI 2.0.5, section 3.2.3).
        Func::EnterEventMode => &[EventMode, ContinuousTimeMode],
        Func::NewDiscreteStates | Func::EnterContinuousTimeMode => &[EventMode],
        Func::CompletedIntegratorStep | Func::SetContinuousStates => &[ContinuousTimeMode],
        Func::SetTime => &[EventMode, ContinuousTimeMode],
        Func::GetEventIndicators | Func::GetContinuousStates => &[
            InitializationMode,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
        ],
        Func::GetDerivatives => &[EventMode, ContinuousTimeMode, Terminated, Error],
        Func::GetNominalsOfContinuousStates => &[
            Instantiated,
            EventMode,
            ContinuousTimeMode,
            Terminated,
            Error,
        ],
    }
}

#[test]
fn every_func_mask_matches_the_standard() {
    // Every function, the Model Exchange ones included (their calls: tests/me_hardening.rs).
    for &f in Func::ALL {
        for p in Phase::ALL {
            assert_eq!(
                f.allowed().contains(p),
                standard(f).contains(&p),
                "{} in state {}",
                f.name(),
                p.name()
            );
        }
    }
}

/// Put a Probe instance into `phase` (through an FMU state with that phase).
fn probe_in(phase: Phase) -> (Instance<Probe>, Records, Snapshot<Probe>) {
    let (mut inst, rec) = initialized::<Probe>(true);
    let good = inst.get_fmu_state(None).unwrap().unwrap();
    let mut snap = good.clone();
    snap.phase = phase;
    assert_eq!(inst.set_fmu_state(&snap), Ok(Status::Ok));
    assert_eq!(inst.phase(), phase);
    take(&rec);
    (inst, rec, good)
}

#[test]
fn every_call_is_accepted_or_refused_as_the_standard_says() {
    type Op = fn(&mut Instance<Probe>, &Snapshot<Probe>) -> CallResult<()>;
    let ops: [(Func, Op); 31] = [
        (Func::SetDebugLogging, |i, _| {
            i.set_debug_logging(true, &[]).map(drop)
        }),
        (Func::FreeInstance, |i, _| i.check(Func::FreeInstance)),
        (Func::SetupExperiment, |i, _| {
            i.setup_experiment(0.0, Some(1.0)).map(drop)
        }),
        (Func::EnterInitializationMode, |i, _| {
            i.enter_initialization_mode().map(drop)
        }),
        (Func::ExitInitializationMode, |i, _| {
            i.exit_initialization_mode().map(drop)
        }),
        (Func::Terminate, |i, _| i.terminate().map(drop)),
        (Func::Reset, |i, _| i.reset().map(drop)),
        (Func::GetReal, |i, _| {
            i.get_real(&[0, 1], &mut [0.0; 2]).map(drop)
        }),
        (Func::GetInteger, |i, _| {
            i.get_integer(&[2, 3], &mut [0; 2]).map(drop)
        }),
        (Func::GetBoolean, |i, _| {
            i.get_boolean(&[4], &mut [0]).map(drop)
        }),
        (Func::GetString, |i, _| {
            i.get_string(&[5], |_, _| {}).map(drop)
        }),
        (Func::SetReal, |i, _| i.set_real(&[0], &[0.5]).map(drop)),
        (Func::SetInteger, |i, _| i.set_integer(&[2], &[3]).map(drop)),
        (Func::SetBoolean, |i, _| i.set_boolean(&[4], &[1]).map(drop)),
        (Func::SetString, |i, _| {
            i.set_string(&[5], &[Ok("x")]).map(drop)
        }),
        (Func::GetFMUstate, |i, _| i.get_fmu_state(None).map(drop)),
        (Func::SetFMUstate, |i, s| i.set_fmu_state(s).map(drop)),
        (Func::FreeFMUstate, |i, _| i.check(Func::FreeFMUstate)),
        (Func::SerializedFMUstateSize, |i, s| {
            i.serialize(Func::SerializedFMUstateSize, s, Vec::new())
                .map(drop)
        }),
        (Func::SerializeFMUstate, |i, s| {
            i.serialize(Func::SerializeFMUstate, s, Vec::new())
                .map(drop)
        }),
        (Func::DeSerializeFMUstate, |i, s| {
            i.deserialize(&snapshot::encode(s, Vec::new())).map(drop)
        }),
        (Func::GetDirectionalDerivative, |i, _| {
            i.unsupported(Func::GetDirectionalDerivative).map(drop)
        }),
        (Func::SetRealInputDerivatives, |i, _| {
            i.unsupported(Func::SetRealInputDerivatives).map(drop)
        }),
        (Func::GetRealOutputDerivatives, |i, _| {
            i.unsupported(Func::GetRealOutputDerivatives).map(drop)
        }),
        (Func::DoStep, |i, _| {
            let t = i.time();
            i.do_step(t, 0.1).map(drop)
        }),
        (Func::CancelStep, |i, _| i.check(Func::CancelStep)),
        (Func::GetStatus, |i, _| {
            i.get_status(STATUS_KIND_DO_STEP).map(drop)
        }),
        (Func::GetRealStatus, |i, _| {
            i.get_real_status(STATUS_KIND_LAST_SUCCESSFUL_TIME, &mut 0.0)
                .map(drop)
        }),
        (Func::GetIntegerStatus, |i, _| {
            i.get_integer_status(STATUS_KIND_PENDING).map(drop)
        }),
        (Func::GetBooleanStatus, |i, _| {
            i.get_boolean_status(STATUS_KIND_TERMINATED, &mut false)
                .map(drop)
        }),
        (Func::GetStringStatus, |i, _| {
            i.get_string_status(STATUS_KIND_PENDING).map(drop)
        }),
    ];
    for (i, f) in FUNCS.iter().enumerate() {
        assert_eq!(ops[i].0, *f, "ops are listed in FUNCS order");
    }
    for (func, op) in ops {
        for phase in Phase::ALL {
            let (mut inst, rec, good) = probe_in(phase);
            let r = op(&mut inst, &good);
            let log = take(&rec);
            let expected_msg = format!("{}: illegal call in state {}", func.name(), phase.name());
            let refused = log
                .iter()
                .any(|(_, _, m)| m.contains("illegal call in state"));
            let allowed = standard(func).contains(&phase);
            assert_eq!(
                !refused,
                allowed,
                "{} in {}: {r:?} {log:?}",
                func.name(),
                phase.name()
            );
            if !allowed {
                assert_eq!(r, Err(Status::Error), "{} in {}", func.name(), phase.name());
                assert_eq!(
                    log,
                    vec![(Status::Error, Category::StatusError, expected_msg)]
                );
                let after = if phase == Fatal { Fatal } else { Error };
                assert_eq!(inst.phase(), after, "{} in {}", func.name(), phase.name());
            }
        }
    }
}

// ----- life cycle ------------------------------------------------------------------------------

#[test]
fn life_cycle_transitions() {
    let (mut inst, rec) = new_inst::<Ctl>(true);
    assert_eq!(inst.phase(), Phase::Instantiated);
    assert_eq!(inst.name(), "test");
    assert_eq!(inst.setup_experiment(0.25, Some(10.0)), Ok(Status::Ok));
    assert_eq!(inst.phase(), Phase::Instantiated);
    assert_eq!(inst.time(), 0.25);
    assert_eq!(inst.enter_initialization_mode(), Ok(Status::Ok));
    assert_eq!(inst.phase(), Phase::InitializationMode);
    assert_eq!(inst.exit_initialization_mode(), Ok(Status::Ok));
    assert_eq!(inst.phase(), Phase::StepComplete);
    let mut t = 0.25;
    for _ in 0..3 {
        assert_eq!(inst.do_step(t, 0.125), Ok(Status::Ok));
        t += 0.125;
        assert_eq!(inst.phase(), Phase::StepComplete);
        assert_eq!(inst.time(), t);
    }
    assert_eq!(inst.time(), 0.625);
    assert_eq!(inst.terminate(), Ok(Status::Ok));
    assert_eq!(inst.phase(), Phase::Terminated);
    assert_eq!(inst.reset(), Ok(Status::Ok));
    assert_eq!(inst.phase(), Phase::Instantiated);
    assert_eq!(inst.time(), 0.0);
    // Events were logged (logging on) and nothing else.
    let log = take(&rec);
    assert!(!log.is_empty());
    assert!(
        log.iter()
            .all(|(s, c, _)| *s == Status::Ok && *c == Category::Events),
        "{log:?}"
    );
    // A second life cycle.
    assert_eq!(inst.enter_initialization_mode(), Ok(Status::Ok));
    assert_eq!(inst.exit_initialization_mode(), Ok(Status::Ok));
    assert_eq!(inst.do_step(0.0, 0.5), Ok(Status::Ok));
    assert_eq!(inst.time(), 0.5);
    // setupExperiment is optional and refuses nonsense.
    let (mut inst, _) = new_inst::<Probe>(false);
    assert_eq!(inst.setup_experiment(1.0, Some(0.5)), Err(Status::Error));
    let (mut inst, _) = new_inst::<Probe>(false);
    assert_eq!(inst.setup_experiment(f64::NAN, None), Err(Status::Error));
    let (mut inst, _) = new_inst::<Probe>(false);
    assert_eq!(inst.setup_experiment(1.0, Some(1.0)), Ok(Status::Ok));
}

#[test]
fn reset_restores_every_start_value_of_the_controller() {
    let (mut inst, _) = new_inst::<Ctl>(false);
    assert!(differing_from_start(inst.model()).is_empty());
    // Fixed parameters in instantiated, tunables and inputs, then run.
    assert_eq!(inst.set_integer(&[vr::<Ctl>("law")], &[1]), Ok(Status::Ok));
    assert_eq!(set1(&mut inst, "m_hat_start", 2.5), Ok(Status::Ok));
    assert_eq!(set1(&mut inst, "d_hat_start", 0.25), Ok(Status::Ok));
    assert_eq!(
        inst.set_integer(&[vr::<Ctl>("adaptation")], &[2]),
        Ok(Status::Ok)
    );
    assert_eq!(
        inst.set_integer(&[vr::<Ctl>("derivative_form")], &[2]),
        Ok(Status::Ok)
    );
    for (name, x) in [
        ("k1", 5.0),
        ("thrust_max", 300.0),
        ("g", 9.81),
        ("cos_tilt_min", 0.7),
        ("p", 3.0),
        ("q", 1.0),
    ] {
        assert_eq!(set1(&mut inst, name, x), Ok(Status::Ok), "{name}");
    }
    inst.setup_experiment(1.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let names = ["z", "vz", "z_ref", "vz_ref", "az_ref", "phi", "theta"];
    let vrs: Vec<u32> = names.iter().map(|n| vr::<Ctl>(n)).collect();
    assert_eq!(
        inst.set_real(&vrs, &[0.5, 0.1, 1.0, 0.2, 0.3, 0.05, -0.05]),
        Ok(Status::Ok)
    );
    let mut t = 1.0;
    for _ in 0..5 {
        inst.do_step(t, 0.01).unwrap();
        t += 0.01;
    }
    let changed = differing_from_start(inst.model());
    for name in [
        "z",
        "vz",
        "theta",
        "thrust",
        "m_hat",
        "d_hat",
        "s",
        "e",
        "m_hat_start",
        "d_hat_start",
        "k1",
        "adaptation",
        "derivative_form",
        "p",
        "q",
    ] {
        assert!(
            changed.contains(&name),
            "{name} should differ before reset: {changed:?}"
        );
    }
    inst.terminate().unwrap();
    assert_eq!(inst.reset(), Ok(Status::Ok));
    assert_eq!(differing_from_start(inst.model()), Vec::<&str>::new());
    assert_eq!(
        inst.model(),
        &Ctl::with_start_values(),
        "hidden states reset too"
    );
    assert_eq!(inst.time(), 0.0);
    let mut last = f64::NAN;
    // Reset from stepComplete and from initializationMode too.
    inst.enter_initialization_mode().unwrap();
    set1(&mut inst, "z", 3.0).unwrap();
    assert_eq!(inst.reset(), Ok(Status::Ok));
    assert!(differing_from_start(inst.model()).is_empty());
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    set1(&mut inst, "z", 3.0).unwrap();
    inst.do_step(0.0, 0.1).unwrap();
    inst.get_real_status(STATUS_KIND_LAST_SUCCESSFUL_TIME, &mut last)
        .unwrap();
    assert_eq!(last, 0.1);
    assert_eq!(inst.reset(), Ok(Status::Ok));
    assert!(differing_from_start(inst.model()).is_empty());
}

#[test]
fn reset_restores_every_start_value_of_the_probe() {
    let (mut inst, _) = new_inst::<Probe>(false);
    assert_eq!(
        inst.set_string(&[vr::<Probe>("label")], &[Ok("changed")]),
        Ok(Status::Ok)
    );
    assert_eq!(
        inst.set_integer(
            &[vr::<Probe>("n"), vr::<Probe>("panic_at_step")],
            &[-7, 1000]
        ),
        Ok(Status::Ok)
    );
    assert_eq!(
        inst.set_boolean(&[vr::<Probe>("flag")], &[1]),
        Ok(Status::Ok)
    );
    assert_eq!(set1(&mut inst, "u", 4.5), Ok(Status::Ok));
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    for k in 0..3 {
        inst.do_step(k as f64, 1.0).unwrap();
    }
    let mut steps = [0];
    inst.get_integer(&[vr::<Probe>("steps")], &mut steps)
        .unwrap();
    assert_eq!(steps, [3]);
    let mut changed = differing_from_start(inst.model());
    changed.sort();
    assert_eq!(
        changed,
        vec!["flag", "label", "n", "panic_at_step", "steps", "u", "y"]
    );
    assert_eq!(inst.reset(), Ok(Status::Ok));
    assert!(differing_from_start(inst.model()).is_empty());
    let mut label = String::new();
    inst.enter_initialization_mode().unwrap();
    inst.get_string(&[vr::<Probe>("label")], |_, s| label = s.to_owned())
        .unwrap();
    assert_eq!(label, "probe");
}

#[test]
fn illegal_call_reports_and_moves_to_error_then_reset_recovers() {
    let (mut inst, rec) = new_inst::<Probe>(false); // logging off: errors still pass
    assert_eq!(inst.do_step(0.0, 0.1), Err(Status::Error));
    assert_eq!(
        take(&rec),
        vec![(
            Status::Error,
            Category::StatusError,
            "fmi2DoStep: illegal call in state instantiated".to_string()
        )]
    );
    assert_eq!(inst.phase(), Phase::Error);
    assert_eq!(inst.do_step(0.0, 0.1), Err(Status::Error));
    assert_eq!(take(&rec)[0].2, "fmi2DoStep: illegal call in state error");
    assert_eq!(inst.reset(), Ok(Status::Ok));
    assert_eq!(inst.phase(), Phase::Instantiated);
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    assert_eq!(inst.do_step(0.0, 0.1), Ok(Status::Ok));

    let (mut inst, rec) = initialized::<Probe>(false);
    assert_eq!(inst.exit_initialization_mode(), Err(Status::Error));
    assert_eq!(
        take(&rec)[0].2,
        "fmi2ExitInitializationMode: illegal call in state stepComplete"
    );
    inst.reset().unwrap();
    assert_eq!(inst.get_real(&[0], &mut [0.0]), Err(Status::Error));
    assert_eq!(
        take(&rec)[0].2,
        "fmi2GetReal: illegal call in state instantiated"
    );

    let (mut inst, rec) = initialized::<Probe>(false);
    inst.terminate().unwrap();
    assert_eq!(inst.terminate(), Err(Status::Error));
    assert_eq!(
        take(&rec)[0].2,
        "fmi2Terminate: illegal call in state terminated"
    );
    assert_eq!(inst.set_real(&[0], &[1.0]), Err(Status::Error));
    assert_eq!(take(&rec)[0].2, "fmi2SetReal: illegal call in state error");

    // Fatal is final: reset is refused and the state stays fatal.
    let (mut inst, rec) = initialized::<Probe>(false);
    inst.panicked(Func::DoStep, "boom");
    assert_eq!(inst.phase(), Phase::Fatal);
    let log = take(&rec);
    assert_eq!(log.len(), 1);
    assert_eq!((log[0].0, log[0].1), (Status::Fatal, Category::StatusFatal));
    assert!(log[0].2.starts_with("fmi2DoStep: "), "{}", log[0].2);
    assert_eq!(inst.reset(), Err(Status::Error));
    assert_eq!(take(&rec)[0].2, "fmi2Reset: illegal call in state fatal");
    assert_eq!(inst.phase(), Phase::Fatal);
}

// ----- get / set rules ---------------------------------------------------------------------------

#[test]
fn unknown_value_reference_and_wrong_type_are_errors() {
    let n = Ctl::variables().len() as u32;
    let cases: Vec<(&str, Box<dyn Fn(&mut Instance<Ctl>) -> CallResult>)> = vec![
        (
            "fmi2SetReal: unknown value reference",
            Box::new(move |i| i.set_real(&[n], &[1.0])),
        ),
        (
            "fmi2GetReal: unknown value reference",
            Box::new(|i| i.get_real(&[1000], &mut [0.0])),
        ),
        (
            "fmi2SetInteger: value reference 0 (z) is of type Real, not Integer",
            Box::new(|i| i.set_integer(&[0], &[1])),
        ),
        (
            "fmi2GetBoolean: value reference 7 (thrust) is of type Real",
            Box::new(|i| i.get_boolean(&[7], &mut [0])),
        ),
        (
            "fmi2SetReal: value reference 13 (law) is of type Integer",
            Box::new(|i| i.set_real(&[13], &[1.0])),
        ),
        (
            "fmi2GetString: value reference 0",
            Box::new(|i| i.get_string(&[0], |_, _| {})),
        ),
        (
            "fmi2SetBoolean: value reference 30",
            Box::new(|i| i.set_boolean(&[30], &[1])),
        ),
        // Outputs cannot be set, in any phase.
        (
            "fmi2SetReal: thrust",
            Box::new(|i| i.set_real(&[7], &[1.0])),
        ),
        (
            "fmi2SetBoolean: saturated",
            Box::new(|i| i.set_boolean(&[12], &[1])),
        ),
    ];
    for (msg, call) in &cases {
        let (mut inst, rec) = initialized::<Ctl>(false);
        assert_eq!(call(&mut inst), Err(Status::Error), "{msg}");
        let log = take(&rec);
        assert_eq!(log.len(), 1, "{log:?}");
        assert_eq!((log[0].0, log[0].1), (Status::Error, Category::StatusError));
        assert!(
            log[0].2.starts_with(msg),
            "{} does not start with {msg}",
            log[0].2
        );
        assert_eq!(inst.phase(), Phase::Error);
    }
    let (mut inst, _) = new_inst::<Ctl>(false);
    assert_eq!(inst.set_real(&[7], &[1.0]), Err(Status::Error));
}

#[test]
fn fixed_parameters_are_frozen_after_initialization_tunables_are_not() {
    // Before initialization (instantiated and initializationMode) fixed parameters can be set.
    let (mut inst, _) = new_inst::<Ctl>(false);
    assert_eq!(set1(&mut inst, "m_hat_start", 3.0), Ok(Status::Ok));
    inst.enter_initialization_mode().unwrap();
    assert_eq!(set1(&mut inst, "m_hat_start", 2.5), Ok(Status::Ok));
    assert_eq!(inst.set_integer(&[vr::<Ctl>("law")], &[2]), Ok(Status::Ok));
    inst.exit_initialization_mode().unwrap();
    assert_eq!(get1(&mut inst, "m_hat_start"), 2.5);

    for (name, call) in [
        (
            "m_hat_start",
            Box::new(|i: &mut Instance<Ctl>| set1(i, "m_hat_start", 1.0))
                as Box<dyn Fn(&mut Instance<Ctl>) -> CallResult>,
        ),
        (
            "d_hat_start",
            Box::new(|i: &mut Instance<Ctl>| set1(i, "d_hat_start", 1.0)),
        ),
        (
            "law",
            Box::new(|i: &mut Instance<Ctl>| i.set_integer(&[vr::<Ctl>("law")], &[1])),
        ),
    ] {
        let (mut inst, rec) = initialized::<Ctl>(false);
        assert_eq!(call(&mut inst), Err(Status::Error), "{name}");
        let log = take(&rec);
        assert!(
            log[0].2.contains(name) && log[0].2.contains("fixed"),
            "{log:?}"
        );
        assert_eq!(inst.phase(), Phase::Error);
        assert!(
            differing_from_start(inst.model())
                .iter()
                .all(|n| *n != name)
        );
    }
    let (mut inst, _) = initialized::<Probe>(false);
    assert_eq!(
        inst.set_string(&[vr::<Probe>("label")], &[Ok("x")]),
        Err(Status::Error)
    );

    // Tunable parameters and inputs after initialization.
    let (mut inst, _) = initialized::<Ctl>(false);
    assert_eq!(set1(&mut inst, "k1", 5.0), Ok(Status::Ok));
    assert_eq!(get1(&mut inst, "k1"), 5.0);
    assert_eq!(
        inst.set_integer(&[vr::<Ctl>("adaptation")], &[3]),
        Ok(Status::Ok)
    );
    let mut a = [0];
    inst.get_integer(&[vr::<Ctl>("adaptation")], &mut a)
        .unwrap();
    assert_eq!(a, [3]);
    assert_eq!(set1(&mut inst, "z", -1.5), Ok(Status::Ok));
    assert_eq!(get1(&mut inst, "z"), -1.5);
    assert_eq!(inst.phase(), Phase::StepComplete);
    // The tuned k1 acts at the next sample: e = -1.5, e' = 0: s = 10*(-1.5) + 1.5*(-3.375),
    // u1z = 9.8 + 5*sqrt(|s|) + 8*asinh(|s|), thrust = 2*u1z.
    inst.do_step(0.0, 0.01).unwrap();
    let s: f64 = -15.0 - 1.5 * 3.375;
    close(get1(&mut inst, "s"), s);
    close(
        get1(&mut inst, "thrust"),
        2.0 * (9.8 + 5.0 * f64::sqrt(-s) + 8.0 * f64::asinh(-s)),
    );
    // adaptation off: the outputs m_hat/d_hat stay at their starts.
    inst.do_step(0.01, 0.01).unwrap();
    assert_eq!(
        (get1(&mut inst, "m_hat"), get1(&mut inst, "d_hat")),
        (2.0, 0.0)
    );
}

#[test]
fn refused_values_are_discarded_and_nothing_changes() {
    let (mut inst, rec) = initialized::<Ctl>(true);
    let z = vr::<Ctl>("z");
    set1(&mut inst, "z", 0.75).unwrap();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(inst.set_real(&[z], &[bad]), Ok(Status::Discard));
        assert_eq!(get1(&mut inst, "z"), 0.75);
        let log = take(&rec);
        assert_eq!(log.len(), 1);
        assert_eq!(
            (log[0].0, log[0].1),
            (Status::Discard, Category::StatusDiscard)
        );
        assert!(log[0].2.contains("z"), "{}", log[0].2);
    }
    // Real ranges (inclusive): g in [0, 100], cos_tilt_min in [1e-3, 1], delta >= 1e-9.
    assert_eq!(set1(&mut inst, "g", 100.5), Ok(Status::Discard));
    assert_eq!(set1(&mut inst, "g", -0.1), Ok(Status::Discard));
    assert_eq!(get1(&mut inst, "g"), 9.8);
    assert_eq!(set1(&mut inst, "g", 100.0), Ok(Status::Ok));
    assert_eq!(set1(&mut inst, "cos_tilt_min", 0.0), Ok(Status::Discard));
    assert_eq!(set1(&mut inst, "cos_tilt_min", 1.5), Ok(Status::Discard));
    assert_eq!(set1(&mut inst, "delta", 0.0), Ok(Status::Discard));
    assert_eq!(set1(&mut inst, "k1", -1.0), Ok(Status::Discard));
    assert_eq!(set1(&mut inst, "cos_tilt_min", 1.0), Ok(Status::Ok));
    assert_eq!(
        inst.phase(),
        Phase::StepComplete,
        "Discard does not change the state"
    );
    // Enumerations: a code that is no item is fmi2Error (Error state), the message names the
    // variable and the allowed items, and the previous value is kept (read in the Error state,
    // where fmi2GetInteger is allowed).
    for (name, bad, items) in [
        ("adaptation", 0, "boundary_layer=1, always=2, off=3"),
        ("adaptation", 4, "boundary_layer=1, always=2, off=3"),
        ("derivative_form", 3, "exact=1, printed=2"),
        ("derivative_form", -1, "exact=1, printed=2"),
        ("anti_windup", 0, "freeze=1, off=2"),
        ("anti_windup", 3, "freeze=1, off=2"),
        ("regressor", 3, "desired=1, command=2"),
        ("regressor", i32::MIN, "desired=1, command=2"),
    ] {
        let (mut inst, rec) = initialized::<Ctl>(true);
        let other = if name == "regressor" {
            "anti_windup"
        } else {
            "regressor"
        };
        assert_eq!(inst.set_integer(&[vr::<Ctl>(name)], &[2]), Ok(Status::Ok));
        assert_eq!(
            inst.set_integer(&[vr::<Ctl>(other), vr::<Ctl>(name)], &[2, bad]),
            Err(Status::Error),
            "{name} = {bad}"
        );
        let log = take(&rec);
        assert_eq!(log.len(), 1, "{log:?}");
        assert_eq!(log[0].0, Status::Error);
        let msg = &log[0].2;
        assert!(msg.starts_with("fmi2SetInteger: "), "{msg}");
        assert!(msg.contains(&format!("{name} = {bad}")), "{msg}");
        assert!(msg.contains(items), "{msg}");
        assert_eq!(inst.phase(), Phase::Error);
        let mut v = [0; 2];
        inst.get_integer(&[vr::<Ctl>(name), vr::<Ctl>(other)], &mut v)
            .unwrap();
        assert_eq!(
            v,
            [2, 1],
            "{name}: previous value kept, and nothing of the batch set"
        );
    }
    for bad in [3, 0] {
        let (mut inst, _) = new_inst::<Ctl>(false);
        assert_eq!(
            inst.set_integer(&[vr::<Ctl>("law")], &[bad]),
            Err(Status::Error)
        );
    }
    let (mut inst, _) = new_inst::<Ctl>(false);
    assert_eq!(inst.set_integer(&[vr::<Ctl>("law")], &[2]), Ok(Status::Ok));
    for (name, code) in [("anti_windup", 2), ("regressor", 2), ("anti_windup", 1)] {
        assert_eq!(
            inst.set_integer(&[vr::<Ctl>(name)], &[code]),
            Ok(Status::Ok)
        );
    }

    // Integer ranges (Probe n in [-10, 10]).
    let (mut inst, _) = initialized::<Probe>(false);
    let n = vr::<Probe>("n");
    for (x, status) in [
        (11, Status::Discard),
        (-11, Status::Discard),
        (i32::MAX, Status::Discard),
        (10, Status::Ok),
        (-10, Status::Ok),
    ] {
        assert_eq!(inst.set_integer(&[n], &[x]), Ok(status), "n = {x}");
    }
    let mut v = [0];
    inst.get_integer(&[n], &mut v).unwrap();
    assert_eq!(v, [-10]);
    assert_eq!(
        inst.set_integer(&[vr::<Probe>("panic_at_step")], &[-1]),
        Ok(Status::Discard)
    );
    // A string that is not UTF-8.
    let (mut inst, _) = new_inst::<Probe>(false);
    assert_eq!(
        inst.set_string(&[5], &[Err(&[0xff, 0xfe][..])]),
        Ok(Status::Discard)
    );
    assert!(differing_from_start(inst.model()).is_empty());
}

#[test]
fn a_batch_is_all_or_nothing() {
    let (mut inst, _) = initialized::<Ctl>(false);
    let (z, vz, g, k2) = (
        vr::<Ctl>("z"),
        vr::<Ctl>("vz"),
        vr::<Ctl>("g"),
        vr::<Ctl>("k2"),
    );
    assert_eq!(
        inst.set_real(&[z, vz, g], &[1.0, 2.0, 1e3]),
        Ok(Status::Discard)
    );
    assert_eq!(
        inst.set_real(&[z, vz, k2], &[1.0, 2.0, f64::NAN]),
        Ok(Status::Discard)
    );
    assert_eq!(inst.set_real(&[g, z], &[200.0, 1.0]), Ok(Status::Discard));
    assert!(
        differing_from_start(inst.model())
            .iter()
            .all(|n| !["z", "vz", "g", "k2"].contains(n))
    );
    assert_eq!(
        inst.set_real(&[z, vz, k2], &[1.0, 2.0, 3.0]),
        Ok(Status::Ok)
    );
    assert_eq!(
        (
            get1(&mut inst, "z"),
            get1(&mut inst, "vz"),
            get1(&mut inst, "k2")
        ),
        (1.0, 2.0, 3.0)
    );
    // Mixed integer batch with an invalid enumeration code.
    let (ad, df) = (vr::<Ctl>("adaptation"), vr::<Ctl>("derivative_form"));
    assert_eq!(inst.set_integer(&[ad, df], &[2, 9]), Err(Status::Error));
    let mut v = [0; 2];
    inst.get_integer(&[ad, df], &mut v).unwrap();
    assert_eq!(v, [1, 1]);
    // A batch with an Error entry (unknown reference, output, fixed parameter) changes nothing either.
    for bad in [9999, vr::<Ctl>("thrust"), vr::<Ctl>("m_hat_start")] {
        let (mut inst, _) = initialized::<Ctl>(false);
        assert_eq!(
            inst.set_real(&[z, vz, bad], &[5.0, 6.0, 1.0]),
            Err(Status::Error)
        );
        let changed = differing_from_start(inst.model());
        assert!(
            !changed.contains(&"z") && !changed.contains(&"vz"),
            "{changed:?}"
        );
    }
}

#[test]
fn tunable_change_that_makes_parameters_inconsistent_is_rolled_back() {
    let (mut inst, rec) = initialized::<Ctl>(true);
    let (tmin, tmax, z) = (
        vr::<Ctl>("thrust_min"),
        vr::<Ctl>("thrust_max"),
        vr::<Ctl>("z"),
    );
    assert_eq!(inst.set_real(&[tmin], &[2e6]), Ok(Status::Discard));
    let log = take(&rec);
    assert_eq!(log.len(), 1);
    assert_eq!(
        (log[0].0, log[0].1),
        (Status::Discard, Category::StatusDiscard)
    );
    assert!(log[0].2.contains("thrust_min"), "{}", log[0].2);
    assert_eq!(get1(&mut inst, "thrust_min"), 0.0);
    assert_eq!(inst.phase(), Phase::StepComplete);
    // With an input in the batch: the input is rolled back too.
    assert_eq!(inst.set_real(&[z, tmax], &[3.0, -1.0]), Ok(Status::Discard));
    assert_eq!(
        (get1(&mut inst, "z"), get1(&mut inst, "thrust_max")),
        (0.0, 1e6)
    );
    // Consistent when applied together: accepted.
    assert_eq!(inst.set_real(&[tmax, tmin], &[40.0, 30.0]), Ok(Status::Ok));
    assert_eq!(
        (get1(&mut inst, "thrust_min"), get1(&mut inst, "thrust_max")),
        (30.0, 40.0)
    );
    assert_eq!(inst.set_real(&[tmin], &[50.0]), Ok(Status::Discard));
    assert_eq!(inst.set_real(&[tmin, tmax], &[50.0, 60.0]), Ok(Status::Ok));
    assert_eq!(
        inst.set_real(&[tmin], &[60.0]),
        Ok(Status::Ok),
        "equal limits are consistent"
    );
    // m_hat projection bounds.
    assert_eq!(set1(&mut inst, "m_hat_min", 2000.0), Ok(Status::Discard));
    assert_eq!(get1(&mut inst, "m_hat_min"), 0.05);
    // After initialization m_hat_start no longer constrains the bounds.
    assert_eq!(set1(&mut inst, "m_hat_max", 1.5), Ok(Status::Ok));
    // The thrust now respects the tuned limits: hover command 2*9.8 = 19.6 < 60 -> 60.
    inst.do_step(0.0, 0.01).unwrap();
    assert_eq!(get1(&mut inst, "thrust"), 60.0);
    let mut sat = [0];
    inst.get_boolean(&[vr::<Ctl>("saturated")], &mut sat)
        .unwrap();
    assert_eq!(sat, [1]);

    // Before initialization inconsistent values are accepted and refused at exitInitializationMode.
    let (mut inst, rec) = new_inst::<Ctl>(false);
    assert_eq!(inst.set_real(&[tmin, tmax], &[10.0, 5.0]), Ok(Status::Ok));
    inst.enter_initialization_mode().unwrap();
    assert_eq!(inst.exit_initialization_mode(), Err(Status::Error));
    let log = take(&rec);
    assert!(
        log[0]
            .2
            .starts_with("fmi2ExitInitializationMode: inconsistent parameters"),
        "{log:?}"
    );
    assert!(log[0].2.contains("thrust_min"));
    assert_eq!(inst.phase(), Phase::Error);
    let (mut inst, _) = new_inst::<Ctl>(false);
    set1(&mut inst, "m_hat_start", 0.01).unwrap();
    inst.enter_initialization_mode().unwrap();
    assert_eq!(inst.exit_initialization_mode(), Err(Status::Error));
}

#[test]
fn outputs_follow_the_inputs_in_initialization_mode() {
    let (mut inst, rec) = new_inst::<Ctl>(true);
    inst.enter_initialization_mode().unwrap();
    // All inputs 0: thrust = m_hat_start*g = 2*9.8.
    close(get1(&mut inst, "thrust"), 19.6);
    // z = -1: e = -1, e' = 0, s = 10*(-1) + 1.5*(-1) = -11.5, sat = -1, D = 0,
    // u1z = 9.8 + 7.5*sqrt(11.5) + 8*asinh(11.5).
    set1(&mut inst, "z", -1.0).unwrap();
    let u1z = 9.8 + 7.5 * f64::sqrt(11.5) + 8.0 * f64::asinh(11.5);
    close(get1(&mut inst, "thrust"), 2.0 * u1z);
    close(get1(&mut inst, "s"), -11.5);
    assert_eq!(get1(&mut inst, "e"), -1.0);
    set1(&mut inst, "z", 0.0).unwrap();
    close(get1(&mut inst, "thrust"), 19.6);
    // Parameters too: m_hat_start = 3 -> m_hat = 3, thrust = 3*9.8.
    set1(&mut inst, "m_hat_start", 3.0).unwrap();
    assert_eq!(get1(&mut inst, "m_hat"), 3.0);
    close(get1(&mut inst, "thrust"), 3.0 * 9.8);
    // Inconsistent parameters: the outputs are not computed and the get warns.
    inst.set_real(
        &[vr::<Ctl>("thrust_min"), vr::<Ctl>("thrust_max")],
        &[10.0, 5.0],
    )
    .unwrap();
    take(&rec);
    let mut v = [0.0];
    assert_eq!(
        inst.get_real(&[vr::<Ctl>("thrust")], &mut v),
        Ok(Status::Warning)
    );
    close(v[0], 3.0 * 9.8);
    let log = take(&rec);
    assert!(
        log.iter()
            .any(|(s, c, _)| *s == Status::Warning && *c == Category::StatusWarning),
        "{log:?}"
    );
    inst.set_real(&[vr::<Ctl>("thrust_max")], &[1e6]).unwrap();
    // exitInitializationMode computes from the initial inputs; a later input change acts at the
    // first step (sample and hold), not before.
    assert_eq!(inst.exit_initialization_mode(), Ok(Status::Ok));
    close(get1(&mut inst, "thrust"), 29.4);
    set1(&mut inst, "z", -1.0).unwrap();
    close(get1(&mut inst, "thrust"), 29.4);
    inst.do_step(0.0, 0.001).unwrap();
    close(get1(&mut inst, "thrust"), 3.0 * u1z);

    // Probe: y follows u in initialization mode.
    let (mut inst, _) = new_inst::<Probe>(false);
    inst.enter_initialization_mode().unwrap();
    set1(&mut inst, "u", 4.0).unwrap();
    assert_eq!(get1(&mut inst, "y"), 4.0);
    set1(&mut inst, "u", -2.0).unwrap();
    assert_eq!(get1(&mut inst, "y"), -2.0);
}

#[test]
fn tilt_warning_raises_the_call_status_once() {
    let (mut inst, rec) = new_inst::<Ctl>(false);
    set1(&mut inst, "phi", 1.3).unwrap();
    inst.enter_initialization_mode().unwrap();
    assert_eq!(inst.exit_initialization_mode(), Ok(Status::Warning));
    assert!(
        take(&rec).is_empty(),
        "warnings are filtered with logging off"
    );
    assert_eq!(inst.do_step(0.0, 0.01), Ok(Status::Ok));
    assert_eq!(inst.do_step(0.01, 0.01), Ok(Status::Ok));
    let (mut inst, rec) = initialized::<Ctl>(true);
    set1(&mut inst, "theta", -1.4).unwrap();
    assert_eq!(inst.do_step(0.0, 0.01), Ok(Status::Warning));
    assert_eq!(inst.do_step(0.01, 0.01), Ok(Status::Ok));
    let log = take(&rec);
    assert_eq!(
        log.iter().filter(|(s, _, _)| *s == Status::Warning).count(),
        1,
        "{log:?}"
    );
}

// ----- stepping ------------------------------------------------------------------------------------

#[test]
fn do_step_argument_checks() {
    for h in [0.0, -0.1, f64::NAN, f64::INFINITY, -0.0] {
        let (mut inst, rec) = initialized::<Probe>(false);
        assert_eq!(inst.do_step(0.0, h), Err(Status::Error), "h = {h}");
        assert!(
            take(&rec)[0]
                .2
                .starts_with("fmi2DoStep: communicationStepSize")
        );
        assert_eq!(inst.phase(), Phase::Error);
        assert_eq!(inst.time(), 0.0);
    }
    // At t = 0 the tolerance is 1e-9*max(1, 0) = 1e-9.
    for tc in [1.5e-9, -1.5e-9, 1e-3, f64::NAN, f64::INFINITY] {
        let (mut inst, rec) = initialized::<Probe>(false);
        assert_eq!(inst.do_step(tc, 0.1), Err(Status::Error), "tc = {tc}");
        assert!(
            take(&rec)[0]
                .2
                .starts_with("fmi2DoStep: currentCommunicationPoint")
        );
        assert_eq!(inst.phase(), Phase::Error);
    }
    for tc in [0.5e-9, -0.5e-9] {
        let (mut inst, _) = initialized::<Probe>(false);
        assert_eq!(inst.do_step(tc, 0.1), Ok(Status::Ok), "tc = {tc}");
        // The master's time is taken as exact.
        assert_eq!(inst.time().to_bits(), (tc + 0.1).to_bits());
        let mut last = 0.0;
        inst.get_real_status(STATUS_KIND_LAST_SUCCESSFUL_TIME, &mut last)
            .unwrap();
        assert_eq!(last.to_bits(), (tc + 0.1).to_bits());
    }
    // At t = 1e6 the tolerance is 1e-9*1e6 = 1e-3.
    let (mut inst, _) = new_inst::<Probe>(false);
    inst.setup_experiment(1e6, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    assert_eq!(inst.do_step(1e6 + 5e-4, 1.0), Ok(Status::Ok));
    assert_eq!(inst.time(), (1e6 + 5e-4) + 1.0);
    assert_eq!(inst.do_step(inst.time() - 9e-4, 2.0), Ok(Status::Ok));
    let t = inst.time();
    assert_eq!(inst.do_step(t + 1.5e-3, 1.0), Err(Status::Error));
    // Variable steps are accepted.
    let (mut inst, _) = initialized::<Ctl>(false);
    let mut t = 0.0;
    for h in [1e-3, 0.0123, 2.5, 1e-7, 0.3] {
        assert_eq!(inst.do_step(t, h), Ok(Status::Ok));
        t += h;
        assert_eq!(inst.time(), t);
    }
}

#[test]
fn last_successful_time_terminated_flag_and_unsupported_status_kinds() {
    let (mut inst, rec) = new_inst::<Probe>(true);
    inst.setup_experiment(0.5, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let mut last = f64::NAN;
    assert_eq!(
        inst.get_real_status(STATUS_KIND_LAST_SUCCESSFUL_TIME, &mut last),
        Ok(Status::Ok)
    );
    assert_eq!(last, 0.5);
    let mut t = 0.5;
    for _ in 0..3 {
        inst.do_step(t, 0.1).unwrap();
        t += 0.1;
    }
    inst.get_real_status(STATUS_KIND_LAST_SUCCESSFUL_TIME, &mut last)
        .unwrap();
    assert_eq!(last.to_bits(), (0.5f64 + 0.1 + 0.1 + 0.1).to_bits());
    let mut term = true;
    assert_eq!(
        inst.get_boolean_status(STATUS_KIND_TERMINATED, &mut term),
        Ok(Status::Ok)
    );
    assert!(!term, "these models never ask to terminate");
    take(&rec);
    // Unsupported kinds: Discard with a message, value untouched, state unchanged.
    for kind in [
        STATUS_KIND_DO_STEP,
        STATUS_KIND_PENDING,
        STATUS_KIND_LAST_SUCCESSFUL_TIME,
        STATUS_KIND_TERMINATED,
        42,
        -1,
    ] {
        assert_eq!(inst.get_status(kind), Ok(Status::Discard), "kind {kind}");
        assert_eq!(
            inst.get_integer_status(kind),
            Ok(Status::Discard),
            "kind {kind}"
        );
        assert_eq!(
            inst.get_string_status(kind),
            Ok(Status::Discard),
            "kind {kind}"
        );
        if kind != STATUS_KIND_LAST_SUCCESSFUL_TIME {
            let mut v = 123.0;
            assert_eq!(
                inst.get_real_status(kind, &mut v),
                Ok(Status::Discard),
                "kind {kind}"
            );
            assert_eq!(v, 123.0);
        }
        if kind != STATUS_KIND_TERMINATED {
            let mut b = true;
            assert_eq!(
                inst.get_boolean_status(kind, &mut b),
                Ok(Status::Discard),
                "kind {kind}"
            );
            assert!(b);
        }
    }
    let log = take(&rec);
    assert_eq!(log.len(), 6 * 5 - 2);
    assert!(
        log.iter()
            .all(|(s, c, _)| *s == Status::Discard && *c == Category::StatusDiscard)
    );
    assert_eq!(inst.phase(), Phase::StepComplete);
    // Still answered after fmi2Terminate.
    inst.terminate().unwrap();
    let mut after = 0.0;
    assert_eq!(
        inst.get_real_status(STATUS_KIND_LAST_SUCCESSFUL_TIME, &mut after),
        Ok(Status::Ok)
    );
    assert_eq!(after, last);
    assert_eq!(
        inst.get_boolean_status(STATUS_KIND_TERMINATED, &mut term),
        Ok(Status::Ok)
    );
    assert!(!term);
}

// ----- FMU states --------------------------------------------------------------------------------

/// Drive the controller for `n` steps from step index `k0` with inputs that keep it inside the
/// boundary layer (so the estimators move); returns every output's bits after every step.
fn drive(inst: &mut Instance<Ctl>, k0: usize, n: usize) -> Vec<u64> {
    let names = ["z", "vz", "z_ref", "phi", "theta"];
    let vrs: Vec<u32> = names.iter().map(|s| vr::<Ctl>(s)).collect();
    let outs: Vec<u32> = ["thrust", "m_hat", "d_hat", "s", "e"]
        .iter()
        .map(|s| vr::<Ctl>(s))
        .collect();
    let mut rec = Vec::new();
    for k in k0..k0 + n {
        let x = k as f64;
        let values = [
            0.05 * f64::sin(0.031 * x),
            0.05 * f64::cos(0.029 * x),
            0.01,
            0.02 * f64::sin(0.1 * x),
            -0.01,
        ];
        inst.set_real(&vrs, &values).unwrap();
        let h = 1e-3 * (1.0 + (k % 3) as f64 * 0.5);
        let t = inst.time();
        inst.do_step(t, h).unwrap();
        let mut o = [0.0; 5];
        inst.get_real(&outs, &mut o).unwrap();
        rec.extend(o.iter().map(|v| v.to_bits()));
        rec.push(inst.time().to_bits());
        let mut sat = [0];
        inst.get_boolean(&[vr::<Ctl>("saturated")], &mut sat)
            .unwrap();
        rec.push(sat[0] as u64);
    }
    rec
}

#[test]
fn fmu_state_restores_bit_identically() {
    let (mut inst, _) = initialized::<Ctl>(false);
    drive(&mut inst, 0, 50);
    let snap = inst.get_fmu_state(None).unwrap().expect("a new snapshot");
    let first = drive(&mut inst, 50, 100);
    let end_state = snapshot::encode(&inst.get_fmu_state(None).unwrap().unwrap(), Vec::new());
    // The continuation really moves the estimators (else the comparison proves little).
    let m_hats: Vec<u64> = first.chunks(7).map(|c| c[1]).collect();
    assert!(m_hats.windows(2).filter(|w| w[0] != w[1]).count() > 50);

    assert_eq!(inst.set_fmu_state(&snap), Ok(Status::Ok));
    assert_eq!(inst.time().to_bits(), snap.time.to_bits());
    let second = drive(&mut inst, 50, 100);
    assert_eq!(first, second);
    assert_eq!(
        snapshot::encode(&inst.get_fmu_state(None).unwrap().unwrap(), Vec::new()),
        end_state
    );

    // Through the serialized form, and into a reused slot.
    let bytes = inst
        .serialize(Func::SerializeFMUstate, &snap, Vec::new())
        .unwrap();
    let back = inst.deserialize(&bytes).unwrap();
    assert_eq!(inst.set_fmu_state(&back), Ok(Status::Ok));
    let third = drive(&mut inst, 50, 100);
    assert_eq!(first, third);
    let mut slot = snap.clone();
    assert!(inst.get_fmu_state(Some(&mut slot)).unwrap().is_none());
    assert_eq!(snapshot::encode(&slot, Vec::new()), end_state);
    // Restoring also restores the state-machine phase.
    inst.terminate().unwrap();
    assert_eq!(inst.set_fmu_state(&snap), Ok(Status::Ok));
    assert_eq!(inst.phase(), Phase::StepComplete);
    assert_eq!(drive(&mut inst, 50, 100), first);
}

#[test]
fn snapshot_encode_decode_round_trip() {
    let (mut inst, _) = initialized::<Ctl>(false);
    drive(&mut inst, 0, 20);
    let snap = inst.get_fmu_state(None).unwrap().unwrap();
    let bytes = snapshot::encode(&snap, Vec::new());
    assert_eq!(&bytes[..8], b"HVLSTATE");
    assert_eq!(
        u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize,
        bytes.len()
    );
    let back = snapshot::decode::<Ctl>(&bytes).unwrap();
    assert_eq!(back.model, snap.model);
    assert_eq!(back.phase, snap.phase);
    assert_eq!(
        (back.outputs_stale, back.terminate_requested),
        (snap.outputs_stale, snap.terminate_requested)
    );
    assert_eq!(back.time.to_bits(), snap.time.to_bits());
    assert_eq!(
        back.last_successful_time.to_bits(),
        snap.last_successful_time.to_bits()
    );
    assert_eq!(back.start_time.to_bits(), snap.start_time.to_bits());
    assert_eq!(snapshot::encode(&back, Vec::new()), bytes);
    // The buffer is reused.
    let mut reused = vec![7u8; 3];
    reused = snapshot::encode(&snap, reused);
    assert_eq!(reused, bytes);
    // Every phase and flag survives.
    for phase in Phase::ALL {
        for (stale, term) in [(false, false), (true, false), (false, true), (true, true)] {
            let s = Snapshot {
                phase,
                outputs_stale: stale,
                terminate_requested: term,
                ..snap.clone()
            };
            let b = snapshot::decode::<Ctl>(&snapshot::encode(&s, Vec::new())).unwrap();
            assert_eq!(
                (b.phase, b.outputs_stale, b.terminate_requested),
                (phase, stale, term)
            );
        }
    }
    // Probe: Strings (non-ASCII) and Integers.
    let (mut p, _) = new_inst::<Probe>(false);
    p.set_string(&[5], &[Ok("Δ probe ✓")]).unwrap();
    p.set_integer(&[2], &[-9]).unwrap();
    let ps = p.get_fmu_state(None).unwrap().unwrap();
    let pb = snapshot::encode(&ps, Vec::new());
    let pback = snapshot::decode::<Probe>(&pb).unwrap();
    assert_eq!(pback.model, ps.model);
    assert_eq!(pback.model.label, "Δ probe ✓");
}

fn controller_snapshot_bytes() -> Vec<u8> {
    let (mut inst, _) = initialized::<Ctl>(false);
    drive(&mut inst, 0, 10);
    snapshot::encode(&inst.get_fmu_state(None).unwrap().unwrap(), Vec::new())
}

/// Patch bytes and re-seal them with a valid length and checksum, so that only the patched
/// field can be the reason of a refusal.
fn reseal(mut bytes: Vec<u8>, patch: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    bytes.truncate(bytes.len() - 4);
    patch(&mut bytes);
    let total = (bytes.len() + 4) as u32;
    bytes[12..16].copy_from_slice(&total.to_le_bytes());
    let crc = crc32fast::hash(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    bytes
}

#[test]
fn snapshot_refuses_every_truncation_and_extension() {
    let bytes = controller_snapshot_bytes();
    for n in 0..bytes.len() {
        assert!(
            snapshot::decode::<Ctl>(&bytes[..n]).is_err(),
            "truncated to {n} bytes"
        );
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(snapshot::decode::<Ctl>(&longer).is_err());
    // Resealed with a trailing byte inside the body: refused for the unexpected byte.
    let resealed = reseal(bytes.clone(), |b| b.push(0));
    let why = snapshot::decode::<Ctl>(&resealed).err().expect("refused");
    assert!(why.contains("unexpected"), "{why}");
    // Resealed short body (last hidden byte removed): refused.
    let short = reseal(bytes.clone(), |b| {
        b.pop();
    });
    assert!(snapshot::decode::<Ctl>(&short).is_err());
    // The untouched bytes still decode, resealing itself is harmless.
    assert!(snapshot::decode::<Ctl>(&reseal(bytes.clone(), |_| {})).is_ok());
}

#[test]
fn snapshot_refuses_every_single_bit_flip() {
    let bytes = controller_snapshot_bytes();
    assert!(snapshot::decode::<Ctl>(&bytes).is_ok());
    let mut flipped = bytes.clone();
    for bit in 0..bytes.len() * 8 {
        flipped[bit / 8] ^= 1 << (bit % 8);
        assert!(
            snapshot::decode::<Ctl>(&flipped).is_err(),
            "bit {bit} flipped was accepted"
        );
        flipped[bit / 8] ^= 1 << (bit % 8);
    }
    assert_eq!(flipped, bytes);
}

#[test]
fn snapshot_refuses_foreign_and_other_versions() {
    // A Probe state is not a controller state, and vice versa.
    let (mut p, _) = initialized::<Probe>(false);
    let probe_bytes = snapshot::encode(&p.get_fmu_state(None).unwrap().unwrap(), Vec::new());
    let why = snapshot::decode::<Ctl>(&probe_bytes)
        .err()
        .expect("refused");
    assert!(
        why.contains("another model") && why.contains(Probe::INFO.guid),
        "{why}"
    );
    let ctl_bytes = controller_snapshot_bytes();
    assert!(snapshot::decode::<Probe>(&ctl_bytes).is_err());
    // Other format versions, with a valid checksum.
    for version in [0u16, 2, 0xffff] {
        let b = reseal(ctl_bytes.clone(), |b| {
            b[8..10].copy_from_slice(&version.to_le_bytes())
        });
        let why = snapshot::decode::<Ctl>(&b).err().expect("refused");
        assert!(why.contains("version"), "{why}");
    }
    // Bad magic with a valid checksum.
    let b = reseal(ctl_bytes.clone(), |b| b[0] = b'X');
    assert!(snapshot::decode::<Ctl>(&b).is_err());
    // Invalid phase byte, invalid enumeration code, invalid boolean byte, each with a valid checksum.
    let guid_len = Ctl::INFO.guid.len();
    let phase_at = 16 + 4 + guid_len;
    let b = reseal(ctl_bytes.clone(), |b| b[phase_at] = 42);
    assert!(
        snapshot::decode::<Ctl>(&b)
            .err()
            .expect("refused")
            .contains("phase")
    );
    // Offsets of the variables: after phase, flags and three times.
    let mut at = phase_at + 2 + 24;
    let mut law_at = None;
    let mut sat_at = None;
    for v in Ctl::variables() {
        match v.name {
            "law" => law_at = Some(at),
            "saturated" => sat_at = Some(at),
            _ => {}
        }
        at += match v.kind {
            Kind::Real { .. } => 8,
            Kind::Integer { .. } | Kind::Enumeration { .. } => 4,
            Kind::Boolean { .. } => 1,
            Kind::String { .. } => unreachable!(),
        };
    }
    let law_at = law_at.unwrap();
    assert_eq!(
        i32::from_le_bytes(ctl_bytes[law_at..law_at + 4].try_into().unwrap()),
        1,
        "offset check"
    );
    let b = reseal(ctl_bytes.clone(), |b| {
        b[law_at..law_at + 4].copy_from_slice(&7i32.to_le_bytes())
    });
    assert!(
        snapshot::decode::<Ctl>(&b)
            .err()
            .expect("refused")
            .contains("law")
    );
    let b = reseal(ctl_bytes.clone(), |b| {
        b[law_at..law_at + 4].copy_from_slice(&2i32.to_le_bytes())
    });
    assert_eq!(
        snapshot::decode::<Ctl>(&b).unwrap().model.codes.law,
        2,
        "a valid code is accepted"
    );
    let sat_at = sat_at.unwrap();
    let b = reseal(ctl_bytes.clone(), |b| b[sat_at] = 2);
    assert!(snapshot::decode::<Ctl>(&b).is_err());

    // Through the instance: refused with fmi2Error and a message; the state is then error.
    let (mut inst, rec) = initialized::<Ctl>(false);
    assert!(matches!(inst.deserialize(&probe_bytes), Err(Status::Error)));
    let log = take(&rec);
    assert!(
        log[0].2.starts_with("fmi2DeSerializeFMUstate: refused: "),
        "{log:?}"
    );
    assert_eq!(inst.phase(), Phase::Error);
    assert!(matches!(
        inst.deserialize(&ctl_bytes[..ctl_bytes.len() - 1]),
        Err(Status::Error)
    ));
    // A good state restores from error.
    let good = inst.deserialize(&ctl_bytes).unwrap();
    assert_eq!(inst.set_fmu_state(&good), Ok(Status::Ok));
    assert_eq!(inst.phase(), Phase::StepComplete);
}

// ----- logging -------------------------------------------------------------------------------------

#[test]
fn set_debug_logging_categories() {
    let (mut inst, rec) = new_inst::<Ctl>(false);
    inst.enter_initialization_mode().unwrap();
    assert!(take(&rec).is_empty(), "events are off with logging off");
    let snap = inst.get_fmu_state(None).unwrap().unwrap();

    // An unknown name: Error, and nothing is changed (not even the valid name before it).
    assert_eq!(
        inst.set_debug_logging(true, &[b"logEvents", b"logNothing"]),
        Err(Status::Error)
    );
    assert_eq!(
        take(&rec),
        vec![(
            Status::Error,
            Category::StatusError,
            "fmi2SetDebugLogging: unknown log category \"logNothing\"".to_string()
        )]
    );
    assert_eq!(inst.phase(), Phase::Error);
    inst.set_fmu_state(&snap).unwrap(); // logs an event if logEvents were on
    assert!(take(&rec).is_empty(), "logEvents must still be off");
    assert_eq!(inst.phase(), Phase::InitializationMode);

    // One category on.
    assert_eq!(
        inst.set_debug_logging(true, &[b"logEvents"]),
        Ok(Status::Ok)
    );
    inst.set_fmu_state(&snap).unwrap();
    let log = take(&rec);
    assert_eq!(log.len(), 1);
    assert_eq!((log[0].0, log[0].1), (Status::Ok, Category::Events));
    assert_eq!(set1(&mut inst, "z", f64::NAN), Ok(Status::Discard));
    assert!(take(&rec).is_empty(), "logStatusDiscard is still off");

    // nCategories = 0: every category.
    assert_eq!(inst.set_debug_logging(true, &[]), Ok(Status::Ok));
    assert_eq!(set1(&mut inst, "z", f64::NAN), Ok(Status::Discard));
    set1(&mut inst, "phi", 1.4).unwrap();
    get1(&mut inst, "thrust"); // initializes in initialization mode: tilt warning
    inst.set_fmu_state(&snap).unwrap();
    let log = take(&rec);
    for cat in [
        Category::StatusDiscard,
        Category::StatusWarning,
        Category::Events,
    ] {
        assert!(
            log.iter().any(|(_, c, _)| *c == cat),
            "{cat:?} missing from {log:?}"
        );
    }
    // One category off again (logAll, which nCategories = 0 switched on too, lets everything pass,
    // so it goes off as well).
    assert_eq!(
        inst.set_debug_logging(false, &[b"logAll", b"logStatusDiscard"]),
        Ok(Status::Ok)
    );
    assert_eq!(set1(&mut inst, "z", f64::NAN), Ok(Status::Discard));
    inst.set_fmu_state(&snap).unwrap();
    let log = take(&rec);
    assert_eq!(log.len(), 1, "{log:?}");
    assert_eq!(log[0].1, Category::Events);

    // nCategories = 0 with off: everything off, but Error messages still pass.
    assert_eq!(inst.set_debug_logging(false, &[]), Ok(Status::Ok));
    assert_eq!(set1(&mut inst, "z", f64::NAN), Ok(Status::Discard));
    inst.set_fmu_state(&snap).unwrap();
    assert!(take(&rec).is_empty());
    assert_eq!(inst.do_step(0.0, 0.1), Err(Status::Error));
    let log = take(&rec);
    assert_eq!(
        log,
        vec![(
            Status::Error,
            Category::StatusError,
            "fmi2DoStep: illegal call in state initializationMode".to_string()
        )]
    );

    // logAll opens every category.
    inst.set_fmu_state(&snap).unwrap();
    assert_eq!(inst.set_debug_logging(true, &[b"logAll"]), Ok(Status::Ok));
    assert_eq!(set1(&mut inst, "z", f64::NAN), Ok(Status::Discard));
    let log = take(&rec);
    assert_eq!(log.len(), 1);
    assert_eq!(log[0].1, Category::StatusDiscard);
}

#[test]
fn a_step_ending_past_the_largest_finite_time_is_refused() {
    let (mut inst, rec) = initialized::<Probe>(false);
    // 1e308 + 1e308 overflows to inf: the instance would be stuck at t = inf.
    assert_eq!(inst.do_step(0.0, 1e308), Ok(Status::Ok));
    assert_eq!(inst.do_step(1e308, 1e308), Err(Status::Error));
    assert!(
        take(&rec)[0]
            .2
            .contains("ends past the largest finite time")
    );
    assert_eq!(inst.time(), 1e308);
}
