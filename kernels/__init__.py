"""Warp code of warpsph: smoothing functions and the ``@wp.kernel`` s of every stage.

Every factory here is cached on its arguments (dimension, smoothing kind, scalar type), so
one kernel variant is built once per process and all kernels of a variant share one Warp
module (one compilation).
"""
