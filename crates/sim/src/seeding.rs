//! Scenario randomness: one scenario seed, independent streams for each source.
//!
//! A scenario seed fixes everything random about an episode. Each source of randomness
//! (wind, gusts, terrain, ...) reads its own ChaCha stream of that seed, so turning one
//! source on or off never changes what another draws.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The independent random sources of a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Per-episode wind parameters.
    Wind = 1,
    /// Per-step gust noise.
    Gusts = 2,
    /// Terrain height field.
    Terrain = 3,
    /// Ground friction.
    Friction = 4,
}

/// The generator for `stream` of scenario `seed`.
pub fn scenario_rng(seed: u64, stream: Stream) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream as u64);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_of_one_seed_differ_and_repeat() {
        let a = scenario_rng(7, Stream::Wind).next_u64();
        let b = scenario_rng(7, Stream::Gusts).next_u64();
        assert_ne!(a, b);
        assert_eq!(a, scenario_rng(7, Stream::Wind).next_u64());
        assert_ne!(a, scenario_rng(8, Stream::Wind).next_u64());
    }
}
