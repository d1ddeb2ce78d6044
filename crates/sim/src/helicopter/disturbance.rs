//! The scenario's disturbances: AR(1) gusts on the accelerations and horizontal wind.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::config::{GustConfig, WindConfig, WindKind};
use crate::seeding::{Stream, scenario_rng};

/// The gust noise of one episode: six AR(1) processes, advanced once per control step.
#[derive(Clone, Debug)]
pub struct Gusts {
    rng: ChaCha8Rng,
    /// Current noise on (u', v', w', p', q', r').
    pub noise: [f64; 6],
}

impl Gusts {
    /// The gusts of scenario `seed`, starting from calm.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: scenario_rng(seed, Stream::Gusts),
            noise: [0.0; 6],
        }
    }

    /// Advances the noise by one control step.
    pub fn advance(&mut self, config: &GustConfig) {
        for (n, sigma) in self.noise.iter_mut().zip(config.sigma) {
            // Always draw, even when gusts are scaled to zero, so a scale change never
            // shifts the random sequence of anything drawn after it.
            let draw: f64 = self.rng.sample(StandardNormal);
            *n = config.ar_coefficient * *n + config.innovation_gain * draw * sigma * config.scale;
        }
    }
}

/// One episode's horizontal wind (world north and east components).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Wind {
    /// No wind.
    Still,
    /// Constant wind, m/s.
    Constant([f64; 2]),
    /// Per component `amplitude * sin(2 pi frequency t + phase) + centre`.
    Sinusoidal {
        /// m/s
        amplitude: [f64; 2],
        /// Hz
        frequency: [f64; 2],
        /// rad
        phase: [f64; 2],
        /// m/s
        centre: [f64; 2],
    },
}

impl Wind {
    /// Draws the wind of scenario `seed`.
    pub fn sample(config: &WindConfig, seed: u64) -> Self {
        let mut rng = scenario_rng(seed, Stream::Wind);
        let mut unit = || rng.random::<f64>();
        let speed = config.max_speed_m_s;
        match config.kind {
            WindKind::None => Wind::Still,
            WindKind::Constant => {
                Wind::Constant([speed * (2.0 * unit() - 1.0), speed * (2.0 * unit() - 1.0)])
            }
            WindKind::Sinusoidal => {
                let mut pair = |scale: f64| [scale * unit(), scale * unit()];
                Wind::Sinusoidal {
                    amplitude: pair(speed),
                    frequency: pair(config.max_frequency_hz),
                    phase: pair(std::f64::consts::TAU),
                    centre: pair(speed),
                }
            }
        }
    }

    /// The wind at time `t` seconds, world (north, east) m/s.
    pub fn at(&self, t: f64) -> [f64; 2] {
        match *self {
            Wind::Still => [0.0; 2],
            Wind::Constant(w) => w,
            Wind::Sinusoidal {
                amplitude,
                frequency,
                phase,
                centre,
            } => std::array::from_fn(|i| {
                amplitude[i] * (std::f64::consts::TAU * frequency[i] * t + phase[i]).sin()
                    + centre[i]
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gusts_repeat_per_seed_and_follow_the_ar1_variance() {
        let config = GustConfig::default();
        let run = |seed| {
            let mut g = Gusts::new(seed);
            (0..20_000)
                .map(|_| {
                    g.advance(&config);
                    g.noise
                })
                .collect::<Vec<_>>()
        };
        let a = run(3);
        assert_eq!(a, run(3));
        assert_ne!(a, run(4));
        // Stationary variance of n <- c n + k s N(0,1) is (k s)^2 / (1 - c^2).
        let var = a.iter().map(|n| n[2] * n[2]).sum::<f64>() / a.len() as f64;
        let expected = (0.4f64 * 0.6058).powi(2) / (1.0 - 0.64);
        assert!((var / expected - 1.0).abs() < 0.1, "{var} vs {expected}");
    }

    #[test]
    fn zero_scale_is_calm() {
        let config = GustConfig {
            scale: 0.0,
            ..GustConfig::default()
        };
        let mut g = Gusts::new(1);
        g.advance(&config);
        assert_eq!(g.noise, [0.0; 6]);
    }

    #[test]
    fn wind_kinds() {
        let mut config = WindConfig::default();
        assert_eq!(Wind::sample(&config, 5).at(3.0), [0.0; 2]);
        config.kind = WindKind::Constant;
        let w = Wind::sample(&config, 5);
        assert_eq!(w.at(0.0), w.at(30.0));
        assert!(w.at(0.0).iter().all(|c| c.abs() <= 5.0));
        assert_ne!(w, Wind::sample(&config, 6));
        config.kind = WindKind::Sinusoidal;
        let w = Wind::sample(&config, 5);
        assert_ne!(w.at(0.0), w.at(0.013));
        assert!(w.at(0.3).iter().all(|c| c.abs() <= 10.0));
    }
}
