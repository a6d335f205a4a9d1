//! The reference problems of rocketgram: one kit shared by the integration tests (`tests/it`,
//! the `it` test binary of this package) and the benches (`benches/`, which depend on this
//! library), so that what a bench times is what a test checks.
//!
//! It depends on the core and io crates only. Everything that needs the real catalogue reads
//! it in place from `$ROCKETGRAM_CATALOG`, else `../shared/catalog/thrustcurve.org` beside the
//! repository ([`catalog::dir`]); a missing catalogue is an error naming the path and the
//! variable (tests panic with it, benches print it and exit).
//!
//! # The reference
//!
//! [`reference`](mod@reference): an adaptive Dormand–Prince 5(4) integrator with relative
//! tolerance 1e-12 that steps exactly onto every thrust-curve breakpoint, finds liftoff and the
//! apex by bisection and carries its own U.S. Standard Atmosphere 1976, written from the
//! standard's formulas and sharing no code with the engine. [`reference::RefProblem::of`]
//! builds the problem of a motor, rocket and `curve`/`atmosphere` configuration,
//! [`reference::RefProblem::fm`] the integrated `fm` problem (constant thrust and mass per
//! phase). Checked itself against the
//! vacuum solution and the published US76 table (`tests/it/reference.rs`) and against the `fm`
//! closed form with drag and propellant (`tests/it/flight.rs`).
//!
//! # The error measure
//!
//! [`accuracy`]: relative errors of the engine's `h_S` and `t_S` against the reference, case
//! by case ([`accuracy::check`]: statuses and liftoff times must agree first), the worst over a
//! set ([`accuracy::worst_errors`]), and step counts scaled by a factor for convergence
//! studies ([`accuracy::scaled`]).
//!
//! # The problems
//!
//! | problem | what | checked by (`tests/it`) | timed by (`benches/`) |
//! |---|---|---|---|
//! | [`cases::synthetic`] | 9 rockets on the hand-drawn [`motors::synthetic_j`], [`motors::ramp`] (liftoff inside the first segment) and [`motors::two_pulse`] (a 2 s gap) | `flight::curve_and_atmosphere_match_the_reference_on_synthetic_curves` (1e-7) | — |
//! | [`cases::transonic`] with [`cases::transonic_shape`] | 2 rockets on [`motors::transonic`] crossing a `Cd(M)` rise | `flight::drag_shape_matches_the_reference` (2e-4 at the default steps, 5x smaller at 8x) | — |
//! | [`cases::class_set`] | 120 rockets on the 60 catalogue motors of [`catalog::class_motors`] (4 files per class A–O), thrust-to-weight 8 and 5; the set the default steps were chosen on | `flight::curve_and_atmosphere_match_the_reference_on_catalogue_motors_a_to_o` (1e-7) | `convergence` (the steps table) |
//! | [`cases::light_set`] | light rockets on the class-J–O motors of the class set: Mach 2–4.5, up to 31 km | `flight::light_fast_rockets_stay_within_1e_5_of_the_reference` (1e-5) | — |
//! | [`cases::convergence_set`] | 8 rockets of the synthetic set on which RK4's error is far above the reference's and far below saturation | `flight::fixed_steps_converge_at_fourth_order` (order 3.6 to 4.4 per doubling from 2 to 8 times [`accuracy::ORDER_BASE`]) | `convergence` (the order table) |
//! | [`cases::apex_cases`] | the typical rocket of AeroTech G339N, J350W and K185W under `fm`, `curve` and `atmosphere`, with the flight model the bench calls | `flight::apex_bench_rockets_match_the_reference` (1e-7; `fm` 1e-11) | `apex` |
//! | [`cases::surface_case`] | J350W's `h_S`, `t_S` surfaces on its default ranges, `curve` and `atmosphere` | `nomogram::surface_bench_grids_are_single_apex_calls_and_match_the_reference` (64 x 64: bit-identical to single apex calls; 1e-6, 1e-7 below thrust-to-weight 20) | `surface` (64 x 64, 256 x 256) |
//! | [`cases::nomogram_case`] | J350W's full nomogram, `atmosphere`, default options | `nomogram::nomogram_bench_problem_sits_on_the_true_surface` | `nomogram` |
//!
//! [`motors::sinking_spike`] (lifts off, falls back while burning) is no reference problem; it
//! serves the status and lockstep-lane tests of `tests/it/flight.rs`.

pub mod accuracy;
pub mod cases;
pub mod catalog;
pub mod motors;
pub mod reference;
