"""tethercs: linear stability of tethered bodies, as a python-control toolbox.

The cable-body stability theory of J. D. DeLaurier (J. Aircraft, 1972): the tether is a chain of
segments obeying linear wave equations with aerodynamic damping, and the body supplies its end
conditions through rigid-body equations with stability derivatives.
"""

from .errors import (
    CaseError,
    DesignError,
    EquilibriumError,
    RootFindingError,
    TethercsError,
    WorkLimitError,
)
from .model import (
    LATERAL_DERIVATIVES,
    LONGITUDINAL_DERIVATIVES,
    PLANES,
    Analysis,
    Body,
    Cable,
    Curve,
    Derivatives,
    DerivativeTable,
    Environment,
    Gas,
    Gyration,
    Inertia,
    Point,
    StaticAerodynamics,
    TetheredSystem,
)

from .bodies import PointBody, RigidBody
from .lower_end import FreePointBody, FreeRigidBody, LowerEnd
from .free_statics import FreeBodyState, FreeEquilibrium, free_equilibrium
from .free_axial import AxialMotion, free_axial_motion
from .free_linear import FreeLinearModel, free_linearize
from .free_exact import FixedEnd, FreeCharacteristicFunction, FreeEnd, free_characteristic
from .free_nonlinear import FreeFlightModel, free_nonlinear_system
from .case import list_cases, load_case, save_case
from .gas import GasState, MassProperties
from .equilibrium import Equilibrium, Profile, solve_equilibria, solve_equilibrium
from .junction_statics import BodyEquilibrium  # also registers the statics with bodies
from .linear import CableLine, LinearModel, PlaneModel, linearize
from .exact import CharacteristicFunction, Convergence
from .entry_points import characteristic, frequency_response, transfer
from .roots import RootSet, free_roots, roots, track_root
from .frequency import CablePort, ExactTransfer
from .lumped import (BalancedTruncation, balanced_truncation, load_statespace, lumped_ss,
                     save_statespace, static_state)
from .nonlinear import LumpedEquilibrium, NonlinearModel, extrapolated_roots, nonlinear_system
from .limit_cycles import LimitCycleStudy, limit_cycle
from .sweep import stability_map, sweep
from .free_map import FreeMap, free_map
from .sweep_results import SweepResult, load_sweep
from .report import report
from .spectra import Dryden, GustSpectrum, VonKarman, gust_spectrum, mil_turbulence
from .turbulence import TurbulenceMap, TurbulenceResponse, turbulence_map, turbulence_response
from .fins import FinGeometry, apply_fins
from .design import DesignResult
from .feedback import ClosedLoop, feedback
from .margins import LoopMargins, disk_margins, loop_margins
from .tuning import TuningResult, tune

__version__ = "0.1.0"

__all__ = [
    "TethercsError", "CaseError", "EquilibriumError", "RootFindingError", "DesignError",
    "WorkLimitError",
    "Analysis", "Body", "Cable", "Curve", "Derivatives", "DerivativeTable", "Environment",
    "Gas", "Gyration", "Inertia", "Point",
    "StaticAerodynamics", "TetheredSystem", "PLANES", "LONGITUDINAL_DERIVATIVES",
    "LATERAL_DERIVATIVES",
    "PointBody", "RigidBody",
    "LowerEnd", "FreePointBody", "FreeRigidBody", "FreeEquilibrium", "FreeBodyState",
    "free_equilibrium", "AxialMotion", "free_axial_motion", "FreeLinearModel", "free_linearize", "free_characteristic",
    "FreeCharacteristicFunction", "FreeEnd", "FixedEnd", "FreeFlightModel",
    "free_nonlinear_system",
    "load_case", "save_case", "list_cases",
    "MassProperties", "GasState",
    "Equilibrium", "Profile", "solve_equilibrium", "solve_equilibria", "BodyEquilibrium",
    "LinearModel", "PlaneModel", "CableLine", "linearize",
    "characteristic", "CharacteristicFunction", "Convergence",
    "roots", "RootSet", "track_root", "free_roots",
    "frequency_response", "transfer", "ExactTransfer", "CablePort",
    "lumped_ss", "balanced_truncation", "BalancedTruncation", "save_statespace",
    "load_statespace", "static_state",
    "nonlinear_system", "NonlinearModel", "LumpedEquilibrium", "extrapolated_roots",
    "limit_cycle", "LimitCycleStudy",
    "sweep", "stability_map", "free_map", "FreeMap", "SweepResult", "load_sweep",
    "report",
    "GustSpectrum", "Dryden", "VonKarman", "gust_spectrum", "mil_turbulence",
    "turbulence_response", "TurbulenceResponse", "turbulence_map", "TurbulenceMap",
    "FinGeometry", "apply_fins",
    "DesignResult",
    "feedback", "ClosedLoop", "loop_margins", "LoopMargins", "disk_margins", "tune",
    "TuningResult",
]
