//! `Simulation<D>`: owns the state, the solver and the communicator, runs
//! the step loop with time-step control, and writes output (VTK frames,
//! probes, summary) with a progress bar.
//!
//! Nothing is lost on failure: the state before each step is kept, and when
//! a step fails (non-finite value, escaped particle, PPE not converging) that
//! last good state is written as a final frame before the error is returned
//! with the step, the time, the particle and the reason.

use crate::case::{Probe, Setup};
use crate::dim::to_xyz;
use crate::mps::energy_ledger::EnergyLedger;
use crate::mps::params::MpsParams;
use crate::mps::pressure::PressureSolver;
use crate::mps::state::State;
use crate::mps::step::{advance_with, PhaseTimes, StepFailure, StepStats};
use crate::output::{self, Field, PointCloud, PvdCollection, RunSummary, TimeSeriesCsv};
use crate::parallel::{Comm, NoExchange, SerialComm, StepExchange};
use crate::particles::{Kind, Particles};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A running simulation.
pub struct Simulation<const D: usize> {
    pub state: State<D>,
    pub params: MpsParams<D>,
    pub solver: PressureSolver,
    pub comm: Box<dyn Comm>,
    pub time: f64,
    pub steps: u64,
    pub end_time: f64,
    pub courant: f64,
    pub max_dt: f64,
    pub output_interval: f64,
    pub write_vtk: bool,
    pub probes: Vec<Probe<D>>,
    /// Per probe, its running time average when `output.pressure_average`
    /// applies to it (pressure probes), sampled after every step.
    pub averages: Vec<Option<output::average::WindowMean>>,
    pub sort_interval: usize,
    /// Phase times summed over the run.
    pub times: PhaseTimes,
    /// The part of `times` spent in communication calls (on ranks).
    pub waits: PhaseTimes,
    pub wall_corrections: u64,
    /// Particles removed for leaving the domain box, summed over the run
    /// (this rank's; `mps::state::State::remove_escaped`).
    pub removed: u64,
    pub last: StepStats,
    /// Each part of the step's energy change summed over the run (this
    /// rank's owned particles; zero unless `params.energy_ledger`).
    pub energy: EnergyLedger,
    /// The BEM far field below the particles (hybrid cases).
    pub junction: Option<crate::coupling::Junction<D>>,
    /// Wall seconds spent in the junction's two half-steps (far-field
    /// mat-vecs, marker motion, pressure sampling), summed over the run.
    pub junction_seconds: f64,
}

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
#[error("run failed at step {step}, t = {time:.6} s: {failure}{written}")]
pub struct RunFailure {
    pub step: u64,
    pub time: f64,
    pub failure: StepFailure,
    pub written: String,
}

impl<const D: usize> Simulation<D> {
    pub fn new(setup: Setup<D>) -> Self {
        Self::with_comm(setup, Box::new(SerialComm))
    }

    pub fn with_comm(setup: Setup<D>, comm: Box<dyn Comm>) -> Self {
        // Cells of half the largest radius (see `neighbors`).
        let cell = 0.5 * setup.params.re_max();
        let mut state = State::new(
            setup.particles,
            setup.markers,
            setup.domain,
            cell,
            setup.params.re_max(),
        );
        state.set_motion(setup.motion);
        state.stop_on_exit = setup.stop_on_exit;
        Simulation {
            junction: setup.junction,
            junction_seconds: 0.0,
            state,
            solver: PressureSolver::new(setup.solver.clone()),
            params: setup.params,
            comm,
            time: 0.0,
            steps: 0,
            end_time: setup.end_time,
            courant: setup.courant,
            max_dt: setup.max_dt,
            output_interval: setup.output_interval,
            write_vtk: setup.write_vtk,
            averages: setup
                .probes
                .iter()
                .map(|p| match (p, setup.pressure_average) {
                    (Probe::Pressure { .. }, Some(w)) => Some(output::average::WindowMean::new(w)),
                    _ => None,
                })
                .collect(),
            probes: setup.probes,
            sort_interval: setup.sort_interval,
            times: PhaseTimes::default(),
            waits: PhaseTimes::default(),
            wall_corrections: 0,
            removed: 0,
            last: StepStats::default(),
            energy: EnergyLedger::default(),
        }
    }

    /// Time step: Courant limit on the fastest particle, the viscous limit
    /// `0.2 l0²/ν`, and `max_dt`.
    pub fn dt(&self) -> f64 {
        let umax = self
            .state
            .particles
            .velocity
            .iter()
            .map(|u| u.norm())
            .fold(0.0, f64::max);
        let umax = self.comm.max_f64(umax);
        let l0 = self.params.spacing;
        let mut dt = self.max_dt;
        if umax > 0.0 {
            dt = dt.min(self.courant * l0 / umax);
        }
        if self.params.viscosity > 0.0 {
            dt = dt.min(0.2 * l0 * l0 / self.params.viscosity);
        }
        dt
    }

    /// One step of size `dt()`.
    pub fn step(&mut self) -> Result<StepStats, StepFailure> {
        self.step_with(&mut NoExchange)
    }

    /// One step on one rank of several (`ex`: see `parallel::exchange`).
    pub fn step_with(&mut self, ex: &mut dyn StepExchange<D>) -> Result<StepStats, StepFailure> {
        if self.sort_interval > 0
            && self.steps > 0
            && self.steps.is_multiple_of(self.sort_interval as u64)
        {
            // Reordering changes the unknowns' order: the kept AMG hierarchy
            // no longer matches, so it is rebuilt.
            ex.sort_by_cell(self.comm.as_ref(), &mut self.state);
            self.solver.invalidate();
        }
        // The run lands exactly on the end time. The approach is split
        // evenly over the last two steps: a sliver of a step would make the
        // PPE's density term (`∝ 1/Δt²`) correct a whole step's density
        // error in that sliver, a velocity spike ∝ 1/Δt.
        let remaining = self.end_time - self.time;
        let dt = self.dt();
        let dt = if remaining <= 0.0 || remaining >= 2.0 * dt {
            dt
        } else if remaining > dt {
            0.5 * remaining
        } else {
            remaining
        };
        // Thin plates: sides are those at the start of the step. Moving
        // walls: placed where x* is, at the step's end time (Predictor) or
        // its middle (Midpoint, and moved on to the end after the step).
        self.state.begin_step();
        self.state
            .move_walls(self.time + self.params.scheme.drift_before_solve() * dt);
        if let Some(j) = self.junction.as_mut() {
            let started = Instant::now();
            j.advance_markers(&mut self.state.markers, dt);
            self.state.markers_moved();
            self.junction_seconds += started.elapsed().as_secs_f64();
        }
        let stats = advance_with(
            &mut self.state,
            &self.params,
            &mut self.solver,
            dt,
            self.comm.as_ref(),
            ex,
        )?;
        if let Some(j) = self.junction.as_mut() {
            let started = Instant::now();
            let s = &self.state;
            let owned = ex.owned(s.particles.len());
            j.take_pressure(
                &s.particles.pressure,
                &s.grid,
                &s.markers,
                owned,
                self.comm.as_ref(),
            )
            .map_err(StepFailure::Junction)?;
            self.junction_seconds += started.elapsed().as_secs_f64();
        }
        // The midpoint scheme solved with the walls at the step's middle;
        // the particles have drifted to its end, so the walls follow them
        // there for what is read between steps (frames, wall forces, the
        // next step's start).
        if self.params.scheme.drift_before_solve() < 1.0 {
            self.state.move_walls(self.time + dt);
        }
        self.time += dt;
        self.steps += 1;
        self.times.add(&stats.times);
        self.waits.add(&stats.waits);
        self.wall_corrections += stats.wall_corrections as u64;
        self.removed += stats.removed as u64;
        self.energy.add(&stats.energy);
        self.last = stats;
        let owned = ex.owned(self.state.particles.len());
        self.sample_averages(owned);
        Ok(stats)
    }

    /// Probe values in the order of `probes` (time-averaged ones as their
    /// running mean once they have a sample).
    pub fn probe_values(&self) -> Vec<f64> {
        self.probe_values_of(&self.state.particles)
    }

    /// Probe values over `particles` (on several ranks: all of them,
    /// gathered), with the walls at the current time.
    pub fn probe_values_of(&self, particles: &Particles<D>) -> Vec<f64> {
        self.probes
            .iter()
            .zip(&self.averages)
            .map(|(p, avg)| match avg.as_ref().and_then(|a| a.mean()) {
                Some(mean) => mean,
                None => self.instantaneous(p, particles),
            })
            .collect()
    }

    /// Collective: probe values over the first `n_owned` particles of every
    /// rank (the owned ones; ghosts would count twice), with the walls at
    /// the current time; time-averaged probes as their running mean once
    /// they have a sample (the same on every rank: each sample was reduced
    /// over the ranks).
    pub fn probe_values_in(&self, n_owned: usize, comm: &dyn Comm) -> Vec<f64> {
        self.probes
            .iter()
            .zip(&self.averages)
            .map(|(probe, avg)| match avg.as_ref().and_then(|a| a.mean()) {
                Some(mean) => mean,
                None => self.instantaneous_in(probe, n_owned, comm),
            })
            .collect()
    }

    /// Collective: one probe's value now over every rank's first `n_owned`
    /// particles (on one rank, all of them: equal to [`Self::instantaneous`]
    /// bit for bit).
    fn instantaneous_in(&self, probe: &Probe<D>, n_owned: usize, comm: &dyn Comm) -> f64 {
        let p = &self.state.particles;
        output::probes::evaluate_in(
            &self.carried_probe(probe),
            &p.position[..n_owned],
            &p.pressure[..n_owned],
            &p.velocity[..n_owned],
            &self.energy,
            self.params.spacing,
            comm,
        )
    }

    fn instantaneous(&self, probe: &Probe<D>, particles: &Particles<D>) -> f64 {
        let p = self.carried_probe(probe);
        output::probes::evaluate(&p, particles, &self.energy, self.params.spacing)
    }

    /// Feeds the time-averaged probes their value after a step.
    /// Collective on several ranks (`n_owned`: this rank's owned
    /// particles): every rank gets the same sample, so the means agree.
    fn sample_averages(&mut self, n_owned: usize) {
        for k in 0..self.probes.len() {
            if self.averages[k].is_some() {
                let v = self.instantaneous_in(&self.probes[k], n_owned, self.comm.as_ref());
                if let Some(a) = self.averages[k].as_mut() {
                    a.push(self.time, v);
                }
            }
        }
    }

    /// A probe fixed to a moving wall, placed where the wall has carried it.
    fn carried_probe(&self, probe: &Probe<D>) -> Probe<D> {
        let bodies = &self.state.motion.bodies;
        let mut p = probe.clone();
        match &mut p {
            Probe::Pressure {
                point,
                follows: Some(b),
                ..
            } => *point = bodies[*b].at(self.time).point(point)[0],
            Probe::WaterHeight {
                at,
                follows: Some(b),
                ..
            } => {
                let mut x = crate::dim::Vector::<D>::zeros();
                for (k, a) in at.iter().enumerate() {
                    x[k] = *a;
                }
                let moved = bodies[*b].at(self.time).point(&x)[0];
                for (k, a) in at.iter_mut().enumerate() {
                    *a = moved[k];
                }
            }
            _ => {}
        }
        p
    }

    /// Runs to the end time without output (tests, benchmarks).
    pub fn run_to(&mut self, end: f64) -> Result<(), RunFailure> {
        crate::parallel::run_on_pool(|| self.run_to_here(end))
    }

    fn run_to_here(&mut self, end: f64) -> Result<(), RunFailure> {
        while self.time < end - 1e-12 {
            if let Err(failure) = self.step() {
                return Err(RunFailure {
                    step: self.steps + 1,
                    time: self.time,
                    failure,
                    written: String::new(),
                });
            }
        }
        Ok(())
    }

    /// Runs to `end_time`, writing frames, probes and the summary into `out`.
    pub fn run(&mut self, out: &Path, quiet: bool) -> Result<RunSummary> {
        let bar = progress_bar(self.end_time, quiet);
        self.run_with_bar(out, bar)
    }

    /// [`run`](Self::run) reporting to a given bar (one of several in a
    /// parameter study). Its length must be [`progress_length`] of the end
    /// time: the position is the simulated time in ms.
    pub fn run_with_bar(&mut self, out: &Path, bar: indicatif::ProgressBar) -> Result<RunSummary> {
        crate::parallel::run_on_pool(|| self.run_here(out, bar))
    }

    fn run_here(&mut self, out: &Path, bar: indicatif::ProgressBar) -> Result<RunSummary> {
        std::fs::create_dir_all(out)
            .with_context(|| format!("cannot create output directory {}", out.display()))?;
        let mut writer = FrameWriter::new(out, self.write_vtk)?;
        let names: Vec<&str> = self.probes.iter().map(|p| p.name()).collect();
        let mut probes = TimeSeriesCsv::create(out.join("probes.csv"), &names)?.flush_every(1);
        let started = Instant::now();
        writer.frame(self.time, &self.state)?;
        probes.push(self.time, &self.probe_values())?;
        let mut next_output = self.output_interval;
        let mut backup = self.state.particles.clone();
        let mut warnings = Vec::new();
        while self.time < self.end_time - 1e-12 {
            backup.clone_from(&self.state.particles);
            let backup_time = self.time;
            if let Err(failure) = self.step() {
                self.state.particles = backup;
                let written = match writer.frame(backup_time, &self.state) {
                    Ok(file) if file.is_empty() => format!(
                        "; the last good state (t = {backup_time:.6} s) was not written: frames are off (output.vtk: false)"
                    ),
                    Ok(file) => {
                        format!("; last good state (t = {backup_time:.6} s) written to {file}")
                    }
                    Err(e) => format!("; writing the last good state failed too: {e:#}"),
                };
                bar.abandon();
                let fail = RunFailure {
                    step: self.steps + 1,
                    time: backup_time,
                    failure,
                    written,
                };
                let mut summary = self.summary(started.elapsed().as_secs_f64(), warnings);
                summary.insert_extra("failure", fail.to_string());
                output::write_json(&out.join("summary.json"), &summary)?;
                return Err(fail.into());
            }
            if self.time >= next_output - 1e-12 || self.time >= self.end_time - 1e-12 {
                writer.frame(self.time, &self.state)?;
                probes.push(self.time, &self.probe_values())?;
                next_output += self.output_interval;
            }
            if self.steps.is_multiple_of(10) || self.time >= self.end_time - 1e-12 {
                let elapsed = started.elapsed().as_secs_f64();
                bar.set_position((self.time * 1000.0) as u64);
                bar.set_message(format!(
                    "dt {:.2e} s | {:.0} steps/s | PPE {} it",
                    self.dt(),
                    self.steps as f64 / elapsed.max(1e-9),
                    self.last.ppe_iterations
                ));
            }
        }
        bar.finish();
        probes.flush()?;
        if self.wall_corrections > 0 {
            warnings.push(format!(
                "{} particle positions were put back inside a wall (safety net; see mps::step)",
                self.wall_corrections
            ));
        }
        if self.removed > 0 {
            warnings.push(removed_warning(self.removed));
        }
        let summary = self.summary(started.elapsed().as_secs_f64(), warnings);
        output::write_json(&out.join("summary.json"), &summary)?;
        Ok(summary)
    }

    fn summary(&self, wall_seconds: f64, warnings: Vec<String>) -> RunSummary {
        let mut s = RunSummary::new(
            self.steps,
            wall_seconds,
            self.state.particles.len(),
            self.solver.total_iterations,
            self.time,
        );
        s.warnings = warnings;
        let t = &self.times;
        s.insert_extra("time_shares", t.shares_json());
        s.insert_extra("wall_corrections", self.wall_corrections);
        s.insert_extra("removed_particles", self.removed);
        s.insert_extra("amg_builds", self.solver.hierarchy_builds);
        s.insert_extra("wall_markers", self.state.markers.len() as u64);
        if let Some(j) = &self.junction {
            // The far field's cost next to the particles': its share of
            // the run, and the once-inverted map it holds.
            s.insert_extra(
                "junction",
                serde_json::json!({
                    "nodes": j.len(),
                    "seconds": self.junction_seconds,
                    "share_of_run": self.junction_seconds / wall_seconds.max(1e-12),
                    "map_bytes": j.map_bytes(),
                }),
            );
        }
        s
    }
}

/// Length of a run's progress bar: the end time in ms.
pub fn progress_length(end: f64) -> u64 {
    (end * 1000.0) as u64
}

fn progress_bar(end: f64, quiet: bool) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(progress_length(end));
    let style =
        indicatif::ProgressStyle::with_template("{bar:30} t = {pos} / {len} ms  {msg}  ETA {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

/// Writes numbered `.vtu` frames (fluid particles then wall markers) and
/// keeps `particles.pvd` listing them.
struct FrameWriter {
    dir: PathBuf,
    pvd: PvdCollection,
    count: usize,
    enabled: bool,
    /// Time and file of the last frame, so the same state is not written twice
    /// (a failure right after an output step).
    last: Option<(f64, String)>,
}

impl FrameWriter {
    fn new(dir: &Path, enabled: bool) -> Result<Self> {
        Ok(FrameWriter {
            dir: dir.to_path_buf(),
            pvd: PvdCollection::new(dir.join("particles.pvd")),
            count: 0,
            enabled,
            last: None,
        })
    }

    fn frame<const D: usize>(&mut self, time: f64, state: &State<D>) -> Result<String> {
        if !self.enabled {
            return Ok(String::new());
        }
        if let Some((t, file)) = &self.last {
            if *t == time {
                return Ok(file.clone());
            }
        }
        let name = format!("particles_{:05}.vtu", self.count);
        write_frame(&self.dir.join(&name), &state.particles, &state.markers)?;
        self.pvd.push(time, &name)?;
        self.count += 1;
        let file = self.dir.join(&name).display().to_string();
        self.last = Some((time, file.clone()));
        Ok(file)
    }
}

/// One `.vtu` with fluid particles (kind 0) then wall markers (kind 1).
pub fn write_frame<const D: usize>(
    path: &Path,
    p: &Particles<D>,
    m: &crate::boundary::WallMarkers<D>,
) -> Result<()> {
    FrameArrays::new(p, p.len(), Some(m)).write(path)
}

/// The arrays of a frame: the first `n` particles of `p`, then the wall
/// markers when given (a piece of a frame on several ranks holds its
/// rank's owned particles, and one piece the markers).
pub struct FrameArrays {
    points: Vec<[f64; 3]>,
    velocity: Vec<[f64; 3]>,
    normal: Vec<[f64; 3]>,
    pressure: Vec<f64>,
    nd: Vec<f64>,
    kind: Vec<u8>,
    surface: Vec<u8>,
    id: Vec<i64>,
}

impl FrameArrays {
    pub fn new<const D: usize>(
        p: &Particles<D>,
        n: usize,
        markers: Option<&crate::boundary::WallMarkers<D>>,
    ) -> Self {
        let empty = crate::boundary::WallMarkers::<D>::default();
        let m = markers.unwrap_or(&empty);
        arrays(p, n, m)
    }

    /// The point cloud over these arrays (also the template of a `.pvtu`).
    pub fn cloud(&self) -> PointCloud<'_> {
        PointCloud::new(&self.points)
            .with("pressure", Field::F64(&self.pressure))
            .with("velocity", Field::Vec3(&self.velocity))
            .with("kind", Field::U8(&self.kind))
            .with("number_density", Field::F64(&self.nd))
            .with("free_surface", Field::U8(&self.surface))
            .with("id", Field::I64(&self.id))
            .with("normal", Field::Vec3(&self.normal))
    }

    /// Writes them as one `.vtu`, atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        output::write_vtu(path, &self.cloud())
    }
}

fn arrays<const D: usize>(
    p: &Particles<D>,
    n: usize,
    m: &crate::boundary::WallMarkers<D>,
) -> FrameArrays {
    let total = n + m.len();
    let points: Vec<[f64; 3]> = p.position[..n]
        .iter()
        .chain(&m.position)
        .map(to_xyz)
        .collect();
    // Markers of walls at rest store no velocity (`WallMarkers::velocity_of`).
    let velocity: Vec<[f64; 3]> = p.velocity[..n]
        .iter()
        .copied()
        .chain((0..m.len()).map(|k| m.velocity_of(k)))
        .map(|u| to_xyz(&u))
        .collect();
    let normal: Vec<[f64; 3]> = std::iter::repeat_n([0.0; 3], n)
        .chain(m.normal.iter().map(to_xyz))
        .collect();
    let mut pressure = p.pressure[..n].to_vec();
    pressure.resize(total, 0.0);
    let mut nd = p.number_density[..n].to_vec();
    nd.resize(total, 0.0);
    let kind: Vec<u8> = std::iter::repeat_n(Kind::Fluid as u8, n)
        .chain(std::iter::repeat_n(Kind::WallMarker as u8, m.len()))
        .collect();
    let surface: Vec<u8> = p.free_surface[..n]
        .iter()
        .map(|&s| s as u8)
        .chain(std::iter::repeat_n(0, m.len()))
        .collect();
    // Markers get ids after the largest particle id, tagged negative so
    // they never collide with particle ids.
    let id: Vec<i64> = p.id[..n]
        .iter()
        .map(|&i| i as i64)
        .chain((0..m.len() as i64).map(|k| -(k + 1)))
        .collect();
    FrameArrays {
        points,
        velocity,
        normal,
        pressure,
        nd,
        kind,
        surface,
        id,
    }
}

/// The run's warning for particles removed at the domain box.
pub fn removed_warning(removed: u64) -> String {
    format!(
        "{removed} particle(s) left the domain box and were removed (spray out of an open tank; set `domain` wider to keep them in the run)"
    )
}
