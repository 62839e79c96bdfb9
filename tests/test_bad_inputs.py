"""The garbage test: every entry point fed NaN, infinities, bad sizes, shapes and dtypes.

Each bad call must raise the documented class (ConfigError or MapError, both FuzzyNavError; a
TypeError only for a Python scalar of the wrong type) with a message naming the argument, and
nothing may ever escape as pyo3's PanicException (a BaseException, not an Exception).
"""

import math
import re
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fuzzynav import ConfigError, FuzzyNavError, GridMap, MapError, Nomad200, Rng, World
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

NAN, INF = math.nan, math.inf

Call = Callable[[], object]


def call_with(f: Callable[..., object], *args: Any, **kwargs: Any) -> Call:
    """`f` bound to its arguments (a lambda in a loop would see the loop's last value)."""
    return lambda: f(*args, **kwargs)


def outcome(call: Call) -> BaseException | None:
    """The exception `call` raises (any BaseException, so that a panic is caught too), or None."""
    try:
        call()
    except BaseException as e:
        return e
    return None


def assert_not_a_panic(error: BaseException | None) -> None:
    if error is None:
        return
    assert type(error).__name__ != "PanicException", f"panic: {error!r}"
    assert isinstance(error, Exception), f"{type(error).__name__} is not an Exception: {error!r}"


def full_message(error: BaseException) -> str:
    """The message plus pyo3's notes ("while processing 'x'") that name the argument."""
    return "\n".join([str(error), *getattr(error, "__notes__", [])])


def names(field: str, message: str) -> bool:
    """Whether `field` appears in `message` as a name (not inside a longer identifier's tail)."""
    return re.search(rf"(?<![\w.]){re.escape(field)}", message) is not None


def check(call: Call, expected: type[Exception], field: str) -> None:
    error = outcome(call)
    assert error is not None, f"no error (expected {expected.__name__} naming {field!r})"
    assert_not_a_panic(error)
    assert type(error) is expected, f"{type(error).__name__}: {full_message(error)}"
    if expected is not TypeError:
        assert isinstance(error, FuzzyNavError)
    message = str(error) if expected is not TypeError else full_message(error)
    assert names(field, message), f"{field!r} not named in {message!r}"


def world() -> World:
    w = World(10.0, 8.0)
    w.add_box(1.0, 1.0, 2.0, 2.0)
    return w


def grid() -> GridMap:
    return GridMap(np.zeros((3, 4), dtype=np.int8), 0.5)


ONE = np.array([[1.0, 1.0]])
ZERO = np.array([0.0])
TRI = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
OBJ = np.array([[1.0, 2.0]], dtype=object)
STR = np.array([["a", "b"]])
CPLX = np.array([[1 + 1j, 2.0]])
BOOL2 = np.array([[True, False]])
POSE = (5.0, 4.0, 0.0)

Case = tuple[str, Call, type[Exception], str]


def bad_scalars(
    prefix: str,
    make: Callable[[Any], Call],
    field: str,
    *,
    zero_ok: bool,
    neg_ok: bool,
    none_ok: bool = False,
) -> list[Case]:
    """NaN, ±inf (and 0 or negative unless allowed) as ConfigError; a string or None as TypeError."""
    cases: list[Case] = [
        (f"{prefix}-nan", make(NAN), ConfigError, field),
        (f"{prefix}-inf", make(INF), ConfigError, field),
        (f"{prefix}--inf", make(-INF), ConfigError, field),
        (f"{prefix}-str", make("1.0"), TypeError, field),
    ]
    if not none_ok:
        cases.append((f"{prefix}-none", make(None), TypeError, field))
    if not neg_ok:
        cases.append((f"{prefix}-negative", make(-1.0), ConfigError, field))
    if not zero_ok:
        cases.append((f"{prefix}-zero", make(0.0), ConfigError, field))
        cases.append((f"{prefix}-minus-zero", make(-0.0), ConfigError, field))
    return cases


def bad_arrays(prefix: str, make: Callable[[Any], Call], field: str, shape_2d: bool) -> list[Case]:
    """Wrong dtypes and shapes for a float array argument of shape (n, 2) or (n,)."""
    if shape_2d:
        garbage: dict[str, object] = {
            "1d": np.array([1.0, 1.0]),
            "3-cols": np.array([[1.0, 1.0, 1.0]]),
            "3d": np.ones((1, 2, 1)),
            "empty-1d": np.array([]),
            "scalar": 1.0,
            "str": STR,
            "complex": CPLX,
            "object": OBJ,
            "bool": BOOL2,
            "ragged": [[1.0, 2.0], [3.0]],
            "none": None,
            "text": "abc",
        }
    else:
        # (A Python scalar is taken as one angle: numpy.ascontiguousarray makes it 1-d.)
        garbage = {
            "2d": np.array([[0.0]]),
            "0d": np.array(0.0),
            "str": np.array(["a"]),
            "complex": np.array([1j]),
            "object": np.array([0.0], dtype=object),
            "bool": np.array([True]),
            "none": None,
            "text": "abc",
        }
    return [(f"{prefix}-{k}", make(v), ConfigError, field) for k, v in garbage.items()]


def world_cases() -> list[Case]:
    w = world()
    cases: list[Case] = []
    cases += bad_scalars(
        "World-width", lambda v: lambda: World(v, 8.0), "width_m", zero_ok=False, neg_ok=False
    )
    cases += bad_scalars(
        "World-height", lambda v: lambda: World(10.0, v), "height_m", zero_ok=False, neg_ok=False
    )
    cases += [
        # Finite but too large for the walls (of 0.1 m) to be represented beside the arena.
        ("World-width-1e300", lambda: World(1e300, 1.0), ConfigError, "width_m"),
        ("World-height-1e17", lambda: World(1.0, 1e17), ConfigError, "height_m"),
    ]
    for i, name in enumerate(("x0", "y0", "x1", "y1")):

        def box(v: Any, i: int = i) -> Call:
            args: list[Any] = [1.0, 1.0, 2.0, 2.0]
            args[i] = v
            return lambda: w.add_box(*args)

        cases += bad_scalars(f"add_box-{name}", box, name, zero_ok=True, neg_ok=True)
    cases += [
        ("add_box-zero-width", lambda: w.add_box(1.0, 1.0, 1.0, 2.0), ConfigError, "x1"),
        ("add_box-zero-height", lambda: w.add_box(1.0, 1.0, 2.0, 1.0), ConfigError, "y1"),
        ("add_box-known-int", lambda: w.add_box(1.0, 1.0, 2.0, 2.0, known=1), TypeError, "known"),  # type: ignore[arg-type]
    ]
    cases += bad_arrays("add_polygon", lambda v: lambda: w.add_polygon(v), "vertices", shape_2d=True)
    cases += [
        ("add_polygon-empty", lambda: w.add_polygon(np.zeros((0, 2))), ConfigError, "vertices"),
        ("add_polygon-two", lambda: w.add_polygon(TRI[:2]), ConfigError, "vertices"),
        (
            "add_polygon-nan",
            lambda: w.add_polygon([[0.0, 0.0], [NAN, 0.0], [0.0, 1.0]]),
            ConfigError,
            "vertices",
        ),
        (
            "add_polygon-inf",
            lambda: w.add_polygon([[0.0, 0.0], [1.0, 0.0], [0.0, INF]]),
            ConfigError,
            "vertices",
        ),
        ("add_polygon-known-str", lambda: w.add_polygon(TRI, known="yes"), TypeError, "known"),  # type: ignore[arg-type]
    ]
    cases += bad_arrays(
        "cast_rays-origins", lambda v: lambda: w.cast_rays(v, ZERO, 5.0), "origins", shape_2d=True
    )
    cases += bad_arrays(
        "cast_rays-angles", lambda v: lambda: w.cast_rays(ONE, v, 5.0), "angles_rad", shape_2d=False
    )
    cases += bad_scalars(
        "cast_rays-max",
        lambda v: lambda: w.cast_rays(ONE, ZERO, v),
        "max_range_m",
        zero_ok=False,
        neg_ok=False,
    )
    cases += [
        ("cast_rays-origin-nan", lambda: w.cast_rays([[1.0, NAN]], ZERO, 5.0), ConfigError, "origins"),
        ("cast_rays-origin-inf", lambda: w.cast_rays([[-INF, 1.0]], ZERO, 5.0), ConfigError, "origins"),
        ("cast_rays-angle-nan", lambda: w.cast_rays(ONE, [NAN], 5.0), ConfigError, "angles_rad"),
        ("cast_rays-angle-inf", lambda: w.cast_rays(ONE, [INF], 5.0), ConfigError, "angles_rad"),
        (
            "cast_rays-fewer-angles",
            lambda: w.cast_rays(np.ones((3, 2)), [0.0, 1.0], 5.0),
            ConfigError,
            "angles_rad",
        ),
        ("cast_rays-more-angles", lambda: w.cast_rays(ONE, [0.0, 1.0], 5.0), ConfigError, "angles_rad"),
        ("cast_rays-no-origins", lambda: w.cast_rays(np.zeros((0, 2)), ZERO, 5.0), ConfigError, "angles_rad"),
        ("cast_rays-known-int", lambda: w.cast_rays(ONE, ZERO, 5.0, known_only=1), TypeError, "known_only"),  # type: ignore[arg-type]
    ]
    disk_methods: list[tuple[str, Callable[..., object]]] = [
        ("collides_disk", w.collides_disk),
        ("contact_disk", w.contact_disk),
        ("contacts_disk", w.contacts_disk),
    ]
    for name, method in disk_methods:
        for i, field in enumerate(("x", "y", "radius_m")):

            def disk(v: Any, i: int = i, method: Callable[..., object] = method) -> Call:
                args: list[Any] = [5.0, 4.0, 0.3]
                args[i] = v
                return lambda: method(*args)

            cases += bad_scalars(f"{name}-{field}", disk, field, zero_ok=True, neg_ok=field != "radius_m")
        cases.append(
            (f"{name}-known-str", call_with(method, 5.0, 4.0, 0.3, known_only="no"), TypeError, "known_only")
        )
    cases += bad_scalars(
        "rasterize-cell", lambda v: lambda: w.rasterize(v), "cell_m", zero_ok=False, neg_ok=False
    )
    cases += [
        ("rasterize-too-many-cells", lambda: w.rasterize(1e-5), ConfigError, "cell_m"),
        ("rasterize-subnormal-cell", lambda: w.rasterize(5e-324), ConfigError, "cell_m"),
        ("rasterize-known-int", lambda: w.rasterize(0.1, known_only=0), TypeError, "known_only"),  # type: ignore[arg-type]
        ("from_grid-none", lambda: World.from_grid(None), TypeError, "grid"),  # type: ignore[arg-type]
        ("from_grid-array", lambda: World.from_grid(np.zeros((2, 2))), TypeError, "grid"),  # type: ignore[arg-type]
    ]
    return cases


def occupancy_garbage(field: str, make: Callable[[Any], Call], *, bool_mask: bool) -> list[Case]:
    garbage: dict[str, object] = {
        "1d": np.zeros(3, dtype=np.bool_ if bool_mask else np.int8),
        "3d": np.zeros((2, 2, 2), dtype=np.bool_ if bool_mask else np.int8),
        "empty": np.zeros((0, 0), dtype=np.bool_ if bool_mask else np.int8),
        "str": np.array([["a"]]),
        "complex": np.array([[1j]]),
        "object": np.array([[0]], dtype=object),
        "float": np.zeros((2, 2)),
        "none": None,
        "text": "0",
        "scalar": 0,
    }
    if not bool_mask:
        garbage |= {"no-rows": np.zeros((0, 3), dtype=np.int8), "no-cols": np.zeros((3, 0), dtype=np.int8)}
    if bool_mask:
        garbage |= {
            "int8": np.zeros((2, 2), dtype=np.int8),
            "int": [[0, 1]],
            "uint8": np.ones((1, 1), np.uint8),
        }
    else:
        garbage |= {
            "bool": np.zeros((2, 2), dtype=np.bool_),
            "int-200": np.array([[200]]),
            "int16-300": np.array([[0, 300]], dtype=np.int16),
            "uint8-255": np.array([[255]], dtype=np.uint8),
            "int-minus-129": np.array([[-129]]),
            "uint64-max": np.array([[2**64 - 1]], dtype=np.uint64),
            "int8-101": np.array([[101]], dtype=np.int8),
            "int8-minus-2": np.array([[0, -2]], dtype=np.int8),
            "int8-minus-128": np.array([[-128]], dtype=np.int8),
        }
    return [(f"{field}-{k}", make(v), ConfigError, field) for k, v in garbage.items()]


def origin_garbage(prefix: str, make: Callable[[Any], Call]) -> list[Case]:
    garbage: dict[str, object] = {
        "1": [0.0],
        "3": [0.0, 0.0, 0.0],
        "2x2": np.zeros((2, 2)),
        "nan": [NAN, 0.0],
        "inf": [0.0, INF],
        "str": ["a", "b"],
        "complex": [1j, 0.0],
        "bool": [True, False],
        "text": "00",
    }
    return [(f"{prefix}-origin-{k}", make(v), ConfigError, "origin") for k, v in garbage.items()]


def grid_cases() -> list[Case]:
    g = grid()
    z8 = np.zeros((2, 2), dtype=np.int8)
    zb = np.zeros((2, 2), dtype=np.bool_)
    cases: list[Case] = []
    cases += occupancy_garbage("occupancy", lambda v: lambda: GridMap(v, 0.1), bool_mask=False)
    cases += occupancy_garbage("occupied", lambda v: lambda: GridMap.from_occupied(v, 0.1), bool_mask=True)
    cases += bad_scalars(
        "GridMap-cell", lambda v: lambda: GridMap(z8, v), "cell_m", zero_ok=False, neg_ok=False
    )
    cases += bad_scalars(
        "from_occupied-cell",
        lambda v: lambda: GridMap.from_occupied(zb, v),
        "cell_m",
        zero_ok=False,
        neg_ok=False,
    )
    cases += origin_garbage("GridMap", lambda v: lambda: GridMap(z8, 0.1, origin=v))
    cases += origin_garbage("from_occupied", lambda v: lambda: GridMap.from_occupied(zb, 0.1, origin=v))
    cases += [
        ("load-int", lambda: GridMap.load(3), ConfigError, "yaml_path"),  # type: ignore[arg-type]
        ("load-none", lambda: GridMap.load(None), ConfigError, "yaml_path"),  # type: ignore[arg-type]
        (
            "load-missing",
            lambda: GridMap.load("/nonexistent/fuzzynav/m.yaml"),
            MapError,
            "/nonexistent/fuzzynav/m.yaml",
        ),
        ("load-empty-path", lambda: GridMap.load(""), MapError, "yaml"),
        ("save-int", lambda: g.save(3), ConfigError, "yaml_path"),  # type: ignore[arg-type]
        ("save-mode", lambda: g.save("/nonexistent/m.yaml", mode="lossy"), ConfigError, "mode"),
        ("save-mode-int", lambda: g.save("/nonexistent/m.yaml", mode=1), TypeError, "mode"),  # type: ignore[arg-type]
        (
            "save-missing-dir",
            lambda: g.save("/nonexistent/fuzzynav/m.yaml"),
            MapError,
            "/nonexistent/fuzzynav",
        ),
        ("save-empty-path", lambda: g.save(""), MapError, "yaml_path"),
    ]
    for i, field in enumerate(("x", "y")):

        def w2c(v: Any, i: int = i) -> Call:
            args: list[Any] = [0.5, 0.5]
            args[i] = v
            return lambda: g.world_to_cell(*args)

        cases += bad_scalars(f"world_to_cell-{field}", w2c, field, zero_ok=True, neg_ok=True)
    cases += [
        ("cell_to_world-row", lambda: g.cell_to_world(3, 0), ConfigError, "row"),
        ("cell_to_world-col", lambda: g.cell_to_world(0, 4), ConfigError, "col"),
        ("cell_to_world-row-negative", lambda: g.cell_to_world(-1, 0), ConfigError, "row"),
        ("cell_to_world-col-huge", lambda: g.cell_to_world(0, 2**70), ConfigError, "col"),
        ("cell_to_world-row-float", lambda: g.cell_to_world(0.5, 0), TypeError, "row"),  # type: ignore[arg-type]
        ("cell_to_world-col-str", lambda: g.cell_to_world(0, "1"), TypeError, "col"),  # type: ignore[arg-type]
    ]
    return cases


def rng_cases() -> list[Case]:
    r = Rng(1)
    cases: list[Case] = [
        (f"Rng-seed-{k}", call_with(Rng, v), ConfigError, "seed")
        for k, v in {"negative": -1, "2**64": 2**64, "huge": 10**30}.items()
    ]
    # Not an int (bool included): TypeError naming the argument.
    cases += [
        (f"Rng-seed-{k}", call_with(Rng, v), TypeError, "seed")
        for k, v in {
            "float": 1.0,
            "nan": NAN,
            "bool": True,
            "str": "1",
            "none": None,
            "numpy-float": np.float64(1.0),
        }.items()
    ]
    cases += [
        (f"Rng-stream-{k}", call_with(Rng, 1, v), error, "stream")
        for k, (v, error) in {
            "negative": (-1, ConfigError),
            "2**64": (2**64, ConfigError),
            "float": (0.5, TypeError),
            "bool": (False, TypeError),
        }.items()
    ]
    cases += bad_scalars("uniform-low", lambda v: lambda: r.uniform(v, 1.0), "low", zero_ok=True, neg_ok=True)
    cases += bad_scalars(
        "uniform-high", lambda v: lambda: r.uniform(0.0, v), "high", zero_ok=True, neg_ok=True
    )
    cases += bad_scalars("normal-mean", lambda v: lambda: r.normal(v, 1.0), "mean", zero_ok=True, neg_ok=True)
    cases += bad_scalars("normal-std", lambda v: lambda: r.normal(0.0, v), "std", zero_ok=True, neg_ok=False)
    cases += [
        ("uniform-reversed", lambda: r.uniform(1.0, 0.0), ConfigError, "high"),
        ("integers-empty", lambda: r.integers(3, 3), ConfigError, "high"),
        ("integers-reversed", lambda: r.integers(3, -3), ConfigError, "high"),
        ("integers-float", lambda: r.integers(0.5, 3), TypeError, "low"),  # type: ignore[arg-type]
        ("integers-str", lambda: r.integers(0, "3"), TypeError, "high"),  # type: ignore[arg-type]
        ("integers-high-2**63", lambda: r.integers(0, 2**63), ConfigError, "high"),
        ("integers-low-below-int64", lambda: r.integers(-(2**63) - 1, 0), ConfigError, "low"),
    ]
    return cases


FLOAT_PARAMS = {
    # name: (zero allowed, upper bound that is refused, or None)
    "body_radius_m": (False, None),
    "sensor_ring_radius_m": (True, None),
    "sonar_min_range_m": (True, 7.0),
    "sonar_max_range_m": (False, None),
    "sonar_cone_rad": (True, math.pi),
    "sonar_noise_m": (True, None),
    "sonar_noise_per_m": (True, None),
    "ir_max_range_m": (False, None),
    "ir_beam_rad": (True, 4.0),
    "ir_noise_m": (True, None),
    "bumper_travel_m": (True, None),
    "max_speed_mps": (False, None),
    "max_turn_rate_radps": (False, None),
    "max_accel_mps2": (False, None),
    "max_turn_accel_radps2": (False, None),
}
COUNT_PARAMS = {
    # name: smallest valid count
    "sonar_count": 0,
    "sonar_rays": 1,
    "ir_count": 0,
    "ir_rays": 1,
    "bumper_rings": 0,
    "bumper_switches": 1,
}


def robot(**kw: Any) -> Call:
    return lambda: Nomad200(**kw)


def keyword(name: str, value: Any) -> Call:
    return robot(**{name: value})


def nomad_cases() -> list[Case]:
    cases: list[Case] = []
    for name, (zero_ok, too_big) in FLOAT_PARAMS.items():
        # None is valid: it takes the default.
        cases += bad_scalars(
            f"Nomad200-{name}", partial(keyword, name), name, zero_ok=zero_ok, neg_ok=False, none_ok=True
        )
        if too_big is not None:
            cases.append((f"Nomad200-{name}-too-big", robot(**{name: too_big}), ConfigError, name))
    for name, least in COUNT_PARAMS.items():
        cases += [
            (f"Nomad200-{name}-negative", robot(**{name: -1}), ConfigError, name),
            (f"Nomad200-{name}-too-many", robot(**{name: 5000}), ConfigError, name),
            (f"Nomad200-{name}-float", robot(**{name: 2.0}), TypeError, name),
            (f"Nomad200-{name}-str", robot(**{name: "3"}), TypeError, name),
        ]
        if least > 0:
            cases.append((f"Nomad200-{name}-zero", robot(**{name: 0}), ConfigError, name))
    cases.append(("Nomad200-sonar_count-2**64", robot(sonar_count=2**64), ConfigError, "sonar_count"))
    cases.append(("Nomad200-unknown-keyword", robot(sonar_range=3.0), TypeError, "sonar_range"))

    n, w = Nomad200(), world()
    pose_garbage: dict[str, tuple[object, str]] = {
        "x-nan": ((NAN, 4.0, 0.0), "pose.x"),
        "y-inf": ((5.0, INF, 0.0), "pose.y"),
        "theta-nan": ((5.0, 4.0, NAN), "pose.theta"),
        "theta--inf": ((5.0, 4.0, -INF), "pose.theta"),
        "short": ((5.0, 4.0), "pose"),
        "long": ((5.0, 4.0, 0.0, 1.0), "pose"),
        "2d": (np.array([POSE]), "pose"),
        "empty": ((), "pose"),
        "str": (("a", "b", "c"), "pose"),
        "complex": ((1j, 0.0, 0.0), "pose"),
        "object": (np.array(POSE, dtype=object), "pose"),
        "bool": ((True, False, True), "pose"),
        "none": (None, "pose"),
        "text": ("abc", "pose"),
        "scalar": (1.0, "pose"),
    }
    for k, (pose, field) in pose_garbage.items():
        cases.append((f"read-pose-{k}", call_with(n.read, w, pose, Rng(0)), ConfigError, field))
        cases.append((f"predict-pose-{k}", call_with(n.predict, w, pose), ConfigError, field))
    cases += [
        ("read-world-none", lambda: n.read(None, POSE, Rng(0)), TypeError, "world"),  # type: ignore[arg-type]
        ("read-rng-none", lambda: n.read(w, POSE, None), TypeError, "rng"),  # type: ignore[arg-type]
        ("read-rng-int", lambda: n.read(w, POSE, 0), TypeError, "rng"),  # type: ignore[arg-type]
        ("predict-world-grid", lambda: n.predict(grid(), POSE), TypeError, "world"),  # type: ignore[arg-type]
        ("predict-known-str", lambda: n.predict(w, POSE, known_only="yes"), TypeError, "known_only"),  # type: ignore[arg-type]
    ]
    return cases


CASES = world_cases() + grid_cases() + rng_cases() + nomad_cases()


@pytest.mark.parametrize(("call", "expected", "field"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input(call: Call, expected: type[Exception], field: str) -> None:
    check(call, expected, field)


def test_case_ids_are_unique() -> None:
    ids = [c[0] for c in CASES]
    assert len(ids) == len(set(ids))


# --- bad map files -----------------------------------------------------------------------------

GOOD_YAML = {
    "image": "m.pgm",
    "resolution": "0.1",
    "origin": "[0.0, 0.0, 0.0]",
    "negate": "0",
    "occupied_thresh": "0.65",
    "free_thresh": "0.196",
}

BAD_YAML: dict[str, tuple[dict[str, str], str]] = {
    "resolution-text": ({"resolution": "abc"}, "resolution"),
    "resolution-negative": ({"resolution": "-0.1"}, "resolution"),
    "resolution-zero": ({"resolution": "0"}, "resolution"),
    "resolution-nan": ({"resolution": ".nan"}, "resolution"),
    "resolution-inf": ({"resolution": ".inf"}, "resolution"),
    "origin-two": ({"origin": "[0.0, 0.0]"}, "origin"),
    "origin-scalar": ({"origin": "0.0"}, "origin"),
    "origin-text": ({"origin": "[a, 0.0, 0.0]"}, "origin"),
    "origin-nan": ({"origin": "[.nan, 0.0, 0.0]"}, "origin"),
    "origin-yaw": ({"origin": "[0.0, 0.0, 0.5]"}, "origin"),
    "occupied-above-1": ({"occupied_thresh": "1.5"}, "occupied_thresh"),
    "free-negative": ({"free_thresh": "-0.1"}, "free_thresh"),
    "free-above-occupied": ({"free_thresh": "0.7"}, "free_thresh"),
    "negate-2": ({"negate": "2"}, "negate"),
    "negate-text": ({"negate": "maybe"}, "negate"),
    "mode": ({"mode": "bogus"}, "mode"),
    "image-empty": ({"image": "''"}, "image"),
    "image-list": ({"image": "[a, b]"}, "image"),
    "image-missing": ({"image": "absent.pgm"}, "absent.pgm"),
    "image-is-a-directory": ({"image": "."}, "image"),
    "image-not-an-image": ({"image": "m.yaml"}, "image"),
}


def write_map(d: Path, overrides: dict[str, str]) -> Path:
    (d / "m.pgm").write_bytes(b"P5\n2 2\n255\n" + bytes([0, 254, 205, 0]))
    keys = GOOD_YAML | overrides
    yaml = d / "m.yaml"
    yaml.write_text("".join(f"{k}: {v}\n" for k, v in keys.items()))
    return yaml


def test_the_good_map_loads(tmp_path: Path) -> None:
    assert GridMap.load(write_map(tmp_path, {})).shape == (2, 2)


@pytest.mark.parametrize(("overrides", "field"), list(BAD_YAML.values()), ids=list(BAD_YAML))
def test_bad_map_yaml(tmp_path: Path, overrides: dict[str, str], field: str) -> None:
    yaml = write_map(tmp_path, overrides)
    check(lambda: GridMap.load(yaml), MapError, field)


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("image: [unclosed\n", "yaml"),
        ("- a\n- list\n", "yaml"),
        ("", "yaml"),
        ("just a string\n", "yaml"),
        ("\x00\x01\x02 binary", "yaml"),
    ],
    ids=["invalid", "list", "empty", "scalar", "binary"],
)
def test_bad_yaml_documents(tmp_path: Path, text: str, field: str) -> None:
    yaml = tmp_path / "m.yaml"
    yaml.write_text(text)
    check(lambda: GridMap.load(yaml), MapError, field)


@pytest.mark.parametrize(
    "image",
    [
        b"",
        b"P5\n",
        b"P5\n2 2\n255\n\x00",
        b"P5\n0 0\n255\n",
        b"P5\n-2 2\n255\n",
        b"\x89PNG\r\n\x1a\n garbage",
    ],
    ids=["empty", "header-only", "truncated", "zero-size", "negative-size", "bad-png"],
)
def test_bad_images(tmp_path: Path, image: bytes) -> None:
    yaml = write_map(tmp_path, {})
    (tmp_path / "m.pgm").write_bytes(image)
    check(lambda: GridMap.load(yaml), MapError, "m.pgm")


def test_save_errors(tmp_path: Path) -> None:
    g = grid()
    check(lambda: g.save(tmp_path), MapError, str(tmp_path))
    check(lambda: g.save(tmp_path / "m.pgm"), MapError, "yaml_path")
    mixed = GridMap(np.array([[0, 50]], dtype=np.int8), 0.1)
    check(lambda: mixed.save(tmp_path / "x.yaml"), MapError, "occupancy")
    assert list(tmp_path.iterdir()) == []


# --- valid edge inputs -------------------------------------------------------------------------


def test_cast_rays_with_no_rays_is_an_empty_float64_array() -> None:
    out = world().cast_rays(np.zeros((0, 2)), np.zeros(0), 5.0)
    assert isinstance(out, np.ndarray)
    assert out.dtype == np.float64
    assert out.shape == (0,)


def test_cast_rays_accepts_lists_int_float32_and_strided_arrays() -> None:
    w = world()
    expected = w.cast_rays(np.array([[0.5, 1.5], [5.0, 4.0]]), np.array([0.0, 3.0]), 20.0)
    # Onto the box at x = 1, and onto the wall at x = 0 at 3 rad.
    assert expected.tolist() == pytest.approx([0.5, 5.0 / abs(math.cos(3.0))], abs=1e-12)
    variants: list[tuple[object, object]] = [
        ([[0.5, 1.5], [5.0, 4.0]], [0.0, 3.0]),
        ((np.array([[0.5, 1.5], [5.0, 4.0]], dtype=np.float32)), np.array([0, 3], dtype=np.int64)),
        (np.asfortranarray([[0.5, 1.5], [5.0, 4.0]]), np.array([0.0, 3.0], dtype=np.float32)),
        (np.array([[0.5, 1.5, 9.0], [5.0, 4.0, 9.0]])[:, :2], np.array([0.0, 9.0, 3.0])[::2]),
    ]
    for origins, angles in variants:
        out = w.cast_rays(origins, angles, 20.0)  # type: ignore[arg-type]
        assert out.dtype == np.float64
        assert out.tolist() == expected.tolist()
    ints = w.cast_rays(np.array([[5, 4]], dtype=np.int32), np.array([3], dtype=np.uint8), 20)
    assert ints.tolist() == [w.cast_rays([[5.0, 4.0]], [3.0], 20.0)[0]]


def test_grid_accepts_other_int_dtypes_within_range() -> None:
    for dtype in (np.int16, np.int32, np.int64, np.uint8, np.uint64):
        values = np.array([[0, 100], [50, 7]], dtype=dtype)
        np.testing.assert_array_equal(GridMap(values, 0.1).occupancy, values.astype(np.int8))
    np.testing.assert_array_equal(GridMap(np.array([[-1, 0]], dtype=np.int64), 0.1).unknown, [[True, False]])


def test_nomad200_smallest_valid_counts() -> None:
    robot = Nomad200(**{k: v for k, v in COUNT_PARAMS.items()})
    scan = robot.predict(world(), POSE)
    assert scan.sonar_m.shape == (0,)
    assert scan.ir_m.shape == (0,)
    assert scan.bumper.shape == (0,)


# --- fuzz: whatever the numbers, an answer or a FuzzyNavError, never a panic --------------------

any_float = st.floats(allow_nan=True, allow_infinity=True)


def fuzz(call: Call) -> None:
    error = outcome(call)
    assert_not_a_panic(error)
    if error is not None:
        assert isinstance(error, FuzzyNavError), f"{type(error).__name__}: {error}"


@settings(max_examples=200, deadline=None)
@given(
    w=any_float,
    h=any_float,
    box=st.lists(any_float, min_size=4, max_size=4),
    poly=hnp.arrays(np.float64, st.tuples(st.integers(0, 6), st.just(2)), elements=any_float),
    origins=hnp.arrays(np.float64, st.tuples(st.integers(0, 4), st.just(2)), elements=any_float),
    angles=hnp.arrays(np.float64, st.integers(0, 4), elements=any_float),
    max_range=any_float,
    disk=st.lists(any_float, min_size=3, max_size=3),
)
def test_fuzz_world(
    w: float,
    h: float,
    box: list[float],
    poly: np.ndarray[Any, np.dtype[np.float64]],
    origins: np.ndarray[Any, np.dtype[np.float64]],
    angles: np.ndarray[Any, np.dtype[np.float64]],
    max_range: float,
    disk: list[float],
) -> None:
    fuzz(lambda: World(w, h))
    world = World(10.0, 8.0)
    fuzz(lambda: world.add_box(box[0], box[1], box[2], box[3]))
    fuzz(lambda: world.add_polygon(poly))
    fuzz(lambda: world.cast_rays(origins, angles, max_range))
    fuzz(lambda: world.cast_rays(origins, angles[: len(origins)], max_range, known_only=True))
    x, y, r = disk
    fuzz(lambda: world.contacts_disk(x, y, r))
    fuzz(lambda: world.collides_disk(x, y, r))
    fuzz(lambda: world.contact_disk(x, y, r, known_only=True))
    fuzz(lambda: world.rasterize(max_range if not max_range < 0.01 else -max_range))


@settings(max_examples=200, deadline=None)
@given(
    occ=hnp.arrays(
        hnp.integer_dtypes() | hnp.unsigned_integer_dtypes(),
        hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4),
    ),
    cell=any_float,
    origin=st.lists(any_float, min_size=0, max_size=3),
    xy=st.lists(any_float, min_size=2, max_size=2),
)
def test_fuzz_grid(
    occ: np.ndarray[Any, np.dtype[Any]], cell: float, origin: list[float], xy: list[float]
) -> None:
    fuzz(lambda: GridMap(occ, cell, origin=origin))
    fuzz(lambda: GridMap.from_occupied(occ.astype(bool), cell, origin=origin))
    g = GridMap(np.zeros((2, 3), dtype=np.int8), 0.25, origin=(-1.0, 2.0))
    fuzz(lambda: g.world_to_cell(*xy))
    made = outcome(lambda: GridMap(np.full((2, 2), 100, dtype=np.int8), abs(cell)))
    assert_not_a_panic(made)
    if made is None:
        # Any valid grid, huge or tiny cells included, is simulated or refused cleanly.
        big = GridMap(np.full((2, 2), 100, dtype=np.int8), abs(cell))
        fuzz(lambda: World.from_grid(big))
        fuzz(lambda: World.from_grid(big).rasterize(big.cell_m))


@settings(max_examples=100, deadline=None)
@given(
    params=st.fixed_dictionaries({}, optional={name: any_float for name in FLOAT_PARAMS}),
    counts=st.fixed_dictionaries({}, optional={name: st.integers(0, 40) for name in COUNT_PARAMS}),
    pose=st.lists(any_float, min_size=3, max_size=3),
    seed=st.integers(0, 2**64 - 1),
)
def test_fuzz_nomad200(params: dict[str, Any], counts: dict[str, Any], pose: list[float], seed: int) -> None:
    made = outcome(lambda: Nomad200(**params, **counts))
    assert_not_a_panic(made)
    if made is not None:
        assert isinstance(made, ConfigError)
        return
    robot = Nomad200(**params, **counts)
    w = world()
    w.add_box(5.0, 3.0, 6.0, 5.0, known=False)
    fuzz(lambda: robot.read(w, pose, Rng(seed)))
    fuzz(lambda: robot.predict(w, pose, known_only=False))
    fuzz(lambda: robot.predict(w, (5.5, 1.0, 0.0)))
