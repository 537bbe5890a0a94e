"""The error a run stops with (exit code 1); bad input is :class:`warpsph.config.ConfigError`."""


class SimulationError(RuntimeError):
    """The run cannot go on (non-finite values, a failed iteration, a guard that fired)."""
