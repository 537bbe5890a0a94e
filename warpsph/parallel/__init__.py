"""Several ranks (``mpiexec -n K warpsph run ...``): recursive coordinate bisection by count
(:mod:`.decomposition`), each rank's particles and halo (:mod:`.halo`), when to redistribute
(:mod:`.domain`), the step report over the ranks (:mod:`.record`); :mod:`.comm` wraps mpi4py."""
