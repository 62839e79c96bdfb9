//! Python bindings of fuzzynav-core, built by maturin as the private module
//! `fuzzynav._fuzzynav` and re-exported by the `fuzzynav` package.
//!
//! One file per core module; `errors.rs` maps core errors onto the exception tree in one place;
//! `detach.rs` runs heavy calls without the GIL; `input.rs` reads arguments with errors naming
//! the argument.

mod boundary_trail;
mod bug;
mod controller_inputs;
mod detach;
mod errors;
mod fuzzy;
mod grid_map;
mod input;
mod localization;
mod nf1;
mod nomad200;
mod plan;
mod rng;
mod simulator;
mod vfh;
mod wall_following;
mod world;

use pyo3::prelude::*;

#[pymodule]
fn _fuzzynav(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<world::World>()?;
    m.add_class::<world::Obstacle>()?;
    m.add_class::<world::Contact>()?;
    m.add_class::<grid_map::GridMap>()?;
    m.add_class::<rng::Rng>()?;
    m.add_class::<nomad200::Nomad200>()?;
    m.add_class::<nomad200::Scan>()?;
    m.add_function(wrap_pyfunction!(nf1::nf1, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan_from_first, m)?)?;
    m.add_class::<plan::Plan>()?;
    m.add_class::<vfh::Vfh>()?;
    m.add_class::<vfh::Steering>()?;
    m.add_class::<vfh::PolarHistogram>()?;
    m.add_class::<fuzzy::Engine>()?;
    m.add_class::<fuzzy::Evaluation>()?;
    m.add_class::<fuzzy::BatchEvaluation>()?;
    m.add_class::<simulator::Simulator>()?;
    m.add_function(wrap_pyfunction!(controller_inputs::controller_inputs, m)?)?;
    m.add_class::<controller_inputs::ControllerInputs>()?;
    m.add_class::<localization::Localizer>()?;
    m.add_class::<localization::Localization>()?;
    m.add_class::<boundary_trail::BoundaryTrail>()?;
    m.add_class::<wall_following::SensorRing>()?;
    m.add_class::<wall_following::RingScan>()?;
    m.add_class::<wall_following::WallEstimate>()?;
    m.add_function(wrap_pyfunction!(wall_following::ring_points, m)?)?;
    m.add_function(wrap_pyfunction!(wall_following::follow_wall, m)?)?;
    m.add_function(wrap_pyfunction!(bug::run_bug_loop, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
