//! The FMUs this workspace ships: which model, which cargo package builds its binary, and its
//! documentation prose. Adding a model means adding a row here.

use crate::{description, docs};
use hoverload::fmi2::Model;
use hoverload::models::controller::AltitudeController;
use hoverload::models::plant::QuadrotorPlant;

pub struct FmuSpec {
    /// modelIdentifier: archive name, binary name, committed XML name.
    pub id: &'static str,
    /// The cargo package whose cdylib is the binary.
    pub package: &'static str,
    pub model_description: fn() -> String,
    pub index_html: fn() -> String,
    /// The README's generated variable table.
    pub markdown_table: fn() -> String,
}

/// Every shipped FMU.
pub fn all() -> Vec<FmuSpec> {
    vec![
        FmuSpec {
            id: AltitudeController::INFO.model_identifier,
            package: "altitude-controller-fmu",
            model_description: description::model_description::<AltitudeController>,
            index_html: || {
                docs::index_html::<AltitudeController>(include_str!(
                    "../docs/AltitudeController.html"
                ))
            },
            markdown_table: docs::markdown_table::<AltitudeController>,
        },
        FmuSpec {
            id: QuadrotorPlant::INFO.model_identifier,
            package: "quadrotor-plant-fmu",
            model_description: description::model_description::<QuadrotorPlant>,
            index_html: || {
                docs::index_html::<QuadrotorPlant>(include_str!("../docs/QuadrotorPlant.html"))
            },
            markdown_table: docs::markdown_table::<QuadrotorPlant>,
        },
    ]
}
