pub mod error;
pub mod kinematics;
pub mod path;
pub mod solve;
pub mod solvers;
