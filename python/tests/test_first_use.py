"""A Config as the process's first use of the binding: the library's table declares rg_config's fields on load,
so the load must come before the first instance (ctypes makes the fields final then)."""
import subprocess
import sys
from pathlib import Path


def test_config_before_anything_else_in_a_fresh_process():
    code = "import reactive_grasp as rg; c = rg.Config(); print(c.alpha_max_m_s, len(rg.Config.fields()))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=Path(__file__).resolve().parents[2])
    assert out.returncode == 0, out.stderr
    value, count = out.stdout.split()
    assert float(value) == 0.3
    assert int(count) > 0
