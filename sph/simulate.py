"""The time loop: one step is a short sequence of named phases (docs/methods.md §1)."""
import math
import time
from collections import OrderedDict

import numpy as np

from . import diagnostics, fields, guards, turbulence
from .boundary.motion import FallingSolids
from .boundary.openings import emit, remove_outflow
from .neighbors import CellList, Grid, NeighborList, bounding_box, permute_rows
from .scenes import build_scene
from .scenes.build import WALL_GAP
from .scenes.emitter import Emitter, kinematic_inflow
from .solvers import dfsph
from .solvers.shifting import apply_shift, shifting_displacement
from .solvers.forces import (add_viscosity, advance_position, advance_velocity, particle_volumes,
                             predicted_speed_squared, serial_max, set_gravity, speed_squared)

# The phases of one step, in order (each timed under its name; docs/methods.md §1), and the
# output-time diagnostics, timed outside the step.
PHASES = ["neighbors", "density", "factors", "divergence_solve", "gravity", "turbulence",
          "viscosity", "time_step", "predict_velocity", "density_solve", "shifting",
          "integration", "diagnostics"]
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
        for f in fields.FLUID_FIELDS:       # sph/fields.py: every per-particle array
            setattr(self, f.name, f.allocate(cap))
        self.x[:self.n] = built["x"]
        self.v[:self.n] = built["v"]
        self.tmp = np.zeros((4, cap))       # scratch rows (sorting, outflow)
        self.xb = built["xb"]
        # v_b: a real array only where solids move; static walls share one zero row (a
        # read-only broadcast view: no 24 bytes per wall particle)
        self.v_b = (np.zeros_like(self.xb) if built["moving"]
                    else np.broadcast_to(np.zeros((1, 3)), self.xb.shape))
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


class Simulation:
    def __init__(self, scene):
        self.scene = scene
        built = build_scene(scene)
        r = scene["particle_radius"]
        self.emitter = Emitter(scene["emitter"], 2 * r, scene["seed"], scene["perturbation"]) \
            if scene["emitter"]["enabled"] else None
        extra = self.emitter.capacity(scene["end_time"]) if self.emitter else 0
        self.st = State(scene, built, capacity=len(built["x"]) + extra)
        rb = scene["removal_box"]
        self.removal = (np.array(rb["min"]), np.array(rb["max"])) if rb["enabled"] else None
        self.model = turbulence.create(scene["turbulence"], self.st.capacity)
        # particle shifting's displacements (scratch, only where the scene asks for it)
        self.shift = np.zeros((self.st.capacity, 3)) if scene["solver"]["shifting"] else None
        self.falling = FallingSolids(scene["boundaries"], self.st.body, self.st.xb,
                                     self.st.spacing, self.st.gravity, 2 * WALL_GAP)
        self.grid = None
        self.grid_bounds = None
        self.cells_f = CellList(self.st.capacity)
        self.cells_b = CellList(len(self.st.xb))
        self.step_count = 0
        self.timers = OrderedDict((p, 0.0) for p in PHASES
                                  if p != "shifting" or self.shift is not None)
        self.phase_list = self.phases()
        self.last = {"density_iterations": 0, "divergence_iterations": 0,
                     "density_error_avg": 0.0, "density_error_max": 0.0}
        self.iteration_sums = {"density": 0, "divergence": 0}
        self.n_emitted = 0
        self.n_removed = 0
        self.falling.update(self.st, 0.0)
        emit(self)
        self.speed_limit = scene["speed_limit"] or \
            guards.SPEED_FACTOR * guards.reference_speed(self.st, self.emitter)
        self.domain = guards.fluid_domain(self.st, self.removal)
        self.neighbor_search()
        self.compute_density()
        self.model.start(self.st)
        self.st.dt = self.time_step()

    # --- phases ----------------------------------------------------------------------
    def neighbors(self):
        """Neighbour lists for the current positions, unless an output row already built them
        (positions have not moved since: the search would sort and list the same); the
        position guard runs either way."""
        if self.lists_current:
            lo, hi = self.fluid_bounds()
            guards.check_positions(lo, hi, self.domain)
        else:
            self.neighbor_search()

    def fluid_bounds(self):
        st = self.st
        lo = np.full(3, np.inf)
        hi = np.full(3, -np.inf)
        bounding_box(st.x, st.n, lo, hi)
        return lo, hi

    def neighbor_search(self, check=True):
        """Grid, cell-ordered fluid arrays and both neighbour lists. check: the position guard
        first (an output row of a state that just left the domain is still written)."""
        st = self.st
        h = st.support
        lo, hi = self.fluid_bounds()
        if check:
            guards.check_positions(lo, hi, self.domain)
        moving = bool(self.falling)
        g = self.grid
        if g is None or np.any(lo < g.origin) or np.any(hi >= g.origin + g.cell * g.dims):
            blo, bhi = lo.copy(), hi.copy()
            if len(st.xb):
                bounding_box(st.xb, len(st.xb), blo, bhi)
            margin = 4 * h
            blo -= margin
            bhi += margin
            guards.check_grid(blo, bhi, h, MAX_CELLS)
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
            st.fb.w_sum[:st.n] = 0.0
            st.fb.nnz = 0

    def sort_by_cell(self):
        """Permute every per-particle array (method state included) into cell order, so that
        neighbour loops read memory nearly in sequence."""
        n = self.st.n
        self.permute_fluid(self.cells_f.cell_particles, n)
        self.cells_f.mark_sorted(n)

    def persistent_fields(self):
        """[(checkpoint key, field, array)] of every persistent per-particle field: the
        engine's (sph/fields.py), then the method's (key prefixed model_)."""
        st = self.st
        out = [(f.name, f, getattr(st, f.name)) for f in fields.FLUID_FIELDS if f.persistent]
        out += [("model_" + f.name, f, getattr(self.model, f.name))
                for f in self.model.FIELDS if f.persistent]
        return out

    def permute_fluid(self, order, m):
        """Every persistent per-particle array: new i <- old order[i], i < m."""
        st = self.st
        for _, f, a in self.persistent_fields():
            if f.columns == 1:
                permute_rows(a.reshape(-1, 1), order, m, st.tmp[0].reshape(-1, 1))
            elif f.columns == 3:
                permute_rows(a, order, m, st.dv)
            else:
                permute_rows(a, order, m, np.empty_like(a))

    def compute_density(self):
        st = self.st
        dfsph.compute_density(st.n, st.mass, st.ff.start, st.ff.w_sum, st.fb.start,
                              st.fb.w_sum, st.density0, st.rho, st.n_neighbors)

    def compute_factors(self):
        """DFSPH factors α_i and G_i; with the divergence solve on, also Dρ̂/Dt of v (its
        source) from the same pair loops: nothing changes v between this phase and that."""
        st = self.st
        dfsph.compute_factors(st.n, st.vol, st.ff.start, st.ff.index, st.ff.grad, st.fb.start,
                              st.fb.index, st.fb.source_weight, st.fb.grad, st.factor,
                              st.grad_sum, self.scene["solver"]["divergence_solve"], st.v,
                              st.v_b, st.div)

    def divergence_solve(self):
        """Make the velocity divergence-free (DFSPH divergence solve, docs/methods.md §1)."""
        sp = self.scene["solver"]
        if sp["divergence_solve"]:
            it, _, _ = dfsph.divergence_solve(self.st, sp, div_current=True)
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
            vmax = max(vmax, self.falling.max_speed(st))
        return vmax

    def time_step(self):
        """CFL Δt = c·0.4·d/max|v + Δt a|, ≤ max_time_step and ≤ 0.125 d²/ν."""
        sc, st = self.scene, self.st
        if sc["fixed_time_step"] > 0:
            return sc["fixed_time_step"]
        vmax = self.max_speed(ahead=True)
        guards.check_speed(vmax, math.inf)
        dt = sc["max_time_step"]
        if vmax > 0:
            dt = min(dt, sc["cfl_factor"] * 0.4 * st.spacing / vmax)
        if sc["viscosity"] > 0:
            dt = min(dt, 0.125 * st.spacing ** 2 / sc["viscosity"])
        guards.check_time_step(dt, vmax, sc["min_time_step"])
        return dt

    def shift_particles(self):
        """δr of every fluid particle from the step's lists (solver.shifting; docs/methods.md
        §1.11); the position update applies it with Δt v. Velocities and the method's state
        (VC's and MP's ω included) stay with their particle."""
        st, so = self.st, self.scene["solver"]
        particle_volumes(st.n, st.mass, st.rho, st.volume)
        fb = st.fb
        shifting_displacement(st.n, st.volume, st.vol_b, st.support, st.spacing,
                              so["shifting_coefficient"], so["shifting_tensile"],
                              so["shifting_power"], so["shifting_max"] * st.spacing,
                              st.ff.start, st.ff.index, st.ff.grad, fb.start, fb.index, fb.grad,
                              self.shift)

    def integrate(self):
        st = self.st
        if self.emitter is not None:
            e = self.emitter
            kinematic_inflow(st.n, st.x, st.v, st.warm_div, st.warm_density, e.origin, e.hi, e.speed)
        if self.shift is not None:
            apply_shift(st.n, st.x, self.shift, st.periodic, st.period_lo, st.period)
        advance_position(st.n, st.x, st.v, st.dt, st.periodic, st.period_lo, st.period)
        self.lists_current = False                 # the lists describe the old positions
        st.time += st.dt
        self.falling.update(st, st.time)
        remove_outflow(self)
        emit(self)
        guards.check_speed(self.max_speed(), self.speed_limit)

    # --- one step --------------------------------------------------------------------
    def phases(self):
        """(name, phase) pairs of one step, in order; the names are PHASES' entries (the
        density solve only where solver.density_solve, shifting only where solver.shifting)."""
        so = self.scene["solver"]
        steps = [("neighbors", self.neighbors), ("density", self.compute_density),
                 ("factors", self.compute_factors), ("divergence_solve", self.divergence_solve),
                 ("gravity", self.gravity), ("turbulence", self.turbulence),
                 ("viscosity", self.viscosity), ("time_step", self.update_time_step),
                 ("predict_velocity", self.predict_velocity)]
        if so["density_solve"]:
            steps.append(("density_solve", self.density_solve))
        if so["shifting"]:
            steps.append(("shifting", self.shift_particles))
        return steps + [("integration", self.integrate)]

    def timed(self, name, phase):
        """phase(), its wall time added to timers[name]."""
        t0 = time.perf_counter()
        phase()
        self.timers[name] += time.perf_counter() - t0

    def step(self):
        """One time step: every phase in order, each timed under its own name."""
        for name, phase in self.phase_list:
            self.timed(name, phase)
        self.step_count += 1

    def refresh_lists(self):
        """Neighbour lists and densities of the current positions, for an output row: every
        column then comes from one consistent state (the next step reuses the lists, so the
        search is timed as the step's "neighbors" and "density" phases, not as diagnostics)."""
        if not self.lists_current:
            self.timed("neighbors", lambda: self.neighbor_search(check=False))
            self.timed("density", self.compute_density)

    def row(self):
        """One row of energy.csv for the current state."""
        st = self.st
        self.refresh_lists()
        t0 = time.perf_counter()
        e = diagnostics.energies(st, self.model.omega, self.model.rotational_inertia(st))
        self.timers["diagnostics"] += time.perf_counter() - t0
        row = {"time": st.time, "n_fluid": st.n, "n_emitted": self.n_emitted,
               "n_removed": self.n_removed, "dt": st.dt}
        row.update(e)
        row.update(self.last)
        return row
