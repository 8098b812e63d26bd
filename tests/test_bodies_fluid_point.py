"""Where a rigid body along the cable meets the fluid: one point for the statics, the exact
junction and the nonlinear model (tethercs.junction_statics.fluid_point), its centre of
buoyancy under the consistent stratification (a hull's buoyancy is rho g over its volume: rho
at the centroid in a linear gradient), as the top body.

Reference: the nonlinear lumped-mass model linearised, 32 and 64 links extrapolated in N^2,
against the certified exact roots (coupled theory in the plane, the paper's laterally), for
the tandem aerostat's lower hull with its attachments 16 m apart across the hull in the ISA
gradient. Measured 9e-7..4.4e-6 in the plane, 8e-8..1.8e-6 laterally (the issue's bound
2e-5); with the exact junction's height gradient at the lower attachment and the statics' and
nonlinear model's fluid at the upper one (as before) the dominant in-plane root was 3.2e-5 off.
"""

import dataclasses

import pytest

import tethercs as tc
from convergence import assert_extrapolates_to, slowest_oscillatory
from tethercs.junction_statics import fluid_height


@pytest.fixture(scope="module")
def apart():
    sys = tc.load_case("tandem_aerostat").replace("analysis.stratification", "consistent")
    hull = dataclasses.replace(sys.cable.bodies[0], lower_attachment=tc.Point(1.5, 8.0),
                               upper_attachment=tc.Point(-1.0, -8.0))
    sys = sys.replace("cable.bodies", (hull,))
    return sys, {n: tc.NonlinearModel(sys, n, stretch=1e-7) for n in (32, 64)}


def test_the_statics_take_the_fluid_at_the_centre_of_buoyancy(apart):
    sys, _ = apart
    eq = sys.equilibrium()
    state, env = eq.bodies[0], sys.environment
    height = fluid_height(sys.cable.bodies[0], state, sys)
    assert abs(height - state.z_upper) > 5.0  # the centre is well off the upper attachment
    assert state.density == pytest.approx(float(env.density_at(env.altitude_of(height))),
                                          rel=1e-12)


@pytest.mark.parametrize("plane", tc.PLANES)
def test_linearisation_converges_to_the_exact_roots(apart, plane):
    sys, models = apart
    rs = tc.roots(sys, plane, in_plane="coupled")
    assert rs.certified
    coarse, fine = (models[n].eigenvalues(plane) for n in (32, 64))
    assert_extrapolates_to(coarse, fine, slowest_oscillatory(rs), fine_bar=1e-2)
