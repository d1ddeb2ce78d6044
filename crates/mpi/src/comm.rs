//! The two collectives kestrel uses, rank 0 as the root: a broadcast of bytes and a gather
//! of bytes of any length per rank.
//!
//! Every collective is started non-blocking and completed by polling with short sleeps. A
//! blocking MPI call busy-polls a core while it waits (Open MPI's default), and a worker
//! waits for most of every iteration that rank 0 spends on its own work; spinning there
//! would take a core from the rollouts of the ranks beside it (and from rank 0's own
//! threads when a benchmark measures rank 0 alone). Blocking and non-blocking collectives
//! do not match each other, so both ends use the non-blocking ones.

use std::time::Duration;

use mpi::datatype::PartitionMut;
use mpi::request::{Request, Scope, scope};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

/// The rank that owns the search.
pub const ROOT: i32 = 0;

/// The first pause between two tests of a pending collective; each pause doubles up to
/// [`LONGEST_POLL`]. A message that arrives soon is noticed soon; a worker waiting through
/// rank 0's own work (or a whole benchmark of rank 0 alone) wakes 1000 times a second,
/// about 1% of a core, instead of spinning one.
const FIRST_POLL: Duration = Duration::from_micros(20);

/// The longest pause: short against a batch of rollouts (tens of milliseconds and up).
const LONGEST_POLL: Duration = Duration::from_millis(1);

/// The world communicator: created on use, because MPI handles may not cross threads and
/// an evaluator must be `Sync`.
pub fn world() -> SimpleCommunicator {
    SimpleCommunicator::world()
}

/// Completes `request`, sleeping between tests instead of spinning.
fn wait_idle<'a, D: ?Sized, S: Scope<'a>>(mut request: Request<'a, D, S>) {
    let mut pause = FIRST_POLL;
    loop {
        match request.test() {
            Ok(_) => return,
            Err(pending) => {
                request = pending;
                std::thread::sleep(pause);
                pause = (pause * 2).min(LONGEST_POLL);
            }
        }
    }
}

/// Rank 0: sends `bytes` to every rank.
pub fn broadcast(bytes: &mut [u8]) {
    let world = world();
    if world.size() == 1 {
        return;
    }
    let root = world.process_at_rank(ROOT);
    let mut len = bytes.len() as u64;
    scope(|s| wait_idle(root.immediate_broadcast_into(s, &mut len)));
    scope(|s| wait_idle(root.immediate_broadcast_into(s, bytes)));
}

/// Any rank but 0: receives what rank 0 broadcasts.
pub fn receive_broadcast() -> Vec<u8> {
    let world = world();
    let root = world.process_at_rank(ROOT);
    let mut len = 0u64;
    scope(|s| wait_idle(root.immediate_broadcast_into(s, &mut len)));
    let mut bytes = vec![0u8; usize::try_from(len).expect("a message fits in memory")];
    scope(|s| wait_idle(root.immediate_broadcast_into(s, &mut bytes[..])));
    bytes
}

/// Rank 0: gathers every rank's bytes (its own are `mine`), indexed by rank.
pub fn gather(mine: &[u8]) -> Vec<Vec<u8>> {
    let world = world();
    let root = world.process_at_rank(ROOT);
    let ranks = world.size() as usize;
    if ranks == 1 {
        // Alone: nothing to gather (and Open MPI refuses a gather of no bytes at all).
        return vec![mine.to_vec()];
    }
    let mut lens = vec![0u64; ranks];
    let my_len = mine.len() as u64;
    scope(|s| wait_idle(root.immediate_gather_into_root(s, &my_len, &mut lens[..])));
    let count = |n: u64| {
        i32::try_from(n).expect("kestrel-mpi: one rank's results exceed MPI's 2 GiB count")
    };
    let counts: Vec<i32> = lens.iter().map(|&n| count(n)).collect();
    let mut displs = Vec::with_capacity(ranks);
    let mut total = 0u64;
    for &n in &lens {
        displs.push(count(total));
        total += n;
    }
    // At least one byte: a gather into an empty buffer passes MPI a dangling pointer.
    let mut all = vec![
        0u8;
        usize::try_from(total)
            .expect("results fit in memory")
            .max(1)
    ];
    {
        let mut parts = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
        scope(|s| wait_idle(root.immediate_gather_varcount_into_root(s, mine, &mut parts)));
    }
    let mut out = Vec::with_capacity(ranks);
    let mut rest = &all[..];
    for &n in &lens {
        let (head, tail) = rest.split_at(n as usize);
        out.push(head.to_vec());
        rest = tail;
    }
    out
}

/// Any rank but 0: sends `mine` to rank 0's [`gather`].
pub fn send_to_root(mine: &[u8]) {
    let world = world();
    let root = world.process_at_rank(ROOT);
    let my_len = mine.len() as u64;
    scope(|s| wait_idle(root.immediate_gather_into(s, &my_len)));
    scope(|s| wait_idle(root.immediate_gather_varcount_into(s, mine)));
}
