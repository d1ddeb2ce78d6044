//! kestrel-sim's integration tests, one module per concern, in one test binary.

mod mjcf;
mod quadruped_env;
mod two_joint_legs;
mod urdf_corpus;
mod urdf_idioms;
mod urdf_meshes;
mod urdf_mutations;
mod urdf_validation;
