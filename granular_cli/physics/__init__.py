"""The physics of a chain, one module per choice a scene makes (docs/DESIGN.md, "Physics"):

- ``laws/``: the contact laws (hertz, harmonic, fput3, fput4), each one module that declares
  its kernel code, its per-contact kernels (force; force and stiffness; energy), its
  coefficient arrays, whether it needs precompression, has a linear spectrum or conserves the
  energy, its runaway amplitude and its row of the model advice;
- ``beads/``: the kinds of chain (today's: radii uniform in [R, alpha R]), each drawing
  realization i's beads from ``SeedSequence([seed, i])``;
- ``boundaries.py``: what holds the chain at its ends (two fixed walls);
- ``chain.py``: the chain the kernels take, its units and its hash; ``assemble.py``: beads, law
  and boundary into it; ``build.py``: the chain of a model code.

Light: numpy and math only, it imports no numba (the kernels compile the laws' plain functions
in forces.py, and the helpers they call in place, when the kernels load), so that ``granchain
status`` and the spec checks can ask a law without the kernels.
"""
