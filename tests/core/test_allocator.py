"""core.allocator: freed frame-sized arrays go back to the system; the environment is untouched."""
import json
import os
import subprocess
import sys

PROBE = r"""
import json, os, sys
import numpy as np
if sys.argv[1] == "1":
    from shadebench.core.allocator import return_freed_memory
    assert return_freed_memory()
def rss():
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS"):
            return int(line.split()[1]) / 1024
first = np.ones(8 << 17)  # 8 MiB, mmapped; its free raises glibc's dynamic threshold
del first
base = rss()
arrays = [np.ones(4 << 17) for _ in range(20)]  # 20 x 4 MiB, pages touched
pins = [np.ones(1024) for _ in range(50)]  # heap blocks above the freed pages
del arrays
print(json.dumps({"retained_mib": rss() - base,
                  "malloc_env": sorted(k for k in os.environ if k.startswith("MALLOC_"))}))
"""


def _probe(mode: str) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_")}
    out = subprocess.run([sys.executable, "-c", PROBE, mode], capture_output=True, text=True,
                         env=env, timeout=120, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_freed_arrays_are_returned_and_no_environment_variable_is_set():
    default, returned = _probe("0"), _probe("1")
    assert default["retained_mib"] > 40, default  # the probe sees glibc keep them by default
    assert returned["retained_mib"] < 10, returned
    assert returned["malloc_env"] == [], returned  # timing processes keep the default allocator
