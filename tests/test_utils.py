"""Process-level helpers."""

import subprocess
import sys

from rot.utils import tune_malloc


def test_tune_malloc_applies_on_glibc_and_can_be_off():
    assert tune_malloc(False) is False
    # in a child process: the settings last for the process's lifetime
    code = (
        "import torch; from rot.utils import tune_malloc; ok = tune_malloc(); "
        "x = [torch.ones(4_000_000) for _ in range(3)]; del x; "  # 16 MB blocks from the heap
        "print(ok, float(torch.ones(4_000_000).sum()))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    expected = "True" if sys.platform.startswith("linux") else "False"
    assert out.stdout.split() == [expected, "4000000.0"]
