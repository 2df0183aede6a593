"""How numbers may be written in TOML, as hypothesis strategies: the tests of the scene
reader's kernels (test_toml_arrays.py, test_toml_tables.py) draw their tokens here."""

from __future__ import annotations

import math

from hypothesis import strategies as st


def _plus(x: float) -> str:
    return ("+" if math.copysign(1.0, x) > 0 else "") + repr(x)


def _exp_zeros(x: float) -> str:  # TOML allows leading zeros in an exponent
    return f"{x:.4E}".replace("E-", "E-0").replace("E+", "e+00")


# how a float may be written in TOML: repr, fixed and exponent forms, signs, exponent zeros
_FORMS = [repr, _plus, _exp_zeros, "{:.3f}".format, "{:.17e}".format, "{:.1e}".format,
          "{:.20f}".format]
_numbers = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.floats(min_value=-1e4, max_value=1e4, allow_nan=False),
    st.floats(min_value=-1e-300, max_value=1e-300, allow_nan=False, allow_subnormal=True),
    st.sampled_from([0.0, -0.0, 1e22, 1e23, 9007199254740993.0, 2.0 ** 53, 0.1, 5e-324]))


@st.composite
def float_token(draw) -> str:
    x = draw(_numbers)
    s = draw(st.sampled_from(_FORMS))(x)
    return s if any(c in s for c in ".eE") else s + ".0"


int_token = st.integers(-10 ** 18 + 1, 10 ** 18 - 1).map(
    lambda k: f"+{k}" if k > 0 and k % 3 == 0 else str(k))
