"""Light rotor configurations for the environment tests (fast enough for CI on 2 cores)."""

from __future__ import annotations

#: Elastic 2-2-0 blade (no torsion), Pitt-Peters dynamic inflow (3 wake states), 24 integrator
#: steps per revolution, 8 spanwise Gauss points: 27 states.
LIGHT = {"wake.model": "pitt-peters", "blade.torsion_modes": 0, "numerics.steps_per_rev": 24,
         "numerics.gauss_points": 8}
#: The same blade with uniform (momentum) inflow held through a transient: 24 states.
LIGHT_UNIFORM = {"wake.model": "uniform", "blade.torsion_modes": 0,
                 "numerics.steps_per_rev": 24, "numerics.gauss_points": 8}
#: Rigid flap-lag blades (Ormiston-Hodges), uniform inflow: 12 states, for learning smoke tests.
RIGID = {"wake.model": "uniform", "blade.model": "rigid", "blade.flap_modes": 1,
         "blade.lag_modes": 1, "blade.torsion_modes": 0, "numerics.steps_per_rev": 24,
         "numerics.gauss_points": 8}
