//! The SI units the models use, with their base-unit exponents for `<UnitDefinitions>`.
//! A unit a table uses that is missing here fails the build (and the drift test).

/// Exponents of kg, m, s, rad; `None`: not expressible with integer exponents (the unit is
/// declared by name only, which FMI 2.0 allows).
pub type Exponents = Option<[i32; 4]>;

pub const UNITS: &[(&str, Exponents)] = &[
    ("1", Some([0, 0, 0, 0])),
    ("m", Some([0, 1, 0, 0])),
    ("m/s", Some([0, 1, -1, 0])),
    ("m/s2", Some([0, 1, -2, 0])),
    ("m/s3", Some([0, 1, -3, 0])),
    ("1/s", Some([0, 0, -1, 0])),
    ("s", Some([0, 0, 1, 0])),
    ("kg", Some([1, 0, 0, 0])),
    ("N", Some([1, 1, -2, 0])),
    ("N.m", Some([1, 2, -2, 0])),
    ("N.s/m", Some([1, 0, -1, 0])),
    ("N.m.s", Some([1, 2, -1, 0])),
    ("kg.s/m2", Some([1, -2, 1, 0])),
    ("kg.m2", Some([1, 2, 0, 0])),
    ("rad", Some([0, 0, 0, 1])),
    ("rad/s", Some([0, 0, -1, 1])),
    ("rad/s2", Some([0, 0, -2, 1])),
    ("N/s", Some([1, 1, -3, 0])),
    ("m0.5/s1.5", None),
    ("m/s1.5", None),
    ("m/s2.5", None),
];

pub fn lookup(name: &str) -> Option<Exponents> {
    UNITS.iter().find(|(n, _)| *n == name).map(|(_, e)| *e)
}
