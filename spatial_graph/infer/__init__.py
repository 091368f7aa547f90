"""Categories and spatial constraints inferred from a demonstration.

A demonstration (both hands' poses over time, optionally what each hand holds) is cut into
segments, and each segment gets a taxonomy category, each hand's (trajectory, goal)
types, a confidence, the alternatives and the evidence in numbers a person can check.

The method, in four reusable steps (one module each):

* :mod:`~spatial_graph.infer.features`: windowed speeds of each hand, the *coupling
  speed* (how fast the hands move relative to each other once their common rigid motion is
  taken out) and each hand's speed in the other hand's frame;
* :mod:`~spatial_graph.infer.evidence`: a small naive-Bayes model: five motion classes
  (still, left only, right only, coupled, independent) from soft thresholds, five hold
  patterns from the object columns, and per category a table of how likely each is;
* :mod:`~spatial_graph.infer.segmentation`: a Viterbi labelling over the categories with
  a cost per switch (so the labelling does not flicker), short segments merged, boundaries
  moved to a hold change or to where the hands are slowest;
* :mod:`~spatial_graph.infer.decision`: per segment the category, or, where kinematics
  cannot decide, the least coupled plausible one (``prefer="coupled"``: the most coupled),
  with the alternatives listed.

:mod:`~spatial_graph.infer.task_file` writes the result as a task file (with ``objects``
and ``hold`` where the task format has them).
"""

from spatial_graph.infer.core import MIN_SAMPLES, Inference, check_demonstration, infer
from spatial_graph.infer.decision import DecisionParams, InferredSegment
from spatial_graph.infer.evidence import CATEGORIES, EvidenceModel, category_posteriors
from spatial_graph.infer.features import Features, compute_features
from spatial_graph.infer.segmentation import SegmentationParams

__all__ = [
    "CATEGORIES",
    "MIN_SAMPLES",
    "DecisionParams",
    "EvidenceModel",
    "Features",
    "Inference",
    "InferredSegment",
    "SegmentationParams",
    "category_posteriors",
    "check_demonstration",
    "compute_features",
    "infer",
]
