//! Unit tests of the safe FMI 3.0 `Instance<M>` (no C ABI): transitions, `time`, the stop
//! time, the step report, refusals and FMU states of this layer.

use super::*;
use crate::core::{Category, LogSink, Model, Status};
use crate::fmi3::snapshot;
use crate::fmi3::state_machine::Phase;
use crate::models::controller::AltitudeController as Ctl;
use crate::models::probe::Probe;
use std::sync::{Arc, Mutex};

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

fn new<M: Model>() -> (Instance<M>, Records) {
    let rec: Records = Arc::default();
    (
        Instance::new("t".into(), Box::new(Recorder(rec.clone())), true),
        rec,
    )
}

fn vr<M: Model>(name: &str) -> u32 {
    M::variables()
        .iter()
        .position(|v| v.name == name)
        .expect("variable") as u32
}

fn stepping<M: Model>() -> (Instance<M>, Records) {
    let (mut i, rec) = new::<M>();
    i.enter_initialization_mode(0.0, None).unwrap();
    i.exit_initialization_mode().unwrap();
    (i, rec)
}

fn last(rec: &Records) -> String {
    rec.lock()
        .unwrap()
        .last()
        .map(|r| r.2.clone())
        .unwrap_or_default()
}

#[test]
fn the_life_cycle_moves_through_the_standard_states() {
    let (mut i, _) = new::<Probe>();
    assert_eq!(i.phase(), Phase::Instantiated);
    i.enter_initialization_mode(2.0, Some(3.0)).unwrap();
    assert_eq!(i.phase(), Phase::InitializationMode);
    i.exit_initialization_mode().unwrap();
    assert_eq!(i.phase(), Phase::StepMode);
    let (r, rep) = i.do_step(2.0, 0.5);
    assert_eq!(r, Ok(Status::Ok));
    assert_eq!(
        rep,
        StepReport {
            event_handling_needed: false,
            terminate_simulation: false,
            early_return: false,
            last_successful_time: 2.5
        }
    );
    i.terminate().unwrap();
    assert_eq!(i.phase(), Phase::Terminated);
    i.reset().unwrap();
    assert_eq!(i.phase(), Phase::Instantiated);
    assert_eq!(i.time(), 0.0);
}

#[test]
fn an_error_moves_to_terminated_where_getters_still_answer() {
    let (mut i, rec) = stepping::<Probe>();
    assert_eq!(i.set_float64(&[999], &[1.0]), Err(Status::Error));
    assert!(last(&rec).starts_with("fmi3SetFloat64: unknown value reference 999"));
    assert_eq!(i.phase(), Phase::Terminated);
    let mut y = [f64::NAN];
    assert_eq!(i.get_float64(&[vr::<Probe>("y")], &mut y), Ok(Status::Ok));
    assert_eq!(i.do_step(0.0, 0.1).0, Err(Status::Error));
    assert!(last(&rec).contains("illegal call in state Terminated"));
}

#[test]
fn time_is_read_as_float64_and_refused_elsewhere() {
    let (mut i, rec) = stepping::<Probe>();
    let t = crate::core::time_value_reference::<Probe>();
    i.do_step(0.0, 0.25).0.unwrap();
    let mut v = [0.0; 2];
    i.get_float64(&[t, vr::<Probe>("u")], &mut v).unwrap();
    assert_eq!(v[0], 0.25);
    assert_eq!(i.set_float64(&[t], &[1.0]), Err(Status::Error));
    assert!(
        last(&rec).contains("(time) is the independent variable"),
        "{}",
        last(&rec)
    );
    let (mut j, rec) = stepping::<Probe>();
    assert_eq!(j.get_int32(&[t], &mut [0]), Err(Status::Error));
    assert!(
        last(&rec).contains("(time) is of type Float64, not Int32"),
        "{}",
        last(&rec)
    );
}

#[test]
fn enumerations_are_int64_and_out_of_range_codes_are_refused() {
    let (mut i, rec) = new::<Ctl>();
    let law = vr::<Ctl>("law");
    assert_eq!(i.set_int64(&[law], &[2]), Ok(Status::Ok));
    let mut v = [0i64];
    i.enter_initialization_mode(0.0, None).unwrap();
    i.get_int64(&[law], &mut v).unwrap();
    assert_eq!(v[0], 2);
    let r = i.set_int64(&[law], &[1 << 40]);
    assert_ne!(r, Ok(Status::Ok), "{}", last(&rec));
    assert!(last(&rec).contains("no item of Law"), "{}", last(&rec));
    assert_eq!(i.get_int32(&[law], &mut [0]), Err(Status::Error));
    assert!(last(&rec).contains("is of type Enumeration (Int64), not Int32"));
}

#[test]
fn a_step_past_the_stop_time_is_refused() {
    let (mut i, rec) = new::<Probe>();
    i.enter_initialization_mode(0.0, Some(1.0)).unwrap();
    i.exit_initialization_mode().unwrap();
    assert_eq!(i.do_step(0.0, 1.0).0, Ok(Status::Ok));
    let (r, rep) = i.do_step(1.0, 0.1);
    assert_eq!(r, Err(Status::Error));
    assert!(last(&rec).contains("past stopTime 1"));
    assert_eq!(rep.last_successful_time, 1.0);
}

#[test]
fn unsupported_functions_name_the_missing_capability() {
    let (mut i, rec) = stepping::<Probe>();
    assert_eq!(i.unsupported(Func::EnterEventMode), Err(Status::Error));
    assert!(last(&rec).contains("hasEventMode is false"));
    assert_eq!(i.phase(), Phase::Terminated);
}

#[test]
fn fmu_states_round_trip_and_refuse_fmi2_bytes() {
    let (mut i, _) = stepping::<Ctl>();
    i.set_float64(&[vr::<Ctl>("z_ref")], &[1.0]).unwrap();
    i.do_step(0.0, 0.01).0.unwrap();
    let snap = i.get_fmu_state(None).unwrap().unwrap();
    let bytes = snapshot::encode(&snap, Vec::new());
    i.do_step(0.01, 0.01).0.unwrap();
    let mut after = [0.0];
    i.get_float64(&[vr::<Ctl>("thrust")], &mut after).unwrap();
    let back = i.deserialize(&bytes).unwrap();
    i.set_fmu_state(&back).unwrap();
    assert_eq!(i.time(), 0.01);
    i.do_step(0.01, 0.01).0.unwrap();
    let mut again = [0.0];
    i.get_float64(&[vr::<Ctl>("thrust")], &mut again).unwrap();
    assert_eq!(after[0].to_bits(), again[0].to_bits());
    // The same model's FMI 2.0 state is refused: another layer's phases.
    let fmi2_snap = crate::core::Snapshot {
        phase: crate::fmi2::Phase::StepComplete,
        outputs_stale: false,
        terminate_requested: false,
        model_exchange: false,
        time: 0.0,
        last_successful_time: 0.0,
        start_time: 0.0,
        model: Ctl::with_start_values(),
    };
    let fmi2_bytes = crate::fmi2::snapshot::encode(&fmi2_snap, Vec::new());
    assert_eq!(i.deserialize(&fmi2_bytes).err(), Some(Status::Error));
}
