"""Type-check the README's Python examples with ``mypy --strict``: each ```python block
is written to a temporary module and checked against the package and its ``_core.pyi``
(so an example that calls a renamed function or a removed keyword fails the gate)."""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    if not blocks:
        print("README.md has no python examples", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        files = []
        for k, code in enumerate(blocks):
            f = Path(tmp) / f"readme_example_{k}.py"
            f.write_text(code)
            files.append(str(f))
        r = subprocess.run(
            [sys.executable, "-m", "mypy", "--strict", "--no-incremental", *files],
            cwd=ROOT,
        )
    return r.returncode


if __name__ == "__main__":
    sys.exit(main())
