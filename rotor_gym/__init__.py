"""rotor_gym: time-domain flap-lag-torsion aeroelasticity of a hingeless rotor with a
finite-state wake (physics and analysis: numpy and scipy only).

Main functions: :func:`load_config`, :func:`build_rotor`, :func:`rhs`, :func:`simulate`,
:func:`natural_frequencies`, :func:`trim`, :func:`floquet`, :func:`moving_block`,
:func:`excite`. Importing the package registers the Gymnasium environment
``RotorFLT-v0`` when gymnasium is installed (the environment itself lives in ``envs``).
"""

from __future__ import annotations

from .config import Config, ConfigError, load_config
from .excitation import ExcitationResult, excite
from .floquet import FloquetResult, floquet
from .frequencies import NaturalFrequencies, natural_frequencies
from .integrate import TimeHistory, simulate
from .linearize import jacobian, rhs_jacobian
from .moving_block import MovingBlockResult, moving_block
from .rotor import RotorSystem, build_rotor, hub_loads, rhs
from .trim import TrimError, TrimResult, trim

__version__ = "0.1.0"

__all__ = ["Config", "ConfigError", "load_config", "build_rotor", "RotorSystem", "rhs",
           "hub_loads", "simulate", "TimeHistory", "natural_frequencies", "NaturalFrequencies",
           "jacobian", "rhs_jacobian", "trim", "TrimResult", "TrimError", "floquet",
           "FloquetResult", "moving_block", "MovingBlockResult", "excite", "ExcitationResult"]


def _register_env() -> None:
    try:
        import gymnasium
    except ImportError:          # physics works without gymnasium
        return
    if "RotorFLT-v0" not in gymnasium.registry:
        gymnasium.register(id="RotorFLT-v0", entry_point="envs.rotor_flt:RotorFLTEnv",
                           vector_entry_point="envs.vector:RotorFLTVectorEnv",
                           max_episode_steps=200)


_register_env()
