//! `isph`: a 2-D incompressible SPH solver (divergence-free projection) for free-surface flow,
//! after Ghadampour et al. (2013), "Numerical simulation of free surface mudflow using
//! incompressible SPH". Equation numbers in comments refer to that paper.
//!
//! Module map, by concept (each module's own doc gives its formulas and references):
//!
//! - scene and its configuration: `scene` (reads the TOML file and composes the tables), `config`
//!   (the scene error and the shared range checks); each table's type and checks live with the
//!   physics below (`pressure::config`, `viscosity::config`, `boundary::config`,
//!   `boundary::wall_function`, `timestep`,
//!   `rheology`, `region`, `material`, `turbulence`, `shifting`, `output`, `vof`);
//! - particles: `particles` (structure of arrays), `placement` (the initial particles: lattice or conforming), `region`
//!   (rectangles and polygons of initial fluid), `material` (the fluids of a scene);
//! - SPH operators: `kernel` (Eq. 10 and the full-lattice kernel sum), `neighbours` (cell lists,
//!   exact lists at any position), `geometry` (vectors, polylines);
//! - boundaries: `boundary` (`walls` geometry, `adami2012` wall pressure and velocity,
//!   `morris1997` pair mirror, `wall_function` log-law wall stress and side walls, the wall
//!   state);
//! - the step: `simulation` (`build` assembles the stages a scene declares, `stages` runs them),
//!   `pressure` (projection: density, free surface, `poisson` assembly of Eq. 15, pressure
//!   gradient Eq. 22), `viscosity` (`operators` Eqs. 23-24 and Morris, `implicit` backward Euler),
//!   `rheology` (Eq. 27 and regularisations), `turbulence` (Smagorinsky, Eqs. 5-8), `shifting`
//!   (Lind et al. 2012), `timestep` (fixed or adaptive dt);
//! - linear algebra: `sparse` (CSR assembly, products), `krylov` (CG, BiCGSTAB, Jacobi and
//!   ILU(0)), `amg` (smoothed-aggregation multigrid);
//! - a run: `run` (time loop; `outputs` histories, fields, checkpoints; `summary`), `checkpoint`
//!   (save and resume), `output` (file formats, atomic writes), `surface` (free-surface
//!   isoline), `diagnostics` (Eq. 28, front, phase extent), `progress`, `bench`.

pub mod amg;
pub mod arrest;
pub mod bench;
pub mod boundary;
pub mod checkpoint;
pub mod config;
pub mod diagnostics;
pub mod geometry;
pub mod kernel;
pub mod krylov;
pub mod loads;
pub mod material;
pub mod neighbours;
pub mod output;
pub mod particles;
pub mod placement;
pub mod pressure;
pub mod process;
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
