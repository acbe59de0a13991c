import numpy as np
import pytest

import coni_gym  # noqa: F401  (registers the env ids)


@pytest.fixture
def rng():
    return np.random.default_rng(1234)
