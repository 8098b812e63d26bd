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

__version__ = "0.1.0"

__all__ = [
    "TethercsError", "CaseError", "EquilibriumError", "RootFindingError", "DesignError",
    "WorkLimitError",
    "Analysis", "Body", "Cable", "Curve", "Derivatives", "DerivativeTable", "Environment",
    "Gas", "Gyration", "Inertia", "Point",
    "StaticAerodynamics", "TetheredSystem", "PLANES", "LONGITUDINAL_DERIVATIVES",
    "LATERAL_DERIVATIVES",
]


def _export(module, names):
    globals().update({n: getattr(module, n) for n in names})
    __all__.extend(names)


# Optional parts are imported when present so that the package stays importable while it grows.
for _mod, _names in (
    ("case", ("load_case", "save_case", "list_cases")),
    ("gas", ("MassProperties", "GasState")),
    ("equilibrium", ("Equilibrium", "Profile", "solve_equilibrium", "solve_equilibria")),
    ("linear", ("LinearModel", "PlaneModel", "CableLine", "linearize")),
    ("exact", ("characteristic", "CharacteristicFunction", "Convergence")),
    ("roots", ("roots", "RootSet", "track_root")),
    ("frequency", ("frequency_response", "transfer", "ExactTransfer", "CablePort")),
    ("lumped", ("lumped_ss", "balanced_truncation", "BalancedTruncation", "save_statespace",
                "load_statespace", "static_state")),
    ("nonlinear", ("nonlinear_system", "NonlinearModel", "LumpedEquilibrium",
                   "extrapolated_roots", "limit_cycle", "LimitCycleStudy")),
    ("sweep", ("sweep", "stability_map", "SweepResult", "load_sweep")),
    ("report", ("report",)),
    ("spectra", ("GustSpectrum", "Dryden", "VonKarman", "gust_spectrum", "mil_turbulence")),
    ("turbulence", ("turbulence_response", "TurbulenceResponse", "turbulence_map",
                    "TurbulenceMap")),
    ("fins", ("FinGeometry", "apply_fins")),
    ("design", ("DesignResult",)),
    ("feedback", ("feedback", "ClosedLoop")),
    ("margins", ("loop_margins", "LoopMargins", "disk_margins")),
):
    try:
        _export(__import__(f"{__name__}.{_mod}", fromlist=list(_names)), list(_names))
    except ModuleNotFoundError as _exc:  # pragma: no cover - only while modules are missing
        if _exc.name != f"{__name__}.{_mod}":
            raise
