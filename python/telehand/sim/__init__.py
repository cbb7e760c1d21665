"""MuJoCo simulation of the Allegro hand holding the paper's objects,
closed through the Rust controller (telehand bindings).

- :mod:`telehand.sim.objects`: the twelve objects O1-O12;
- :mod:`telehand.sim.scene`: the MJCF scene from urdf/allegro_hand_right.urdf;
- :mod:`telehand.sim.loop`: :class:`Simulation`, the controller on MuJoCo;
- :mod:`telehand.sim.pipeline`: operator -> estimator -> predictor -> link -> controller -> MuJoCo in one call;
- :mod:`telehand.sim.evaluate`: the twelve-object table (``python -m telehand.sim.evaluate``);
- :mod:`telehand.sim.render`: PNG/MP4 frames (EGL/OSMesa) or matplotlib plots.

Needs ``pip install mujoco`` (and matplotlib for figures).
"""

from .objects import OBJECTS, SimObject, by_key

__all__ = ["OBJECTS", "SimObject", "by_key"]
