"""Jobs on a Dask ``distributed`` cluster: the executor behind ``--scheduler ADDRESS``.

A cluster is one ``dask scheduler`` and any number of ``dask worker ADDRESS`` processes,
on one machine or many; every worker needs this package installed (same version), since a
job names a function of it. :class:`DaskExecutor` is
:class:`bimanual.experiments.cluster.ClusterExecutor`: it checks the address
(``tcp://HOST:PORT`` or ``tls://HOST:PORT``), asks the scheduler who it is within a
timeout, submits every job and yields each result as it arrives, and stops with one line
when the scheduler has had no worker for a minute;
:func:`bimanual.experiments.parallel.run_jobs` sorts the results by key, so the table does
not depend on which worker ran what. This module keeps the name that ``falsify``, the
benchmarks and older scripts import.

``distributed`` is imported only when a run starts (the ``studies`` extra).
"""

from __future__ import annotations

from bimanual.experiments.cluster import CONNECT_TIMEOUT_S
from bimanual.experiments.cluster import ClusterExecutor as DaskExecutor

__all__ = ["CONNECT_TIMEOUT_S", "DaskExecutor"]
