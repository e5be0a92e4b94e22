"""Particle frames as VTK PolyData (.vtp, readable by ParaView and pyvista), written atomically."""
import json
import os
from pathlib import Path

import numpy as np

from .diagnostics import add_pressure, density_solve_pressure, mean_pressure
from .operators import difference_curl
from .outputs import atomic_write_text


def _save_polydata(path, points, arrays):
    import pyvista as pv
    mesh = pv.PolyData(np.ascontiguousarray(points, dtype=np.float32))
    for name, a in arrays.items():
        mesh.point_data[name] = np.ascontiguousarray(a, dtype=np.float32)
    tmp = path.with_name(f".{path.stem}.tmp{os.getpid()}.vtp")
    mesh.save(str(tmp), binary=True)
    os.replace(tmp, path)


def collection_xml(index):
    """A ParaView collection (.pvd) of the frames: part 0 the fluid, part 1 the solids, at
    each frame's simulated time (s), so ParaView's File > Open gives an animated series."""
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             '  <Collection>']
    for e in index:
        t = repr(float(e["time"]))
        lines.append(f'    <DataSet timestep="{t}" group="" part="0" name="fluid" '
                     f'file="{e["fluid"]}"/>')
        if e.get("solids"):
            lines.append(f'    <DataSet timestep="{t}" group="" part="1" name="solids" '
                         f'file="{e["solids"]}"/>')
    lines += ['  </Collection>', '</VTKFile>', '']
    return "\n".join(lines)


def write_index(frame_dir, index):
    """frames.json (each frame's time and files) and frames.pvd (the same for ParaView)."""
    atomic_write_text(frame_dir / "frames.json", json.dumps(index, indent=1) + "\n")
    atomic_write_text(frame_dir / "frames.pvd", collection_xml(index))


class FrameWriter:
    """Fluid particles (velocity; speed, vorticity and ω magnitudes; pressure, last and mean
    since the previous frame) and solids every 1/fps seconds."""

    def __init__(self, out_dir, fps):
        self.dir = Path(out_dir) / "frames"
        self.dir.mkdir(parents=True, exist_ok=True)
        self.fps = fps
        self.index = []
        self.next_time = 0.0
        self.static_solids = None

    def state(self):
        """What a checkpoint keeps (the frame files themselves are already on disk)."""
        return {"index": self.index, "next_time": self.next_time,
                "static_solids": self.static_solids}

    def restore(self, state):
        self.index = [dict(e) for e in state["index"]]
        self.next_time = state["next_time"]
        self.static_solids = state["static_solids"]
        write_index(self.dir, self.index)

    def due(self, t):
        return t >= self.next_time - 1e-9 / self.fps

    def accumulate(self, sim):
        """After each step: add its pressure to the mean the next frame writes."""
        st = sim.st
        add_pressure(st.n, st.density0, st.warm_density, st.dt, st.pressure_sum,
                     st.pressure_steps)

    def write(self, sim):
        sim.refresh_lists()
        st = sim.st
        n = st.n
        k = len(self.index)
        ff, fb = st.ff, st.fb
        difference_curl(n, st.mass, st.rho, st.v, ff.start, ff.index, ff.grad, False, st.density0,
                        st.vol_b, st.v_b, fb.start, fb.index, fb.grad, st.curl)
        om = sim.model.omega
        fluid = f"fluid_{k:05d}.vtp"
        _save_polydata(self.dir / fluid, st.x[:n], {
            "velocity": st.v[:n],                      # m/s, for glyphs and streamlines
            "speed": np.linalg.norm(st.v[:n], axis=1),
            "vorticity": np.linalg.norm(st.curl[:n], axis=1),
            "omega": np.linalg.norm(om[:n], axis=1) if om is not None else np.zeros(n),
            "pressure": density_solve_pressure(st),    # Pa, the last density solve's
            "pressure_mean": mean_pressure(st),        # Pa, its mean since the last frame
        })
        st.pressure_sum[:n] = 0.0
        st.pressure_steps[:n] = 0.0
        if sim.falling or self.static_solids is None:
            solids = f"solids_{k:05d}.vtp" if sim.falling else "solids_static.vtp"
            _save_polydata(self.dir / solids, st.xb, {"body": st.body.astype(np.float32)})
            self.static_solids = solids
        self.index.append({"time": st.time, "fluid": fluid, "solids": self.static_solids})
        write_index(self.dir, self.index)
        while self.next_time <= st.time + 1e-9 / self.fps:
            self.next_time += 1.0 / self.fps
