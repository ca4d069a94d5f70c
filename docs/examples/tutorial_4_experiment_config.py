"""
An experiment config
====================

The paper's experiments are TOML config files run by the staged runner (checkpoints,
``--resume``, figures): here the quick version of ``experiments/isotropic_hydraulic.toml``
(Section 4.1), with a GSD trajectory for OVITO, read back as a pandas table. From a
shell: ``pendular run experiments/isotropic_hydraulic.toml --quick --out runs/iso``.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import pendular.io
from pendular.config import load_config
from pendular.experiments.runner import Runner, get_experiment

try:
    here = Path(__file__).resolve().parent
except NameError:  # sphinx-gallery runs the script in its own folder, without __file__
    here = Path.cwd()
root = here.parents[1]  # the repository: docs/examples/..
config = root / "experiments" / "isotropic_hydraulic.toml"
work = Path(tempfile.mkdtemp(prefix="pendular-docs-"))
text = config.read_text().replace("gsd = false", "gsd = true")
(work / "iso.toml").write_text(text)

cfg = load_config(work / "iso.toml", quick=True)
Runner(get_experiment(cfg.experiment)(cfg), work / "run", quiet=True).run()
print(sorted(p.name for p in (work / "run").iterdir()))

# %%
# The time series, a plain CSV with its sidecar of metadata: pandas reads it as is;
# ``pendular.io.read_table`` adds the metadata and units.
df = pendular.io.read_table(work / "run" / "timeseries.csv")
print(df.attrs["meta"])
eq = df[(df["stage"] == "hydraulic") & (df["equilibrium"] == 1)]
print(
    eq[["suction_Pa", "saturation", "p_cap_Pa", "p_bishop_Pa", "n_bridges"]].to_string(index=False)
)

fig, ax = plt.subplots(figsize=(5, 3.5))
ax.semilogx(eq["suction_Pa"], eq["p_cap_Pa"], "o-", label="p_cap")
ax.semilogx(eq["suction_Pa"], eq["p_bishop_Pa"], "s--", label="-uc Sr")
ax.set_xlabel("suction [Pa]")
ax.set_ylabel("mean capillary stress [Pa]")
ax.legend()
fig.tight_layout()

# %%
# The GSD trajectory: one frame per VTK frame, contacts and bridges as two bond types.
import gsd.hoomd  # noqa: E402

with gsd.hoomd.open(work / "run" / "trajectory.gsd", "r") as traj:
    last = traj[-1]
    n_bridges = int((last.bonds.typeid == 1).sum())
    print(f"{len(traj)} frames; last: {last.particles.N} spheres, {n_bridges} bridges")
