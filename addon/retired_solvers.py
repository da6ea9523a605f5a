"""Solvers cancelled during their background setup (issue 10): the setup cannot stop
half-way, and dropping the solver then would wait for its end in the window's thread (the
freeze that background setup removes). They are kept here until their setup ends and freed
from a timer; a new bake waits meanwhile (two setups would hold two atlases)."""
import bpy

_retired = []


def retire(solver):
    solver.cancel()
    _retired.append(solver)
    if not bpy.app.timers.is_registered(_prune):
        bpy.app.timers.register(_prune, first_interval=0.5)


def busy():
    """True while a cancelled solver still sets up."""
    _prune()
    return bool(_retired)


def _prune():
    _retired[:] = [s for s in _retired if s.progress["setting_up"]]
    return 0.5 if _retired else None
