"""Category-based motion generation and task-space impedance control (numpy + pin, no mujoco)."""
