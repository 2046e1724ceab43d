"""The shared input checks (envcore._validate): the documented contract of each message."""
from __future__ import annotations

import math

import numpy as np
import pytest

from envcore._validate import as_vectors, vector3
from envcore.errors import InputError


def test_vector3_gives_plain_floats_for_the_one_point_forms():
    for value in ((7e6, 0.0, 1.0), [7000000, 0, 1], np.array([7e6, 0.0, 1.0])):
        out = vector3("r_ecef_m", value)
        assert out == (7e6, 0.0, 1.0) and all(type(c) is float for c in out)


@pytest.mark.parametrize("bad, index", [(["1", 2, 3], 0), ([0.0, True, 0.0], 1),
                                        ([0.0, 0.0, None], 2)])
def test_vector3_refuses_what_is_not_a_number_naming_its_index(bad, index):
    with pytest.raises(InputError) as err:
        vector3("v_ecef_m_s", bad)
    assert err.value.field == "v_ecef_m_s" and err.value.index == index


def test_vector3_refuses_non_finite_and_too_long_vectors():
    with pytest.raises(InputError, match="finite"):
        vector3("r_ecef_m", [0.0, math.nan, 0.0])
    # |(3, 4, 12)| = 13 exactly: at the bound it passes, just above it does not
    assert vector3("r_ecef_m", [3.0, 4.0, 12.0], max_norm=13.0) == (3.0, 4.0, 12.0)
    with pytest.raises(InputError) as err:
        vector3("r_ecef_m", [3.0, 4.0, 12.0], max_norm=12.999)
    assert err.value.valid_range == (0.0, 12.999)


def test_vector3_is_one_vector_only():
    with pytest.raises(InputError, match="one 3-vector"):
        vector3("r_ecef_m", [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])


def test_as_vectors_names_the_first_bad_vector():
    r = np.zeros((4, 3))
    r[2] = [1e14, 0.0, 0.0]
    with pytest.raises(InputError) as err:
        as_vectors("r_ecef_m", r, max_norm=1e13)
    assert err.value.index == 2
    with pytest.raises(InputError, match="shape"):
        as_vectors("r_ecef_m", np.zeros((4, 2)))
