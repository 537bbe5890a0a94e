"""The incompressible water scheme: divergence-free SPH (see :mod:`.scheme`). Its parameters are
the water scheme's (:class:`warpsph.schemes.water.WaterNumerics`, ``solver=dfsph``)."""
