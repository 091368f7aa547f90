"""Temporal layer: category Petri nets, the composed task net, its analysis and the scheduler."""
