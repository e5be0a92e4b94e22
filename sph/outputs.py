"""Atomic writers and provenance."""
import functools
import json
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from . import __version__

ENERGY_COLUMNS = [
    "time", "kinetic_energy", "potential_energy", "enstrophy", "rotational_energy", "n_fluid",
    "n_emitted", "n_removed", "dt", "density_iterations", "divergence_iterations",
    "density_error_avg", "density_error_max", "max_speed", "mean_neighbors",
]
TIMING_COLUMNS = ["time", "step", "wall_time"]
_UMASK = os.umask(0)
os.umask(_UMASK)


def atomic_write_bytes(path, data):
    """Write to a temporary file beside path, fsync, then rename over path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)           # mkstemp makes 0600; give the usual mode
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def atomic_write_text(path, text):
    atomic_write_bytes(path, text.encode())


def atomic_write_json(path, obj):
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=False, default=_jsonable) + "\n")


def _jsonable(o):
    if hasattr(o, "tolist"):
        return o.tolist()
    if hasattr(o, "item"):
        return o.item()
    return str(o)


def _fmt(v):
    if isinstance(v, (int,)) and not isinstance(v, bool):
        return str(v)
    return repr(float(v))


def csv_text(columns, rows):
    """CSV with floats in repr form (shortest round-trip), so equal runs give equal bytes."""
    lines = [",".join(columns)]
    for row in rows:
        lines.append(",".join(_fmt(row[c]) for c in columns))
    return "\n".join(lines) + "\n"


def table_csv(rows, columns=None):
    """CSV text of dict rows (columns: the first row's keys; other keys are left out)."""
    import csv
    import io
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns or list(rows[0]), extrasaction="ignore",
                       lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def markdown_table(rows, columns):
    """Markdown table of dict rows: floats to 4 significant digits, a missing cell as –."""
    def cell(v):
        return f"{v:.4g}" if isinstance(v, float) else ("–" if v is None else str(v))
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(r.get(c)) for c in columns) + " |" for r in rows]
    return lines


@functools.lru_cache(maxsize=None)
def engine_hash(scenes_dir=None):
    """sha256 (16 hex) of the engine's sources (sph/ without sph/study/) and, with scenes_dir,
    of its scene files: what makes a result, apart from its resolved scene."""
    import hashlib
    h = hashlib.sha256()
    pkg = Path(__file__).resolve().parent
    files = sorted(p for p in pkg.rglob("*.py") if "study" not in p.relative_to(pkg).parts)
    if scenes_dir is not None:
        files += sorted(Path(scenes_dir).glob("*.yaml"))
    for p in files:
        h.update(str(p.relative_to(p.parents[1])).encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def git_commit():
    """HEAD of the repository holding this package, with '-dirty' if it has changes."""
    root = Path(__file__).resolve().parents[1]
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                              text=True, timeout=10).stdout.strip()
        if not head:
            return "unknown"
        # the benchmarks' committed results are outputs, not code: rewriting one is not dirt
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain",
                                "--untracked-files=no", "--", ".", ":!benchmarks/results"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return head + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def versions():
    import numba
    import numpy
    return {"sph": __version__, "python": sys.version.split()[0], "numba": numba.__version__,
            "numpy": numpy.__version__}


def host():
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "platform": platform.platform(),
            "hostname": platform.node()}


def results_header(title, argv=None):
    """Markdown lines that open a benchmark's results file: the title, then the command
    (argv, script first; default sys.argv), commit, CPU, UTC time and load average now.
    Call it when the benchmark starts, so the time and load are those of the start."""
    argv = list(sys.argv if argv is None else argv)
    root = Path(__file__).resolve().parents[1]
    script = Path(argv[0]).resolve() if argv else None
    if script is not None and script.is_relative_to(root):
        argv[0] = script.relative_to(root).as_posix()
    cmd = shlex.join(["python", *argv])
    tick = "``" if "`" in cmd else "`"
    commit = git_commit()
    h = host()
    try:
        load = "/".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        load = "unavailable"
    return [f"# {title}", "",
            f"- Command: {tick}{cmd}{tick}",
            f"- Code: git {commit}" + (" (dirty: uncommitted changes to tracked files)"
                                      if commit.endswith("-dirty") else ""),
            f"- Host: {h['cpu']}, {h['cores']} cores",
            f"- Started: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}",
            f"- Load average (1/5/15 min) at start: {load}", ""]
