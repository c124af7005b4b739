//! Checks that a built binary exports exactly the FMI 2.0 functions, nothing more or less.

use object::{Object, ObjectSymbol};

/// The 34 functions of the FMI 2.0 common and Co-Simulation API.
pub const FMI2_CS_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The names of the functions a shared library exports (defined dynamic symbols).
pub fn exported(binary: &[u8]) -> Result<Vec<String>, String> {
    let file = object::File::parse(binary).map_err(|e| format!("not an object file: {e}"))?;
    let mut names: Vec<String> = match file.format() {
        object::BinaryFormat::Elf => file
            .dynamic_symbols()
            .filter(|s| s.is_definition() && s.is_global())
            .filter_map(|s| s.name().ok().map(str::to_owned))
            .collect(),
        _ => file
            .exports()
            .map_err(|e| format!("reading exports: {e}"))?
            .iter()
            .map(|e| String::from_utf8_lossy(e.name()).into_owned())
            .collect(),
    };
    names.sort();
    names.dedup();
    Ok(names)
}

/// `Ok` when `binary` exports exactly [`FMI2_CS_FUNCTIONS`].
pub fn check_exports(binary: &[u8]) -> Result<(), String> {
    let names = exported(binary)?;
    let missing: Vec<&str> = FMI2_CS_FUNCTIONS
        .iter()
        .copied()
        .filter(|f| !names.iter().any(|n| n == f))
        .collect();
    let extra: Vec<&String> = names
        .iter()
        .filter(|n| !FMI2_CS_FUNCTIONS.contains(&n.as_str()))
        .collect();
    if missing.is_empty() && extra.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "exports differ from the FMI 2.0 API: missing {missing:?}, extra {extra:?}"
        ))
    }
}
