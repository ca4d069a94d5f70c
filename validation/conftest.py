"""The validation tier: the paper's experiments at full size (N = 1000 spheres), minutes
to hours each. Opt-in:

    pytest validation --run-validation [--runs-dir runs]

Each test runs its experiment into ``<runs-dir>/<experiment>`` (resuming it if a run with
the same config is there; a finished run is reused as is), then checks it against the
paper's numbers with the tolerance each assertion states.
"""

from pathlib import Path

import pytest


def pytest_addoption(parser):
    parser.addoption(
        "--run-validation",
        action="store_true",
        default=False,
        help="run the slow validation tests (the paper's experiments, full size)",
    )
    parser.addoption(
        "--runs-dir",
        default=str(Path(__file__).resolve().parent.parent / "runs"),
        help="folder of the validation runs' output folders (default: runs/)",
    )


def pytest_collection_modifyitems(config, items):
    if config.getoption("--run-validation"):
        return
    skip = pytest.mark.skip(reason="validation tier: pass --run-validation to run it")
    for item in items:
        if "validation" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def runs_dir(request) -> Path:
    return Path(request.config.getoption("--runs-dir"))
