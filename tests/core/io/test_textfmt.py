"""Text of numbers for the ASCII writers: every value reads back bit-exactly."""

import numpy as np
import pytest

from meshviz.core.io.textfmt import rows


def _text(*columns):
    return b"".join(rows(list(columns), chunk=1000)).decode()


def test_hand_values():
    ints = np.array([0, 7, -7, 10, 9999, 10000, -123456789])
    floats = np.array([0.0, -0.0, 1.0, 65536.0, 792404.2183036357, -123456.789, 1e20, 0.1])
    assert _text(ints[:3], floats[:3]).split("\n") == ["0 0.0", "7 -0.0", "-7 1.0", ""]
    assert _text(floats[3:]).split() == ["65536.0", "792404.2183036357", "-123456.789",
                                         "1e+20", "0.1"]
    assert _text(ints).split() == ["0", "7", "-7", "10", "9999", "10000", "-123456789"]
    assert _text(np.array([123.5, 6000.0], np.float32)).split() == ["123.5", "6000.0"]
    assert _text(np.array([b"ND", b"E3T"])) == "ND\nE3T\n"


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("scale", [1e-3, 1.0, 70.0, 7e4, 1e6, 1e7, 4e15])
def test_floats_read_back_exactly(dtype, scale):
    x = np.random.default_rng(int(scale)).uniform(-scale, scale, 20_000).astype(dtype)
    back = np.array(_text(x).split(), dtype=dtype)
    np.testing.assert_array_equal(back, x)


def test_powers_of_two_and_their_neighbours_read_back_exactly():
    p = np.ldexp(1.0, np.arange(-30, 60))
    x = np.concatenate([p, np.nextafter(p, 0), np.nextafter(p, np.inf), -p])
    np.testing.assert_array_equal(np.array(_text(x).split(), float), x)
    p32 = p[(p > 1e-30) & (p < 1e30)].astype(np.float32)
    x32 = np.concatenate([p32, np.nextafter(p32, np.float32(0)), -p32])
    np.testing.assert_array_equal(np.array(_text(x32).split(), np.float32), x32)


def test_integers_read_back_exactly():
    v = np.random.default_rng(2).integers(-10**17, 10**17, 20_000)
    np.testing.assert_array_equal(np.array(_text(v).split(), np.int64), v)
