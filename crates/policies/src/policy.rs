//! The interface every controller implements.

/// A controller: maps what the environment shows to what it is sent.
pub trait Policy {
    /// What the controller sees.
    type Observation;
    /// What the controller sends.
    type Action;

    /// The action for `observation`.
    fn act(&self, observation: &Self::Observation) -> Self::Action;
}

/// A policy whose behaviour is set by a fixed-length vector of named parameters: what a
/// policy search tunes.
pub trait Parameterised {
    /// One name per parameter, in vector order.
    fn param_names(&self) -> &'static [&'static str];

    /// The current parameters.
    fn params(&self) -> &[f64];

    /// Replaces the parameters; `params.len()` must equal `param_names().len()`.
    fn set_params(&mut self, params: &[f64]);
}
