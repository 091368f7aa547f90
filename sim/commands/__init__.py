"""Sub-commands of ``bimanual``; each module has ``register(subparsers)``."""
