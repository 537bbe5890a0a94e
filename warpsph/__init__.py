"""warpsph: smoothed particle hydrodynamics on NVIDIA Warp."""

__version__ = "0.1.0"

from .config import ConfigError, Precision, RunOptions, SmoothingKind  # noqa: E402
from .scene import Scene, SceneSetup, load_scene  # noqa: E402

__all__ = ["ConfigError", "Precision", "RunOptions", "Scene", "SceneSetup", "SmoothingKind",
           "__version__", "load_scene", "run_scene"]


def run_scene(*args, **kwargs):
    """Set up and run a scene (see :func:`warpsph.runner.run_scene`)."""
    from .runner import run_scene as _run

    return _run(*args, **kwargs)
