//! The bytes ranks exchange: requests from rank 0 and the workers' results.
//!
//! Every value is written as little-endian 64-bit words, floats by their bit patterns, so a
//! result decoded on rank 0 is the very `f64` the worker computed: nothing is rounded
//! through text. Both ends run the same binary (the README says so), so the format needs no
//! version.

use kestrel_optim::{ExploreJob, ExploredRollout, Job, Rollout, RolloutStatus};

/// Appends values to a byte buffer.
#[derive(Debug, Default)]
pub struct Writer(pub Vec<u8>);

impl Writer {
    /// A 64-bit word.
    pub fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }

    /// A float, by its bits.
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }

    /// A length-prefixed slice of floats.
    pub fn f64s(&mut self, values: &[f64]) {
        self.u64(values.len() as u64);
        for &v in values {
            self.f64(v);
        }
    }

    /// Length-prefixed bytes.
    pub fn bytes(&mut self, bytes: &[u8]) {
        self.u64(bytes.len() as u64);
        self.0.extend_from_slice(bytes);
    }

    /// One rollout's outcome.
    pub fn rollout(&mut self, r: &Rollout) {
        self.f64(r.episode_return);
        self.u64(status_code(r.status));
        self.u64(r.steps);
        for &m in &r.metrics {
            self.f64(m);
        }
    }

    /// One scenario's rollout and return gradient.
    pub fn gradient(&mut self, r: &Rollout, gradient: &[f64]) {
        self.rollout(r);
        self.f64s(gradient);
    }

    /// One exploring rollout's rewards and scores.
    pub fn explored(&mut self, r: &ExploredRollout) {
        self.u64(status_code(r.status));
        self.u64(r.dim() as u64);
        self.f64s(&r.rewards);
        self.f64s(&r.scores);
    }
}

/// Reads values in the order a [`Writer`] wrote them.
///
/// A short or malformed buffer is a bug (both ends run the same binary), so reading one
/// panics; the panic hook then aborts the whole MPI job instead of leaving it hanging.
#[derive(Debug)]
pub struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    /// Reads `bytes` from the start.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes }
    }

    /// Whether everything has been read.
    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    fn take(&mut self, n: usize) -> &'a [u8] {
        assert!(
            self.bytes.len() >= n,
            "kestrel-mpi: a message ended early ({} bytes left, {n} wanted): the ranks run \
             different kestrel binaries?",
            self.bytes.len()
        );
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        head
    }

    /// A 64-bit word.
    pub fn u64(&mut self) -> u64 {
        let mut word = [0u8; 8];
        word.copy_from_slice(self.take(8));
        u64::from_le_bytes(word)
    }

    /// A length or index.
    pub fn usize(&mut self) -> usize {
        usize::try_from(self.u64()).expect("kestrel-mpi: a length does not fit in usize")
    }

    /// A float.
    pub fn f64(&mut self) -> f64 {
        f64::from_bits(self.u64())
    }

    /// A length-prefixed slice of floats, appended to `out`.
    pub fn f64s_into(&mut self, out: &mut Vec<f64>) {
        let n = self.usize();
        out.reserve(n);
        for _ in 0..n {
            out.push(self.f64());
        }
    }

    /// A length-prefixed slice of floats.
    pub fn f64s(&mut self) -> Vec<f64> {
        let mut out = Vec::new();
        self.f64s_into(&mut out);
        out
    }

    /// Length-prefixed bytes.
    pub fn bytes(&mut self) -> &'a [u8] {
        let n = self.usize();
        self.take(n)
    }

    /// One rollout's outcome.
    pub fn rollout(&mut self) -> Rollout {
        let episode_return = self.f64();
        let status = status_of(self.u64());
        let steps = self.u64();
        let mut metrics = [0.0; Rollout::METRICS];
        for m in &mut metrics {
            *m = self.f64();
        }
        Rollout::new(episode_return, status, steps).with_metrics(metrics)
    }

    /// One scenario's rollout, its return gradient appended to `gradients`.
    pub fn gradient_into(&mut self, gradients: &mut Vec<f64>) -> Rollout {
        let r = self.rollout();
        self.f64s_into(gradients);
        r
    }

    /// One exploring rollout, into `out` (its buffers reused).
    pub fn explored_into(&mut self, out: &mut ExploredRollout) {
        let status = status_of(self.u64());
        let dim = self.usize();
        out.clear(dim);
        self.f64s_into(&mut out.rewards);
        self.f64s_into(&mut out.scores);
        out.status = status;
    }
}

fn status_code(status: RolloutStatus) -> u64 {
    match status {
        RolloutStatus::Completed => 0,
        RolloutStatus::Terminated => 1,
        RolloutStatus::Diverged => 2,
    }
}

fn status_of(code: u64) -> RolloutStatus {
    match code {
        0 => RolloutStatus::Completed,
        1 => RolloutStatus::Terminated,
        2 => RolloutStatus::Diverged,
        other => panic!("kestrel-mpi: unknown rollout status {other} in a message"),
    }
}

/// What rank 0 broadcasts: one command for every worker.
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    /// The command is over: leave the worker loop.
    Stop,
    /// What the workers build their objectives from (a task's config as TOML; empty for a
    /// command whose objectives need no config). Each worker answers with its status.
    Setup(Vec<u8>),
    /// A batch of deterministic rollouts of objective `objective`.
    Rollouts {
        /// Index in the objectives every rank agrees on.
        objective: usize,
        /// Row-major points.
        points: Vec<f64>,
        /// The jobs, in job order.
        jobs: Vec<Job>,
    },
    /// A batch of exact gradients of objective `objective` at `params`, one per seed.
    Gradients {
        /// Index in the objectives every rank agrees on.
        objective: usize,
        /// The parameters differentiated at.
        params: Vec<f64>,
        /// The scenario seeds, in seed order.
        seeds: Vec<u64>,
    },
    /// A batch of exploring rollouts of objective `objective` at `params`.
    Explore {
        /// Index in the objectives every rank agrees on.
        objective: usize,
        /// The parameters explored around.
        params: Vec<f64>,
        /// The jobs, in job order.
        jobs: Vec<ExploreJob>,
        /// Exploration noise.
        sigma: f64,
    },
}

impl Request {
    /// The request as bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = Writer::default();
        match self {
            Request::Stop => w.u64(0),
            Request::Setup(bytes) => {
                w.u64(1);
                w.bytes(bytes);
            }
            Request::Rollouts {
                objective,
                points,
                jobs,
            } => {
                w.u64(2);
                w.u64(*objective as u64);
                w.f64s(points);
                w.u64(jobs.len() as u64);
                for job in jobs {
                    w.u64(job.point as u64);
                    w.u64(job.seed);
                }
            }
            Request::Explore {
                objective,
                params,
                jobs,
                sigma,
            } => {
                w.u64(3);
                w.u64(*objective as u64);
                w.f64s(params);
                w.f64(*sigma);
                w.u64(jobs.len() as u64);
                for job in jobs {
                    w.u64(job.scenario_seed);
                    w.u64(job.exploration_seed);
                }
            }
            Request::Gradients {
                objective,
                params,
                seeds,
            } => {
                w.u64(4);
                w.u64(*objective as u64);
                w.f64s(params);
                w.u64(seeds.len() as u64);
                for &seed in seeds {
                    w.u64(seed);
                }
            }
        }
        w.0
    }

    /// The request `bytes` encode.
    pub fn decode(bytes: &[u8]) -> Self {
        let mut r = Reader::new(bytes);
        let request = match r.u64() {
            0 => Request::Stop,
            1 => Request::Setup(r.bytes().to_vec()),
            2 => {
                let objective = r.usize();
                let points = r.f64s();
                let n = r.usize();
                let jobs = (0..n)
                    .map(|_| Job {
                        point: r.usize(),
                        seed: r.u64(),
                    })
                    .collect();
                Request::Rollouts {
                    objective,
                    points,
                    jobs,
                }
            }
            3 => {
                let objective = r.usize();
                let params = r.f64s();
                let sigma = r.f64();
                let n = r.usize();
                let jobs = (0..n)
                    .map(|_| ExploreJob {
                        scenario_seed: r.u64(),
                        exploration_seed: r.u64(),
                    })
                    .collect();
                Request::Explore {
                    objective,
                    params,
                    jobs,
                    sigma,
                }
            }
            4 => {
                let objective = r.usize();
                let params = r.f64s();
                let n = r.usize();
                let seeds = (0..n).map(|_| r.u64()).collect();
                Request::Gradients {
                    objective,
                    params,
                    seeds,
                }
            }
            other => panic!("kestrel-mpi: unknown request {other}"),
        };
        assert!(r.is_empty(), "kestrel-mpi: trailing bytes after a request");
        request
    }
}

/// The contiguous block of `jobs` jobs that `rank` of `ranks` runs: blocks differ in size
/// by at most one, lower ranks taking the larger ones.
pub fn block(jobs: usize, rank: usize, ranks: usize) -> std::ops::Range<usize> {
    let base = jobs / ranks;
    let extra = jobs % ranks;
    let start = rank * base + rank.min(extra);
    let len = base + usize::from(rank < extra);
    start..start + len
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_cover_the_jobs_in_order_without_overlap() {
        for jobs in 0..20 {
            for ranks in 1..7 {
                let mut next = 0;
                for rank in 0..ranks {
                    let b = block(jobs, rank, ranks);
                    assert_eq!(b.start, next, "jobs {jobs} ranks {ranks}");
                    assert!(b.len() <= jobs / ranks + 1);
                    next = b.end;
                }
                assert_eq!(next, jobs);
            }
        }
    }

    #[test]
    fn requests_round_trip() {
        let requests = [
            Request::Stop,
            Request::Setup(b"task = \"hover\"".to_vec()),
            Request::Rollouts {
                objective: 2,
                points: vec![1.5, -0.0, f64::MIN_POSITIVE, 1e300],
                jobs: vec![
                    Job {
                        point: 1,
                        seed: u64::MAX,
                    },
                    Job { point: 0, seed: 7 },
                ],
            },
            Request::Explore {
                objective: 0,
                params: vec![0.1, 0.2],
                jobs: vec![ExploreJob {
                    scenario_seed: 3,
                    exploration_seed: 4,
                }],
                sigma: 0.1,
            },
            Request::Gradients {
                objective: 1,
                params: vec![0.5, -1e-300],
                seeds: vec![0, u64::MAX, 9],
            },
        ];
        for request in requests {
            assert_eq!(Request::decode(&request.encode()), request);
        }
    }

    #[test]
    fn rollouts_round_trip_to_the_bit() {
        let mut metrics = [0.0; Rollout::METRICS];
        metrics[0] = 0.1 + 0.2;
        metrics[7] = -f64::EPSILON;
        let rollouts = [
            Rollout::new(-1748.8, RolloutStatus::Terminated, 12).with_metrics(metrics),
            Rollout::new(f64::NAN, RolloutStatus::Diverged, 0),
            Rollout::completed(1.0 / 3.0, 600),
        ];
        let mut w = Writer::default();
        for r in &rollouts {
            w.rollout(r);
        }
        let mut r = Reader::new(&w.0);
        for want in &rollouts {
            let got = r.rollout();
            assert_eq!(got.episode_return.to_bits(), want.episode_return.to_bits());
            assert_eq!((got.status, got.steps), (want.status, want.steps));
            assert_eq!(
                got.metrics.map(f64::to_bits),
                want.metrics.map(f64::to_bits)
            );
        }
        assert!(r.is_empty());
    }

    #[test]
    fn gradients_round_trip_to_the_bit() {
        let sent = [
            (Rollout::completed(-2.5, 600), vec![0.1 + 0.2, -0.0, 1e-310]),
            (
                Rollout::new(-9.0, RolloutStatus::Terminated, 3),
                vec![f64::MAX, 7.0, -1.5],
            ),
        ];
        let mut w = Writer::default();
        for (r, g) in &sent {
            w.gradient(r, g);
        }
        let mut r = Reader::new(&w.0);
        let mut gradients = vec![42.0];
        for (want, _) in &sent {
            assert_eq!(r.gradient_into(&mut gradients), *want);
        }
        assert!(r.is_empty());
        let want: Vec<u64> = [42.0]
            .iter()
            .chain(sent.iter().flat_map(|(_, g)| g))
            .map(|v: &f64| v.to_bits())
            .collect();
        assert_eq!(
            gradients.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            want
        );
    }

    #[test]
    fn explored_rollouts_round_trip_into_reused_buffers() {
        let mut sent = ExploredRollout::default();
        sent.clear(2);
        sent.push_step(-1.0, &[0.5, 0.25]);
        sent.push_step(-2.0, &[1.0 / 3.0, -0.0]);
        sent.status = RolloutStatus::Terminated;
        let mut w = Writer::default();
        w.explored(&sent);
        let mut got = ExploredRollout::default();
        got.clear(5);
        got.push_step(9.0, &[0.0; 5]);
        Reader::new(&w.0).explored_into(&mut got);
        assert_eq!(got, sent);
    }
}
