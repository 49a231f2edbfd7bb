"""What a spec will cost and do before it runs: dt: auto and the check of a dt (timestep.py),
the compute time (calibration.py), the energy front and the walls (forecast.py), memory and
disk (resources.py) and the model a scene requires (advice.py)."""
