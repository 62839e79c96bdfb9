//! fuzzynav-core: the pure-Rust core of fuzzynav.
//!
//! Exact 2-D world geometry with fast ray casting ([`world`]), occupancy grids and the ROS
//! map_server format ([`grid_map`], [`map_yaml`]), the run's random generator ([`rng`]) and the
//! Nomad 200 sensor ring ([`nomad200`]), and the fuzzy controller's engine ([`fuzzy`]) with its
//! fuzzylite-language rule files ([`fll`]). It knows nothing of Python; `fuzzynav-py` binds it.

pub mod boundary_trail;
pub mod bug;
pub mod c_space;
pub mod controller_inputs;
pub mod error;
pub mod fis;
pub mod fll;
pub mod fuzzy;
mod fuzzy_program;
pub mod geometry;
pub mod grid_map;
pub mod grid_walk;
pub mod localization;
pub mod map_yaml;
pub mod nf1;
pub mod nomad200;
pub mod plan;
mod ray_cost;
pub mod ray_grid;
pub mod rng;
pub mod simulator;
pub mod sin_cos;
pub mod units;
pub mod vfh;
pub mod wall_following;
pub mod world;

pub use error::{Error, Result};
