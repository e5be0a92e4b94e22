"""tools/mutation_check.py stays usable: every planted bug's text is found in the sources as
often as the tool expects (a refactor that moves the code must update the tool)."""
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import mutation_check  # noqa: E402


def test_every_mutation_anchor_matches():
    for name, path, old, new, count, what, first in mutation_check.MUTATIONS:
        assert old != new, name
        assert (ROOT / path).read_text().count(old) == count, (name, path)
        assert (ROOT / first.split("::")[0]).is_file(), (name, first)
