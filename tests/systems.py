"""Test systems shared by several test modules (closed-form cases of MODEL.md section 7)."""

import tethercs as tc

G0 = 9.80665


def vacuum_system(length, tension, mass, mass_per_length, *, gravity=G0, attachment=(0.0, 0.0),
                  buoyancy_centre=(0.0, -1.0), inertia=(1.0, 1.0, 1.0, 0.0), **analysis):
    """A body on a vertical cable in vacuum; buoyancy set so that the top tension is given."""
    return tc.TetheredSystem(
        cable=tc.Cable(length=length, diameter=0.01, mass_per_length=mass_per_length),
        body=tc.Body(mass=mass, buoyancy=tension + mass * gravity,
                     inertia=tc.Inertia(*inertia), attachment=tc.Point(*attachment),
                     center_of_buoyancy=tc.Point(*buoyancy_centre)),
        environment=tc.Environment(fluid="constant", density=0.0, gravity=gravity),
        analysis=tc.Analysis(**analysis),
    )
