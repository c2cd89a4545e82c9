//! Where the time of [`reduced_dynamics`](crate::reduced::reduced_dynamics) goes: the
//! nanoseconds spent in each phase of its pipeline, summed per thread (feature
//! `section-timing`, for profiling; off by default).
//!
//! With the feature off the phase marks compile to nothing. With it on, every mark reads
//! [`Instant::now`](std::time::Instant::now) once (about 20 ns here, so measure differences between two builds rather
//! than absolute values), and [`totals`] returns what the calling thread has spent in each
//! [`Phase`] since the last [`reset`]:
//!
//! ```
//! # #[cfg(feature = "section-timing")] {
//! use appell::timing::{Phase, reset, totals};
//! reset();
//! // ... many calls of appell::reduced::reduced_dynamics ...
//! for (phase, ns) in Phase::ALL.iter().zip(totals()) {
//!     println!("{:24} {ns} ns", phase.name());
//! }
//! # }
//! ```

#[cfg(feature = "section-timing")]
use std::cell::Cell;
#[cfg(feature = "section-timing")]
use std::time::Instant;

/// A phase of the reduced right-hand side, in pipeline order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Phase {
    /// Poses, Jacobian columns, world inertias.
    Positions,
    /// The rows $A$, $b$ of every constraint.
    ConstraintRows,
    /// The LU factors of the non-constant rows' dependent block.
    Factor,
    /// $G$, $g$ and $u = G v + g$.
    PseudoVelocities,
    /// Spatial velocities and velocity-product accelerations.
    Velocities,
    /// $\gamma$ of every constraint and $w$.
    Gamma,
    /// Every force element's `apply`.
    ForceElements,
    /// The finiteness check of the loads.
    FiniteCheck,
    /// The mass matrix (CRBA).
    MassMatrix,
    /// The bias forces $h$ (RNEA).
    Bias,
    /// $\tau - h - M w$.
    Load,
    /// $\tilde M = G^T M G$, $\tilde F$.
    Projection,
    /// The Cholesky factor of $\tilde M$ and the solve.
    Solve,
    /// $\dot u = G \dot v + w$.
    JointAccelerations,
}

impl Phase {
    /// Number of phases.
    pub const COUNT: usize = 14;
    /// Every phase, in pipeline order (the order of [`totals`]).
    pub const ALL: [Phase; Self::COUNT] = [
        Phase::Positions,
        Phase::ConstraintRows,
        Phase::Factor,
        Phase::PseudoVelocities,
        Phase::Velocities,
        Phase::Gamma,
        Phase::ForceElements,
        Phase::FiniteCheck,
        Phase::MassMatrix,
        Phase::Bias,
        Phase::Load,
        Phase::Projection,
        Phase::Solve,
        Phase::JointAccelerations,
    ];

    /// A short name for tables.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Positions => "positions",
            Phase::ConstraintRows => "constraint rows",
            Phase::Factor => "LU of the dependent block",
            Phase::PseudoVelocities => "G, g, u",
            Phase::Velocities => "velocities",
            Phase::Gamma => "gamma, w",
            Phase::ForceElements => "force elements",
            Phase::FiniteCheck => "finiteness check",
            Phase::MassMatrix => "CRBA",
            Phase::Bias => "RNEA bias",
            Phase::Load => "tau - h - M w",
            Phase::Projection => "G^T M G, F~",
            Phase::Solve => "Cholesky, solve",
            Phase::JointAccelerations => "udot",
        }
    }
}

#[cfg(feature = "section-timing")]
thread_local! {
    static TOTALS: [Cell<u64>; Phase::COUNT] = const { [const { Cell::new(0) }; Phase::COUNT] };
}

/// Nanoseconds the calling thread has spent in each phase since the last [`reset`], in the
/// order of [`Phase::ALL`] (zeros without the feature `section-timing`).
pub fn totals() -> [u64; Phase::COUNT] {
    #[cfg(feature = "section-timing")]
    {
        TOTALS.with(|t| std::array::from_fn(|i| t[i].get()))
    }
    #[cfg(not(feature = "section-timing"))]
    {
        [0; Phase::COUNT]
    }
}

/// Sets the calling thread's totals to zero.
pub fn reset() {
    #[cfg(feature = "section-timing")]
    TOTALS.with(|t| t.iter().for_each(|c| c.set(0)));
}

/// Marks the ends of phases: [`lap`](Self::lap) charges the time since the previous mark.
/// Zero-sized and free without the feature.
pub(crate) struct Clock {
    #[cfg(feature = "section-timing")]
    last: Instant,
}

impl Clock {
    #[inline(always)]
    pub(crate) fn start() -> Self {
        Self {
            #[cfg(feature = "section-timing")]
            last: Instant::now(),
        }
    }

    #[inline(always)]
    pub(crate) fn lap(&mut self, _phase: Phase) {
        #[cfg(feature = "section-timing")]
        {
            let now = Instant::now();
            let ns = now.duration_since(self.last).as_nanos() as u64;
            TOTALS.with(|t| {
                let c = &t[_phase as usize];
                c.set(c.get() + ns);
            });
            self.last = now;
        }
    }
}
