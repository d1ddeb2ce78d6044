//! kestrel-optim's integration tests, one module per concern, in one test binary.

mod analytic;
mod gradients;
mod keep_best;
mod search;
mod study;
