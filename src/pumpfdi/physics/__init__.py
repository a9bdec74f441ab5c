"""pumpfdi.physics: pure, vectorised, cited physics functions of the EHA pump (see DESIGN.md).

Modules (contract in docs/physics_api.md; each lists its numba-compilable kernels in ``KERNELS``):

- ``kinematics``: piston stroke, velocity, chamber volume, displacement, ideal flow and ripple
- ``fluid``: viscosity (Walther / ASTM D341), density, effective bulk modulus with air
- ``orifices``: regularised turbulent orifice, kidney-slot opening area
- ``gaps``: eccentric annular piston gap, valve-plate land leakage, barrel viscous moment
- ``plate``: the valve-plate land layout at a shaft angle (slot regions, chamber ports outside
  the slots, bridges; every arc of the kidney ring counted once)
- ``barrel``: barrel/plate film and chamber pressure forces, squeeze-film damping
- ``bearings``: SKF rolling-bearing friction through zero speed
- ``components``: accumulator, check valves, relief valve
- ``_smooth``: smooth abs/sign/max/min/clip/step helpers shared by the kernels
"""
