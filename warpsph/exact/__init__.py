"""Reference solutions: exact Riemann solver, Sedov-Taylor similarity solution."""
