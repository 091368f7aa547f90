"""The paper's evaluation, reproduced in simulation (paper Sec. V, VI).

* :mod:`sim.experiments.parallel`: independent simulations in a process pool, one progress
  bar, results sorted by job key (identical whatever the number of workers).
* :mod:`sim.experiments.table5`: the Sec. V-B reference experiment (Table V, Fig. 10).
* :mod:`sim.experiments.scenarios`: the four real-robot scenarios of Sec. V-A (Fig. 8).
* :mod:`sim.experiments.baselines`: the rolling-dough task against the two fixed strategies
  of Sec. VI (every segment ``uncoord_bi`` / every segment ``sym``).
* :mod:`sim.experiments.objects`: the same strategies with the rolling pin held: internal
  force on the pin, slips and drops.

The command line is ``bimanual experiment {table5,scenarios,baselines,robustness,objects}``
(:mod:`sim.commands.experiment`).
"""
