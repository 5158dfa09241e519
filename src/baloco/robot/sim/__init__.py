"""Physics simulation of a plan on the full robot: the engine's model built from the URDF (:mod:`.engine`), the
plan's references between samples (:mod:`.reference`), the project's whole-body QP controller
(:mod:`.controller`), and the run that writes ``simulation.json`` (:mod:`.run`).

Needs the ``sim`` extra (the ``robot`` extra and MuJoCo).
"""
