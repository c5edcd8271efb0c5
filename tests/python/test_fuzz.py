"""Property-based fuzzing of every public Python entry point (docs/reliability.md).

Every call gets random shapes, dtypes (ints, float16/32/64, longdouble, bool, complex, object,
strings, dates), layouts (C, Fortran, strided views, nested lists), zero-length batches, NaN and
infinity, huge (1e300) and tiny (1e-300) numbers, and wrong types for every field. Each call
either returns a correct result, checked here against an independent oracle (shapes, dtypes,
FK(IK(T)) = T on every valid branch, batch = one by one, the SIMD validity kernel = the scalar IK,
result fields consistent with one another), or raises ValueError/TypeError whose message names
the argument. Anything else (IndexError, RuntimeError, SystemError, OverflowError, a crash) fails.

The hypothesis profile is set in conftest.py: "ci" (default, derandomized) or BEZGA_FUZZ_PROFILE=long.
"""

from __future__ import annotations

import decimal
import fractions
import math
import re

import numpy as np
import pytest
from conftest import SEED_A, SEED_B
from hypothesis import assume, given, note
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import bezga
from bezga.scenario import MAX_POINTS

PAPER = bezga.Robot.preset("paper")
LIMITED = bezga.Robot.preset("paper-limited")
ROBOTS = st.sampled_from([PAPER, LIMITED])
INT_MAX = 2**31 - 1

# -- values ---------------------------------------------------------------------------------------

SPECIAL = [
    math.nan,
    math.inf,
    -math.inf,
    1e300,
    -1e300,
    1e-300,
    -1e-300,
    0.0,
    -0.0,
    5e-324,
    1.7976931348623157e308,
    -1.7976931348623157e308,
    1e154,
    1e-154,
]
# Mostly moderate numbers (so that results can be checked), often special ones, sometimes anything.
FLOATS = st.one_of(
    st.floats(-4.0, 4.0), st.floats(-1e3, 1e3), st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True)
)
JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.text(max_size=5),
    st.binary(max_size=5),
    st.just(object()),
    st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
    st.sets(st.integers(), max_size=3),
    st.just(decimal.Decimal("1.5")),
    st.just(fractions.Fraction(1, 3)),
    st.just(10**400),
    st.just(-(10**400)),
    st.just(1j),
    st.just([[1.0, 2.0], [3.0]]),
    st.just(np.float64(np.nan)),
    st.just(np.int64(3)),
    st.just(np.str_("gaussian")),
    st.just(bezga.Box((0, 0, 0), (1, 1, 1))),
)
DTYPES = st.sampled_from(
    ["f8"] * 6 + ["f4", "f2", "g", "i1", "i4", "i8", "u1", "u8", "?", "c16", "O", "U3", "M8[s]", "m8[s]"]
)


def _data(draw, dtype: str, shape: tuple[int, ...]) -> np.ndarray:
    kind = np.dtype(dtype).kind
    if kind == "f":
        raw = draw(hnp.arrays("f8", shape, elements=FLOATS))
        with np.errstate(all="ignore"):  # float16 overflowing to inf is part of the test
            return raw.astype(dtype)
    if kind in "iu":
        info = np.iinfo(dtype)
        return draw(
            hnp.arrays(
                dtype,
                shape,
                elements=st.one_of(
                    st.integers(-3, 3).filter(lambda i: info.min <= i), st.integers(int(info.min), int(info.max))
                ),
            )
        )
    if kind == "b":
        return draw(hnp.arrays("?", shape))
    if kind == "c":
        raw = draw(hnp.arrays("f8", shape, elements=FLOATS))
        return raw + 1j * draw(hnp.arrays("f8", shape, elements=st.sampled_from([0.0, 1.0])))
    if kind == "O":
        out = np.empty(shape, dtype=object)
        for index in np.ndindex(shape):
            out[index] = draw(st.one_of(FLOATS, st.integers(), st.just(None), st.text(max_size=2)))
        return out
    if kind == "U":
        return draw(
            hnp.arrays(
                dtype, shape, elements=st.text(st.characters(codec="utf-8", exclude_characters="\x00"), max_size=3)
            )
        )
    return np.zeros(shape, dtype=dtype)  # dates and timedeltas


@st.composite
def arrays_like(draw, trailing: tuple[int, ...], batch: bool = True):
    """Something shaped like ``trailing`` (or a batch of them), or not, in any dtype and layout."""
    form = draw(st.sampled_from(["exact"] * 3 + (["batch"] * 3 if batch else []) + ["wrong", "junk"]))
    if form == "junk":
        return draw(JUNK)
    if form == "exact":
        shape = trailing
    elif form == "batch":
        shape = (draw(st.sampled_from([0, 1, 2, 3, 7])), *trailing)
    else:
        shape = draw(hnp.array_shapes(min_dims=0, max_dims=4, min_side=0, max_side=5))
    array = _data(draw, draw(DTYPES), shape)
    layout = draw(st.sampled_from(["C", "C", "F", "strided", "list"]))
    if layout == "F":
        array = np.asfortranarray(array)
    elif layout == "strided" and array.ndim:
        wide = np.empty((*array.shape[:-1], 2 * array.shape[-1]), dtype=array.dtype)
        wide[..., ::2] = array
        array = wide[..., ::2]  # the same values, not contiguous
        assert array.size == 0 or not array.flags.c_contiguous or array.shape[-1] <= 1
    elif layout == "list":
        return array.tolist()
    return array


def acceptable(value, trailing: tuple[int, ...], batch: bool = True):
    """The oracle: the float64 array (N, *trailing) a valid input stands for, or None if it is invalid.

    Valid: array-like (not str/bytes/None), bool/int/uint/float dtype, shape trailing or (N, *trailing),
    every entry finite as a float64.
    """
    if isinstance(value, (str, bytes)) or value is None:
        return None
    try:
        array = np.asarray(value)
    except Exception:
        return None
    if array.dtype.kind not in "biuf":
        return None
    if tuple(array.shape) == trailing:
        array = array.reshape((1, *trailing))
    elif not (batch and array.ndim == len(trailing) + 1 and array.shape[1:] == trailing):
        return None
    with np.errstate(over="ignore"):
        array = array.astype(np.float64)
    return array if np.isfinite(array).all() else None


def names(exc: BaseException, *candidates: str) -> bool:
    """Does the message mention one of the candidate argument names, as a word?"""
    message = str(exc)
    return any(re.search(rf"(?<![A-Za-z_]){re.escape(c)}(?![A-Za-z_])", message) for c in candidates)


def expect_error(call, *candidates: str):
    """Call; it must raise ValueError or TypeError naming one of the candidates."""
    with pytest.raises((ValueError, TypeError)) as info:
        call()
    assert names(info.value, *candidates), f"{type(info.value).__name__}: {info.value} names none of {candidates}"
    return info.value


def outcome(call, *candidates: str):
    """(result, None) or (None, the ValueError/TypeError, checked to name a candidate). Anything else escapes."""
    try:
        return call(), None
    except (ValueError, TypeError) as exc:
        assert names(exc, *candidates), f"{type(exc).__name__}: {exc} names none of {candidates}"
        return None, exc


def close_pose(a: np.ndarray, b: np.ndarray, scale: float = 1.0, tol: float = 1e-5) -> bool:
    return bool(np.abs(a[:3, :3] - b[:3, :3]).max() <= tol and np.abs(a[:3, 3] - b[:3, 3]).max() <= tol * scale)


# -- poses and joints -----------------------------------------------------------------------------

MODERATE_Q = hnp.arrays(
    "f8", (6,), elements=st.one_of(st.floats(-7.0, 7.0), st.sampled_from([0.0, math.pi, -math.pi, math.pi / 2]))
)


@st.composite
def poses(draw, robot):
    """A (4, 4) or (N, 4, 4) that is mostly a real pose (FK of some q, maybe a little off), or anything."""
    kind = draw(st.sampled_from(["fk", "fk", "fk-batch", "noisy", "any"]))
    if kind == "any":
        return draw(arrays_like((4, 4)))
    if kind == "fk-batch":
        q = np.array([draw(MODERATE_Q) for _ in range(draw(st.integers(0, 4)))]).reshape(-1, 6)
        return robot.fk(q)
    T = robot.fk(draw(MODERATE_Q))
    if kind == "noisy":  # rotation off by up to 1e-3: IK must reject beyond kRotationTolerance or solve
        T = T.copy()
        T[:3, :3] += draw(hnp.arrays("f8", (3, 3), elements=st.floats(-1e-3, 1e-3)))
    return T


def check_ik(robot, T, reference, details):
    """FK(q) = T on every valid branch; the flags agree with each other; batch = one by one."""
    poses_, batched = np.asarray(T, dtype=float), np.asarray(T).ndim == 3
    q = details.q if batched else details.q[None]
    valid, reachable = (details.valid, details.reachable) if batched else (details.valid[None], details.reachable[None])
    singular = details.singular if batched else details.singular[None]
    poses_ = poses_ if batched else poses_[None]
    n = len(poses_)
    assert q.shape == (n, 8, 6) and q.dtype == np.float64
    assert valid.shape == reachable.shape == singular.shape == (n, 8)
    assert valid.dtype == reachable.dtype == np.bool_ and singular.dtype == np.uint8
    assert not (valid & ~reachable).any(), "valid implies reachable"
    assert np.isfinite(q[reachable]).all() and np.isnan(q[~reachable]).all()
    assert (singular <= 7).all()
    if batched and n:
        # One pose goes through the scalar solve_ik, a batch through the SIMD kernel: the same
        # branches and flags, angles to a few ulps (xsimd's atan2 is not libm's), and so at the
        # seam of (-pi, pi] one may give pi where the other gives -pi + 1 ulp: compare modulo 2 pi.
        # Near the wrist singularity theta4 and theta6 are fixed only in their sum (or difference):
        # there the two solvers' few-ulp differences grow as 1 / |sin theta5|, so each branch's
        # angles are compared to 1e-12 over that conditioning (the FK check below holds both to the pose).
        one = robot.ik_details(poses_[0], reference)
        assert np.array_equal(np.isnan(one.q), np.isnan(details.q[0]))
        finite = ~np.isnan(one.q)
        wrist_sine = np.abs(np.sin(np.asarray(robot.signs)[4] * one.q[:, 4] + np.asarray(robot.offset)[4]))
        tolerance = 1e-12 / np.clip(wrist_sine, 1e-6, 1.0)
        difference = one.q - details.q[0]
        wrapped = np.abs(np.remainder(difference + np.pi, 2 * np.pi) - np.pi)
        assert np.all(wrapped[finite] <= np.broadcast_to(tolerance[:, None], wrapped.shape)[finite]), difference
        np.testing.assert_array_equal(one.valid, details.valid[0])
    for i in range(n):
        for b in np.flatnonzero(valid[i]):
            assert robot.within_limits(q[i, b]), (i, b, q[i, b])
            # The pose may be up to 1e-6 from orthonormal (check_pose's tolerance): compare loosely.
            assert close_pose(robot.fk(q[i, b]), poses_[i]), (i, b, q[i, b])


# -- Robot ----------------------------------------------------------------------------------------


@given(ROBOTS, arrays_like((6,)))
def test_fk(robot, q):
    expected = acceptable(q, (6,))
    result, error = outcome(lambda: robot.fk(q), "q")
    assert (error is None) == (expected is not None), (q, error)
    if error is None:
        batched = np.asarray(q).ndim == 2
        assert result.shape == ((len(expected), 4, 4) if batched else (4, 4)) and result.dtype == np.float64
        poses_ = result if batched else result[None]
        assert np.isfinite(poses_).all()
        for i, T in enumerate(poses_):
            np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-9)
            np.testing.assert_array_equal(T[3], [0, 0, 0, 1])
            # The batch kernel and the one-pose chain of frames agree.
            np.testing.assert_allclose(T, robot.frames(expected[i])[-1], rtol=0, atol=1e-12)


@given(st.data(), ROBOTS)
def test_ik_round_trip(data, robot):
    T = data.draw(poses(robot), "T")
    reference = data.draw(st.one_of(st.none(), MODERATE_Q, arrays_like((6,), batch=False)), "reference")
    ok_T = acceptable(T, (4, 4))
    ok_ref = reference is None or acceptable(reference, (6,), batch=False) is not None
    details, error = outcome(lambda: robot.ik_details(T, reference), "T", "reference")
    if ok_T is None or not ok_ref:
        assert error is not None, "an invalid T or reference was accepted"
        return
    if error is not None:  # a finite (4, 4) may still not be a pose: the message says why
        assert re.search(r"orthonormal|reflection|last row", str(error)), error
        return
    check_ik(robot, T, reference, details)
    q, valid = robot.ik(T, reference)
    np.testing.assert_array_equal(q, details.q)
    np.testing.assert_array_equal(valid, details.valid)


@given(
    ROBOTS,
    hnp.arrays("f8", (6,), elements=st.one_of(st.floats(1e-6, 1 - 1e-6), st.sampled_from([0.5, 0.25, 0.75]))),
    st.booleans(),
)
def test_ik_finds_the_configuration_that_made_the_pose(robot, u, with_reference):
    """Completeness: T = FK(q0), q0 inside the limits (with a margin) -> some branch is valid and reproduces T."""
    lo, hi = np.array(robot.lower), np.array(robot.upper)
    q0 = lo + u * (hi - lo)  # 0.5 is the middle: 0 for symmetric limits, where the paper's arm is singular
    T = robot.fk(q0)
    details = robot.ik_details(T, q0 if with_reference else None)
    assert details.valid.any(), (q0, details)
    check_ik(robot, T, q0, details)
    if with_reference:  # the nearest solution to q0 is q0 itself (free angles at singular poses from q0)
        q = details.q[details.valid]
        assert np.min(np.abs(robot.fk(q0) - np.array([robot.fk(x) for x in q])).max(axis=(1, 2))) <= 1e-6


@given(
    ROBOTS,
    arrays_like((3,)),
    st.one_of(hnp.arrays("f8", (3,), elements=st.floats(-4, 4)), arrays_like((3,), batch=False)),
)
def test_validity_matches_the_scalar_ik(robot, points, rpy):
    ok_points, ok_rpy = acceptable(points, (3,)), acceptable(rpy, (3,), batch=False)
    result, error = outcome(lambda: robot.validity(points, rpy), "points", "rpy")
    assert (error is None) == (ok_points is not None and ok_rpy is not None), (points, rpy, error)
    if error is None:
        assert result.shape == (len(ok_points), 8) and result.dtype == np.bool_
        R = bezga.rotation_from_rpy(rpy)
        T = np.tile(np.eye(4), (len(ok_points), 1, 1))
        T[:, :3, :3], T[:, :3, 3] = R, ok_points
        _, valid = robot.ik(T)
        disagree = np.flatnonzero((valid != result).any(axis=1))
        for i in disagree:
            note(f"point {ok_points[i]}: kernel {result[i]} scalar {valid[i]}")
        assert len(disagree) == 0


@given(
    st.one_of(
        arrays_like((8,)),
        hnp.arrays("?", hnp.array_shapes(min_dims=1, max_dims=3, max_side=4).map(lambda s: (*s[:-1], 8))),
    )
)
def test_arm_configurations(valid):
    array = (
        None if isinstance(valid, (str, bytes)) or valid is None else np.asarray(valid) if _array_ok(valid) else None
    )
    ok = (
        array is not None
        and array.dtype.kind in "biuf"
        and array.ndim >= 1
        and array.shape[-1] == 8
        and not (array.dtype.kind == "f" and np.isnan(array).any())
    )
    result, error = outcome(lambda: bezga.Robot.arm_configurations(valid), "valid")
    assert (error is None) == ok, (valid, error)
    if ok:
        v = array.astype(bool)
        assert result.shape == (*v.shape[:-1], 4) and result.dtype == np.bool_
        np.testing.assert_array_equal(result, v[..., 0::2] | v[..., 1::2])


def _array_ok(value) -> bool:
    try:
        np.asarray(value)
        return True
    except Exception:
        return False


@given(ROBOTS, arrays_like((6,), batch=False), st.one_of(MODERATE_Q, arrays_like((6,), batch=False)))
def test_joint_functions(robot, q, reference):
    ok_q, ok_ref = acceptable(q, (6,), batch=False), acceptable(reference, (6,), batch=False)
    inside, error = outcome(lambda: robot.within_limits(q), "q")
    assert (error is None) == (ok_q is not None)
    frames, error = outcome(lambda: robot.frames(q), "q")
    assert (error is None) == (ok_q is not None)
    moved, error = outcome(lambda: robot.nearest_alternative(q, reference), "q", "reference")
    exact = ok_q is not None and bool(np.all(np.abs(ok_q[0]) <= 1e6))  # beyond, 2*pi*k is refused as inexact
    assert (error is None) == (exact and ok_ref is not None)
    if ok_q is None:
        return
    q64 = ok_q[0]
    assert type(inside) is bool
    lo, hi = np.array(robot.lower), np.array(robot.upper)
    if np.all((lo <= q64) & (q64 <= hi)):
        assert inside
    assert frames.shape == (7, 4, 4) and np.isfinite(frames).all()
    np.testing.assert_array_equal(frames[0], np.eye(4))
    np.testing.assert_allclose(frames[-1], robot.fk(q64), rtol=0, atol=1e-12)
    if ok_ref is None or not exact:
        return
    assert moved.shape == (6,) and np.isfinite(moved).all()
    if np.all(np.abs(q64) < 1e6) and np.all(np.abs(ok_ref[0]) < 1e6):  # beyond, 2*pi*k is not representable
        k = (moved - q64) / (2 * math.pi)
        np.testing.assert_allclose(k, np.round(k), atol=1e-6)
        if inside:
            assert robot.within_limits(moved)


@given(ROBOTS, arrays_like((3,), batch=False), st.one_of(st.just((0.0, 0.0, 0.0)), arrays_like((3,), batch=False)))
def test_reach_excess(robot, position, rpy):
    ok_position = acceptable(position, (3,), batch=False)
    ok = ok_position is not None and acceptable(rpy, (3,), batch=False) is not None
    result, error = outcome(lambda: robot.reach_excess(position, rpy), "position", "rpy")
    assert (error is None) == ok
    if ok:
        assert type(result) is float and result >= 0
        if np.abs(ok_position).max() < 1e300:  # scale-safe: far is large, not infinite
            assert math.isfinite(result)


@given(arrays_like((3,), batch=False))
def test_rotation_from_rpy(rpy):
    ok = acceptable(rpy, (3,), batch=False)
    R, error = outcome(lambda: bezga.rotation_from_rpy(rpy), "rpy")
    assert (error is None) == (ok is not None)
    if ok is not None:
        assert R.shape == (3, 3)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)


# -- Robot construction ---------------------------------------------------------------------------

HALF_PI = math.pi / 2
LENGTH = st.one_of(st.just(0.0), st.floats(1e-3, 1e3), st.floats(-1e3, -1e-3))


@st.composite
def dh_tables(draw):
    """Random arms of the family the closed-form IK solves, metres 1e-3..1e3, and random limits."""
    sign = lambda: draw(st.sampled_from([1.0, -1.0]))  # noqa: E731
    alpha = [sign() * HALF_PI, 0.0, sign() * HALF_PI, sign() * HALF_PI, sign() * HALF_PI, draw(st.floats(-4, 4))]
    a = [draw(LENGTH), draw(st.floats(1e-2, 1e3)), draw(LENGTH), 0.0, 0.0, draw(LENGTH)]
    d = [draw(LENGTH), draw(LENGTH), draw(LENGTH), draw(LENGTH), 0.0, draw(LENGTH)]
    assume(math.hypot(a[2], d[3]) > 1e-2)
    lower = [draw(st.floats(-2 * math.pi, 0.0)) for _ in range(6)]
    upper = [lo + draw(st.floats(0.0, 4 * math.pi)) for lo in lower]
    offset = [draw(st.sampled_from([0.0, HALF_PI, -HALF_PI, math.pi])) for _ in range(6)]
    return dict(alpha=alpha, a=a, d=d, lower=lower, upper=upper, offsets=offset)


@given(dh_tables(), st.lists(MODERATE_Q, min_size=1, max_size=4))
def test_from_dh_round_trip(table, qs):
    robot = bezga.Robot.from_dh(**table, name="fuzz")
    scale = 1.0 + sum(map(abs, table["a"])) + sum(map(abs, table["d"]))
    for q0 in qs:
        T = robot.fk(q0)
        details = robot.ik_details(T, q0)
        for b in np.flatnonzero(details.reachable):
            # 1e-6: at an elbow singularity theta3 is an acos near 1, good to sqrt(eps) only.
            assert close_pose(robot.fk(details.q[b]), T, scale, tol=1e-6), (b, details.q[b])
        inside = np.all(q0 > np.array(robot.lower) + 1e-6) and np.all(q0 < np.array(robot.upper) - 1e-6)
        if inside:  # completeness, also where elbow and wrist are singular at once
            assert details.valid.any()
    again = bezga.Robot.from_dict(robot.to_dict())
    assert again == robot


FIELDS_DH = ("alpha", "a", "d", "lower", "upper", "offsets")


@given(dh_tables(), st.sampled_from(FIELDS_DH + ("name",)), st.data())
def test_from_dh_rejects_each_bad_field_by_name(table, field, data):
    if field == "name":
        value = data.draw(st.one_of(JUNK, st.text(max_size=4), st.just("\ud800")), "name")
        result, error = outcome(lambda: bezga.Robot.from_dh(**table, name=value), "robot.name")
        assert (error is None) == (isinstance(value, str) and value != "\ud800")
        if error is None:
            assert result.name == value
        return
    value = data.draw(arrays_like((6,), batch=False), field)
    kwargs = {**table, field: value}
    shown = {"offsets": "offset"}.get(field, field)
    # A changed field can break a rule that ties two together: "robot.lower[0] ... is above robot.upper[0]".
    result, error = outcome(lambda: bezga.Robot.from_dh(**kwargs), f"robot.{shown}")
    if field == "offsets" and value is None:  # the default: no offsets
        assert error is None, error
    elif acceptable(value, (6,), batch=False) is None:
        assert error is not None, f"robot.{shown} = {value!r} was accepted"


# A robot table: mostly the real one with one part changed, sometimes anything at all.
TOML_SCALARS = st.one_of(
    st.integers(-(2**63), 2**63 - 1),
    FLOATS,
    st.booleans(),
    st.text(max_size=4),
    st.just("deg"),
    st.just("rad"),
    st.integers(),
    st.just("\ud800"),
)
TABLE_VALUES = st.recursive(
    TOML_SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=7), st.dictionaries(st.text(max_size=6), inner, max_size=4)),
    max_leaves=12,
)


@st.composite
def robot_tables(draw):
    table = LIMITED.to_dict()
    if draw(st.integers(0, 9)) == 0:
        return draw(st.one_of(TABLE_VALUES, JUNK))
    for _ in range(draw(st.integers(1, 3))):
        path = draw(
            st.sampled_from(
                [
                    ("name",),
                    ("unit",),
                    ("dh",),
                    ("limits",),
                    ("colour",),
                    ("dh", "alpha"),
                    ("dh", "a"),
                    ("dh", "d"),
                    ("dh", "offset"),
                    ("limits", "lower"),
                    ("limits", "upper"),
                    ("dh", "extra"),
                    ("dh", "a", 1),
                    ("limits", "lower", 0),
                    ("limits", "upper", 5),
                ]
            )
        )
        where = table
        try:
            for key in path[:-1]:
                where = where[key]
            if draw(st.integers(0, 4)) == 0 and isinstance(where, dict) and path[-1] in where:
                del where[path[-1]]
            else:
                where[path[-1]] = draw(TABLE_VALUES)
        except (KeyError, TypeError, IndexError):  # an earlier change replaced a parent
            pass
    return table


@given(robot_tables(), st.sampled_from(["robot", "robots/arm.toml"]))
def test_from_dict(table, where):
    result, error = outcome(lambda: bezga.Robot.from_dict(table, where), where)
    if error is None:
        assert isinstance(result, bezga.Robot)
        assert bezga.Robot.from_dict(result.to_dict()) == result
        T = result.fk([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
        q, valid = result.ik(T)
        assert all(close_pose(result.fk(q[b]), T) for b in np.flatnonzero(valid))


@given(st.one_of(st.text(max_size=14), st.sampled_from(["paper", "paper-limited", "\ud800", "paper\x00"]), JUNK))
def test_preset(name):
    result, error = outcome(lambda: bezga.Robot.preset(name), "preset", "preset name")
    assert (error is None) == (isinstance(name, str) and name in ("paper", "paper-limited"))
    if error is None:
        assert result.name == name


# -- straight line and survey ---------------------------------------------------------------------

POINT_COUNTS = st.one_of(
    st.integers(-3, 40),
    st.sampled_from([0, 1, 2, MAX_POINTS + 1, 2**31, 2**63, 10**30, -(10**30)]),
    st.just(np.int64(5)),
    st.just(np.uint8(3)),
    JUNK,
    st.floats(0, 10),
)


@given(arrays_like((3,), batch=False), arrays_like((3,), batch=False), POINT_COUNTS)
def test_straight_line(start, goal, points):
    ok = acceptable(start, (3,), batch=False), acceptable(goal, (3,), batch=False)
    ok_n = not isinstance(points, bool) and isinstance(points, (int, np.integer)) and 2 <= points <= MAX_POINTS
    result, error = outcome(lambda: bezga.straight_line(start, goal, points), "start", "goal", "points")
    assert (error is None) == (ok[0] is not None and ok[1] is not None and ok_n)
    if error is None:
        assert result.shape == (int(points), 3)
        np.testing.assert_array_equal(result[0], ok[0][0])
        np.testing.assert_array_equal(result[-1], ok[1][0])


@given(ROBOTS, arrays_like((3,)), st.one_of(st.just((0.0, 0.0, 0.0)), arrays_like((3,), batch=False)))
def test_survey(robot, points, rpy):
    ok_points, ok_rpy = acceptable(points, (3,)), acceptable(rpy, (3,), batch=False)
    result, error = outcome(lambda: bezga.survey(robot, points, rpy), "points", "rpy")
    assert (error is None) == (ok_points is not None and len(ok_points) > 0 and ok_rpy is not None)
    if error is None:
        n = len(ok_points)
        assert result.points.shape == (n, 3) and result.available8.shape == (n, 8) and result.available.shape == (n, 4)
        np.testing.assert_array_equal(result.available8, robot.validity(ok_points, rpy))
        assert result.total == int(result.available.sum())
        assert isinstance(result.report(), str)
        for k, intervals in enumerate(result.intervals):
            mask = np.zeros(n, bool)
            for first, last in intervals:
                mask[first : last + 1] = True  # 0-based, inclusive
            np.testing.assert_array_equal(mask, result.available[:, k])


def test_survey_rejects_a_robot_that_is_not_one():
    expect_error(lambda: bezga.survey("paper", [[0.0, 0.0, 0.5]]), "robot")


@given(st.one_of(arrays_like((5,)), hnp.arrays("?", st.integers(0, 30))))
def test_runs(mask):
    array = None if isinstance(mask, (str, bytes)) or mask is None or not _array_ok(mask) else np.asarray(mask)
    ok = (
        array is not None
        and array.ndim == 1
        and array.dtype.kind in "biuf"
        and not (array.dtype.kind == "f" and np.isnan(array).any())
    )
    result, error = outcome(lambda: bezga.runs(mask), "mask")
    assert (error is None) == ok, (mask, error)
    if ok:
        rebuilt = np.zeros(len(array), bool)
        for first, last in result:
            assert 0 <= first <= last < len(array)
            rebuilt[first : last + 1] = True
        np.testing.assert_array_equal(rebuilt, array.astype(bool))
        assert isinstance(bezga.format_runs(result), str)


# -- Box, Scenario, GAConfig -----------------------------------------------------------------------

VECTOR3 = st.one_of(hnp.arrays("f8", (3,), elements=st.floats(-1, 1)), arrays_like((3,), batch=False))
NUMBER = st.one_of(
    FLOATS,
    st.integers(-5, 5),
    st.sampled_from([10**400, -(10**400), fractions.Fraction(10**400, 3)]),
    st.just(np.float32(0.5)),
    JUNK,
)
INTEGER = st.one_of(
    st.integers(-5, 300),
    st.sampled_from([0, 1, 2, INT_MAX, INT_MAX + 1, 2**63, 2**64, 10**400, -(10**400), -(10**5000)]),
    st.just(np.int64(7)),
    st.floats(0, 5),
    JUNK,
)


@given(VECTOR3, VECTOR3)
def test_box(lo, hi):
    ok_lo, ok_hi = acceptable(lo, (3,), batch=False), acceptable(hi, (3,), batch=False)
    box, error = outcome(lambda: bezga.Box(lo, hi), "box", "box.min", "box.max")
    valid = (
        ok_lo is not None
        and ok_hi is not None
        and bool(np.all(ok_lo[0] <= ok_hi[0]))
        and bool(np.all(np.abs(np.concatenate([ok_lo[0], ok_hi[0]])) <= 1e6))
    )
    assert (error is None) == valid, (lo, hi, error)
    if valid:
        assert box.min == tuple(ok_lo[0]) and box.max == tuple(ok_hi[0])
        assert all(type(x) is float for x in box.min + box.max)


SCENARIO_FIELDS = {
    "start": st.one_of(st.just(SEED_A), VECTOR3),
    "goal": st.one_of(st.just(SEED_B), VECTOR3),
    "rpy": st.one_of(st.just((0.0, 0.0, 0.0)), VECTOR3),
    "points": POINT_COUNTS,
    "obstacles": st.one_of(
        st.lists(st.builds(bezga.Box, st.just((0.2, 0.3, 0.3)), st.just((0.4, 0.5, 0.6))), max_size=2),
        st.just([bezga.Box((0, 0, 0), (1e6, 1e6, 1e6))]),
        JUNK,
        st.lists(JUNK, max_size=2),
    ),
    "safe_distance": NUMBER,
    "reduction": NUMBER,
    "arc_length": st.one_of(st.booleans(), JUNK, st.just(np.bool_(True))),
}
SMALL_GA = dict(population=6, generations=3, tournament=2, elite=1)
GA_FIELDS = {
    **{name: INTEGER for name in ("population", "generations", "tournament", "elite", "seed", "early_stop", "threads")},
    **{name: NUMBER for name in ("crossover", "mutation", "bounds", "mutation_sigma")},
    "mutation_operator": st.one_of(st.sampled_from(["gaussian", "uniform", "flip", ""]), JUNK),
    "objective": st.one_of(st.sampled_from(["paper", "seed"]), JUNK),
}


@given(st.data(), st.sampled_from(sorted(SCENARIO_FIELDS)))
def test_scenario_names_the_bad_field_and_the_core_agrees(data, field):
    """One field random, the rest the seed's: an error names that field; a Scenario built is one the core takes."""
    value = data.draw(SCENARIO_FIELDS[field], field)
    kwargs = {"start": SEED_A, "goal": SEED_B, "points": 30, field: value}
    scenario, error = outcome(lambda: bezga.Scenario(**kwargs), field)
    if error is not None:
        return
    _check_scenario(scenario)
    # The core's own checks only add what needs the robot (start and goal reachable), named so.
    planner, error = outcome(
        lambda: bezga.Planner(LIMITED, scenario, bezga.GAConfig(population=4, generations=2)),
        "scenario.start",
        "scenario.goal",
        "scenario.obstacles",
        "scenario.points",
    )
    if error is None and scenario.points <= 100:
        r = planner.plan(2)
        _check_result(r, scenario, planner.ga, 2)


def _check_scenario(s: bezga.Scenario):
    for name in ("start", "goal", "rpy"):
        value = getattr(s, name)
        assert type(value) is tuple and len(value) == 3 and all(type(x) is float and math.isfinite(x) for x in value)
    assert type(s.points) is int and 2 <= s.points <= MAX_POINTS
    assert type(s.obstacles) is tuple and all(isinstance(b, bezga.Box) for b in s.obstacles)
    assert type(s.safe_distance) is float and s.safe_distance >= 0 and math.isfinite(s.safe_distance)
    assert type(s.reduction) is float and math.isfinite(s.reduction)
    assert type(s.arc_length) is bool


@given(st.fixed_dictionaries({}, optional=SCENARIO_FIELDS))
def test_scenario_any_fields(kwargs):
    kwargs = {"start": SEED_A, "goal": SEED_B, **kwargs}
    scenario, error = outcome(lambda: bezga.Scenario(**kwargs), *SCENARIO_FIELDS)
    if error is None:
        _check_scenario(scenario)


@given(st.data(), st.sampled_from(sorted(GA_FIELDS)))
def test_ga_config_names_the_bad_field_and_the_core_agrees(data, field):
    """One field random, the rest small and valid: an error names that field; what Python accepts, the core does."""
    value = data.draw(GA_FIELDS[field], field)
    ga, error = outcome(lambda: bezga.GAConfig(**{**SMALL_GA, field: value}), field)
    if error is not None:
        return
    _check_ga(ga)
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, points=20)
    planner = bezga.Planner(LIMITED, scene, ga)
    if ga.population * ga.generations <= 2000 and ga.threads <= 4:
        _check_result(planner.plan(3), scene, ga, 3)


def _check_ga(ga: bezga.GAConfig):
    for name in ("population", "generations", "tournament", "elite", "early_stop", "threads"):
        assert type(getattr(ga, name)) is int and 0 <= getattr(ga, name) <= INT_MAX
    assert ga.threads <= bezga.scenario.MAX_THREADS
    assert type(ga.seed) is int and 0 <= ga.seed < 2**64
    for name in ("crossover", "mutation", "bounds", "mutation_sigma"):
        assert type(getattr(ga, name)) is float and math.isfinite(getattr(ga, name))
    assert isinstance(ga.mutation_operator, str) and isinstance(ga.objective, str)


@given(st.fixed_dictionaries({}, optional=GA_FIELDS))
def test_ga_config_any_fields(kwargs):
    ga, error = outcome(lambda: bezga.GAConfig(**kwargs), *GA_FIELDS)
    if error is None:
        _check_ga(ga)
        bezga.Planner(LIMITED, bezga.Scenario(start=SEED_A, goal=SEED_B, points=20), ga)


@given(st.sampled_from(["robot", "scenario", "ga"]), JUNK)
def test_planner_arguments(which, value):
    args = {"robot": LIMITED, "scenario": bezga.Scenario(start=SEED_A, goal=SEED_B, points=20), "ga": bezga.GAConfig()}
    args[which] = value
    if which == "ga" and value is None:
        bezga.Planner(**args)  # None is the default
        return
    expect_error(lambda: bezga.Planner(**args), which)


# -- planning ---------------------------------------------------------------------------------------

SMALL_SCENES = st.builds(
    bezga.Scenario,
    start=st.just(SEED_A),
    goal=st.just(SEED_B),
    points=st.integers(2, 60),
    rpy=st.sampled_from([(0.0, 0.0, 0.0), (1e-300, 0.0, 0.0), (0.0, 0.0, 1e-9)]),
    obstacles=st.sampled_from(
        [
            (),
            (bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6)),),
            (bezga.Box((-1e6,) * 3, (1e6,) * 3),),
            (bezga.Box((0.1, 0.0, 0.5), (0.1, 0.0, 0.5)),),
        ]
    ),
    safe_distance=st.sampled_from([0.0, 0.05, 1e-300, 1e300]),
    reduction=st.sampled_from([-1.0, 0.0, 1e300, -1e300, 1e-300]),
    arc_length=st.booleans(),
)
SMALL_GAS = st.builds(
    bezga.GAConfig,
    population=st.integers(2, 6),
    generations=st.integers(1, 4),
    tournament=st.just(2),
    elite=st.integers(0, 1),
    bounds=st.sampled_from([0.5517, 1e-300, 1e300, 8e307]),
    seed=st.sampled_from([0, 1, 2**64 - 1]),
    mutation=st.sampled_from([0.0, 0.05, 1.0]),
    crossover=st.sampled_from([0.0, 0.89, 1.0]),
    mutation_operator=st.sampled_from(["gaussian", "uniform"]),
    mutation_sigma=st.sampled_from([0.1, 1e-300, 1e300]),
    early_stop=st.integers(0, 2),
    threads=st.integers(0, 2),
)


def _check_result(r: bezga.PlanResult, scene: bezga.Scenario, ga: bezga.GAConfig, order: int):
    n = scene.points
    assert r.order == order and r.control_points.shape == (order + 1, 3)
    np.testing.assert_array_equal(r.control_points[0], scene.start)
    np.testing.assert_array_equal(r.control_points[-1], scene.goal)
    assert r.path.shape == (n, 3)
    assert 0 <= r.generations_run <= ga.generations
    assert r.fitness_history.shape == r.mean_fitness_history.shape == (r.generations_run,)
    if order > 1 and r.generations_run:
        assert r.best_fitness == r.fitness_history.max()
        assert 1 <= r.best_generation <= r.generations_run
    assert r.available.shape == (n, 4) and r.available8.shape == (n, 8) and r.available.dtype == np.bool_
    np.testing.assert_array_equal(r.available, bezga.Robot.arm_configurations(r.available8))
    assert r.total_available == int(r.available.sum())
    assert r.gaps == int((~r.available.any(axis=1)).sum()) and r.feasible == (r.gaps == 0)
    assert r.route_configuration.shape == (n,) and r.joint_angles.shape == (n, 6)
    assert r.min_clearance.shape == (len(scene.obstacles),) and (r.min_clearance >= 0).all()
    assert r.near_obstacle.shape == (n,) and r.points_near_obstacles == int(r.near_obstacle.sum())
    assert r.seed == ga.seed and r.evaluations >= 0 and isinstance(r.summary(), str)
    gap = r.route_configuration < 0
    assert np.isnan(r.joint_angles[gap]).all() and np.isfinite(r.joint_angles[~gap]).all()


@given(
    SMALL_SCENES,
    SMALL_GAS,
    st.one_of(st.integers(-2, 12), JUNK),
    st.sampled_from([None, "none", "true", "false", "np-false", "zero", "raise", "not-callable"]),
)
def test_plan(scene, ga, order, progress_kind):
    planner = bezga.Planner(PAPER, scene, ga)

    class Stop(Exception):
        pass

    progress = {
        None: None,
        "none": lambda g, b, m: None,
        "true": lambda g, b, m: True,
        "false": lambda g, b, m: False,
        "np-false": lambda g, b, m: np.False_,
        "zero": lambda g, b, m: 0,
        "not-callable": 3,
        "raise": lambda g, b, m: (_ for _ in ()).throw(Stop("from progress")),
    }[progress_kind]
    ok_order = not isinstance(order, bool) and isinstance(order, (int, np.integer)) and 1 <= order <= 10
    try:
        r = planner.plan(order, progress=progress)
    except Stop as stop:  # the callback's own exception comes back, with the partial result
        assert ok_order and order > 1
        assert stop.partial_result.interrupted and stop.partial_result.generations_run == 1
        return
    except (ValueError, TypeError) as exc:
        assert not ok_order or progress_kind == "not-callable", exc
        assert names(exc, "order", "progress"), exc
        return
    assert ok_order and progress_kind != "not-callable"
    _check_result(r, scene, ga, int(order))
    if order > 1 and progress_kind == "false":  # only False itself stops (not np.False_ or 0)
        assert r.interrupted and r.generations_run == 1


@given(SMALL_SCENES, arrays_like((3,)))
def test_evaluate(scene, control_points):
    planner = bezga.Planner(LIMITED, scene, bezga.GAConfig(population=4, generations=2))
    ok = acceptable(control_points, (3,))
    r, error = outcome(lambda: planner.evaluate(control_points), "control_points")
    assert (error is None) == (ok is not None and 2 <= len(ok) <= 11), (control_points, error)
    if error is None:
        cp = ok
        assert r.order == len(cp) - 1 and r.generations_run == 0
        np.testing.assert_array_equal(r.control_points, cp)
        assert r.path.shape == (scene.points, 3)
        if np.all(np.abs(cp) < 1e100):  # the curve interpolates its end points
            scale = 1.0 + np.abs(cp).max()
            np.testing.assert_allclose(r.path[0], cp[0], atol=1e-9 * scale)
            np.testing.assert_allclose(r.path[-1], cp[-1], atol=1e-9 * scale)


def test_straight_line_and_cancel_when_idle():
    planner = bezga.Planner(
        LIMITED, bezga.Scenario(start=SEED_A, goal=SEED_B, points=50), bezga.GAConfig(population=4, generations=2)
    )
    planner.cancel()  # nothing is running: a no-op, and the next plan is not affected
    r = planner.plan(2)
    assert not r.interrupted and r.generations_run == 2
    line = planner.straight_line()
    assert line.order == 1 and line.path.shape == (50, 3)
    np.testing.assert_allclose(line.path, bezga.straight_line(SEED_A, SEED_B, 50), atol=1e-12)


# -- core bugs that fuzzing found, fixed (docs/reliability.md; C++: tests/cpp/test_ik_extremes.cpp) ------


def test_far_points_are_invalid_on_the_simd_kernel_too():
    """The SIMD kernels squared distances of ~1e154 m into inf and called such points valid."""
    far = np.array([[1e300, 1e300, 0.0], [1e160, 0.0, 0.0], [-7.5e299, 7.5e299, 0.05], [1e154, 1e154, 0.0]] * 4)
    assert not PAPER.validity(far).any()
    _, valid = PAPER.ik(
        np.array([np.block([[np.eye(3), p[:, None]], [np.zeros((1, 3)), np.ones((1, 1))]]) for p in far])
    )
    assert not valid.any()


def test_huge_reference_at_a_wrist_singularity():
    """theta6 = phi - theta4(reference) lost phi for |reference| ~ 1e300 (cos and wrap_angle reduced differently)."""
    T = PAPER.fk(np.zeros(6))  # theta5 = 0
    q, valid = PAPER.ik(T, reference=np.full(6, 1e300))
    assert valid.any()
    assert all(close_pose(PAPER.fk(q[b]), T) for b in np.flatnonzero(valid))


def test_huge_link_lengths_are_refused_naming_the_parameter():
    """Lengths of ~1e154 m overflowed when squared and IK reported wrong valid branches: now refused."""
    r = PAPER
    with pytest.raises(
        ValueError, match=r"robot\.a\[0\] \(joint 1\) must be at most 10000 m in magnitude, got 1e\+154"
    ):
        bezga.Robot.from_dh(r.alpha, np.array(r.a) * 1e155, np.array(r.d) * 1e155, r.lower, r.upper)
    big = bezga.Robot.from_dh(r.alpha, np.array(r.a) * 1e4, np.array(r.d) * 1e4, r.lower, r.upper)  # 3 km: accepted
    T = big.fk([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    q, valid = big.ik(T)
    assert valid.any() and all(close_pose(big.fk(q[b]), T, scale=1e4) for b in np.flatnonzero(valid))


def test_elbow_and_wrist_singular_at_once():
    """An elbow singularity hid a wrist singularity (theta5 ~ 3e-8), so the in-limits solution was missed."""
    h = math.pi / 2
    robot = bezga.Robot.from_dh(
        [h, 0, h, h, h, 0],
        [0, 18.641172293407017, 0, 0, 0, 0],
        [0, 0, 0, -1, 0, 0],
        [-1, 0, -1, -1, -1, -4],
        [1, 2, 1, 1, 1, -3],
        [0, 0, h, h, 0, 0],
    )
    q0 = np.array([0, 1, 0, 0, 0, -math.pi])  # inside the limits
    T = robot.fk(q0)
    details = robot.ik_details(T, q0)
    assert details.valid.any()
    singular = details.singular[details.valid]
    assert (singular & bezga.ELBOW_SINGULAR).all() and (singular & bezga.WRIST_SINGULAR).all()
    assert all(close_pose(robot.fk(details.q[b]), T, tol=1e-6) for b in np.flatnonzero(details.valid))
    # The SIMD kernel (zero reference) decides the pose as the scalar IK does.
    rpy = _rpy_of(T[:3, :3])
    T_rpy = T.copy()
    T_rpy[:3, :3] = bezga.rotation_from_rpy(rpy)  # the same rotation to rounding
    np.testing.assert_array_equal(robot.validity(np.tile(T[:3, 3], (16, 1)), rpy), np.tile(robot.ik(T_rpy)[1], (16, 1)))


def _rpy_of(R: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll), away from pitch = +-pi/2."""
    return (math.atan2(R[2, 1], R[2, 2]), -math.asin(R[2, 0]), math.atan2(R[1, 0], R[0, 0]))


def test_reach_excess_of_a_far_point_is_finite():
    """reach_excess squared the wrist centre's distance and returned inf beyond ~1e154 m."""
    for x in (1e200, -1e300):
        excess = PAPER.reach_excess((x, 0.0, 0.0))
        assert math.isfinite(excess) and excess == pytest.approx(abs(x), rel=1e-9)


def test_nearly_orthonormal_pose_near_a_wrist_singularity():
    """theta4 and theta6 came from small entries of M, each with the pose's non-orthonormality
    (2.5e-9 here, accepted up to 1e-6) as error: FK missed the pose by 0.96 (profile "long")."""
    e = 2.5e-9
    T = np.eye(4)
    T[:3, :3] = [[1, e, e], [e, -1 + 2e-9, e], [e, e, -1 + 2e-9]]
    T[:3, 3] = [0.51136, 0.0, -0.035]
    details = PAPER.ik_details(T)
    assert details.reachable.any()
    for b in np.flatnonzero(details.reachable):
        assert np.abs(PAPER.fk(details.q[b]) - T).max() < 1e-7, b
