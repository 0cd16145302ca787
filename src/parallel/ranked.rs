//! [`RankedSimulation`]: a [`Simulation`] on one rank of several. Every rank
//! builds the whole case, keeps its region's particles, and steps them with a
//! [`DomainExchange`].
//!
//! Output on several ranks: each frame is one `.vtu` piece per rank
//! (`particles_NNNNN_RRRR.vtu`, the rank's owned particles; rank 0's also
//! holds the wall markers, which every rank has) and a `.pvtu` index by
//! rank 0 (`particles_NNNNN.pvtu`), which `particles.pvd` lists; probes
//! are reduced over the ranks' owned particles; rank 0 writes the probe
//! table and the summary with global counts. No rank holds the whole
//! frame, so output scales with the run. On one rank the run writes plain
//! `.vtu` frames, gathered exactly as a serial run writes them.

use super::domain_exchange::{DomainExchange, ExchangeCounters};
use super::{Comm, DecompositionKind, Migratable, RebalancePolicy};
use crate::case::Setup;
use crate::linalg::LinearSolver;
use crate::mps::step::{StepFailure, StepStats};
use crate::output::{self, PvdCollection, RunSummary, TimeSeriesCsv};
use crate::particles::Particles;
use crate::sim::{write_frame, FrameArrays, RunFailure, Simulation};
use anyhow::{bail, Context, Result};
use std::path::Path;
use std::time::Instant;

/// One rank's part of a run on several ranks.
pub struct RankedSimulation<const D: usize> {
    pub sim: Simulation<D>,
    pub ex: DomainExchange<D>,
}

impl<const D: usize> RankedSimulation<D> {
    /// Collective: this rank's part of `setup` (the whole case, the same on
    /// every rank), cut as `decomposition` says. `rebalance`: re-cut when
    /// the particle-count imbalance passes its threshold (`None`: never).
    pub fn new(
        mut setup: Setup<D>,
        comm: Box<dyn Comm>,
        decomposition: DecompositionKind,
        rebalance: Option<RebalancePolicy>,
    ) -> Result<Self> {
        if comm.size() > 1 && setup.solver.solver == LinearSolver::Direct {
            bail!(
                "solver.solver = Direct has no distributed version: use Bicgstab on several ranks"
            );
        }
        let mut ex = DomainExchange::split(
            comm.as_ref(),
            &mut setup.particles,
            &setup.params,
            setup.domain,
            decomposition,
            rebalance,
        );
        let mut sim = Simulation::with_comm(setup, comm);
        ex.renew(sim.comm.as_ref(), &mut sim.state);
        Ok(RankedSimulation { sim, ex })
    }

    pub fn comm(&self) -> &dyn Comm {
        self.sim.comm.as_ref()
    }

    /// Collective: one step.
    pub fn step(&mut self) -> Result<StepStats, StepFailure> {
        self.sim.step_with(&mut self.ex)
    }

    /// Collective: steps to `end` without output. Runs on the calling
    /// thread (several thread "ranks" must not each hold a pool worker
    /// while waiting for the others; see `ThreadComm`).
    pub fn run_to(&mut self, end: f64) -> Result<(), RunFailure> {
        while self.sim.time < end - 1e-12 {
            if let Err(failure) = self.step() {
                return Err(RunFailure {
                    step: self.sim.steps + 1,
                    time: self.sim.time,
                    failure,
                    written: String::new(),
                });
            }
        }
        Ok(())
    }

    /// Global ids of this rank's owned particles.
    pub fn owned_ids(&self) -> &[u64] {
        &self.sim.state.particles.id[..self.ex.n_owned()]
    }

    /// Collective: particles over all ranks.
    pub fn global_count(&self) -> usize {
        self.comm().sum_usize(self.ex.n_owned())
    }

    /// Collective: every rank's owned particles, on rank 0 (in id order);
    /// `None` elsewhere.
    pub fn gather(&self) -> Option<Particles<D>> {
        let comm = self.comm();
        let (rank, size) = (comm.rank(), comm.size());
        let p = &self.sim.state.particles;
        let n = self.ex.n_owned();
        let peers: Vec<usize> = if rank == 0 {
            (1..size).collect()
        } else {
            vec![0]
        };
        let msgs: Vec<Vec<u64>> = if rank == 0 {
            vec![Vec::new(); size - 1]
        } else {
            let mut m = Vec::with_capacity(n * p.words());
            for i in 0..n {
                p.pack(i, &mut m);
            }
            vec![m]
        };
        let got = comm.exchange(&peers, &msgs);
        if rank != 0 {
            return None;
        }
        let mut all = Particles::<D>::default();
        for i in 0..n {
            let mut w = Vec::with_capacity(p.words());
            p.pack(i, &mut w);
            all.push_packed(&w);
        }
        let w = p.words();
        for m in &got {
            for item in m.chunks_exact(w) {
                all.push_packed(item);
            }
        }
        let mut order: Vec<u32> = (0..all.len() as u32).collect();
        order.sort_by_key(|&i| all.id[i as usize]);
        all.permute(&order);
        Some(all)
    }

    /// Collective: runs to the end time, writing frames (see the module
    /// docs), and on rank 0 probes and the summary, into `out`. Returns the
    /// summary on rank 0.
    pub fn run(&mut self, out: &Path, quiet: bool) -> Result<Option<RunSummary>> {
        let root = self.comm().is_root();
        // Every rank writes its pieces there; a rank that cannot create it
        // stops every rank (the others would wait for it in the first step).
        let made = std::fs::create_dir_all(out)
            .with_context(|| format!("cannot create output directory {}", out.display()));
        if self.comm().any(made.is_err()) {
            made?;
            bail!(
                "cannot create output directory {} on another rank",
                out.display()
            );
        }
        let mut writer = if root {
            let names: Vec<&str> = self.sim.probes.iter().map(|p| p.name()).collect();
            let probes = TimeSeriesCsv::create(out.join("probes.csv"), &names)?.flush_every(1);
            Some(RootWriter {
                pvd: PvdCollection::new(out.join("particles.pvd")),
                probes,
                frames: 0,
            })
        } else {
            None
        };
        let bar = if root && !quiet {
            indicatif::ProgressBar::new(crate::sim::progress_length(self.sim.end_time))
        } else {
            indicatif::ProgressBar::hidden()
        };
        let started = Instant::now();
        let mut frames = 0;
        self.output(out, writer.as_mut(), &mut frames)?;
        let mut next_output = self.sim.output_interval;
        let end = self.sim.end_time;
        // The state before each step (owned particles and ghosts, matching
        // the halo plan, which a failed step leaves as it was).
        let mut backup = self.sim.state.particles.clone();
        while self.sim.time < end - 1e-12 {
            backup.clone_from(&self.sim.state.particles);
            if let Err(failure) = self.step() {
                bar.abandon();
                let written =
                    self.write_last_good(out, writer.as_mut(), &mut frames, backup, &failure);
                let shared = self.fails_alike(&failure);
                let fail = RunFailure {
                    step: self.sim.steps + 1,
                    time: self.sim.time,
                    failure,
                    written,
                };
                if shared {
                    let wall = started.elapsed().as_secs_f64();
                    self.write_summary(out, writer.as_mut(), wall, Some(fail.to_string()))?;
                }
                return Err(fail.into());
            }
            if self.sim.time >= next_output - 1e-12 || self.sim.time >= end - 1e-12 {
                self.output(out, writer.as_mut(), &mut frames)?;
                next_output += self.sim.output_interval;
            }
            if self.sim.steps.is_multiple_of(10) {
                bar.set_position((self.sim.time * 1000.0) as u64);
            }
        }
        bar.finish();
        let wall = started.elapsed().as_secs_f64();
        self.write_summary(out, writer.as_mut(), wall, None)
    }

    /// Collective: the run's summary with global counts, written by rank 0
    /// (`None` elsewhere); `failure` names why a run stopped early.
    fn write_summary(
        &mut self,
        out: &Path,
        writer: Option<&mut RootWriter>,
        wall: f64,
        failure: Option<String>,
    ) -> Result<Option<RunSummary>> {
        let particles = self.global_count();
        let c = self.ex.counters;
        let migrated = self.comm().sum_usize(c.sent as usize);
        let ghosts = self
            .comm()
            .sum_f64(c.ghost_steps as f64 / c.steps.max(1) as f64);
        let corrections = self.comm().sum_usize(self.sim.wall_corrections as usize);
        let removed = self.comm().sum_usize(self.sim.removed as usize);
        // Rank 0's time in messages and waits (the summary is rank 0's),
        // and every rank's with its owned count: a rank that waits much
        // longer than the others has less work (the cut is off balance).
        let comm_time = self.comm().communication();
        // Per phase, the seconds outside communication calls: the work
        // of each rank, which is where an imbalance shows (wall seconds
        // per phase are alike on every rank, waits included).
        let (t, w) = (&self.sim.times, &self.sim.waits);
        let mine = [
            comm_time.map_or(0.0, |(sec, _)| sec).to_bits(),
            self.ex.n_owned() as u64,
            (t.search - w.search).to_bits(),
            (t.explicit - w.explicit).to_bits(),
            (t.density - w.density).to_bits(),
            (t.assembly - w.assembly).to_bits(),
            (t.solve - w.solve).to_bits(),
            (t.correction - w.correction).to_bits(),
        ];
        let by_rank = self.comm().all_gather_u64(&mine);
        let Some(w) = writer else {
            return Ok(None);
        };
        w.probes.flush()?;
        let mut s = RunSummary::new(
            self.sim.steps,
            wall,
            particles,
            self.sim.solver.total_iterations,
            self.sim.time,
        );
        if corrections > 0 {
            s.warnings.push(format!(
                "{corrections} particle positions were put back inside a wall (safety net; see mps::step)"
            ));
        }
        if removed > 0 {
            s.warnings.push(crate::sim::removed_warning(removed as u64));
        }
        if c.margin_exceeded > 0 {
            s.warnings.push(format!(
                "on {} steps a particle moved more than the halo margin allows ({:.3e} m at most): lower the Courant number",
                c.margin_exceeded, c.largest_move
            ));
        }
        s.insert_extra("ranks", self.comm().size() as u64);
        s.insert_extra("decomposition", self.ex.layout.name());
        s.insert_extra("migrated_particles", migrated as u64);
        s.insert_extra("rebalances", c.rebalances);
        s.insert_extra("mean_ghosts_per_rank", ghosts / self.comm().size() as f64);
        s.insert_extra("wall_corrections", corrections as u64);
        s.insert_extra("removed_particles", removed as u64);
        let t = &self.sim.times;
        s.insert_extra("time_shares", t.shares_json());
        s.insert_extra("amg_builds", self.sim.solver.hierarchy_builds);
        if let Some((seconds, calls)) = comm_time {
            s.insert_extra("communication_seconds", seconds);
            s.insert_extra("communication_calls", calls);
            let waits: Vec<f64> = by_rank.chunks(8).map(|c| f64::from_bits(c[0])).collect();
            s.insert_extra("communication_seconds_by_rank", waits);
        }
        let owned: Vec<u64> = by_rank.chunks(8).map(|c| c[1]).collect();
        s.insert_extra("owned_particles_by_rank", owned);
        // Work seconds per phase (search, explicit, density, assembly,
        // solve, correction) per rank, communication calls excluded.
        let phases: Vec<Vec<f64>> = by_rank
            .chunks(8)
            .map(|c| c[2..].iter().map(|&b| f64::from_bits(b)).collect())
            .collect();
        s.insert_extra("work_seconds_by_rank", phases);
        if let Some(f) = failure {
            s.insert_extra("failure", f);
        }
        output::write_json(&out.join("summary.json"), &s)?;
        Ok(Some(s))
    }

    /// True when every rank's step failed with `failure`'s kind, so that
    /// collectives (a last frame, the summary) can follow: the votes in
    /// the step make all failures shared except a pressure-matrix error
    /// from a rank's own rows.
    fn fails_alike(&self, failure: &StepFailure) -> bool {
        self.comm().size() == 1 || !matches!(failure, StepFailure::Matrix(_))
    }

    /// After a failed step (its time not advanced): puts `backup`, the
    /// state before the step, back and writes it as a frame; returns what
    /// to add to the failure's message. Collective, so only for failures
    /// every rank sees alike ([`Self::fails_alike`]); otherwise nothing is
    /// written (the other ranks would wait for it in the frame's
    /// collectives).
    fn write_last_good(
        &mut self,
        out: &Path,
        writer: Option<&mut RootWriter>,
        frames: &mut usize,
        backup: Particles<D>,
        failure: &StepFailure,
    ) -> String {
        if !self.fails_alike(failure) || !self.sim.write_vtk {
            return String::new();
        }
        self.sim.state.particles = backup;
        let time = self.sim.time;
        let written = if self.comm().size() == 1 {
            self.output_gathered_frame(out, writer)
        } else {
            self.write_pieces(out, *frames).and_then(|name| {
                *frames += 1;
                if let Some(w) = writer {
                    w.pvd.push(time, &name)?;
                }
                Ok(name)
            })
        };
        match written {
            Ok(file) => format!("; last good state (t = {time:.6} s) written to {file}"),
            Err(e) => format!("; writing the last good state failed too: {e:#}"),
        }
    }

    /// Collective: writes frame number `*frames` (when frames are on) and,
    /// on rank 0, a probe row. One rank: gathered plain `.vtu`; several:
    /// pieces and a `.pvtu`.
    fn output(
        &self,
        out: &Path,
        mut writer: Option<&mut RootWriter>,
        frames: &mut usize,
    ) -> Result<()> {
        if self.comm().size() == 1 {
            return self.output_gathered(out, writer);
        }
        let time = self.sim.time;
        if self.sim.write_vtk {
            let name = self.write_pieces(out, *frames)?;
            if let Some(w) = writer.as_deref_mut() {
                w.pvd.push(time, &name)?;
            }
            *frames += 1;
        }
        let values = self.sim.probe_values_in(self.ex.n_owned(), self.comm());
        if let Some(w) = writer {
            w.probes.push(time, &values)?;
        }
        Ok(())
    }

    /// Collective: this rank's piece of frame `frame`, then (rank 0) the
    /// `.pvtu` naming every rank's piece; returns the `.pvtu`'s file name.
    /// A piece that fails to write fails the output on every rank (the
    /// vote is also what keeps the index from naming a piece not yet
    /// renamed into place).
    fn write_pieces(&self, out: &Path, frame: usize) -> Result<String> {
        let comm = self.comm();
        let piece = |r: usize| format!("particles_{frame:05}_{r:04}.vtu");
        let st = &self.sim.state;
        let markers = comm.is_root().then_some(&st.markers);
        let arrays = FrameArrays::new(&st.particles, self.ex.n_owned(), markers);
        let written = arrays.write(&out.join(piece(comm.rank())));
        if comm.any(written.is_err()) {
            written?;
            bail!("writing frame {frame} failed on another rank");
        }
        let name = format!("particles_{frame:05}.pvtu");
        if comm.is_root() {
            let pieces: Vec<String> = (0..comm.size()).map(piece).collect();
            output::write_pvtu(&out.join(&name), &arrays.cloud(), &pieces)?;
        }
        Ok(name)
    }

    /// Collective: gathers the particles and, on rank 0, writes a frame and
    /// a probe row.
    fn output_gathered(&self, out: &Path, writer: Option<&mut RootWriter>) -> Result<()> {
        let all = self.gather();
        let (Some(w), Some(all)) = (writer, all) else {
            return Ok(());
        };
        if self.sim.write_vtk {
            self.write_gathered_frame(out, w, &all)?;
        }
        w.probes
            .push(self.sim.time, &self.sim.probe_values_of(&all))?;
        Ok(())
    }

    /// Rank 0 (one rank): `all` as the next plain `.vtu` frame, listed in
    /// the `.pvd`; returns its file name.
    fn write_gathered_frame(
        &self,
        out: &Path,
        w: &mut RootWriter,
        all: &Particles<D>,
    ) -> Result<String> {
        let name = format!("particles_{:05}.vtu", w.frames);
        write_frame(&out.join(&name), all, &self.sim.state.markers)?;
        w.pvd.push(self.sim.time, &name)?;
        w.frames += 1;
        Ok(name)
    }

    /// Collective (one rank): the gathered frame alone, no probe row;
    /// returns its file name.
    fn output_gathered_frame(&self, out: &Path, writer: Option<&mut RootWriter>) -> Result<String> {
        let all = self.gather();
        let (Some(w), Some(all)) = (writer, all) else {
            return Ok(String::new());
        };
        self.write_gathered_frame(out, w, &all)
    }

    /// This rank's decomposition counters.
    pub fn counters(&self) -> ExchangeCounters {
        self.ex.counters
    }
}

/// Files only rank 0 writes.
struct RootWriter {
    pvd: PvdCollection,
    probes: TimeSeriesCsv,
    frames: usize,
}
