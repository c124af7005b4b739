//! The QuadrotorPlant FMU binary: the FMI 2.0 functions (Co-Simulation and Model Exchange) for the plant model.
#![allow(non_snake_case)]
hoverload::export_fmi2!(hoverload::models::plant::QuadrotorPlant, ModelExchange);
