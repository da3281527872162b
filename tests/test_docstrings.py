"""The examples in the installed package's docstrings run and print what they say."""

import doctest
import importlib
import pkgutil

import pytest

import sim2d
import sim3d

MODULES = sorted(info.name for package in (sim2d, sim3d)
                 for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."))


@pytest.mark.parametrize("name", [package.__name__ for package in (sim2d, sim3d)] + MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    failed, _ = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert failed == 0


def test_the_examples_are_found():
    """Both packages show a run in their docstring; a doctest that is never collected proves nothing."""
    assert all(doctest.DocTestFinder().find(package)[0].examples for package in (sim2d, sim3d))
