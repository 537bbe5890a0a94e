"""Warp code every scheme shares: smoothing functions, the neighbour loop, the pair terms of
both schemes, the leapfrog's kernels. The schemes' own kernels live in their folders
(:mod:`warpsph.schemes`).

Every factory is cached on its arguments (dimension, smoothing kind, scalar type), so one
kernel variant is built once per process, and the kernels of one (smoothing kind, dimension,
precision) share one Warp module (one compilation).
"""
