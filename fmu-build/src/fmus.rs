//! The FMUs this workspace ships: which model, which FMI version, which cargo package builds its
//! binary, and its documentation prose. Adding a model means adding a row to each list here.

use crate::{description, description3, docs};
use hoverload::core::Model;
use hoverload::models::controller::AltitudeController;
use hoverload::models::plant::QuadrotorPlant;

/// An FMI version the FMUs are shipped for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Fmi {
    V2,
    V3,
}

impl Fmi {
    pub const ALL: [Fmi; 2] = [Fmi::V2, Fmi::V3];

    /// "FMI 2.0" / "FMI 3.0".
    pub fn name(self) -> &'static str {
        match self {
            Fmi::V2 => "FMI 2.0",
            Fmi::V3 => "FMI 3.0",
        }
    }

    /// The sub-folder of `target/fmu/`, `target/fmu/stage/` and `modelDescription/` of this
    /// version: the FMI 2.0 files stay where they always were, FMI 3.0's are in `fmi3/`.
    pub fn subdir(self) -> &'static str {
        match self {
            Fmi::V2 => "",
            Fmi::V3 => "fmi3",
        }
    }
}

pub struct FmuSpec {
    /// modelIdentifier: archive name, binary name in the archive, committed XML name (the same
    /// in both versions; the built file's name is [`lib_name`]).
    pub id: &'static str,
    pub fmi: Fmi,
    /// The cargo package whose cdylib is the binary.
    pub package: &'static str,
    pub model_description: fn() -> String,
    pub index_html: fn() -> String,
    /// The README's generated variable table.
    pub markdown_table: fn() -> String,
    /// Model Exchange is offered beside Co-Simulation (`export_fmi2!(M, ModelExchange)`).
    pub model_exchange: bool,
}

/// The row of model `$model` as an FMU of version `$fmi`, built by cargo package `$package`,
/// with its prose page `fmu-build/docs/$doc`.
/// With `ModelExchange` the model is offered as Model Exchange too.
macro_rules! spec {
    ($model:ty, $fmi:expr, $package:literal, $doc:literal) => {
        FmuSpec {
            id: <$model>::INFO.model_identifier,
            fmi: $fmi,
            package: $package,
            model_description: match $fmi {
                Fmi::V2 => description::model_description::<$model>,
                Fmi::V3 => description3::model_description::<$model>,
            },
            index_html: || {
                docs::index_html::<$model>($fmi, include_str!(concat!("../docs/", $doc)))
            },
            markdown_table: docs::markdown_table::<$model>,
            model_exchange: false,
        }
    };
    ($model:ty, $fmi:expr, $package:literal, $doc:literal, ModelExchange) => {
        FmuSpec {
            model_description: match $fmi {
                Fmi::V2 => description::model_description_me::<$model>,
                Fmi::V3 => description3::model_description_me::<$model>,
            },
            model_exchange: true,
            ..spec!($model, $fmi, $package, $doc)
        }
    };
}

/// Every FMU of version `fmi`.
pub fn of(fmi: Fmi) -> Vec<FmuSpec> {
    match fmi {
        Fmi::V2 => vec![
            spec!(
                AltitudeController,
                Fmi::V2,
                "altitude-controller-fmu",
                "AltitudeController.html"
            ),
            spec!(
                QuadrotorPlant,
                Fmi::V2,
                "quadrotor-plant-fmu",
                "QuadrotorPlant.html",
                ModelExchange
            ),
        ],
        Fmi::V3 => vec![
            spec!(
                AltitudeController,
                Fmi::V3,
                "altitude-controller-fmu3",
                "AltitudeController.html"
            ),
            spec!(
                QuadrotorPlant,
                Fmi::V3,
                "quadrotor-plant-fmu3",
                "QuadrotorPlant.html",
                ModelExchange
            ),
        ],
    }
}

/// Every FMU of both versions: what `cargo fmu build` ships.
pub fn shipped() -> Vec<FmuSpec> {
    Fmi::ALL.into_iter().flat_map(of).collect()
}

/// The FMI 2.0 FMUs (the README's tables, the SSP and most tests are about these).
pub fn all() -> Vec<FmuSpec> {
    of(Fmi::V2)
}

/// The cargo lib name of model `id`'s cdylib of version `fmi`, i.e. the stem of the file cargo
/// writes: the model identifier for FMI 2.0, `<id>_fmi3` for FMI 3.0 (the `[lib] name` of
/// `fmus/*-fmi3/Cargo.toml`). Distinct names let both versions build in one target directory in
/// one cargo run; [`crate::assemble`] packages each as `binaries/<platform>/<id>.so|.dll`.
pub fn lib_name(fmi: Fmi, id: &str) -> String {
    match fmi {
        Fmi::V2 => id.to_owned(),
        Fmi::V3 => format!("{id}_fmi3"),
    }
}

/// The Probe test fixture's package (not shipped; `cargo fmu test` builds it beside the FMUs
/// because the C-ABI tests and the panic tests of each platform load it).
pub fn probe_package(fmi: Fmi) -> &'static str {
    match fmi {
        Fmi::V2 => "probe-fmu",
        Fmi::V3 => "probe-fmu3",
    }
}
