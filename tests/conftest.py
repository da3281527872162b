import pytest

from helpers import DIMS


@pytest.fixture(params=DIMS, ids=lambda d: f"{d}d")
def dim(request):
    """Run a test in 2D and in 3D: the core is written once for any dimension."""
    return request.param
