"""MuJoCo simulation of the humanoid, experiments and the command line."""
