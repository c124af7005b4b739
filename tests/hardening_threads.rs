//! 64 closed loops (controller + plant, through the C ABI) flown on 8 threads at once give the
//! same bits as the same 64 loops flown one after another.
//!
//! Each loop is SPEC scenario S2 (exact hover at 5 m, +1 kg at 20 s, -0.5 kg at 40 s), shortened
//! to 30 s of simulated time (so the second event is not reached) to keep the runtime down,
//! with its own parameters (controller k1 and the plant's first payload delta vary with the
//! loop index), so that any leak of state between
//! instances (a `static` in the FMU, a shared buffer, a logger mix-up) changes some trajectory.
//! Each thread keeps its 8 loops alive together and steps them round-robin.
//!
//! Both libraries are loaded once per process (`OnceLock` in abi_support): all 128 instances
//! live in the same two loaded copies of the FMU code, as in an importer that instantiates an
//! FMU many times.
//!
//! Build the libraries first:
//! `cargo build --release -p altitude-controller-fmu -p probe-fmu -p quadrotor-plant-fmu`.

mod abi_support;

use abi_support::closed_loop::{REC, Record, Scenario, cvr, pvr};
use abi_support::*;
use hoverload::core::Model;
use hoverload::models::controller::AltitudeController;
use hoverload::models::plant::QuadrotorPlant;

const LOOPS: usize = 64;
const THREADS: usize = 8;
const SECONDS: f64 = 30.0;

fn scenario(i: usize) -> Scenario {
    let mut s = Scenario::s2(SECONDS);
    s.ctrl_reals.push((cvr::K1, 5.0 + 0.1 * i as f64));
    s.plant_reals.retain(|(vr, _)| *vr != pvr::LOAD_DELTA_1);
    s.plant_reals
        .push((pvr::LOAD_DELTA_1, 1.0 + 0.01 * i as f64));
    s
}

/// One loop's instances, named after the loop.
struct Pair {
    i: usize,
    ctrl: Instance,
    plant: Instance,
    sc: Scenario,
    hash: Fnv,
    last: Record,
}

fn pair(i: usize) -> Pair {
    Pair {
        i,
        ctrl: controller().instantiate(&format!("ctrl{i}"), AltitudeController::INFO.guid),
        plant: plant().instantiate(&format!("plant{i}"), QuadrotorPlant::INFO.guid),
        sc: scenario(i),
        hash: Fnv::default(),
        last: [0; REC],
    }
}

impl Pair {
    fn step(&mut self, k: usize) {
        let r = self.sc.step(&self.ctrl, &self.plant, k);
        for w in r {
            self.hash.word(w);
        }
        self.last = r;
    }

    /// Every log line of each instance carries that instance's name.
    fn check_logs(&self) {
        for (inst, name) in [
            (&self.ctrl, format!("ctrl{}", self.i)),
            (&self.plant, format!("plant{}", self.i)),
        ] {
            let log = inst.log();
            assert!(!log.is_empty());
            assert!(
                log.iter().all(|e| e.instance == name),
                "{name}: a message of another instance reached this logger:\n{}",
                inst.log_dump()
            );
        }
        let events = self
            .plant
            .log()
            .iter()
            .filter(|e| e.message.starts_with("payload event"))
            .count();
        assert_eq!(events, 1, "plant{}: payload events logged", self.i);
    }

    fn result(&self) -> (u64, Record) {
        (self.hash.0, self.last)
    }
}

#[test]
fn sixty_four_loops_on_eight_threads_are_bit_identical_to_sequential() {
    let steps = scenario(0).steps;
    let t0 = std::time::Instant::now();
    // One after another.
    let sequential: Vec<(u64, Record)> = (0..LOOPS)
        .map(|i| {
            let mut p = pair(i);
            p.sc.init(&p.ctrl, &p.plant);
            for k in 0..steps {
                p.step(k);
            }
            p.check_logs();
            p.result()
        })
        .collect();
    let t_seq = t0.elapsed();

    // 8 threads, 8 loops each, stepped round-robin.
    let t0 = std::time::Instant::now();
    let mut parallel: Vec<(usize, (u64, Record))> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..THREADS)
            .map(|t| {
                s.spawn(move || {
                    let mut pairs: Vec<Pair> = (t..LOOPS).step_by(THREADS).map(pair).collect();
                    for p in &pairs {
                        p.sc.init(&p.ctrl, &p.plant);
                    }
                    for k in 0..steps {
                        for p in &mut pairs {
                            p.step(k);
                        }
                    }
                    pairs
                        .iter()
                        .map(|p| {
                            p.check_logs();
                            (p.i, p.result())
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a loop thread panicked"))
            .collect()
    });
    let t_par = t0.elapsed();
    parallel.sort_by_key(|(i, _)| *i);
    assert_eq!(parallel.len(), LOOPS);
    for (i, got) in parallel {
        let want = sequential[i];
        assert_eq!(
            got.0,
            want.0,
            "loop {i}: the threaded trajectory differs from the sequential one\n  last \
             threaded   {:?}\n  last sequential {:?}",
            got.1.map(f64::from_bits),
            want.1.map(f64::from_bits)
        );
        assert_eq!(got.1, want.1, "loop {i}: last record");
    }
    // The loops really differ (k1 and the load vary), so mixing them up would show.
    let mut hashes: Vec<u64> = sequential.iter().map(|r| r.0).collect();
    hashes.sort_unstable();
    hashes.dedup();
    assert_eq!(hashes.len(), LOOPS, "two loops flew identical trajectories");
    // And they fly: back at 5 m 10 s after the event, carrying 2.0 + 1.0 + 0.01 i kg.
    for (i, (_, last)) in sequential.iter().enumerate() {
        let z = f64::from_bits(last[7]);
        let mass = f64::from_bits(last[10]);
        assert!((z - 5.0).abs() < 0.05, "loop {i}: z = {z} at the end");
        assert!(
            (mass - (3.0 + 0.01 * i as f64)).abs() < 1e-12,
            "loop {i}: mass {mass}"
        );
    }
    eprintln!("{LOOPS} loops x {steps} steps: sequential {t_seq:?}, {THREADS} threads {t_par:?}");
}

/// Concurrent calls on one instance are refused with fmi2Error by the FMU's call guard, never
/// raced: one thread steps a plant instance (retrying a step the guard refused) while three
/// others hammer it with fmi2GetReal. Every call returns fmi2OK or fmi2Error with the guard's
/// reason, a refusal leaves the instance's state alone, and at the end the plant's trajectory
/// is bit-identical to the same steps taken without interference.
#[test]
fn concurrent_calls_on_one_instance_are_refused_not_raced() {
    const STEPS: usize = 2000;
    let setup = |name: &str| {
        let p = plant().instantiate(name, QuadrotorPlant::INFO.guid);
        assert_eq!(p.setup_experiment(0.0, None), OK);
        assert_eq!(p.enter_init(), OK);
        assert_eq!(p.set_real(&[pvr::THRUST, pvr::TAU_X], &[25.0, 0.01]), OK);
        assert_eq!(p.exit_init(), OK);
        p
    };
    let quiet = setup("quiet");
    for k in 0..STEPS {
        assert_eq!(quiet.do_step(k as f64 * 0.01, 0.01), OK);
    }
    let want = quiet.reals(&pvr::OUTPUTS);

    let shared_plant = setup("shared");
    let shared = SharedInstance(&shared_plant);
    let done = std::sync::atomic::AtomicBool::new(false);
    let (step_refusals, read_refusals): (usize, usize) = std::thread::scope(|s| {
        let done = &done;
        let readers: Vec<_> = (0..3)
            .map(|_| {
                let sh = shared;
                s.spawn(move || {
                    let mut refused = 0;
                    let mut out = [0.0; 3];
                    while !done.load(std::sync::atomic::Ordering::Relaxed) {
                        match sh
                            .inst()
                            .get_real_into(&[pvr::Z, pvr::VZ, pvr::MASS], &mut out)
                        {
                            OK => assert!(out.iter().all(|v| v.is_finite())),
                            ERROR => refused += 1,
                            st => panic!("fmi2GetReal returned {st}"),
                        }
                    }
                    refused
                })
            })
            .collect();
        let sh = shared;
        let stepper = s.spawn(move || {
            let mut refused = 0;
            let mut k = 0;
            while k < STEPS {
                match sh.inst().do_step(k as f64 * 0.01, 0.01) {
                    OK => k += 1,
                    ERROR => refused += 1, // the guard: retry the same step
                    st => panic!("fmi2DoStep returned {st}"),
                }
            }
            done.store(true, std::sync::atomic::Ordering::Relaxed);
            refused
        });
        let steps = stepper.join().unwrap();
        let reads = readers.into_iter().map(|h| h.join().unwrap()).sum();
        (steps, reads)
    });
    let log = shared_plant.log();
    let guard_msgs = log
        .iter()
        .filter(|e| {
            e.status == ERROR
                && e.message
                    .contains("refused, another call on this instance is still running")
        })
        .count();
    let errors = log.iter().filter(|e| e.status == ERROR).count();
    assert_eq!(
        guard_msgs,
        step_refusals + read_refusals,
        "every refusal logs the guard's reason"
    );
    assert_eq!(
        errors,
        guard_msgs,
        "an error other than the guard's:
{}",
        shared_plant.log_dump()
    );
    // The refusals did not move the instance to error, and nothing was corrupted.
    let got = shared_plant.reals(&pvr::OUTPUTS);
    assert_eq!(
        got.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        want.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        "the trajectory under concurrent reads differs"
    );
    eprintln!(
        "guard refusals: {step_refusals} of the stepper's calls, {read_refusals} of the readers'"
    );
}

/// `&Instance` across threads for the test above (the FMU must guard the instance itself).
#[derive(Clone, Copy)]
struct SharedInstance<'a>(&'a Instance);

impl<'a> SharedInstance<'a> {
    /// Through a method, so that closures capture the wrapper and not the bare reference.
    fn inst(self) -> &'a Instance {
        self.0
    }
}
// SAFETY: the test deliberately makes concurrent calls on one instance; the FMU's per-instance
// call guard is what is under test. The recorder behind the logger is a Mutex.
unsafe impl Send for SharedInstance<'_> {}
unsafe impl Sync for SharedInstance<'_> {}
