//! Watch on sustained compression: a liquid that stays squeezed is a run that means nothing.
//!
//! Weakly compressible SPH sets its speed of sound c to at least ten times the fastest flow speed v, so
//! that the Mach number v/c stays below 0.1 and the density varies by about (v/c)² ≈ 1 % (Monaghan 1994,
//! "Simulating free surface flows with SPH"); at rest the hydrostatic compression is g H / c², a few tenths
//! of a per cent for the built-in Müller 2003 scene. A mean compression that stays above [`WARN_COMPRESSION`]
//! (3 %, three times that design target) says the pressure is too soft for the scene: the volume, the water
//! level and every pressure force are off by as much. Above [`STOP_COMPRESSION`] (50 %: the liquid fills two
//! thirds of its volume) nothing of the run is physical any more, and the world stops it like an instability.
//!
//! The mean compression [`crate::StepStats::avg_density_error`] is averaged over consecutive windows of
//! [`WINDOW`] simulated seconds (weighted by the time steps), so that a brief peak, such as a splash's impact,
//! does not count as sustained. A run shorter than one window is not judged. Measured on the tiny dam break of
//! the CLI tests (96 particles, Müller 2003, 0.1–0.2 s window): stiffness 1 → 50.4 % (stops), 3 → 38 %,
//! 10 → 18 %, 30 → 6.3 % (warn), 100 and more → under 3 %. The built-in scenes over their whole runs
//! (`meniscus-io`'s tests): `dam_break_classic` (Müller 2003) at most 0.29 %, the DFSPH ones at most 0.12 %.

use crate::{Real, SolverConfig, TimeStepParams};

/// Length of the averaging window (s of simulated time).
pub(crate) const WINDOW: f64 = 0.1;
/// A window whose mean compression exceeds this (a fraction: 0.03 = 3 %) raises a [`SimWarning`], once a run.
pub(crate) const WARN_COMPRESSION: Real = 0.03;
/// A window whose mean compression exceeds this (0.5 = 50 %) stops the run with
/// [`crate::SimError::SustainedCompression`].
pub(crate) const STOP_COMPRESSION: Real = 0.5;

/// Something a run should tell its user although it goes on.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SimWarning {
    /// The mean compression stayed above 3 % (`WARN_COMPRESSION`) over a window.
    #[error(
        "the fluid stays compressed: mean compression {:.1} % over t = {from:.3}-{to:.3} s (a liquid should stay \
         below {:.0} %); pressures, volume and water level are off by as much. {advice}",
        100.0 * mean,
        100.0 * WARN_COMPRESSION
    )]
    SustainedCompression {
        /// Start of the window (s).
        from: Real,
        /// End of the window (s).
        to: Real,
        /// Time-averaged mean compression over the window (fraction).
        mean: Real,
        /// What to change in the scene, naming its keys.
        advice: String,
    },
    /// An emitter's layer was not emitted because the fluid would exceed `max_particles`.
    #[error(
        "emission paused at t = {time:.3} s: {particles} particles and the next layer would exceed the limit of \
         {limit} (simulation.max_particles); layers are skipped until outflows make room. Raise \
         simulation.max_particles (or run with --max-particles), or add [[outflows]] boxes."
    )]
    ParticleLimit {
        /// Simulated time (s).
        time: Real,
        /// Fluid particles at that time.
        particles: usize,
        /// The limit.
        limit: usize,
    },
}

/// A window of the average that has closed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedWindow {
    /// Start of the window (s).
    pub from: f64,
    /// End of the window (s).
    pub to: f64,
    /// Time-averaged mean compression (fraction).
    pub mean: Real,
    /// Largest particle speed seen in the window (m/s).
    pub max_speed: Real,
}

/// Time-weighted average of the per-step mean compression over consecutive windows of 0.1 s (`WINDOW`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CompressionWatch {
    start: f64,
    elapsed: f64,
    /// ∫ mean compression dt over the open window (s).
    integral: f64,
    max_speed: Real,
    /// A warning was already raised this run.
    pub warned: bool,
}

impl CompressionWatch {
    /// A watch whose first window starts at `time` (s).
    pub fn starting_at(time: f64) -> Self {
        Self { start: time, ..Self::default() }
    }

    /// Adds a step of `dt` (s) ending with mean compression `mean` (fraction) and largest speed `max_speed`
    /// (m/s); returns the window it completes, if any.
    pub fn record(&mut self, dt: Real, mean: Real, max_speed: Real) -> Option<ClosedWindow> {
        self.elapsed += dt as f64;
        self.integral += mean as f64 * dt as f64;
        self.max_speed = self.max_speed.max(max_speed);
        // A window of f32 steps lands a hair below its length (10 × 0.01f32 = 0.099999998 s).
        if self.elapsed < WINDOW * (1.0 - 1e-6) {
            return None;
        }
        let closed = ClosedWindow {
            from: self.start,
            to: self.start + self.elapsed,
            mean: (self.integral / self.elapsed) as Real,
            max_speed: self.max_speed,
        };
        *self = Self { warned: self.warned, ..Self::starting_at(closed.to) };
        Some(closed)
    }
}

/// What to change in a scene with `solver` and `time_step` against sustained compression, naming the scene
/// keys, for flows up to `max_speed` (m/s).
pub(crate) fn advice(solver: &SolverConfig, time_step: &TimeStepParams, max_speed: Real) -> String {
    let max_dt = time_step.max_dt;
    match *solver {
        SolverConfig::Muller2003(p) => {
            let needed = (10.0 * max_speed).powi(2);
            format!(
                "Raise solver.muller2003.stiffness (now {} m²/s²: speed of sound √k = {:.2} m/s; keep √k ≥ 10 × the \
                 fastest flow, here {max_speed:.2} m/s, i.e. stiffness ≥ {needed:.0}) and, if it then turns \
                 unstable, lower time_step.max_dt (now {max_dt} s).",
                p.stiffness,
                p.stiffness.max(0.0).sqrt()
            )
        }
        SolverConfig::Dfsph(p) => format!(
            "Lower solver.dfsph.max_density_error (now {}) or raise solver.dfsph.max_iterations (now {}), or lower \
             time_step.max_dt (now {max_dt} s).",
            p.max_density_error, p.max_iterations
        ),
        SolverConfig::Flip(p) => format!(
            "Lower solver.flip.pressure_tolerance (now {}) or raise solver.flip.max_pressure_iterations (now {}).",
            p.pressure_tolerance, p.max_pressure_iterations
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_average_over_simulated_time() {
        let mut w = CompressionWatch::starting_at(1.0);
        // 0.09 s at 10 %, then 0.01 s at 0: no window yet, then one of mean 9 %.
        for _ in 0..9 {
            assert_eq!(w.record(0.01, 0.1, 2.0), None);
        }
        let c = w.record(0.01, 0.0, 3.0).expect("a window closes after 0.1 s");
        assert!((c.mean - 0.09).abs() < 1e-5, "{c:?}");
        assert!((c.from - 1.0).abs() < 1e-9 && (c.to - 1.1).abs() < 1e-6 && c.max_speed == 3.0, "{c:?}");
        // The next window starts afresh.
        let c = (0..10).find_map(|_| w.record(0.01, 0.02, 1.0)).expect("second window");
        assert!((c.mean - 0.02).abs() < 1e-5 && c.max_speed == 1.0, "{c:?}");
    }

    #[test]
    fn muller_advice_names_the_stiffness_it_needs() {
        let solver = SolverConfig::Muller2003(crate::Muller2003Params { stiffness: 1.0, ..Default::default() });
        let a = advice(&solver, &TimeStepParams::default(), 3.0);
        assert!(a.contains("solver.muller2003.stiffness (now 1 m²/s²") && a.contains("stiffness ≥ 900"), "{a}");
        assert!(a.contains("time_step.max_dt"), "{a}");
    }
}
