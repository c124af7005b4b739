//! Issue 12 section 2: the controller tick of the AltitudeController FMU against the same SPEC law
//! (v3: behind the observer of SPEC 2.i, issue 16) hand-written in bare C
//! (`benches/c/bare_controller.c`: values in an array, no checks), both
//! loaded with dlopen in this one process and driven alike: fmi2SetReal(z, vz, z_ref) +
//! fmi2DoStep + fmi2GetReal(thrust, m_hat, d_hat, s), S2's replayed inputs. Target: FMU / C <= 1.5x.
//!
//! Beside them, the same FMU tick with the call guard's bias revoked (one call from another
//! thread first: every call then takes the guard's compare-exchange, as where `membarrier` is
//! not available): the ratio biased / revoked is what the biased guard saves (issue 20).
//!
//! Two figures, both kept in BENCHMARKS.md:
//! * isolated: replayed inputs, so nothing in tick k+1 depends on tick k and the CPU may overlap
//!   consecutive ticks (the C library's ticks do overlap);
//! * chained: each tick's z depends on the previous tick's thrust, as in a closed loop.
//!
//! The cases are interleaved round after round (the order reversed every other round), timed as
//! the thread's CPU time; the ratios are computed per round and their median is the figure.
//! Before timing, both libraries fly the same 25 s of S2 and their outputs are compared: the
//! comparison is only meaningful if they compute the same law.
//!
//! `cargo bench -p hoverload --bench vs_c` (after `cargo fmu test`, or `cargo build
//! --release -p altitude-controller-fmu -p probe-fmu`; the C library is compiled by the benchmark).
//! Environment: `HOVERLOAD_BENCH_ROUNDS` (default 41), `HOVERLOAD_BENCH_ITERS` (default 100000),
//! `HOVERLOAD_BENCH_BEFORE=/path/to/libAltitudeController.so` (an older build of the FMU, timed
//! beside this one: before/after in one process; `HOVERLOAD_BENCH_BEFORE_GUID` if its GUID is
//! not this one's), `HOVERLOAD_BENCH_ONLY` (run only the cases
//! whose name starts with it, untimed: for callgrind, see scripts/bench_instructions.sh).

mod common;

use common::bare_c::BareController;
use common::timing::*;
use common::*;
use hoverload::core::Model;
use hoverload::models::controller::AltitudeController;

/// Largest difference allowed between the FMU's and the C library's outputs over the check,
/// relative to the largest magnitude of that output over it. The two evaluate the same formulas
/// in nearly the same order with the same libm; what differs is rounding (the FMU's powers with
/// integer exponents by multiplication, its own asinh), amplified by the estimator's integration
/// over 25,000 steps.
const AGREEMENT: f64 = 1e-9;

/// Fly both libraries through the same S2 replay and return, per output (thrust, m_hat, d_hat,
/// s), the largest difference relative to the output's largest magnitude.
fn agreement(fmu: &'static abi_support::Fmu) -> [f64; 4] {
    let mut rust = AbiController::with_fmu(fmu, s2_inputs());
    let mut c = BareController::new(s2_inputs());
    let mut diff = [0.0f64; 4];
    let mut scale = [0.0f64; 4];
    for _ in 0..S2_STEPS {
        let (a, b) = (rust.tick(), c.ticks.tick());
        for i in 0..4 {
            diff[i] = diff[i].max((a[i] - b[i]).abs());
            scale[i] = scale[i].max(a[i].abs()).max(b[i].abs());
        }
    }
    std::array::from_fn(|i| diff[i] / scale[i].max(f64::MIN_POSITIVE))
}

struct Case {
    name: String,
    run: Box<dyn FnMut(u64)>,
    ns: Vec<f64>,
}

fn case(name: &str, run: impl FnMut(u64) + 'static) -> Case {
    Case {
        name: name.to_owned(),
        run: Box::new(run),
        ns: Vec::new(),
    }
}

fn isolated<T: 'static>(mut x: T, mut tick: impl FnMut(&mut T) + 'static) -> impl FnMut(u64) {
    move |n| {
        for _ in 0..n {
            tick(&mut x);
        }
    }
}

fn chained_run<T: 'static>(
    mut x: T,
    mut tick: impl FnMut(&mut T, &mut f64) + 'static,
) -> impl FnMut(u64) {
    let mut prev = 0.0;
    move |n| {
        for _ in 0..n {
            tick(&mut x, &mut prev);
        }
    }
}

const FMU_ISO: &str = "FMU tick, isolated";
const C_ISO: &str = "C tick, isolated";
const FMU_CH: &str = "FMU tick, chained";
const C_CH: &str = "C tick, chained";
const REV_ISO: &str = "FMU tick, guard revoked (CAS), isolated";
const REV_CH: &str = "FMU tick, guard revoked (CAS), chained";
const BEFORE_ISO: &str = "before: FMU tick, isolated";
const BEFORE_CH: &str = "before: FMU tick, chained";

fn main() {
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    if !filter.is_empty() && !filter.iter().any(|f| "vs_c".contains(f.as_str())) {
        return;
    }
    let rounds = env_or("HOVERLOAD_BENCH_ROUNDS", 41) as usize;
    let iters = env_or("HOVERLOAD_BENCH_ITERS", 100_000);
    let before: Option<&'static abi_support::Fmu> =
        std::env::var("HOVERLOAD_BENCH_BEFORE").ok().map(|path| {
            let fmu = abi_support::Fmu::load("AltitudeController (before)", &path, "-");
            &*Box::leak(Box::new(fmu))
        });
    let before_guid = std::env::var("HOVERLOAD_BENCH_BEFORE_GUID")
        .unwrap_or_else(|_| AltitudeController::INFO.guid.to_owned());
    let fmu = abi_support::controller();
    let profiling = std::env::var("HOVERLOAD_BENCH_ONLY").ok();

    if profiling.is_none() {
        let d = agreement(fmu);
        println!(
            "agreement FMU vs C over 25 s of S2 (max |difference| / max |value|): thrust {:.1e}, m_hat {:.1e}, d_hat {:.1e}, s {:.1e}",
            d[0], d[1], d[2], d[3]
        );
        // The C file implements SPEC v3's defaults (the observer of 2.i in front of the law, v2's
        // estimator: regressor `desired`, anti-windup). A build
        // of the FMU from before v2 has no `regressor` parameter and integrates m_hat with the
        // printed regressor: then only what does not depend on m_hat is compared.
        let v2 = AltitudeController::variables()
            .iter()
            .any(|v| v.name == "regressor");
        let compared: &[usize] = if v2 {
            &[0, 1, 2, 3]
        } else {
            println!(
                "(this FMU predates SPEC v2's estimator: thrust and m_hat are not compared, d_hat and s are)"
            );
            &[2, 3]
        };
        assert!(
            compared.iter().all(|&i| d[i] <= AGREEMENT),
            "the FMU and the C baseline do not compute the same law (tolerance {AGREEMENT:e}): the comparison would be meaningless"
        );
    }

    let mut cases = vec![
        case(
            FMU_ISO,
            isolated(AbiController::with_fmu(fmu, s2_inputs()), |x| {
                x.tick();
            }),
        ),
        case(
            C_ISO,
            isolated(BareController::new(s2_inputs()), |x| {
                x.ticks.tick();
            }),
        ),
        case(
            FMU_CH,
            chained_run(AbiController::with_fmu(fmu, s2_inputs()), |x, p| {
                x.tick_chained(p)
            }),
        ),
        case(
            C_CH,
            chained_run(BareController::new(s2_inputs()), |x, p| {
                x.ticks.tick_chained(p)
            }),
        ),
        // What the call guard's bias saves: the same library with the bias revoked (a call
        // from another thread first), every call through the compare-exchange (issue 20).
        case(
            REV_ISO,
            isolated(AbiController::revoked(fmu, s2_inputs()), |x| {
                x.tick();
            }),
        ),
        case(
            REV_CH,
            chained_run(AbiController::revoked(fmu, s2_inputs()), |x, p| {
                x.tick_chained(p)
            }),
        ),
        // Where the FMU's time goes: the law alone, and the FMI layer alone (Probe model).
        case(
            "plain Rust law::sample+advance, isolated",
            isolated(PlainLaw::new(s2_inputs()), |x| {
                x.tick();
            }),
        ),
        case(
            "plain Rust law, chained",
            chained_run(PlainLaw::new(s2_inputs()), |x, p| x.tick_chained(p)),
        ),
        case(
            "Probe FMU tick (the FMI layer alone)",
            isolated(AbiProbe::new(), |x| {
                x.tick();
            }),
        ),
    ];
    if let Some(b) = before {
        cases.push(case(
            BEFORE_ISO,
            isolated(
                AbiController::with_fmu_guid(b, &before_guid, s2_inputs()),
                |x| {
                    x.tick();
                },
            ),
        ));
        cases.push(case(
            BEFORE_CH,
            chained_run(
                AbiController::with_fmu_guid(b, &before_guid, s2_inputs()),
                |x, p| x.tick_chained(p),
            ),
        ));
    }

    if let Some(only) = profiling {
        for c in cases
            .iter_mut()
            .filter(|c| c.name.starts_with(only.as_str()))
        {
            (c.run)(iters);
        }
        return;
    }

    let clock = Clock::new();
    for c in cases.iter_mut() {
        (c.run)(iters / 10);
    }
    let n = cases.len();
    for round in 0..rounds {
        for j in 0..n {
            let c = &mut cases[if round % 2 == 0 { j } else { n - 1 - j }];
            let t0 = clock.now_ns();
            (c.run)(iters);
            c.ns.push((clock.now_ns() - t0) as f64 / iters as f64);
        }
    }

    println!();
    println!(
        "hoverload vs_c: {rounds} rounds x {iters} ticks per case, interleaved in one process, {}",
        clock.name()
    );
    println!("{:<44} {:>9} {:>9} {:>9}", "case", "median", "min", "max");
    for c in &cases {
        let (lo, hi) = min_max(&c.ns);
        println!(
            "{:<44} {:>6.1} ns {:>6.1} ns {:>6.1} ns",
            c.name,
            median(&c.ns),
            lo,
            hi
        );
    }
    let ns =
        |name: &str| -> Option<&Vec<f64>> { cases.iter().find(|c| c.name == name).map(|c| &c.ns) };
    println!();
    println!(
        "{:<48} {:>7} {:>7} {:>7}",
        "ratio (per round)", "median", "min", "max"
    );
    let mut verdicts = Vec::new();
    for (label, a, b, target) in [
        ("FMU / C, isolated", FMU_ISO, C_ISO, Some(1.5)),
        ("FMU / C, chained", FMU_CH, C_CH, Some(1.5)),
        (
            "FMU biased / guard revoked, isolated",
            FMU_ISO,
            REV_ISO,
            None,
        ),
        ("FMU biased / guard revoked, chained", FMU_CH, REV_CH, None),
        ("before FMU / C, isolated", BEFORE_ISO, C_ISO, None),
        ("before FMU / C, chained", BEFORE_CH, C_CH, None),
        ("FMU / before FMU, isolated", FMU_ISO, BEFORE_ISO, None),
        ("FMU / before FMU, chained", FMU_CH, BEFORE_CH, None),
    ] {
        let (Some(a), Some(b)) = (ns(a), ns(b)) else {
            continue;
        };
        let r: Vec<f64> = a.iter().zip(b).map(|(x, y)| x / y).collect();
        let m = median(&r);
        let (lo, hi) = min_max(&r);
        println!("{label:<48} {m:>6.2}x {lo:>6.2}x {hi:>6.2}x");
        if let Some(t) = target {
            let v = if m <= t { "met" } else { "MISSED" };
            verdicts.push(format!("RATIO {label}: {m:.2}x (target <= {t}x: {v})"));
        }
        if label.starts_with("FMU biased") {
            // Issue 20: the bias stays only if it saves at least 5 % of a tick.
            let saved = (1.0 - m) * 100.0;
            let ns = median(b) - median(a);
            let v = if saved >= 5.0 { "kept" } else { "UNDER 5 %" };
            verdicts.push(format!(
                "SAVED by the biased guard ({label}): {saved:.1} % of a revoked tick, {ns:.1} ns ({v})"
            ));
        }
    }
    println!();
    for v in verdicts {
        println!("{v}");
    }
}
