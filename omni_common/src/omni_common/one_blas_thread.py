"""Import first in a node's launcher: the node's BLAS (numpy's and scipy's OpenBLAS) runs one
thread.

A node's linear algebra is on small matrices (3x3 covariances, pose-graph blocks), where a
second BLAS thread only spins: OpenBLAS's worker busy-waits after every call, and at a few
hundred small calls a second it burns most of a core for nothing (docs/speed.md has the
figures). On this workspace's two cores that core belongs to the other nodes. A user's own
``OPENBLAS_NUM_THREADS`` is kept.
"""
from __future__ import annotations

import os
import sys

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
if "numpy" in sys.modules or "scipy" in sys.modules:  # loaded before us: limit it at run time
    from threadpoolctl import threadpool_limits
    threadpool_limits(int(os.environ["OPENBLAS_NUM_THREADS"]), user_api="blas")
