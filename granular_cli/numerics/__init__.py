"""The numerics: the numba kernels over flat arrays (forces.py: the laws' contact loops, drift,
kick, corrector and tangent kick; integrators.py: the stage tables and the one stage loop;
measures.py: the observables' kernels), the stepper that binds a method to a chain
(stepper.py) and the methods' linear stability limits (stability.py)."""
