"""The ``geometry`` scene: fluid and solids of any shape, from the config or an STL/OBJ file.

- :mod:`~mpsframe.scenes.geometry.spec`: the config models of the shapes and their checks;
- :mod:`~mpsframe.scenes.geometry.shapes`: primitives and CSG (contains, signed distance);
- :mod:`~mpsframe.scenes.geometry.mesh`: closed triangle surfaces read with meshio;
- :mod:`~mpsframe.scenes.geometry.build`: the lattice classified into fluid, wall and ghost;
- :mod:`~mpsframe.scenes.geometry.scene`: the scene component (params, pressure, layout).
"""
