"""Imported once by the forkserver of the engine's local workers (Linux, macOS).

The workers are forked from one server process that has imported bogiesim, numpy, scipy,
numba, h5py and distributed and loaded the numba kernels of both kinds of case, so that each
worker starts warm instead of paying the imports and the kernel loading itself (measured
about 2.5 s per worker process, paid by two processes at once on two cores). On a cold
numba cache nothing is compiled here: the workers compile on their first case.
"""

from bogiesim._numba import all_cached
from bogiesim.sweep.worker import kernels, warm_up

for _kind in ("run", "flange_climb"):  # their shipped defaults' (the engine warms the cases')
    if all_cached(kernels(_kind)):
        warm_up(_kind)
