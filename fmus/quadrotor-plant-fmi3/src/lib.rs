//! The QuadrotorPlant FMU binary (FMI 3.0): the FMI 3.0 functions (Co-Simulation and Model Exchange) for the plant model.
//! Its file is `lib<id>_fmi3.so` / `<id>_fmi3.dll`, so that it builds beside the FMI 2.0 one in the same
//! target directory; `cargo fmu build` packages it as `binaries/<platform>/<id>.so|.dll` (fmus.rs: lib_name).
#![allow(non_snake_case)]
hoverload::export_fmi3!(hoverload::models::plant::QuadrotorPlant, ModelExchange);
