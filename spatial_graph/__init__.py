"""Spatial layer: vocabulary, task model, loader, spatial graph and spatial checks."""
