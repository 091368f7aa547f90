"""numpy's ``dot`` and ``copyto`` without the ``__array_function__`` dispatch, for the
1 kHz control loop.

Each call of a numpy array function first runs its Python dispatcher (NEP 18); on the tiny
arrays of one control period that is about a third of the call. ``_implementation`` is the
very C function the dispatch ends in, so the results are the same, bit for bit; the
arrays here are plain ``ndarray`` (no other array type takes part), which is all the
dispatch would look for. Where a numpy lacks the attribute the public functions are used.

>>> import numpy as np
>>> out = np.zeros(2)
>>> _ = dot(np.eye(2), np.array([1.0, 2.0]), out)
>>> out.tolist()
[1.0, 2.0]
"""

from __future__ import annotations

import numpy as np

__all__ = ["copyto", "dot"]

dot = getattr(np.dot, "_implementation", np.dot)
copyto = getattr(np.copyto, "_implementation", np.copyto)
