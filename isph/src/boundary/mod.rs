//! Solid walls and the boundary conditions they impose.
//!
//! - `config`: the `[[walls]]` and `[periodic]` tables and the wall-velocity choice;
//! - `walls`: walls as polylines, wall particles on the fluid lattice, no fluid through a wall.

pub mod config;
pub mod walls;

pub use config::{Periodic, SolidSide, Wall, WallSlip, WallVelocity};
pub use walls::{WallShape, Walls};
