"""Rng: reproducible streams, the distributions, and seed validation."""

import math

import numpy as np
import pytest
from fuzzynav import ConfigError, FuzzyNavError, Rng
from hypothesis import example, given, settings
from hypothesis import strategies as st

u64 = st.integers(0, 2**64 - 1)


def draws(rng: Rng, n: int) -> list[int]:
    return [rng.next_u64() for _ in range(n)]


@settings(max_examples=50, deadline=None)
@given(seed=u64, stream=u64)
def test_same_seed_and_stream_same_sequence(seed: int, stream: int) -> None:
    a, b = Rng(seed, stream), Rng(seed, stream)
    assert (a.seed, a.stream) == (seed, stream)
    assert draws(a, 200) == draws(b, 200)
    # Also across methods: the same calls give the same values.
    assert [a.uniform(), a.normal(), a.integers(-5, 5)] == [b.uniform(), b.normal(), b.integers(-5, 5)]


def test_a_long_run_replays_from_a_fresh_generator() -> None:
    a = Rng(42, 3)
    first = draws(a, 10_000)
    b = Rng(42, 3)
    assert draws(b, 10_000) == first
    # Both continue identically after the long run.
    assert draws(a, 100) == draws(b, 100)
    assert len(set(first)) == len(first)


def test_default_stream_is_zero() -> None:
    assert Rng(7).stream == 0
    assert draws(Rng(7), 50) == draws(Rng(7, 0), 50)


@settings(max_examples=50, deadline=None)
@given(seed=u64, s1=u64, s2=u64)
def test_different_streams_differ(seed: int, s1: int, s2: int) -> None:
    if s1 == s2:
        s2 = (s1 + 1) % 2**64
    assert draws(Rng(seed, s1), 8) != draws(Rng(seed, s2), 8)


@settings(max_examples=50, deadline=None)
@given(s1=u64, s2=u64)
def test_different_seeds_differ(s1: int, s2: int) -> None:
    if s1 == s2:
        s2 = (s1 + 1) % 2**64
    assert draws(Rng(s1), 8) != draws(Rng(s2), 8)


def test_next_u64_covers_64_bits() -> None:
    values = draws(Rng(1), 2000)
    assert all(0 <= v < 2**64 for v in values)
    assert max(values) > 2**63
    bits = np.array([[(v >> k) & 1 for k in range(64)] for v in values])
    assert np.all(np.abs(bits.mean(axis=0) - 0.5) < 0.06)


@settings(max_examples=200, deadline=None)
@example(low=-1e308, high=1e308)
@example(low=-math.ulp(0.0), high=math.ulp(0.0))
@example(low=1.0, high=math.nextafter(1.0, 2.0))
@example(low=1.0, high=1.0)
@given(
    low=st.floats(allow_nan=False, allow_infinity=False),
    high=st.floats(allow_nan=False, allow_infinity=False),
)
def test_uniform_in_range(low: float, high: float) -> None:
    low, high = min(low, high), max(low, high)
    rng = Rng(9)
    for _ in range(20):
        v = rng.uniform(low, high)
        assert math.isfinite(v)
        if low < high:
            assert low <= v < high
        else:
            assert v == low


def test_uniform_defaults_and_moments() -> None:
    rng = Rng(3)
    v = np.array([rng.uniform() for _ in range(20_000)])
    assert v.min() >= 0.0
    assert v.max() < 1.0
    assert abs(v.mean() - 0.5) < 0.01
    assert abs(v.var() - 1 / 12) < 0.003
    w = np.array([rng.uniform(-2.0, 6.0) for _ in range(20_000)])
    assert w.min() >= -2.0
    assert w.max() < 6.0
    assert abs(w.mean() - 2.0) < 0.08


def test_normal_moments() -> None:
    rng = Rng(5)
    z = np.array([rng.normal() for _ in range(40_000)])
    assert abs(z.mean()) < 0.02
    assert abs(z.std() - 1.0) < 0.02
    assert abs(float(np.mean(z**3))) < 0.06
    assert abs(float(np.mean(z**4)) - 3.0) < 0.15
    # Tails: about 4.55 % beyond two standard deviations.
    assert 0.04 < float(np.mean(np.abs(z) > 2.0)) < 0.051
    x = np.array([rng.normal(10.0, 0.5) for _ in range(40_000)])
    assert abs(x.mean() - 10.0) < 0.01
    assert abs(x.std() - 0.5) < 0.01


def test_normal_with_zero_std_is_the_mean() -> None:
    rng = Rng(5)
    assert [rng.normal(3.25, 0.0) for _ in range(5)] == [3.25] * 5


@settings(max_examples=200, deadline=None)
@given(low=st.integers(-(2**63), 2**63 - 1), span=st.integers(1, 2**64))
def test_integers_in_range(low: int, span: int) -> None:
    high = min(low + span, 2**63 - 1)
    if high <= low:
        low, high = high - 1, high
    rng = Rng(13)
    for _ in range(20):
        v = rng.integers(low, high)
        assert isinstance(v, int)
        assert low <= v < high


def test_integers_are_uniform_over_a_small_span() -> None:
    rng = Rng(17)
    counts = np.bincount([rng.integers(-3, 3) + 3 for _ in range(60_000)], minlength=6)
    assert counts.size == 6
    assert np.all(np.abs(counts - 10_000) < 500)
    assert [rng.integers(4, 5) for _ in range(10)] == [4] * 10


@pytest.mark.parametrize("seed", [-1, -(2**70), 2**64, 2**64 + 5])
def test_seed_out_of_range(seed: int) -> None:
    with pytest.raises(ConfigError, match="seed") as info:
        Rng(seed)
    assert isinstance(info.value, FuzzyNavError)


# Not an int (bool included): a TypeError naming the argument, as for every integer argument.
@pytest.mark.parametrize("seed", [1.0, 0.5, math.nan, True, False, "1", None, 1 + 0j, np.float64(3.0)])
def test_seed_of_another_type(seed: object) -> None:
    with pytest.raises(TypeError, match="seed"):
        Rng(seed)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("stream", "error"),
    [(-1, ConfigError), (2**64, ConfigError), (1.5, TypeError), (True, TypeError), ("0", TypeError)],
)
def test_bad_stream(stream: object, error: type[Exception]) -> None:
    with pytest.raises(error, match="stream"):
        Rng(1, stream)  # type: ignore[arg-type]


def test_extreme_seeds_are_accepted() -> None:
    for seed in (0, 1, 2**63, 2**64 - 1):
        rng = Rng(seed, 2**64 - 1)
        assert rng.seed == seed
        assert 0 <= rng.next_u64() < 2**64
