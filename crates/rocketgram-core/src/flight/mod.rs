//! Vertical flight of one rocket on one motor: inputs, the prepared [`FlightModel`] and results.
//!
//! The physics is `physics.md` §2–4: `m(t) dv/dt = F(t) - (K/2) rho(h)/rho(site) v|v| f(M)
//! - m(t) g(h)`, `dh/dt = v`, with `m(t) = m0 + m_p (1 - I(t)/I_tot)`. Three model levels:
//! [`Model::Fm`] (closed form), [`Model::Curve`] (real curve, constant `rho` and `g`) and
//! [`Model::Atmosphere`] (real curve, U.S. Standard Atmosphere 1976, inverse-square gravity).
//!
//! `K` is always the drag parameter **at the launch site**, `rho(site) A Cd`, kg/m. The density
//! setting of [`FlightConfig`] only converts a diameter and `Cd` into `K`; in the atmosphere
//! model the drag at height `h` scales with the standard atmosphere's own `rho(h)/rho(site)`.
//!
//! [`FlightModel::new`] hoists everything that depends only on the motor, the site and the
//! configuration (segment slopes, cumulative impulses, step counts, the density table), so that
//! [`FlightModel::apex`] — the call a surface grid makes thousands of times — allocates nothing.
//!
//! | file | job |
//! |---|---|
//! | `inputs.rs` | what a computation is given: [`Model`], [`Rocket`], [`Drag`], [`LaunchSite`], [`DragShape`], [`Steps`], [`FlightConfig`] |
//! | `outputs.rs` | what it returns: [`FlightStatus`], [`Apex`], [`FlightWarning`], [`Sample`], [`Flight`] |
//! | `model.rs` | [`FlightModel`]: preparation and the public calls (`apex`, `apex_lanes`, `simulate`), the `fm` closed form, liftoff |
//! | `air.rs` | gravity and drag at a height, exact or linearised |
//! | `rk4.rs` | the three RK4 kernels (exact, constant and linearised air) |
//! | `mesh.rs` | where the steps fall: burn steps on the curve's segments, the graded coast |
//! | `kinks.rs` | steps split at the atmosphere's layer boundaries and a drag table's Mach points |
//! | `drive.rs` | the one driver: burn, coast and Newton apex search for `N` lanes; a single flight is one lane |

mod air;
mod drive;
mod inputs;
mod kinks;
mod mesh;
mod model;
mod outputs;
mod rk4;

pub use inputs::{
    Drag, DragShape, FlightConfig, LIGHTEST_CHART_ROCKET, LaunchSite, MAX_CREDIBLE_MACH,
    MIN_THRUST_TO_WEIGHT, Model, Rocket, Steps, drag_coefficient, drag_parameter_kg_m,
};
pub use model::{BATCH_LANES, FlightModel, simulate};
pub use outputs::{Apex, Flight, FlightStatus, FlightWarning, Sample};
