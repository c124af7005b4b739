//! The parameter checks: ranges, consistency rules and enumeration codes, with the refusal
//! messages written out here (the FMU's words, `src/core/instance.rs`).
#[allow(unused_imports)]
use std::prelude::rust_2024::*;
#[allow(unused_imports)]
use std::{format, vec};

use crate::law::{Law, Params};
use crate::observer::Observer;
use crate::params::{self, Codes, REALS, Refusal, check, check_range, consistency, range};

#[test]
fn the_defaults_pass_and_every_real_is_listed_once() {
    assert_eq!(check(&Params::DEFAULT), Ok(()));
    assert_eq!(REALS.len(), 27);
    for (i, r) in REALS.iter().enumerate() {
        assert!(
            REALS[..i].iter().all(|o| o.name != r.name),
            "{} twice",
            r.name
        );
        // get and set reach the same field, and only it.
        let mut p = Params::DEFAULT;
        (r.set)(&mut p, 0.123);
        assert_eq!((r.get)(&p), 0.123, "{}", r.name);
        for o in REALS.iter().filter(|o| o.name != r.name) {
            assert_eq!(
                (o.get)(&p),
                (o.get)(&Params::DEFAULT),
                "{} moved {}",
                r.name,
                o.name
            );
        }
    }
    assert_eq!(
        params::real("sigma_vz").map(|r| r.range),
        Some(range::SIGMA)
    );
    assert!(params::real("thrust").is_none());
}

#[test]
fn range_messages_are_the_fmus() {
    let why = |x, r| format!("{}", check_range(x, r).unwrap_err());
    assert_eq!(why(-1.0, range::NON_NEGATIVE), "outside [0, inf]");
    assert_eq!(why(2.0, range::COS_TILT_MIN), "outside [0.001, 1]");
    assert_eq!(
        why(f64::NAN, range::SIGMA),
        "not a finite number (allowed: [0.000000001, 1000000000])"
    );
    assert_eq!(why(f64::INFINITY, range::ANY), "not a finite number");
    assert_eq!(check_range(0.0, range::NON_NEGATIVE), Ok(()));
    assert_eq!(check_range(1.0, range::COS_TILT_MIN), Ok(()));
    let p = Params {
        a0: -1.0,
        k1: -2.0,
        ..Params::DEFAULT
    };
    // The first real out of its range, in table order.
    assert_eq!(
        format!("{}", check(&p).unwrap_err()),
        "a0 = -1 refused: outside [0, inf]"
    );
}

#[test]
fn consistency_rules_and_their_messages() {
    let p = Params {
        thrust_min: 5.0,
        thrust_max: 1.0,
        m_hat_min: 3.0,
        m_hat_max: 2.0,
        ..Params::DEFAULT
    };
    assert_eq!(
        format!("{}", check(&p).unwrap_err()),
        "inconsistent parameters: thrust_min = 5 > thrust_max = 1; m_hat_min = 3 > m_hat_max = 2; \
         m_hat_start = 2 outside [m_hat_min, m_hat_max] = [3, 2]"
    );
    // m_hat_start matters only before initialization, and only to LR-SMC.
    let q = Params {
        m_hat_start: 5000.0,
        ..Params::DEFAULT
    };
    assert!(consistency(&q, false).is_err());
    assert_eq!(consistency(&q, true), Ok(()));
    let st = Params {
        law: Law::StSmc,
        ..q
    };
    assert_eq!(consistency(&st, false), Ok(()));
    // At the bounds: accepted.
    let at = Params {
        m_hat_start: 0.05,
        thrust_min: 7.0,
        thrust_max: 7.0,
        ..Params::DEFAULT
    };
    assert_eq!(check(&at), Ok(()));
}

#[test]
fn codes_decode_and_refuse_what_is_no_item() {
    let mut p = Params::DEFAULT;
    let codes = Codes {
        law: 2,
        observer: 2,
        ..Codes::DEFAULT
    };
    assert_eq!(codes.apply(&mut p), Ok(()));
    assert_eq!((p.law, p.observer), (Law::StSmc, Observer::Off));
    assert_eq!(Codes::of(&p), codes);
    let bad = Codes {
        adaptation: 4,
        ..Codes::DEFAULT
    };
    let why = bad.apply(&mut p).unwrap_err();
    assert!(matches!(
        why,
        Refusal::Code {
            name: "adaptation",
            code: 4,
            ..
        }
    ));
    assert_eq!(
        format!("{why}"),
        "adaptation = 4 refused: no item of Adaptation (allowed: boundary_layer=1, always=2, off=3)"
    );
    assert_eq!(Law::from_code(0), None);
    assert_eq!(Law::ITEMS[1], ("stsmc", 2, Law::ITEMS[1].2));
}
