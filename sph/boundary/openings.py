"""Open boundaries (docs/methods.md §5.1): the inflow emitter appends layers of fluid, the
removal box deactivates fluid that left it. Both keep every persistent per-particle field
(sph/fields.py) in step through Simulation.permute_fluid and the fields' emission values."""
from ..guards import Diverged
from ..neighbors import inside_box


def remove_outflow(sim):
    """Deactivate fluid particles outside the removal box (stable compaction)."""
    if sim.removal is None:
        return
    st = sim.st
    keep = sim.cells_f.cell_id            # scratch: free between neighbour searches
    m = inside_box(st.x, st.n, sim.removal[0], sim.removal[1], keep)
    if m == st.n:
        return
    sim.permute_fluid(keep, m)
    sim.n_removed += st.n - m
    st.n = m
    sim.lists_current = False


def emit(sim):
    """Append the layers due by now, moved on by the time since their emission."""
    if sim.emitter is None:
        return
    st, e = sim.st, sim.emitter
    for layer, t_k in e.due(st.time):
        lo, k = st.n, len(e.layer)
        if lo + k > st.capacity:
            raise Diverged(f"emitter capacity {st.capacity} exceeded")
        st.x[lo:lo + k] = e.positions(layer)
        st.x[lo:lo + k, 0] += e.speed * (st.time - t_k)
        st.v[lo:lo + k] = 0.0
        st.v[lo:lo + k, 0] = e.speed
        for _, f, a in sim.persistent_fields():
            if f.emitted is not None:
                a[lo:lo + k] = f.emitted
        st.n += k
        sim.n_emitted += k
        sim.lists_current = False
