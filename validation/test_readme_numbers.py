"""The README's demo and triaxial numbers, recomputed (a few minutes): each as the README
rounds it, wall times excepted (scripts/readme_numbers.py)."""

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _script():
    spec = importlib.util.spec_from_file_location(
        "readme_numbers", ROOT / "scripts" / "readme_numbers.py"
    )
    m = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = m  # dataclasses look their module up
    spec.loader.exec_module(m)
    return m


@pytest.mark.validation
@pytest.mark.parametrize("group", ["demo", "triaxial"])
def test_readme_numbers_match_the_code(group):
    rn = _script()
    g = rn.GROUPS[group]
    assert rn.differences(rn.README.read_text(), g, g.compute()) == []
