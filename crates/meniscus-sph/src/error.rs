//! Error types of the SPH core.

use crate::Real;

/// A world configuration that cannot be simulated.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ConfigError {
    /// A parameter has a value outside its physical range.
    #[error("{key} = {value} is invalid: {expected}")]
    InvalidValue {
        /// Dotted path of the parameter, as in the scene file (e.g. `fluid.rest_density`).
        key: String,
        /// The offending value, printed.
        value: String,
        /// What would have been accepted.
        expected: String,
    },
    /// The configuration produces no fluid particles.
    #[error("the scene contains no fluid particles: {0}")]
    NoParticles(String),
    /// The configuration produces more particles than allowed.
    #[error("the scene would create {count} particles, more than the limit of {limit}")]
    TooManyParticles {
        /// Particles the scene would create.
        count: usize,
        /// The configured limit.
        limit: usize,
    },
}

/// A simulation that cannot continue.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SimError {
    /// A particle position or velocity became NaN or infinite.
    #[error(
        "simulation became unstable at t = {time:.5} s (step {step}): particle {particle} has a non-finite {field}. \
         Try a smaller time step (lower cfl_factor or max_dt), a stiffer or more viscous fluid, or a finer particle radius."
    )]
    NonFinite {
        /// Simulated time (s).
        time: Real,
        /// Step counter.
        step: u64,
        /// Index of the first offending particle.
        particle: usize,
        /// Which field went bad.
        field: &'static str,
    },
    /// The solver's device failed (a GPU lost, a read-back that failed): the step did not complete.
    #[error(
        "simulation stopped at t = {time:.5} s (step {step}): {message}. The frames written so far are kept; \
         continue from the last checkpoint, or run with --device cpu"
    )]
    DeviceFault {
        /// Simulated time (s).
        time: Real,
        /// Step counter.
        step: u64,
        /// What failed.
        message: String,
    },
    /// A particle reached an implausible speed: the explicit integration is blowing up.
    #[error(
        "simulation became unstable at t = {time:.5} s (step {step}): particle speed {speed:.3} m/s exceeds the \
         abort limit of {limit:.3} m/s. Try a smaller time step (lower cfl_factor or max_dt) or more viscosity."
    )]
    RunawaySpeed {
        /// Simulated time (s).
        time: Real,
        /// Step counter.
        step: u64,
        /// The speed reached (m/s).
        speed: Real,
        /// The abort limit (m/s).
        limit: Real,
    },
    /// The mean compression stayed above 50 % (`STOP_COMPRESSION`) over a window of
    /// 0.1 s (`WINDOW`): the fluid is too soft for the scene and the run means nothing.
    #[error(
        "simulation stopped at t = {time:.5} s (step {step}): the mean compression stayed at {:.1} % over \
         t = {from:.3}-{time:.3} s, beyond the {:.0} % at which nothing of the run is physical. {advice}",
        100.0 * mean,
        100.0 * limit
    )]
    SustainedCompression {
        /// Simulated time (s).
        time: Real,
        /// Step counter.
        step: u64,
        /// Start of the window (s).
        from: Real,
        /// Time-averaged mean compression over the window (fraction).
        mean: Real,
        /// The stop limit (fraction).
        limit: Real,
        /// What to change in the scene, naming its keys.
        advice: String,
    },
}
