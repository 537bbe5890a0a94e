"""The error a run stops with (exit code 1); bad input is :class:`warpsph.config.ConfigError`."""


class SimulationError(RuntimeError):
    """The run cannot go on (non-finite values, a failed iteration, a guard that fired);
    ``ids``: the particles it names, where it names some."""

    def __init__(self, message: str, ids=None):
        super().__init__(message)
        self.ids = ids
