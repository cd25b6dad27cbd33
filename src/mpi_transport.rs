//! The `decomp::Transport` over MPI (the `mpi` feature; rsmpi on the system's MPI library):
//! one process per rank, launched by `mpirun -n N ballista run DECK`.
//!
//! The halo exchange posts every send as a non-blocking send, then receives each
//! neighbour's message (one per neighbour and step) with a matched, sized receive, then
//! completes the sends: no ordering between ranks can deadlock it. The reductions gather
//! every rank's bytes (sizes first, then the bytes) and leave the adding to the caller, in
//! an order that does not depend on the number of ranks (`decomp`).

use mpi::datatype::PartitionMut;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;

use crate::decomp::{Msg, Transport};

/// Whether this process was started by an MPI launcher (Open MPI's mpirun, or a PMI
/// one such as Slurm's srun or MPICH's hydra).
pub fn launched() -> bool {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"]
        .iter()
        .any(|k| std::env::var_os(k).is_some())
}

/// Stop every rank (a rank that cannot go on). Where MPI is done already (the error
/// came before the decomposition was built, on every rank alike), just this process.
pub fn abort(code: i32) -> ! {
    if !mpi::environment::is_initialized() || mpi::environment::is_finalized() {
        std::process::exit(code)
    }
    SimpleCommunicator::world().abort(code)
}

/// MPI's world: this rank and the others.
pub struct Mpi {
    world: SimpleCommunicator,
    rank: usize,
    size: usize,
    // Last: MPI_Finalize when the transport goes, after everything that used it.
    _universe: mpi::environment::Universe,
}

impl Mpi {
    pub fn init() -> Result<Mpi, String> {
        let universe = mpi::initialize().ok_or("MPI could not be initialised (already done?)")?;
        // A rank that panics (a stop with a message, `count`) ends the job: the others
        // would wait for it in the next collective, and MPI_Finalize waits for them.
        let report = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            report(info);
            abort(101);
        }));
        let world = universe.world();
        let (rank, size) = (world.rank() as usize, world.size() as usize);
        Ok(Mpi {
            world,
            rank,
            size,
            _universe: universe,
        })
    }
}

/// A byte count as MPI's count, or a clear stop where it does not fit.
fn count(n: usize) -> Count {
    Count::try_from(n).unwrap_or_else(|_| {
        panic!("a message or gather of {n} bytes exceeds MPI's count limit (2^31 - 1 bytes): the grid is too large to gather its fields on one rank")
    })
}

/// A message's tag, from its pair of blocks. A receiver takes one message per sending block
/// and exchange, matched by source rank and tag; with one block per rank that is one per
/// pair, so the tag need not tell the pairs of one sender apart.
fn tag(from: usize, to: usize) -> i32 {
    (2 * from + (to > from) as usize) as i32
}

/// `counts` as displacements and a total, or a clear stop where the total exceeds MPI's
/// count (the displacements are counts too).
fn displs(counts: &[Count]) -> (Vec<Count>, usize) {
    let mut d = Vec::with_capacity(counts.len());
    let mut at: usize = 0;
    for &c in counts {
        d.push(count(at));
        at += c as usize;
    }
    count(at);
    (d, at)
}

/// `mine` behind one leading byte: an empty buffer's address is 1, which Open MPI reads as
/// MPI_IN_PLACE (and refuses on a rank other than the root).
fn padded(mine: Vec<u8>) -> Vec<u8> {
    let mut v = Vec::with_capacity(mine.len() + 1);
    v.push(0);
    v.extend(mine);
    v
}

/// `buf` cut at `counts`, each piece without the byte `padded` put in front.
fn split(buf: Vec<u8>, counts: &[Count]) -> Vec<Vec<u8>> {
    let mut out = Vec::with_capacity(counts.len());
    let mut at = 0;
    for &c in counts {
        out.push(buf[at + 1..at + c as usize].to_vec());
        at += c as usize;
    }
    out
}

impl Transport for Mpi {
    fn rank(&self) -> usize {
        self.rank
    }
    fn ranks(&self) -> usize {
        self.size
    }
    fn holder(&self, k: usize, n: usize) -> usize {
        k * self.size / n
    }
    fn exchange(&mut self, out: Vec<Msg>, expect: Vec<Msg>) -> Vec<Msg> {
        let world = &self.world;
        mpi::request::scope(|scope| {
            let sends: Vec<_> = out
                .iter()
                .map(|m| {
                    world
                        .process_at_rank(m.to_rank as i32)
                        .immediate_send_with_tag(scope, &m.bytes[..], tag(m.from, m.to))
                })
                .collect();
            let got = expect
                .into_iter()
                .map(|mut e| {
                    let (bytes, _) = world
                        .process_at_rank(e.from_rank as i32)
                        .receive_vec_with_tag::<u8>(tag(e.from, e.to));
                    e.bytes = bytes;
                    e
                })
                .collect();
            for s in sends {
                s.wait();
            }
            got
        })
    }
    fn allgather(&mut self, mine: Vec<u8>) -> Vec<Vec<u8>> {
        let mine = padded(mine);
        let mut counts = vec![0 as Count; self.size];
        self.world
            .all_gather_into(&count(mine.len()), &mut counts[..]);
        let (d, total) = displs(&counts);
        let mut buf = vec![0u8; total];
        {
            let mut part = PartitionMut::new(&mut buf[..], &counts[..], &d[..]);
            self.world.all_gather_varcount_into(&mine[..], &mut part);
        }
        split(buf, &counts)
    }
    fn gather(&mut self, mine: Vec<u8>) -> Vec<Vec<u8>> {
        let mine = padded(mine);
        let root = self.world.process_at_rank(0);
        let n = count(mine.len());
        if self.rank != 0 {
            root.gather_into(&n);
            root.gather_varcount_into(&mine[..]);
            return Vec::new();
        }
        let mut counts = vec![0 as Count; self.size];
        root.gather_into_root(&n, &mut counts[..]);
        let (d, total) = displs(&counts);
        let mut buf = vec![0u8; total];
        {
            let mut part = PartitionMut::new(&mut buf[..], &counts[..], &d[..]);
            root.gather_varcount_into_root(&mine[..], &mut part);
        }
        split(buf, &counts)
    }
    fn announce(&mut self, cmd: &[u8]) {
        let root = self.world.process_at_rank(0);
        let mut n = cmd.len() as u64;
        root.broadcast_into(&mut n);
        let mut buf = cmd.to_vec();
        root.broadcast_into(&mut buf[..]);
    }
    fn next_command(&mut self) -> Vec<u8> {
        let root = self.world.process_at_rank(0);
        let mut n = 0u64;
        root.broadcast_into(&mut n);
        let mut buf = vec![0u8; n as usize];
        root.broadcast_into(&mut buf[..]);
        buf
    }
    fn abort(&self, code: i32) -> ! {
        self.world.abort(code)
    }
    fn describe(&self) -> String {
        format!("MPI, {} ranks", self.size)
    }
}
