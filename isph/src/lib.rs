//! `isph`: a 2-D incompressible SPH solver (divergence-free projection) for free-surface flow,
//! after Ghadampour et al. (2013), "Numerical simulation of free surface mudflow using
//! incompressible SPH". Equation numbers in comments refer to that paper.
//!
//! Module map: `kernel` (Eq. 10), `neighbours` (cell lists), `particles` (arrays and initial
//! lattice), `boundary` (walls), `pressure` (projection; `pressure::poisson` assembles Eq. 15),
//! `krylov` (CG, BiCGSTAB, preconditioners), `amg` (multigrid preconditioner), `rheology` (Eq. 27 and regularisations),
//! `turbulence` (Smagorinsky, Eqs. 5-8), `viscosity` (the viscous stage: `operators` Eqs. 23-24
//! and Morris, `implicit` backward Euler), `shifting`, `timestep`,
//! `simulation` (one step), `run` (a whole run with outputs), `checkpoint` (save and resume), `scene` (TOML scenes), `output`,
//! `surface` (free-surface isoline), `diagnostics` (Eq. 28, front), `bench`.

pub mod amg;
pub mod bench;
pub mod boundary;
pub mod checkpoint;
pub mod config;
pub mod diagnostics;
pub mod geometry;
pub mod kernel;
pub mod krylov;
pub mod material;
pub mod neighbours;
pub mod output;
pub mod particles;
pub mod placement;
pub mod pressure;
pub mod progress;
pub mod region;
pub mod rheology;
pub mod run;
pub mod scene;
pub mod shifting;
pub mod simulation;
pub mod sparse;
pub mod surface;
pub mod timestep;
pub mod turbulence;
pub mod viscosity;
pub mod vof;

pub use scene::Scene;
pub use simulation::Simulation;
