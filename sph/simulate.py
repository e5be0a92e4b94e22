"""The time loop: one step is a short sequence of named phases (docs/methods.md §1)."""
import math
import time
from collections import OrderedDict

import numpy as np

from . import diagnostics, turbulence
from .kernels import cubic_w
from .neighbors import CellList, Grid, NeighborList, bounding_box, inside_box, permute_rows
from .scenes import build_scene
from .scenes.build import WALL_GAP
from .scenes.emitter import Emitter, kinematic_inflow
from .solvers import dfsph
from .solvers.forces import (add_viscosity, advance_position, advance_velocity, particle_volumes,
                             predicted_speed_squared, serial_max, set_gravity, speed_squared)

# The phases of one step, in order (each timed under its name; docs/methods.md §1), and the
# output-time diagnostics, timed outside the step.
PHASES = ["neighbors", "density", "factors", "divergence_solve", "gravity", "turbulence",
          "viscosity", "time_step", "predict_velocity", "density_solve", "integration",
          "diagnostics"]
MAX_CELLS = 64_000_000


class State:
    """Structure of arrays for the fluid (first n of capacity) and the boundary particles."""

    def __init__(self, scene, built, capacity):
        r = scene["particle_radius"]
        self.radius = r
        self.spacing = 2 * r
        self.support = 4 * r
        self.density0 = scene["density0"]
        self.vol = scene["fluid_volume_factor"] * self.spacing ** 3     # V = m/ρ0
        self.mass = self.density0 * self.vol
        self.gravity = np.array(scene["gravity"])
        self.n = len(built["x"])
        cap = capacity
        self.capacity = cap
        z3 = lambda: np.zeros((cap, 3))
        z1 = lambda: np.zeros(cap)
        self.x, self.v, self.a, self.dv, self.curl = z3(), z3(), z3(), z3(), z3()
        self.grad_sum = z3()                # G_i = Σ_F V_j ∇W_ij + Σ_B V_b ∇W_ib
        self.x[:self.n] = built["x"]
        self.v[:self.n] = built["v"]
        self.rho, self.factor, self.div, self.source, self.error, self.k = (z1() for _ in range(6))
        self.warm_div, self.warm_density = z1(), z1()   # last κ_v·Δt, κ·Δt²: warm starts
        self.speed2 = z1()
        self.volume = z1()                  # V_i = m/ρ_i (viscosity)
        self.tmp = np.zeros((4, cap))
        self.n_neighbors = np.zeros(cap, dtype=np.int64)
        self.xb = built["xb"]
        self.x0_b = self.xb.copy()
        self.v_b = np.zeros_like(self.xb)
        self.vol_b = built["vol_b"]
        self.body = built["body"]
        self.ff = NeighborList(cap, self.support)
        self.fb = NeighborList(cap, self.support, pairs_per_point=8, with_weight=True)
        self.dt = scene["max_time_step"]
        self.time = 0.0
        per = scene["periodic"]
        self.periodic = np.array(per["axes"], dtype=np.bool_)
        self.period_lo = np.array(per["min"])
        self.period = np.where(self.periodic, np.array(per["max"]) - self.period_lo, 0.0)


class Diverged(Exception):
    """The run left the physical range; carries the reason."""


class Simulation:
    def __init__(self, scene):
        self.scene = scene
        built = build_scene(scene)
        r = scene["particle_radius"]
        self.emitter = Emitter(scene["emitter"], 2 * r) if scene["emitter"]["enabled"] else None
        extra = self.emitter.capacity(scene["end_time"]) if self.emitter else 0
        self.st = State(scene, built, capacity=len(built["x"]) + extra)
        rb = scene["removal_box"]
        self.removal = (np.array(rb["min"]), np.array(rb["max"])) if rb["enabled"] else None
        self.model = turbulence.create(scene["turbulence"], self.st.capacity)
        self.falling = [(n, b) for n, b in enumerate(scene["boundaries"])
                        if b.get("motion") == "fall"]
        self.falling_sel = [np.flatnonzero(self.st.body == n) for n, _ in self.falling]
        self.grid = None
        self.grid_bounds = None
        self.cells_f = CellList(self.st.capacity)
        self.cells_b = CellList(len(self.st.xb))
        self.step_count = 0
        self.timers = OrderedDict((p, 0.0) for p in PHASES)
        self.phase_list = self.phases()
        self.last = {"density_iterations": 0, "divergence_iterations": 0,
                     "density_error_avg": 0.0, "density_error_max": 0.0}
        self.iteration_sums = {"density": 0, "divergence": 0}
        self.n_emitted = 0
        self.n_removed = 0
        self.update_bodies(0.0)
        self.emit()
        self.speed_limit = scene["speed_limit"] or 10.0 * self.reference_speed()
        self.domain = self.fluid_domain()
        self.neighbor_search()
        self.compute_density()
        self.st.dt = self.time_step()

    # --- scene quantities -------------------------------------------------------------
    def reference_speed(self):
        """v_ref = max(√(2|g|H), max initial speed, fastest solid's impact speed)."""
        st = self.st
        pts = np.concatenate([st.x[:st.n], st.xb]) if len(st.xb) else st.x[:st.n]
        g = float(np.linalg.norm(st.gravity))
        H = float(np.ptp(pts[:, 1])) if len(pts) else 0.0
        v0 = float(np.sqrt((st.v[:st.n] ** 2).sum(axis=1).max())) if st.n else 0.0
        u = self.emitter.speed if self.emitter else 0.0
        return max(math.sqrt(2 * g * H), v0, u, 1e-3)

    def fluid_domain(self):
        """Where fluid may be without a removal box: the solids' bounding box grown by two
        supports, open upwards (against gravity) and along periodic axes; None = anywhere."""
        st = self.st
        if self.removal is not None or not len(st.xb):
            return None
        lo = st.xb.min(axis=0) - 2 * st.support
        hi = st.xb.max(axis=0) + 2 * st.support
        up = int(np.argmax(-st.gravity)) if np.any(st.gravity) else -1
        if up >= 0:
            hi[up] = np.inf
        lo[st.periodic] = -np.inf
        hi[st.periodic] = np.inf
        return lo, hi

    def update_bodies(self, t):
        """Kinematic solids: y(t) = y0 − ½gt², v = −gt, until the bottom is 2 d above the floor
        (room for one layer of water at rest density, which a sampled solid cannot expel),
        then at rest."""
        st = self.st
        g = -st.gravity[1]
        for (n, b), sel in zip(self.falling, self.falling_sel):
            drop = max(b["min"][1] - (b["floor"] + 2 * WALL_GAP * st.spacing), 0.0)
            t_stop = math.sqrt(2 * drop / g) if g > 0 else math.inf
            tt = min(t, t_stop)
            st.xb[sel, 1] = st.x0_b[sel, 1] - 0.5 * g * tt * tt
            st.v_b[sel, 1] = -g * t if t < t_stop else 0.0

    # --- phases ----------------------------------------------------------------------
    def neighbor_search(self):
        st = self.st
        h = st.support
        lo = np.full(3, np.inf)
        hi = np.full(3, -np.inf)
        bounding_box(st.x, st.n, lo, hi)
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise Diverged("non-finite particle position")
        if self.domain is not None and (np.any(lo < self.domain[0]) or np.any(hi > self.domain[1])):
            raise Diverged(f"fluid left the domain bounded by the solids (fluid spans "
                           f"{np.round(lo, 3).tolist()}–{np.round(hi, 3).tolist()} m)")
        moving = bool(self.falling)
        g = self.grid
        if g is None or np.any(lo < g.origin) or np.any(hi >= g.origin + g.cell * g.dims):
            blo, bhi = lo.copy(), hi.copy()
            if len(st.xb):
                bounding_box(st.xb, len(st.xb), blo, bhi)
            margin = 4 * h
            blo -= margin
            bhi += margin
            if np.prod(np.maximum((bhi - blo) / h, 1.0)) > MAX_CELLS:
                raise Diverged("particles left the domain (grid would exceed "
                               f"{MAX_CELLS} cells)")
            blo = np.where(st.periodic, st.period_lo, blo)
            self.grid_bounds = (blo, bhi)        # checkpointed: the layout fixes the cell order
            self.grid = Grid(blo, bhi, h, st.periodic, st.period)
            moving = True
        self.cells_f.build(self.grid, st.x, st.n)
        self.sort_by_cell()
        self.lists_current = True
        st.ff.build(st.x, st.n, st.x, self.cells_f, True, self.cells_f)
        if len(st.xb):
            if moving:
                self.cells_b.build(self.grid, st.xb, len(st.xb))
            st.fb.build(st.x, st.n, st.xb, self.cells_b, False, self.cells_f,
                        source_weight=st.vol_b)     # V_b per pair: no gather in the solver
        else:
            st.fb.start[:st.n + 1] = 0
            st.fb.nnz = 0

    def sort_by_cell(self):
        """Permute every per-particle array (method state included) into cell order, so that
        neighbour loops read memory nearly in sequence."""
        n = self.st.n
        self.permute_fluid(self.cells_f.cell_particles, n)
        self.cells_f.mark_sorted(n)

    def permute_fluid(self, order, m):
        """Every per-particle array (method state included): new i <- old order[i], i < m."""
        st = self.st
        for a in (st.x, st.v):
            permute_rows(a, order, m, st.dv)
        col = st.tmp[0].reshape(-1, 1)
        for a in (st.warm_div, st.warm_density):
            permute_rows(a.reshape(-1, 1), order, m, col)
        self.model.permute(order, m)

    def compute_density(self):
        st = self.st
        dfsph.compute_density(st.n, st.mass, cubic_w(0.0, st.support), st.ff.start, st.ff.w,
                              st.fb.start, st.fb.source_weight, st.fb.w, st.density0, st.rho,
                              st.n_neighbors)

    def compute_factors(self):
        st = self.st
        dfsph.compute_factors(st.n, st.vol, st.ff.start, st.ff.grad, st.fb.start,
                              st.fb.source_weight, st.fb.grad, st.factor, st.grad_sum)

    def divergence_solve(self):
        """Make the velocity divergence-free (DFSPH divergence solve, docs/methods.md §1)."""
        sp = self.scene["solver"]
        if sp["divergence_solve"]:
            it, _, _ = dfsph.divergence_solve(self.st, sp)
            self.last["divergence_iterations"] = it
            self.iteration_sums["divergence"] += it

    def gravity(self):
        """a_i = g: the non-pressure accelerations start from gravity."""
        set_gravity(self.st.n, self.st.gravity, self.st.a)

    def turbulence(self):
        """The turbulence method's stage (docs/methods.md §2, §3): may add to a, change v."""
        self.model.apply(self.st)

    def viscosity(self):
        """a_i += ν ∇²v_i, the explicit standard viscosity (docs/methods.md §1)."""
        st = self.st
        if self.scene["viscosity"] > 0:
            particle_volumes(st.n, st.mass, st.rho, st.volume)
            add_viscosity(st.n, st.x, st.v, st.volume, self.scene["viscosity"], st.support,
                          st.ff.start, st.ff.index, st.ff.grad, st.periodic, st.period, st.a)

    def update_time_step(self):
        """Δt of this step from the CFL condition (after the non-pressure accelerations)."""
        self.st.dt = self.time_step()

    def predict_velocity(self):
        """v* = v + Δt a (the non-pressure accelerations)."""
        st = self.st
        advance_velocity(st.n, st.v, st.a, st.dt)

    def density_solve(self):
        """Correct v* so that ρ = ρ0 after the position update (DFSPH density solve)."""
        it, avg, mx = dfsph.density_solve(self.st, self.scene["solver"])
        self.last.update(density_iterations=it, density_error_avg=avg, density_error_max=mx)
        self.iteration_sums["density"] += it

    def max_speed(self, ahead=False):
        """max |v| over the fluid (ahead: |v + Δt a|, Δt the last step's and a after the
        non-pressure stage, the CFL speed as in the reference), and the fastest solid's speed."""
        st = self.st
        if ahead:
            predicted_speed_squared(st.n, st.v, st.a, st.dt, st.speed2)
        else:
            speed_squared(st.n, st.v, st.speed2)
        vmax = math.sqrt(serial_max(st.speed2, st.n))
        if self.falling:
            vmax = max(vmax, float(np.abs(st.v_b[:, 1]).max()))
        return vmax

    def time_step(self):
        """CFL Δt = c·0.4·d/max|v + Δt a|, ≤ max_time_step and ≤ 0.125 d²/ν."""
        sc, st = self.scene, self.st
        if sc["fixed_time_step"] > 0:
            return sc["fixed_time_step"]
        vmax = self.max_speed(ahead=True)
        if not math.isfinite(vmax):
            raise Diverged("non-finite velocity")
        dt = sc["max_time_step"]
        if vmax > 0:
            dt = min(dt, sc["cfl_factor"] * 0.4 * st.spacing / vmax)
        if sc["viscosity"] > 0:
            dt = min(dt, 0.125 * st.spacing ** 2 / sc["viscosity"])
        if dt < sc["min_time_step"]:
            raise Diverged(f"time step {dt:.3g} s fell below min_time_step "
                           f"{sc['min_time_step']:.3g} s (max speed {vmax:.3g} m/s)")
        return dt

    def integrate(self):
        st = self.st
        if self.emitter is not None:
            e = self.emitter
            kinematic_inflow(st.n, st.x, st.v, st.warm_div, st.warm_density, e.origin, e.hi, e.speed)
        advance_position(st.n, st.x, st.v, st.dt, st.periodic, st.period_lo, st.period)
        st.time += st.dt
        self.update_bodies(st.time)
        self.remove_outflow()
        self.emit()
        self.check()

    def remove_outflow(self):
        """Deactivate fluid particles outside the removal box (stable compaction)."""
        if self.removal is None:
            return
        st = self.st
        keep = self.cells_f.cell_id            # scratch: free between neighbour searches
        m = inside_box(st.x, st.n, self.removal[0], self.removal[1], keep)
        if m == st.n:
            return
        self.permute_fluid(keep, m)
        self.n_removed += st.n - m
        st.n = m
        self.lists_current = False

    def emit(self):
        """Append the layers due by now, moved on by the time since their emission."""
        if self.emitter is None:
            return
        st, e = self.st, self.emitter
        for t_k in e.due(st.time):
            lo, k = st.n, len(e.layer)
            if lo + k > st.capacity:
                raise Diverged(f"emitter capacity {st.capacity} exceeded")
            st.x[lo:lo + k] = e.layer
            st.x[lo:lo + k, 0] += e.speed * (st.time - t_k)
            st.v[lo:lo + k] = 0.0
            st.v[lo:lo + k, 0] = e.speed
            st.warm_div[lo:lo + k] = 0.0
            st.warm_density[lo:lo + k] = 0.0
            self.model.reset(lo, lo + k)
            st.n += k
            self.n_emitted += k
            self.lists_current = False

    def check(self):
        """Divergence guard: NaN/inf or a speed above the scene's bound stops the run."""
        vmax = self.max_speed()
        if not math.isfinite(vmax):
            raise Diverged("non-finite velocity")
        if vmax > self.speed_limit:
            raise Diverged(f"max speed {vmax:.4g} m/s exceeded the bound {self.speed_limit:.4g} m/s")

    # --- one step --------------------------------------------------------------------
    def phases(self):
        """(name, phase) pairs of one step, in order; the names are PHASES' first entries."""
        return [("neighbors", self.neighbor_search), ("density", self.compute_density),
                ("factors", self.compute_factors), ("divergence_solve", self.divergence_solve),
                ("gravity", self.gravity), ("turbulence", self.turbulence),
                ("viscosity", self.viscosity), ("time_step", self.update_time_step),
                ("predict_velocity", self.predict_velocity),
                ("density_solve", self.density_solve), ("integration", self.integrate)]

    def step(self):
        """One time step: every phase in order, each timed under its own name."""
        timers, clock = self.timers, time.perf_counter
        for name, phase in self.phase_list:
            t0 = clock()
            phase()
            timers[name] += clock() - t0
        self.step_count += 1

    def refresh_lists(self):
        """Neighbour lists and densities for output after particles were emitted or removed."""
        if not self.lists_current:
            self.neighbor_search()
            self.compute_density()

    def row(self):
        """One row of energy.csv for the current state."""
        st = self.st
        t0 = time.perf_counter()
        self.refresh_lists()
        e = diagnostics.energies(st, self.model.omega)
        self.timers["diagnostics"] += time.perf_counter() - t0
        row = {"time": st.time, "n_fluid": st.n, "n_emitted": self.n_emitted,
               "n_removed": self.n_removed, "dt": st.dt}
        row.update(e)
        row.update(self.last)
        return row


class Interrupted(Exception):
    """A stop was requested (SIGTERM/SIGINT); the state at the end of a step was checkpointed."""


def run(scene, progress=None, frame_dir=None, checkpoint=None, every=None, resume=False,
        stop_requested=None):
    """Run a validated scene to its end time. Returns (rows, timing_rows, summary, sim).

    frame_dir: with frames.fps > 0, write frame_dir/frames/*.vtp and frames.json.
    progress: a sph.progress.Progress, or None for silence.
    checkpoint: path of the checkpoint file; one is written every `every` wall seconds
    (None: never on a timer) and when stop_requested() turns true, which raises Interrupted.
    resume: continue from the checkpoint when the file exists.
    """
    from . import checkpoint as ckpt
    wall0 = time.perf_counter()
    sim = Simulation(scene)
    frames = None
    if frame_dir is not None and scene["frames"]["fps"] > 0:
        from .frames import FrameWriter
        frames = FrameWriter(frame_dir, scene["frames"]["fps"])
    interval = scene["output_interval"]
    end = scene["end_time"]
    if resume and checkpoint is not None and checkpoint.exists():
        rec = ckpt.restore(sim, *ckpt.load(checkpoint, scene))
        if frames is not None:
            frames.restore(rec["frames"])
        rec["resumed"] = rec.get("resumed", 0) + 1
    else:
        if frames is not None:
            frames.write(sim)
        rec = {"rows": [sim.row()], "timing": [{"time": 0.0, "step": 0, "wall_time": 0.0}],
               "next_out": interval, "fluid_steps": 0, "loop_seconds": 0.0, "wall_seconds": 0.0,
               "setup_seconds": time.perf_counter() - wall0, "resumed": 0}
        rec["timing"][0]["wall_time"] = rec["setup_seconds"]
    status, reason = "completed", ""
    wall_before, loop_before = rec["wall_seconds"], rec["loop_seconds"]
    loop0 = last_ckpt = time.perf_counter()

    def elapsed():
        return wall_before + time.perf_counter() - wall0

    def save():
        rec["loop_seconds"] = loop_before + time.perf_counter() - loop0
        rec["wall_seconds"] = elapsed()
        if frames is not None:
            rec["frames"] = frames.state()
        ckpt.save(checkpoint, sim, rec)

    try:
        while sim.st.time < end - 1e-12 * max(end, 1.0):
            rec["fluid_steps"] += sim.st.n
            sim.step()
            if sim.st.time >= rec["next_out"] - 1e-9 * interval:
                rec["rows"].append(sim.row())
                rec["timing"].append({"time": sim.st.time, "step": sim.step_count,
                                      "wall_time": elapsed()})
                while rec["next_out"] <= sim.st.time + 1e-9 * interval:
                    rec["next_out"] += interval
            if frames is not None and frames.due(sim.st.time):
                frames.write(sim)
            if progress is not None:
                progress.update(sim.st.time, sim.step_count, sim.st.n)
            if checkpoint is not None:
                if stop_requested is not None and stop_requested():
                    save()
                    raise Interrupted(f"stopped at t={sim.st.time:.6g} s, step {sim.step_count}; "
                                      f"checkpoint {checkpoint}")
                if every is not None and time.perf_counter() - last_ckpt >= every:
                    save()
                    last_ckpt = time.perf_counter()
    except Diverged as e:
        status, reason = "diverged", str(e)
        try:             # the state it stopped in, unless the last output already shows it
            if frames is not None and not (frames.index and frames.index[-1]["time"] == sim.st.time):
                frames.write(sim)
            if rec["rows"][-1]["time"] != sim.st.time:
                rec["rows"].append(sim.row())
                rec["timing"].append({"time": sim.st.time, "step": sim.step_count,
                                      "wall_time": elapsed()})
        except Exception:  # state too broken for diagnostics: keep the curve so far
            pass
    if progress is not None:
        progress.update(sim.st.time, sim.step_count, sim.st.n, force=True)
        progress.close()
    loop = loop_before + time.perf_counter() - loop0
    summary = {
        "status": status,
        "reason": reason,
        "end_time_reached": sim.st.time,
        "steps": sim.step_count,
        "n_fluid": sim.st.n,
        "n_boundary": len(sim.st.xb),
        "resumed": rec["resumed"],
        "setup_seconds": rec["setup_seconds"],
        "loop_seconds": loop,
        "fluid_particle_steps_per_second": rec["fluid_steps"] / loop if loop > 0 else 0.0,
        "simulated_seconds_per_wall_second": sim.st.time / loop if loop > 0 else 0.0,
        "phase_seconds": dict(sim.timers),
        "mean_density_iterations": sim.iteration_sums["density"] / max(sim.step_count, 1),
        "mean_divergence_iterations": sim.iteration_sums["divergence"] / max(sim.step_count, 1),
        "speed_limit": sim.speed_limit,
    }
    return rec["rows"], rec["timing"], summary, sim
