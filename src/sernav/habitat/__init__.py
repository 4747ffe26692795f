"""Habitat adapter (optional extra ``habitat``): run sernav agents in habitat-lab.

- :mod:`sernav.habitat.goals` -- Habitat goal ids <-> category names (HM3D, MP3D);
- :mod:`sernav.habitat.sensors` -- camera, depth and motion settings from a Habitat config;
- :mod:`sernav.habitat.adapter` -- the habitat-free core of the agent wrapper;
- :mod:`sernav.habitat.agent` -- ``SernavHabitatAgent``, a ``habitat.Agent`` (imports habitat);
- :mod:`sernav.habitat.embedded_sim` -- the embedded simulator as a habitat ``Simulator``
  (``SernavSim-v0``), so habitat-lab's own Env, task and measures run on sernav datasets;
- :mod:`sernav.habitat.evaluate` -- the ``sernav habitat-eval`` loop.

Importing this package imports nothing from habitat; see docs/habitat.md.
"""
