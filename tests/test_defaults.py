"""Every default is declared once, in a key table: the constructors that take a key's value
default to the table's (the model's coefficients, the wind's, each obstacle's fields), and a
scene has a field for every key."""

import dataclasses
import inspect

import numpy as np
import pytest

import sim2d
import sim3d
from sim3d.core.forces import Elasticity, Gravity
from sim3d.core.keys import FRICTION, OPTIONAL, REQUIRED, SCENE_KEYS
from sim3d.core.model import Model
from sim3d.core.scene import Scene
from sim3d.core.surface import Surface
from sim3d.wind import Wind

from helpers import flat_grid

KINDS = [(front_end.name, shape, kind) for front_end in (sim2d.FRONT_END, sim3d.FRONT_END)
         for shape, kind in front_end.obstacle_kinds.items()]


def _same(a, b) -> bool:
    """Equal, a tuple to a list and a number to a number alike."""
    return np.array_equal(np.asarray(a, dtype=object), np.asarray(b, dtype=object))


def _defaults(function) -> dict:
    return {name: p.default for name, p in inspect.signature(function).parameters.items()
            if p.default is not inspect.Parameter.empty}


def test_the_models_coefficients_default_to_the_key_table():
    """(gravity: the next test; obstacles and velocity are other things than the scene's keys:
    solids, and an array whose default None means at rest.)"""
    defaults = _defaults(Model.__init__)
    for name in ("km", "kc", "damping", "backend", "yield_strain", "break_strain"):
        assert defaults[name] == SCENE_KEYS[name].default, name


@pytest.mark.parametrize("dim", [2, 3])
def test_a_model_made_with_no_coefficients_is_the_default_scenes(dim):
    """Gravity's default is the table's for the surface's dimension; the springs are the table's."""
    model = Model(Surface(flat_grid(3, 3, dim)))
    (gravity,) = [t for t in model.terms if isinstance(t, Gravity)]
    (springs,) = [t for t in model.terms if isinstance(t, Elasticity)]
    np.testing.assert_array_equal(gravity.g, SCENE_KEYS["gravity"].default_for(dim))
    assert springs.km == SCENE_KEYS["km"].default and model.backend == SCENE_KEYS["backend"].default


def test_the_winds_defaults_are_the_key_tables():
    defaults = _defaults(Wind.__init__)
    assert defaults == {name: SCENE_KEYS[f"wind_{name}"].default for name in ("gust", "period", "drag")}


@pytest.mark.parametrize("front_end, shape, kind", KINDS, ids=[f"{f}-{s}" for f, s, _ in KINDS])
def test_each_obstacle_tables_fields_default_to_its_keys(front_end, shape, kind):
    """The typed table an obstacle table becomes has a field for each key, defaulting to the
    key's default (none where the key is required)."""
    fields = {f.name: f for f in dataclasses.fields(kind.make) if f.init}
    for key in (*kind.keys, FRICTION):
        assert key.name in fields, f"{shape}: no field for {key.name!r}"
        default = fields[key.name].default
        if key.default in (REQUIRED, OPTIONAL):
            assert default in (dataclasses.MISSING, None), f"{shape}.{key.name} has a default of its own: {default!r}"
        else:
            assert _same(default, key.default), f"{shape}.{key.name}: {default!r} against the table's {key.default!r}"


def test_a_scene_has_a_field_for_every_key():
    fields = {f.name for f in dataclasses.fields(Scene)}
    assert set(SCENE_KEYS) <= fields, set(SCENE_KEYS) - fields
