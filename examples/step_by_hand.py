"""The paper's method as your own loop: step a scene by hand, force term by force term.

Change anything here (a force, the update, the order) and see what it does; the tests hold this
loop, as it is shipped, to the simulator's own run of the same scene, bit for bit.

Run:  python examples/step_by_hand.py [SCENE]     (a 2D scene; default paper-5x5)
"""

import sys

import numpy as np

import sim2d
from sim3d.core.springs import SpringGeometry


def step_by_hand(scene):
    """The scene's run to its end, on the numpy backend; returns the state reached."""
    model = sim2d.build_model(scene.replace(backend="numpy"))
    state = model.initial_state()                   # t, x, v, the run's own bodies and contact memory
    geometry = SpringGeometry(model.surface)        # each spring's length and direction, measured each step
    scratch = [term.workspace() for term in model.terms]
    F = np.zeros_like(state.x)
    for _ in range(scene.step_count):
        x, v, dt = state.x, state.v, scene.dt
        springs = geometry.measure(x, state.springs)
        F[...] = 0.0
        for term, work in zip(model.terms, scratch):    # gravity, elasticity, curvature, damping, ...
            term.add_force(F, x, v, state.t, springs, work)
        a = F * model.inverse_mass                  # a = F / m; a fixed point has no inverse mass
        v += a * dt                                 # the paper's update: the velocity first,
        x += v * dt                                 # then the position with the new velocity
        state.tick(dt)
        if state.world is not None:                 # pymunk's bodies move over the same step
            state.world.advance(dt)
        if state.contact is not None:               # contact and friction with the solids
            model.contacts.apply(x, v, dt, state.t, state.contact)
        if state.springs is not None:               # springs that yield and break
            model.inelastic.update(state.springs, geometry.measure(x, state.springs))
    return state


if __name__ == "__main__":
    scene = sim2d.load_scene(sys.argv[1] if len(sys.argv) > 1 else "paper-5x5")
    state = step_by_hand(scene)
    print(f"{scene.name}: t = {state.t:g} s, the last point at {state.x[-1, -1]}")
