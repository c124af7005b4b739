//! Checks that a built binary exports exactly the functions of its FMI version, nothing more
//! or less.

use crate::fmus::Fmi;
use object::{Object, ObjectSymbol};

/// The 34 functions of the FMI 2.0 common and Co-Simulation API: the layer's own list, the
/// one that generates the exports.
pub use hoverload::fmi2::CS_FUNCTION_NAMES as FMI2_CS_FUNCTIONS;

/// The 44 functions of an FMI 2.0 binary with Model Exchange beside Co-Simulation (the 34 and
/// the 10 of Model Exchange).
pub use hoverload::fmi2::FUNCTION_NAMES as FMI2_ME_CS_FUNCTIONS;

/// The 75 functions `fmi3Functions.h` (FMI 3.0.2) declares: the layer's own list, the one
/// that generates the exports (checked against a transcription of the header below).
pub use hoverload::fmi3::FUNCTION_NAMES as FMI3_FUNCTIONS;

/// The functions a binary of FMI version `fmi` must export; `model_exchange`: the FMU offers
/// Model Exchange too (FMI 2.0 then exports its 10 functions; an FMI 3.0 binary exports the
/// whole header either way).
pub fn functions(fmi: Fmi, model_exchange: bool) -> &'static [&'static str] {
    match (fmi, model_exchange) {
        (Fmi::V2, false) => FMI2_CS_FUNCTIONS,
        (Fmi::V2, true) => FMI2_ME_CS_FUNCTIONS,
        (Fmi::V3, _) => FMI3_FUNCTIONS,
    }
}

/// The names of the functions a shared library exports (defined dynamic symbols).
pub fn exported(binary: &[u8]) -> Result<Vec<String>, String> {
    let file = object::File::parse(binary).map_err(|e| format!("not an object file: {e}"))?;
    let mut names: Vec<String> = match file.format() {
        object::BinaryFormat::Elf => file
            .dynamic_symbols()
            .filter(|s| s.is_definition() && s.is_global())
            .filter_map(|s| s.name().ok().map(str::to_owned))
            .collect(),
        // Mach-O names carry C's leading underscore: _fmi2DoStep is fmi2DoStep.
        object::BinaryFormat::MachO => file
            .exports()
            .map_err(|e| format!("reading exports: {e}"))?
            .iter()
            .map(|e| String::from_utf8_lossy(e.name()))
            .map(|n| n.strip_prefix('_').unwrap_or(&n).to_owned())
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

/// What the Mach-O binaries export besides the standard's functions: zig's Mach-O linker (the
/// darwin platforms are cross-linked by cargo-zigbuild) does not apply the exported-symbols list
/// rustc gives it, so three symbols that stay global after LTO remain visible, and the linker
/// adds the image's own two. None is an FMI name, and macOS's two-level namespace binds every
/// importer's lookup of an fmi2/fmi3 function to this image, so they cannot clash with another
/// library's. Listed exactly (the Rust one by its unmangled path): anything else fails.
/// (Names as [`exported`] gives them, one leading underscore removed.)
pub const DARWIN_EXTRA_EXPORTS: &[&str] = &[
    "__dso_handle",
    "_mh_dylib_header",
    "rust_eh_personality",
    "std::panicking::EMPTY_PANIC",
];

/// Whether `name` is one of [`DARWIN_EXTRA_EXPORTS`] (a v0-mangled Rust symbol by its path).
pub fn is_darwin_extra_export(name: &str) -> bool {
    DARWIN_EXTRA_EXPORTS.contains(&name)
        || (name.starts_with("_RNv") && name.ends_with("_3std9panicking11EMPTY_PANIC"))
}

/// `Ok` when `binary` exports exactly the functions of FMI version `fmi` (with Model Exchange
/// when `model_exchange`).
pub fn check_exports(binary: &[u8], fmi: Fmi, model_exchange: bool) -> Result<(), String> {
    check_exports_besides(binary, fmi, model_exchange, |_| false)
}

/// `Ok` when `binary` exports exactly the functions of FMI version `fmi`, and beside them only
/// names `extra` accepts.
pub fn check_exports_besides(
    binary: &[u8],
    fmi: Fmi,
    model_exchange: bool,
    extra: impl Fn(&str) -> bool,
) -> Result<(), String> {
    let wanted = functions(fmi, model_exchange);
    let names: Vec<String> = exported(binary)?
        .into_iter()
        .filter(|n| !extra(n))
        .collect();
    let missing: Vec<&str> = wanted
        .iter()
        .copied()
        .filter(|f| !names.iter().any(|n| n == f))
        .collect();
    let extra: Vec<&String> = names
        .iter()
        .filter(|n| !wanted.contains(&n.as_str()))
        .collect();
    if missing.is_empty() && extra.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "exports differ from the {} API{}: missing {missing:?}, extra {extra:?}",
            fmi.name(),
            if model_exchange {
                " with Model Exchange"
            } else {
                ""
            }
        ))
    }
}

/// The transcription of `fmi3Functions.h` the C-ABI tests share (its sections there).
#[cfg(test)]
#[path = "../../tests/abi3_support/header.rs"]
mod fmi3_header;

#[cfg(test)]
mod tests {
    #[test]
    fn the_layers_fmi3_list_is_the_header() {
        assert_eq!(super::FMI3_FUNCTIONS, &super::fmi3_header::HEADER[..]);
    }

    /// An independent transcription of the Model Exchange part of `fmi2Functions.h` (FMI 2.0.5).
    const FMI2_ME: [&str; 10] = [
        "fmi2EnterEventMode",
        "fmi2NewDiscreteStates",
        "fmi2EnterContinuousTimeMode",
        "fmi2CompletedIntegratorStep",
        "fmi2SetTime",
        "fmi2SetContinuousStates",
        "fmi2GetDerivatives",
        "fmi2GetEventIndicators",
        "fmi2GetContinuousStates",
        "fmi2GetNominalsOfContinuousStates",
    ];

    #[test]
    fn the_fmi2_lists_are_the_header() {
        assert_eq!(super::FMI2_CS_FUNCTIONS.len(), 34);
        let mut me: Vec<&str> = super::FMI2_ME_CS_FUNCTIONS.to_vec();
        me.retain(|f| !super::FMI2_CS_FUNCTIONS.contains(f));
        assert_eq!(me, FMI2_ME);
        assert_eq!(super::functions(super::Fmi::V2, true).len(), 44);
    }
}
