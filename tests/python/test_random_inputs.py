"""Property-based tests: every public function, constructor and method of `ur5` driven with
random input (Hypothesis).

The property: each call returns, or raises Ur5Error, TypeError or OSError: never another
exception (a NumPy warning is one too: pytest.ini turns warnings into errors), a crash or a hang.
Inputs are NumPy arrays of random shapes (0-d to 4-d, the right and the wrong lengths, batches)
and dtypes (floats of every width, integers, booleans, complex, datetime, timedelta, object,
str, bytes, records) in random layouts (Fortran order, strided, read-only, unaligned), floats
including NaN, ±inf, ±1e308, subnormals and -0.0, huge integers, NumPy scalars, nested and
ragged lists, tuples, None, strings and bytes; and inputs close to valid ones (rigid poses, joint
angles, mutated URDF documents, CSV outlines): most calls get every argument valid but one,
drawn at random, so that they get past their first check and run. A controller runs at most
three steps; move_place and trace get max_task_steps of at most 20,000 (a task estimated to
take more is refused before any motion, a run stops there), sweep n <= 2.

Hypothesis draws the structure of each input (which case, shape, dtype, layout, which argument
is odd) and one 64-bit seed per array, scalar, text or nested list, from which NumPy and
random.Random fill in the contents (see "Fast generation from a seed"): Hypothesis costs about
0.3 ms of CPU per example and 50 us per choice drawn, so contents drawn entry by entry made an
example cost milliseconds.

Environment variables:

- UR5_RANDOM_EXAMPLES (default 800: about 50 s of CPU for the file, on one core): examples per
  test; the tests of sweep, of the result files (write_mcap, plot, to_csv, to_urscript) and of
  the calls without arguments take a fifth of it (SWEEP_EXAMPLES, FILE_EXAMPLES, FEW_EXAMPLES
  below).
  UR5_RANDOM_EXAMPLES=100000 for a long run.
- UR5_RANDOM_SEED (default: none): without it the examples are derandomized (the same on every
  run, as CI needs); with it they are drawn from that seed, for a long run exploring afresh.
- UR5_RANDOM_HANG_SECONDS (default 60): a single call running longer is a hang: faulthandler
  prints every thread's stack to the terminal and ends the process with status 1.
"""

import concurrent.futures
import faulthandler
import itertools
import math
import operator
import os
import pathlib
import random
import re
import shutil
import struct
import sys
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, seed, settings
from hypothesis import strategies as st

import ur5

EXAMPLES = int(os.environ.get("UR5_RANDOM_EXAMPLES", "800"))
TASK_EXAMPLES = EXAMPLES  # move_place and trace: short runs, refused or within 20,000 ticks
SWEEP_EXAMPLES = max(10, EXAMPLES // 5)  # up to 2 pairs by up to 4 methods each
FILE_EXAMPLES = max(10, EXAMPLES // 5)  # per result and method (plot renders a PNG)
FEW_EXAMPLES = max(10, EXAMPLES // 5)  # calls taking no arguments, classes without constructors
HANG_SECONDS = float(os.environ.get("UR5_RANDOM_HANG_SECONDS", "60"))
_SEED = os.environ.get("UR5_RANDOM_SEED")

SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    database=None,
    derandomize=_SEED is None,
    # Large arrays and URDF documents are drawn on purpose.
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
TASK_SETTINGS = settings(SETTINGS, max_examples=TASK_EXAMPLES)
FEW_SETTINGS = settings(SETTINGS, max_examples=FEW_EXAMPLES)
SWEEP_SETTINGS = settings(SETTINGS, max_examples=SWEEP_EXAMPLES)
FILE_SETTINGS = settings(SETTINGS, max_examples=FILE_EXAMPLES)


def seeded(test):
    """The test with UR5_RANDOM_SEED as its seed when that is set."""
    return seed(int(_SEED))(test) if _SEED is not None else test


ALLOWED = (ur5.Ur5Error, TypeError, OSError)
# Hypothesis warns of its own long reprs of failing examples (large arrays): not a finding.
pytestmark = pytest.mark.filterwarnings("ignore:Generating overly large repr")
REFUSED = object()

# Where faulthandler reports a hang: the copy of the terminal's stderr that pytest's faulthandler
# plugin keeps (fd 2 itself is captured), else stderr.
_hang_file = [sys.__stderr__]


@pytest.fixture(scope="module", autouse=True)
def _watchdog(request):
    """Reports a hang to the terminal; the watchdog is off after the module's tests."""
    try:
        from _pytest.faulthandler import fault_handler_stderr_fd_key

        _hang_file[0] = request.config.stash.get(fault_handler_stderr_fd_key, _hang_file[0])
    except ImportError:  # pragma: no cover - another pytest
        pass
    yield
    faulthandler.cancel_dump_traceback_later()
    _armed[0] = -math.inf


_armed = [-math.inf]  # when the watchdog was last set (time.monotonic())


def call(f, /, *args, **kwargs):
    """f(*args, **kwargs), or REFUSED when it raises one of ALLOWED; any other exception
    propagates (and fails the test). A call longer than HANG_SECONDS ends the process: the
    watchdog is set again at most once a second (setting it costs a thread), so it goes off
    within HANG_SECONDS + 1 s of the start of a call that does not return."""
    now = time.monotonic()
    if now - _armed[0] > 1.0:
        faulthandler.dump_traceback_later(HANG_SECONDS + 1.0, exit=True, file=_hang_file[0])
        _armed[0] = now
    try:
        return f(*args, **kwargs)
    except ALLOWED:
        return REFUSED


ROBOT = ur5.Robot.ur5()
URDF_ROBOT = ur5.Robot.from_urdf_str(ur5.UR5_URDF)
CALIBRATION = pathlib.Path(__file__).parents[2] / "crates/ur5-core/tests/data/ur5e_calibration.yaml"
CALIBRATED_ROBOT = ur5.Robot.ur("ur5e", kinematics=CALIBRATION)
METHODS = ["ik", "rr", "tj", "dls"]
LINKS = re.findall(r'<link name="([^"]+)"', ur5.UR5_URDF)
NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


# ----------------------------------------------------------------------------------------------
# Strategies: scalars

EXTREME_FLOATS = [
    math.nan,
    -math.nan,
    math.inf,
    -math.inf,
    1e308,
    -1e308,
    sys.float_info.max,
    -sys.float_info.max,
    5e-324,
    -5e-324,
    sys.float_info.min,
    1e-300,
    -1e-300,
    1e300,
    0.0,
    -0.0,
    1e-16,
    1e10,
    -1e10,
    2**53 + 1.0,
    math.pi,
    2 * math.pi,
    7.0,
    -7.0,
]
EXTREME_INTS = [
    0,
    1,
    -1,
    2,
    3,
    2**31,
    2**32,
    2**53 + 1,
    2**63 - 1,
    2**63,
    -(2**63),
    -(2**63) - 1,
    2**64 - 1,
    2**64,
    2**70,
    -(2**70),
    10**400,
    -(10**400),
]

floats = st.one_of(
    st.sampled_from(EXTREME_FLOATS),
    st.floats(),
    st.floats(-10.0, 10.0),
    st.floats(-1e-300, 1e-300),
)
small_floats = st.one_of(st.floats(-2.0, 2.0), st.sampled_from([0.0, -0.0, 1e-9, 0.5, 1.0]))
ints = st.one_of(st.sampled_from(EXTREME_INTS), st.integers(-10, 10), st.integers())
# ----------------------------------------------------------------------------------------------
# Fast generation from a seed
#
# Hypothesis spends about 50 us of CPU on every choice it draws (on top of about 300 us per
# example), so an array drawn entry by entry, a nested list leaf by leaf or a text character by
# character makes an example cost milliseconds. Here Hypothesis draws the structure (which case,
# which shape, dtype and layout) and one 64-bit seed, and NumPy fills the contents from it: the
# same kinds of values (the extreme floats, every bit pattern of a dtype, uniform values, the
# ends of a range), a few choices per example.

seeds = st.integers(0, 2**64 - 1)
_fractions = st.integers(0, 2**16 - 1)


def below(draw, n):
    """An integer in [0, n) (n >= 1) from one draw of a strategy built once: a strategy built
    per draw (st.integers(0, n - 1)) costs Hypothesis more than the draw."""
    return draw(_fractions) * n >> 16
_EXTREME_ARRAY = np.array(EXTREME_FLOATS)
_BEYOND = np.array([np.longdouble(x) for x in ["1e4000", "-1e4000", "1e-4000", "nan", "inf"]])
# The characters file names and parsers trip on (NUL, lone surrogates, markup, separators).
_CHAR_POOL = [*"\x00\ud800\udcff\n\r\t <>&\"'/.,#-e019\\\u00e9\U0001f600", *"abcxyz_ ABC"]


_IEEE = {2: (np.uint16, 10), 4: (np.uint32, 23), 8: (np.uint64, 52)}  # bits, mantissa bits


def _quiet(a):
    """a (floats or complex numbers of random bits) with its signalling NaNs made quiet, in
    place: NumPy itself warns ("invalid value") when it converts one, whatever then takes it,
    and Hypothesis draws none."""
    parts = a.view(f"f{a.dtype.itemsize // 2}") if a.dtype.kind == "c" else a  # native order
    unsigned, m = _IEEE[parts.dtype.itemsize]
    bits = parts.view(unsigned)
    exponent = (bits >> m) & ((1 << (8 * parts.dtype.itemsize - 1 - m)) - 1)
    signalling = (exponent == (1 << (8 * parts.dtype.itemsize - 1 - m)) - 1) & (
        bits & ((1 << m) - 1) != 0
    )
    bits[signalling] |= unsigned(1 << (m - 1))
    return a


def _specials(lo, hi):
    """The floats of [lo, hi] drawn often: its ends and middle, zeros, subnormals, 0.5 and 1.
    No -0.0 when it starts at 0.0 (nor does Hypothesis draw it)."""
    special = [lo, hi, 0.5 * (lo + hi), 0.0, -0.0, 5e-324, -5e-324, 1e-300, 1e-9, 0.5, 1.0]
    return [
        x
        for x in special
        if lo <= x <= hi and math.copysign(1.0, x) >= math.copysign(1.0, lo) or lo < x <= hi
    ]


def _floats_of(rng, n, lo=None, hi=None):
    """n float64 values. Within [lo, hi]: uniform, its ends, zero and subnormals often. Else a
    mixture, its weights drawn per array (so that some arrays are all finite and some all odd),
    of the extreme floats, every bit pattern (NaN payloads, subnormals, ±1e308), uniform values
    in [-10, 10], small integers and tiny values."""
    if lo is not None:
        out = rng.uniform(lo, hi, n)
        special = _specials(lo, hi)
        pick = rng.random(n) < rng.choice([0.0, 0.2, 0.5])
        out[pick] = np.array(special)[rng.integers(0, len(special), int(pick.sum()))]
        return out
    weights = rng.random(5) ** 3
    kinds = rng.choice(5, n, p=weights / weights.sum())
    out = _EXTREME_ARRAY[rng.integers(0, len(EXTREME_FLOATS), n)]
    bits = _quiet(np.frombuffer(rng.bytes(8 * n), dtype=np.float64).copy())
    out = np.where(kinds == 1, bits, out)
    out = np.where(kinds == 2, rng.uniform(-10.0, 10.0, n), out)
    out = np.where(kinds == 3, rng.integers(-10, 11, n).astype(np.float64), out)
    out = np.where(kinds == 4, rng.uniform(-1e-300, 1e-300, n), out)
    return out


# Scalars, text and nested lists from a random.Random (cheaper than NumPy for one value).


def _py_int(r):
    k = r.random()
    if k < 0.3:
        return r.choice(EXTREME_INTS)
    if k < 0.6:
        return r.randint(-10, 10)
    bits = 8 * r.randint(1, 16)
    return r.getrandbits(bits) - (1 << (bits - 1))  # up to 128 bits, signed


def _py_float(r, k=None):
    """A float as `floats` draws them: an extreme one, any bit pattern (no signalling NaN),
    uniform in [-10, 10], a small integer, a tiny one (k: which of them, else at random)."""
    k = r.randrange(5) if k is None else k
    if k == 0:
        return r.choice(EXTREME_FLOATS)
    if k == 1:
        bits = r.getrandbits(64)
        if (bits >> 52) & 0x7FF == 0x7FF and bits & ((1 << 52) - 1):
            bits |= 1 << 51  # quiet
        return struct.unpack("<d", bits.to_bytes(8, "little"))[0]
    if k == 2:
        return r.uniform(-10.0, 10.0)
    if k == 3:
        return float(r.randint(-10, 10))
    return r.uniform(-1e-300, 1e-300)


_WORDS = ["", "tree", "ik", "xz", "nan", "1.5", "\ud800", "ik\udcff", "\x00"]


def _py_floats(r, n, lo=None, hi=None):
    """n floats, as _floats_of draws them, from a random.Random (cheaper for a few)."""
    if lo is not None:
        special = _specials(lo, hi)
        p = r.choice([0.0, 0.2, 0.5])
        return [r.choice(special) if r.random() < p else r.uniform(lo, hi) for _ in range(n)]
    weights = [r.random() ** 3 for _ in range(5)]
    return [_py_float(r, k) for k in r.choices(range(5), weights, k=n)]


def _text(r, max_size=30):
    """Up to max_size characters, short ones mostly: those file names and parsers trip on (NUL,
    lone surrogates, markup, separators) and any code point; at times a word of the API."""
    if r.random() < 0.15:
        return r.choice(_WORDS)[:max_size]
    n = min(int(r.expovariate(0.3)), max_size)
    return "".join(
        r.choice(_CHAR_POOL) if r.random() < 0.6 else chr(r.randrange(0x110000)) for _ in range(n)
    )


def _numpy_scalar(r):
    k = r.randrange(10)
    with np.errstate(all="ignore"):
        if k < 3:
            return (np.float64, np.float32, np.float16)[k](_py_float(r))
        if k == 3:
            return np.int64(r.randrange(-(2**63), 2**63))
        if k == 4:
            return np.uint64(r.randrange(2**64))
        if k == 5:
            return np.int8(r.randint(-128, 127))
        if k == 6:
            return np.bool_(r.random() < 0.5)
        if k == 7:
            return np.complex128(complex(_py_float(r), _py_float(r)))
        if k == 8:
            return np.datetime64(r.randint(-(10**9), 10**9), "s")
        return np.timedelta64(r.randint(-(10**9), 10**9), "ms")


def _py_scalar(r):
    """One value as `scalars` draws them: floats, integers, booleans, None, text, bytes,
    complex numbers, NumPy scalars."""
    k = r.randrange(8)
    if k == 0:
        return _py_float(r)
    if k == 1:
        return _py_int(r)
    if k == 2:
        return r.random() < 0.5
    if k == 3:
        return None
    if k == 4:
        return _text(r)
    if k == 5:
        return r.randbytes(r.randint(0, 8))
    if k == 6:
        return complex(_py_float(r), _py_float(r))
    return _numpy_scalar(r)


def _nested(seed):
    """Nested lists (up to 7 items) and pairs of scalars, ragged, up to 40 leaves."""
    r = random.Random(seed)
    leaves = [40]

    def build(depth):
        k = r.random()
        if leaves[0] <= 0 or depth >= 5 or k < 0.35:
            leaves[0] -= 1
            return _py_scalar(r)
        if k < 0.85:
            return [build(depth + 1) for _ in range(r.randint(0, 7))]
        return (build(depth + 1), build(depth + 1))

    return build(0)


def _array_values(rng, dtype, n):
    """n values of dtype: every value of it, as Hypothesis's defaults draw them."""
    kind = dtype.kind
    if dtype.fields is not None:  # records of float64 fields
        out = np.zeros(n, dtype)
        for name in dtype.names:
            out[name] = _floats_of(rng, n)
        return out
    if kind == "f" and dtype.itemsize > 8:  # long double: beyond float64's range too
        out = _floats_of(rng, n).astype(np.longdouble)
        pick = rng.random(n) < 0.3
        out[pick] = _BEYOND[rng.integers(0, len(_BEYOND), int(pick.sum()))]
        return out
    if kind == "f" and dtype.itemsize == 8:
        return _floats_of(rng, n).astype(dtype)
    if kind == "b":
        return rng.random(n) < 0.5
    if kind in "fciumM":  # every bit pattern (NaN, inf, NaT, the extreme integers), small ones
        out = np.frombuffer(rng.bytes(n * dtype.itemsize), dtype=dtype).copy()
        if kind in "fc":
            _quiet(out)
        pick = rng.random(n) < 0.5
        with np.errstate(all="ignore"):
            if kind in "fc":
                out[pick] = _floats_of(rng, int(pick.sum())).astype(dtype)
            else:
                out.view(f"i{dtype.itemsize}")[pick] = rng.integers(-3, 4, int(pick.sum()))
        return out
    r = random.Random(int(rng.integers(2**63)))
    if kind == "U":
        return np.array([_text(r, dtype.itemsize // 4) for _ in range(n)], dtype=dtype)
    if kind == "S":
        return np.array([r.randbytes(r.randint(0, dtype.itemsize)) for _ in range(n)], dtype=dtype)
    assert kind == "O", dtype
    out = np.empty(n, dtype=object)
    for i in range(n):
        k = r.randrange(5)
        if k == 4:
            out[i] = [r.uniform(-2.0, 2.0) for _ in range(r.randint(0, 3))]
        else:
            out[i] = (_py_float, _py_int, lambda r: None, _text)[k](r)
    return out


def _fill(seed, dtype, shape, lo=None, hi=None):
    """An array of dtype and shape from a seed: floats within [lo, hi] if given, else any
    values of dtype (_array_values). A few float64 values come from random.Random, more (and
    other dtypes) from NumPy: either costs tens of microseconds."""
    n = math.prod(shape)
    r = random.Random(seed)
    if n <= 64 and (lo is not None or dtype == np.float64):
        return np.array(_py_floats(r, n, lo, hi), dtype=np.float64).reshape(shape)
    rng = np.random.default_rng(r.getrandbits(64))
    if lo is not None:
        values = _floats_of(rng, n, lo, hi)
    else:
        values = _array_values(rng, dtype, n)
    return values.reshape(shape)


# Text with the characters file names and parsers trip on, NUL and lone surrogates included
# (_text), and the words of the API.
texts = st.one_of(seeds.map(lambda s: _text(random.Random(s))), st.sampled_from(_WORDS))
# Floats, integers, booleans, None, text, bytes, complex numbers and NumPy scalars (float64/32/16,
# int64, uint64, int8, bool, complex128, datetime64, timedelta64): one seed each (_py_scalar).
scalars = seeds.map(lambda s: _py_scalar(random.Random(s)))


# ----------------------------------------------------------------------------------------------
# Strategies: arrays

DTYPES = [
    "f8",
    "f4",
    "f2",
    "g",
    ">f8",
    "i1",
    "i8",
    "u1",
    "u8",
    "?",
    "c16",
    "c8",
    "M8[s]",
    "m8[ms]",
    "O",
    "U3",
    "S3",
    [("x", "f8")],
]
SHAPE_LIST = [
    (),
    (0,),
    (1,),
    (2,),
    (3,),
    (5,),
    (6,),
    (7,),
    (12,),
    (16,),
    (0, 0),
    (1, 1),
    (3, 3),
    (4, 4),
    (3, 4),
    (4, 3),
    (4, 5),
    (6, 6),
    (0, 6),
    (1, 6),
    (2, 6),
    (3, 6),
    (6, 1),
    (0, 2),
    (1, 2),
    (2, 2),
    (5, 2),
    (25, 2),
    (0, 3),
    (1, 3),
    (2, 3),
    (5, 3),
    (0, 4, 4),
    (1, 4, 4),
    (3, 4, 4),
    (2, 3, 3),
    (2, 6, 1),
    (2, 4, 4, 1),
    (1, 1, 4, 4),
]



def _strided(a):
    """The same values as a view with gaps between them."""
    if a.ndim == 0:
        return a
    wide = np.zeros(a.shape[:-1] + (2 * a.shape[-1],), dtype=a.dtype)
    wide[..., ::2] = a
    return wide[..., ::2]


def _readonly(a):
    a = a.copy()
    a.flags.writeable = False
    return a


def _unaligned(a):
    """The same values in a buffer offset by one byte (float64 and other numeric dtypes)."""
    if a.dtype.kind not in "biufc" or a.size == 0:
        return a
    raw = np.zeros(a.nbytes + 1, dtype=np.uint8)
    out = np.frombuffer(raw.data, dtype=a.dtype, count=a.size, offset=1).reshape(a.shape)
    out[...] = a
    return out


def _reversed_twice(a):
    """The same values through a view of negative strides."""
    return a[::-1].copy()[::-1] if a.ndim else a


LAYOUTS = [
    lambda a: a,
    np.asfortranarray,
    _strided,
    _readonly,
    _unaligned,
    _reversed_twice,
    lambda a: a.T,
    lambda a: a.tolist(),
    lambda a: tuple(a.tolist()) if a.ndim else a.tolist(),
    lambda a: list(a) if a.ndim else a,  # a list of NumPy scalars or rows
]


@st.composite
def laid_out(draw, arrays):
    """An array of `arrays` in a random layout, or as nested lists."""
    a = draw(arrays)
    return draw(st.sampled_from(LAYOUTS))(a)


def _any_array(seed):
    """An array of any dtype (DTYPES) and shape (SHAPE_LIST, or up to 4-d, sides up to 7) in any
    layout (LAYOUTS), from one seed."""
    r = random.Random(seed)
    dtype = np.dtype(r.choice(DTYPES))
    if r.random() < 0.5:
        shape = r.choice(SHAPE_LIST)
    else:
        shape = tuple(r.randint(0, 7) for _ in range(r.randint(0, 4)))
    return r.choice(LAYOUTS)(_fill(r.getrandbits(64), dtype, shape))


any_arrays = seeds.map(_any_array)
nested = seeds.map(_nested)
anything = st.one_of(any_arrays, nested, scalars, st.dictionaries(texts, scalars, max_size=2))


def float_arrays(shape, lo=None, hi=None):
    """float64 arrays of a shape (or a strategy of shapes), their entries in [lo, hi] or, without
    bounds, any floats (_floats_of)."""
    shapes = shape if isinstance(shape, st.SearchStrategy) else st.just(shape)
    return st.tuples(seeds, shapes).map(lambda s: _fill(s[0], np.dtype(np.float64), s[1], lo, hi))


_extreme_floats = st.sampled_from(EXTREME_FLOATS)


@st.composite
def with_one_extreme(draw, arrays):
    """An array of arrays with one entry replaced by an extreme float."""
    a = np.array(draw(arrays), dtype=np.float64)
    if a.size:
        a.flat[below(draw, a.size)] = draw(_extreme_floats)
    return a


# Joint angles: plausible, with an extreme entry, or anything.
plausible_q = float_arrays((6,), -7.0, 7.0)
q_like = st.one_of(
    plausible_q,
    laid_out(plausible_q),
    with_one_extreme(plausible_q),
    float_arrays((6,)),
    laid_out(float_arrays(st.sampled_from([(5,), (7,), (1, 6), (6, 1), (2, 6), ()]))),
    anything,
)


def _rotation(qw, qx, qy, qz):
    """The rotation of a quaternion (not necessarily unit), in plain Python floats."""
    n = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    w, x, y, z = qw / n, qx / n, qy / n, qz / n
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]


def _rigid_pose(seed, bounds):
    r = random.Random(seed)
    if r.random() < 0.1:  # an axis-aligned quaternion: the identity or a half turn
        q = [0.0] * 4
        q[r.randrange(4)] = 1.0
    else:
        q = [r.uniform(-1.0, 1.0) for _ in range(4)]
        while sum(x * x for x in q) <= 1e-6:
            q = [r.uniform(-1.0, 1.0) for _ in range(4)]
    g = np.eye(4)
    g[:3, :3] = _rotation(*q)
    g[:3, 3] = _py_floats(r, 3, *(bounds or (None, None)))
    return g


def rigid_poses(bounds=(-1.0, 1.0)):
    """4x4 rigid transforms: a random rotation, a translation within bounds (None: any floats)."""
    return seeds.map(lambda s: _rigid_pose(s, bounds))


_noise_scales = st.sampled_from([1e-15, 1e-12, 1e-9, 1e-7, 1e-6, 1e-4, 1e-2, 1.0])


@st.composite
def noisy(draw, arrays):
    """An array of arrays with noise of a random size on its entries."""
    a = np.array(draw(arrays), dtype=np.float64)
    scale = draw(_noise_scales)
    noise = _fill(draw(seeds), np.dtype(np.float64), a.shape, -1.0, 1.0)
    return a + scale * noise


reachable_poses = plausible_q.map(ROBOT.fk)
poses = st.one_of(rigid_poses(), rigid_poses(None), reachable_poses)
pose_like = st.one_of(
    poses,
    laid_out(poses),
    with_one_extreme(poses),
    noisy(poses),
    float_arrays((4, 4)),
    laid_out(float_arrays(st.sampled_from([(3, 3), (4, 3), (1, 4, 4), (16,), (4, 4, 1)]))),
    anything,
)
pose_batch_like = st.one_of(
    st.lists(poses, max_size=4).map(lambda gs: np.array(gs).reshape(-1, 4, 4)),
    st.lists(pose_like, max_size=4),
    laid_out(st.lists(poses, min_size=1, max_size=4).map(np.stack)),
    with_one_extreme(st.lists(poses, min_size=1, max_size=4).map(np.stack)),
    float_arrays(st.sampled_from([(0, 4, 4), (1, 4, 4), (3, 4, 4), (2, 16), (4, 4)])),
    pose_like,
)
rotation_like = st.one_of(
    poses.map(lambda g: g[:3, :3]),
    noisy(poses.map(lambda g: g[:3, :3])),
    with_one_extreme(poses.map(lambda g: g[:3, :3])),
    laid_out(poses.map(lambda g: g[:3, :3])),
    float_arrays((3, 3)),
    anything,
)
point_like = st.one_of(
    float_arrays((3,)),
    laid_out(float_arrays((3,), -2.0, 2.0)),
    float_arrays(st.sampled_from([(2,), (4,), (1, 3), ()])),
    anything,
)


# ----------------------------------------------------------------------------------------------
# Checks of results the stubs promise


def check_array(a, shape=None):
    assert isinstance(a, np.ndarray) and a.dtype == np.float64
    if shape is not None:
        assert a.shape == shape, (a.shape, shape)


def check_ik_solution(s):
    assert isinstance(s, ur5.IkSolution)
    check_array(s.q, (6,))
    assert s.shoulder in ("left", "right")
    assert s.elbow in ("up", "down")
    assert s.wrist in ("up", "down")
    assert s == s and not (s != s)


def batch_of(arg, tail):
    """The leading shape of an ndarray argument of trailing shape tail, or None."""
    if isinstance(arg, np.ndarray) and arg.shape[arg.ndim - len(tail) :] == tail:
        return arg.shape[: arg.ndim - len(tail)]
    return None


# ----------------------------------------------------------------------------------------------
# Arguments valid but one at random (or none), so that the calls get past their checks and run

OMIT = object()  # the argument is not given


def one_odd(valid, odd):
    """Keyword arguments: those of `valid` (name -> strategy, OMIT leaves one out) drawn from
    it, except one name of `odd` (at times none) drawn from its strategy of odd values. The
    strategies are built once, not per draw."""
    choose = st.one_of(st.none(), st.sampled_from(sorted(odd)))
    unknown = st.from_regex(r"\A[a-z_]{1,12}\Z").filter(lambda t: t not in {**odd, **valid})
    names = sorted(valid)

    @st.composite
    def draw_arguments(draw):
        chosen = draw(choose)
        out = {name: draw(valid[name]) for name in names if name != chosen}
        if chosen is not None:
            out[chosen] = draw(odd[chosen])
        if draw(_one_in_50) == 17:  # an unknown keyword
            out[draw(unknown)] = 1.0
        return {name: value for name, value in out.items() if value is not OMIT}

    return draw_arguments()


_one_in_50 = st.integers(0, 49)


def omitted_or(strategy):
    return st.one_of(st.just(OMIT), strategy)


# ----------------------------------------------------------------------------------------------
# Robot: constructors, properties and kinematics

robots = st.sampled_from([ROBOT, URDF_ROBOT, CALIBRATED_ROBOT])


def check_robot(robot, q):
    assert isinstance(robot.name, str)
    names = robot.joint_names
    assert isinstance(names, list) and len(names) == 6
    assert all(isinstance(n, str) for n in names)
    check_array(robot.limits, (6, 2))
    for f in (robot.fk, robot.body_jacobian, robot.space_jacobian, robot.frames):
        call(f, q)
    call(robot.manipulability, q)
    call(robot.ik, np.eye(4))


@SETTINGS
@given(args=st.lists(anything, max_size=2))
@seeded
def test_robot_ur5(args):
    robot = call(ur5.Robot.ur5, *args)
    if robot is not REFUSED:
        assert isinstance(robot, ur5.Robot)


_one_to_three = st.integers(1, 3)
_one_to_six = st.integers(1, 6)
_mutation_kinds = st.sampled_from(["number", "attribute", "cut", "insert", "type", "repeat"])
_number_words = st.one_of(
    st.sampled_from(["nan", "inf", "-inf", "1e309", "-1e309", "5e-324", "-0", "", "1e308"]),
    st.sampled_from(["0x10", "1_0", " 1 ", "1,2", "+1", ".", "1e", "--1"]),
    floats.map(repr),
)
_attribute_words = st.one_of(texts, st.sampled_from(LINKS))
_pieces = st.one_of(
    texts,
    st.sampled_from(
        [
            "<link name='base_link'/>",
            '<joint name="x" type="revolute"><parent link="tool0"/>'
            '<child link="base_link"/></joint>',
            "<!--",
            "<![CDATA[",
            "&amp;",
            "&#0;",
            "&undefined;",
            "<?xml version='1.0'?>",
            "<a>" * 70,
        ]
    ),
)
_joint_types = st.one_of(
    st.sampled_from(["continuous", "prismatic", "fixed", "floating", "planar", ""]), texts
)


@st.composite
def urdf_texts(draw):
    """The project's URDF with one to three random mutations."""
    text = ur5.UR5_URDF
    for _ in range(draw(_one_to_three)):
        kind = draw(_mutation_kinds)
        if kind == "number":
            spans = [m.span() for m in NUMBER.finditer(text)]
            if not spans:
                continue
            i, j = spans[below(draw, len(spans))]
            value = draw(_number_words)
            text = text[:i] + value + text[j:]
        elif kind == "attribute":
            spans = [m.span(1) for m in re.finditer(r'"([^"]*)"', text)]
            i, j = spans[below(draw, len(spans))] if spans else (0, 0)
            text = text[:i] + draw(_attribute_words) + text[j:]
        elif kind == "cut":
            i = below(draw, len(text) + 1)
            j = i + below(draw, min(len(text), i + 200) - i + 1)
            text = text[:i] + text[j:]
        elif kind == "insert":
            i = below(draw, len(text) + 1)
            piece = draw(_pieces)
            text = text[:i] + piece + text[i:]
        elif kind == "type":
            word = draw(_joint_types)
            text = text.replace('type="revolute"', f'type="{word}"', draw(_one_to_six))
        else:
            i = below(draw, len(text) + 1)
            j = i + below(draw, min(len(text), i + 400) - i + 1)
            text = text[:j] + text[i:j] * draw(_one_to_three) + text[j:]
    return text


urdf_like = st.one_of(
    urdf_texts(),
    texts,
    st.text(st.sampled_from("<>/ =\"'ab!-?&;#x01\n"), max_size=200),
    st.integers(0, 100).map(lambda n: "<a>" * n + "</a>" * n),
    st.just(ur5.UR5_URDF),
    anything,
)
link_like = st.one_of(st.sampled_from(LINKS), texts, anything)


URDF_VALID = {
    "xml": st.one_of(st.just(ur5.UR5_URDF), urdf_texts()),
    "base_link": omitted_or(st.sampled_from(LINKS)),
    "tip_link": omitted_or(st.sampled_from(LINKS)),
}
URDF_ODD = {"xml": urdf_like, "base_link": link_like, "tip_link": link_like}


@SETTINGS
@given(kwargs=one_odd(URDF_VALID, URDF_ODD), positional=st.booleans(), q=q_like)
@seeded
def test_robot_from_urdf_str(kwargs, positional, q):
    args = [kwargs.pop("xml")] if positional and "xml" in kwargs else []
    robot = call(ur5.Robot.from_urdf_str, *args, **kwargs)
    if robot is not REFUSED:
        assert isinstance(robot, ur5.Robot)
        check_robot(robot, q)


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    """A directory for the files of the tests: `in` for inputs, `out` emptied per example. It
    is the working directory while the tests use it, so that a random relative path lands
    there."""
    root = tmp_path_factory.mktemp("random_inputs")
    (root / "in").mkdir()
    (root / "out").mkdir()
    (root / "in" / "dir").mkdir()
    before = os.getcwd()
    os.chdir(root / "out")
    yield root
    os.chdir(before)


def _safe_name(name):
    """A relative name that cannot climb out of its directory."""
    return ".." not in re.split(r"[/\\]", name)


names = st.one_of(
    st.sampled_from(["", ".", "dir", "dir/", "missing/x", "x.png", "x.mcap", "x" * 300, "a\x00b"]),
    st.sampled_from(["\ud800", "x\udcff.png", "\udc80/x"]),
    seeds.map(lambda s: _text(random.Random(s), 20)),
).filter(_safe_name)


def path_in(directory, kind, name):
    text = str(directory) + os.sep + name
    if kind == "str":
        return text
    if kind == "path":
        return pathlib.Path(text)
    try:
        return os.fsencode(text)
    except UnicodeEncodeError:
        return text


path_kinds = st.sampled_from(["str", "path", "bytes"])
file_contents = st.one_of(
    st.binary(max_size=64),
    urdf_like.filter(lambda x: isinstance(x, str)).map(
        lambda s: s.encode("utf-8", "surrogatepass")
    ),
)


class File:
    """A file to write into the scratch directory and a path of a kind (str, Path, bytes) and
    a name (the file's or any other) in that directory."""

    def __init__(self, contents, kind, name):
        self.contents, self.kind, self.name = contents, kind, name

    def __repr__(self):
        return f"File({self.contents!r}, {self.kind!r}, {self.name!r})"

    def path(self, directory, filename):
        (directory / filename).write_bytes(self.contents)
        return path_in(directory, self.kind, filename if self.name is None else self.name)


urdf_file_valid = st.builds(
    File,
    st.one_of(st.just(ur5.UR5_URDF), urdf_texts()).map(
        lambda s: s.encode("utf-8", "surrogatepass")
    ),
    st.sampled_from(["str", "path"]),
    st.none(),
)
urdf_file_odd = st.one_of(
    st.builds(File, file_contents, path_kinds, st.one_of(st.none(), names)), anything
)


@SETTINGS
@given(
    kwargs=one_odd(
        {**URDF_VALID, "path": urdf_file_valid},
        {"path": urdf_file_odd, "base_link": link_like, "tip_link": link_like},
    ),
    positional=st.booleans(),
)
@seeded
def test_robot_from_urdf(scratch, kwargs, positional):
    del kwargs["xml"]
    if isinstance(kwargs["path"], File):
        kwargs["path"] = kwargs["path"].path(scratch / "in", "doc.urdf")
    args = [kwargs.pop("path")] if positional else []
    robot = call(ur5.Robot.from_urdf, *args, **kwargs)
    if robot is not REFUSED:
        assert isinstance(robot, ur5.Robot)
        check_robot(robot, np.zeros(6))


_calibration_text = CALIBRATION.read_text()
calibration_contents = st.one_of(
    st.just(_calibration_text.encode()),
    file_contents,
    seeds.map(
        lambda s: _calibration_text.replace(
            random.Random(s).choice(["0.1624826", "x:", "pitch", "  wrist_2:", "\n"]),
            random.Random(s + 1).choice(["nan", "", ".inf", "[", "- - - -", "abc", "1e309"]),
        ).encode("utf-8", "surrogatepass")
    ),
)
calibration_file = st.one_of(
    st.builds(File, calibration_contents, path_kinds, st.one_of(st.none(), names)), anything
)


@SETTINGS
@given(
    model=st.one_of(st.sampled_from(["ur5", "ur5e", "ur10e", "UR5e", ""]), texts, anything),
    kinematics=omitted_or(st.one_of(st.none(), calibration_file)),
    tool=omitted_or(st.one_of(st.none(), pose_like)),
)
@seeded
def test_robot_ur(scratch, model, kinematics, tool):
    kwargs = {}
    if kinematics is not OMIT:
        if isinstance(kinematics, File):
            kinematics = kinematics.path(scratch / "in", "kinematics.yaml")
        kwargs["kinematics"] = kinematics
    if tool is not OMIT:
        kwargs["tool"] = tool
    robot = call(ur5.Robot.ur, model, **kwargs)
    if robot is not REFUSED:
        assert isinstance(robot, ur5.Robot)
        assert robot.calibration_hash is None or isinstance(robot.calibration_hash, str)
        check_array(robot.tool, (4, 4))
        assert robot.base_frame == "base"
        check_robot(robot, np.zeros(6))


@pytest.mark.parametrize("method", ["with_tool", "tool_pose", "tool0_goal"])
@SETTINGS
@given(robot=robots, pose=pose_like)
@seeded
def test_robot_tool(method, robot, pose):
    out = call(getattr(robot, method), pose)
    if out is REFUSED:
        return
    if method == "with_tool":
        assert isinstance(out, ur5.Robot)
        check_array(out.tool, (4, 4))
    else:
        check_array(out, (4, 4))


KINEMATICS = {
    "fk": (4, 4),
    "body_jacobian": (6, 6),
    "space_jacobian": (6, 6),
    "frames": (6, 4, 4),
}


# The threads keyword of the batched calls: omitted, None, a count (valid or not) or anything.
threads_like = st.one_of(
    st.just({}),
    st.sampled_from([None, 1, 2, 3]).map(lambda t: {"threads": t}),
    st.one_of(ints, scalars, anything).map(lambda t: {"threads": t}),
)
q_batch_like = st.one_of(q_like, laid_out(float_arrays(st.integers(0, 4).map(lambda n: (n, 6)))))


@pytest.mark.parametrize("method", KINEMATICS)
@SETTINGS
@given(robot=robots, q=q_batch_like, threads=threads_like)
@seeded
def test_robot_kinematics(method, robot, q, threads):
    out = call(getattr(robot, method), q, **threads)
    if out is not REFUSED:
        check_array(out)
        lead = batch_of(q, (6,))
        if lead is not None:
            assert out.shape == lead + KINEMATICS[method]


@SETTINGS
@given(robot=robots, q=q_batch_like, threads=threads_like, extra=st.lists(anything, max_size=1))
@seeded
def test_robot_manipulability(robot, q, threads, extra):
    out = call(robot.manipulability, q, *extra, **threads)
    if out is not REFUSED:
        assert set(out) == {"sigma_min", "inverse_condition", "det"}
        values = list(out.values())
        if isinstance(values[0], float):
            assert all(isinstance(v, float) for v in values)
        else:
            for v in values:
                check_array(v)
                assert v.shape == values[0].shape and v.ndim == 1


@SETTINGS
@given(
    robot=robots,
    q=q_batch_like,
    threads=threads_like,
    limits=st.fixed_dictionaries(
        {},
        optional={"floor_margin": st.one_of(floats, scalars), "singularity_threshold": st.one_of(floats, scalars)},
    ),
)
@seeded
def test_robot_check(robot, q, threads, limits):
    out = call(robot.check, q, **threads, **limits)
    if out is REFUSED:
        return
    assert len(out["floor_points"]) == 6
    if isinstance(out["ok"], bool):
        assert out["ok"] == (out["violation"] is None)
    else:
        assert out["ok"].dtype == bool and len(out["violation"]) == len(out["ok"])
        for name in ("floor_heights", "joint_limit_margins", "det"):
            check_array(out[name])


@SETTINGS
@given(robot=robots, poses=pose_batch_like, threads=threads_like)
@seeded
def test_robot_ik_array(robot, poses, threads):
    out = call(robot.ik_array, poses, **threads)
    if out is REFUSED:
        return
    n = out["valid"].shape[0]
    assert out["q"].shape == (n, 8, 6) and out["valid"].dtype == bool
    assert all(out[k].shape == (n, 8) for k in ("shoulder", "elbow", "wrist"))
    assert not np.isnan(out["q"][out["valid"]]).any()


SE3 = ["exp", "log", "adjoint", "inv", "hat", "vee"]


@pytest.mark.parametrize("name", SE3)
@SETTINGS
@given(x=st.one_of(q_batch_like, pose_like, pose_batch_like, point_like, rotation_like, anything))
@seeded
def test_se3(name, x):
    out = call(getattr(ur5.se3, name), x)
    if out is not REFUSED:
        check_array(out)


q6_like = st.one_of(floats, scalars, any_arrays)


@pytest.mark.parametrize("method", ["ik", "ik_reason", "ik_course", "ik_unconverged"])
@SETTINGS
@given(
    robot=robots,
    pose=pose_like,
    q6=st.one_of(st.just({}), q6_like.map(lambda v: {"q6_preferred": v})),
)
@seeded
def test_robot_ik(method, robot, pose, q6):
    out = call(getattr(robot, method), pose, **q6)
    if out is REFUSED:
        return
    if method == "ik":
        assert isinstance(out, list) and len(out) <= 8
        for s in out:
            check_ik_solution(s)
    elif method == "ik_reason":
        assert out is None or isinstance(out, str)
    elif method == "ik_unconverged":
        assert isinstance(out, list) and len(out) <= 8
        assert all(isinstance(b, tuple) and len(b) == 3 for b in out)
    elif out is not None:
        check_ik_solution(out)


@SETTINGS
@given(robot=robots, pose=pose_like, current=q_like)
@seeded
def test_robot_ik_nearest(robot, pose, current):
    out = call(robot.ik_nearest, pose, current)
    if out is not REFUSED and out is not None:
        check_ik_solution(out)


@SETTINGS
@given(
    robot=robots,
    poses=pose_batch_like,
    q6=st.one_of(st.just({}), q6_like.map(lambda v: {"q6_preferred": v})),
)
@seeded
def test_robot_ik_batch(robot, poses, q6):
    out = call(robot.ik_batch, poses, **q6)
    if out is not REFUSED:
        assert isinstance(out, list)
        lead = batch_of(poses, (4, 4))
        if lead is not None and len(lead) == 1:
            assert len(out) == lead[0]
        for solutions in out:
            assert isinstance(solutions, list) and len(solutions) <= 8
            for s in solutions:
                check_ik_solution(s)


@SETTINGS
@given(q=plausible_q, other=anything)
@seeded
def test_ik_solution_comparisons(q, other):
    solutions = ROBOT.ik(ROBOT.fk(q))
    assume(solutions)
    s = solutions[0]
    # NumPy answers for an array (elementwise), whatever IkSolution.__eq__ says.
    for op in (lambda: s == other, lambda: s != other, lambda: hash(s), lambda: repr(s)):
        call(op)


# ----------------------------------------------------------------------------------------------
# Frames, distances and the other module functions

@SETTINGS
@given(a=rotation_like, b=rotation_like)
@seeded
def test_d_so3(a, b):
    out = call(ur5.d_so3, a, b)
    if out is not REFUSED:
        assert isinstance(out, float)


@SETTINGS
@given(a=point_like, b=point_like)
@seeded
def test_d_r3(a, b):
    out = call(ur5.d_r3, a, b)
    if out is not REFUSED:
        assert isinstance(out, float)


@pytest.mark.parametrize("name", ["tool0_goal", "gripper_pose", "to_base_link", "from_base_link"])
@SETTINGS
@given(pose=pose_like, extra=st.lists(anything, max_size=1))
@seeded
def test_frame_helpers(name, pose, extra):
    out = call(getattr(ur5, name), pose, *extra)
    if out is not REFUSED:
        check_array(out, (4, 4))


@FEW_SETTINGS
@given(
    name=st.sampled_from(["gripper_in_tool0", "base_in_base_link", "tree_outline"]),
    args=st.lists(anything, max_size=2),
    kwargs=st.dictionaries(texts, anything, max_size=1),
)
@seeded
def test_functions_without_arguments(name, args, kwargs):
    out = call(getattr(ur5, name), *args, **kwargs)
    if out is not REFUSED:
        check_array(out, (25, 2) if name == "tree_outline" else (4, 4))


@SETTINGS
@given(seed_=st.one_of(ints, scalars), index=st.one_of(ints, scalars))
@seeded
def test_sweep_pair(seed_, index):
    out = call(ur5.sweep_pair, seed_, index)
    if out is not REFUSED:
        assert isinstance(out, tuple) and len(out) == 2
        for g in out:
            check_array(g, (4, 4))


RESULT_CLASSES = [
    "IkSolution",
    "Robot",
    "Step",
    "Outcome",
    "SegmentReport",
    "MovePlaceResult",
    "TraceSegment",
    "TraceResult",
    "SweepResult",
]


@FEW_SETTINGS
@given(
    name=st.sampled_from(RESULT_CLASSES),
    args=st.lists(anything, max_size=3),
    kwargs=st.dictionaries(texts, anything, max_size=1),
)
@seeded
def test_classes_without_a_constructor(name, args, kwargs):
    call(getattr(ur5, name), *args, **kwargs)


# ----------------------------------------------------------------------------------------------
# Controllers

odd_floats = st.one_of(floats, small_floats, scalars, any_arrays)
odd_counts = st.one_of(ints, st.integers(-3, 5), scalars, any_arrays)
odd_words = st.one_of(texts, scalars, any_arrays)
SETTING_RANGES = {
    "gain": st.floats(1e-3, 50.0),
    "dt": st.floats(1e-4, 0.05),
    "position_tolerance": st.floats(1e-6, 0.1),
    "rotation_tolerance": st.floats(1e-6, 0.5),
    "max_joint_speed": st.floats(0.01, 10.0),
    "max_joint_acceleration": st.floats(0.5, 100.0),
    "max_joint_jerk": st.floats(5.0, 1000.0),
    "singularity_threshold": st.floats(0.0, 0.1),
    "floor_margin": st.floats(-1.0, 0.1),
    "approach_height": st.floats(0.0, 0.3),
    "line_speed": st.floats(1e-3, 1.0),
    "damping_band": st.floats(1e-3, 0.5),
    "damping_max": st.floats(0.0, 0.5),
    "speed": st.floats(1e-3, 1.0),
    "angular_speed": st.floats(1e-3, 10.0),
    "scale": st.floats(0.8, 1.1),
    "approach_distance": st.floats(0.0, 0.2),
}


def settings_options(names, words=None):
    """(valid, odd) strategies of the named options: valid ones omitted or in range."""
    words = words or {}
    valid, odd = {}, {}
    for name in names:
        if name in words:
            valid[name] = omitted_or(st.sampled_from(words[name]))
            odd[name] = st.one_of(st.sampled_from(words[name]), odd_words)
        elif name in ("max_steps", "max_task_steps"):
            valid[name] = omitted_or(st.integers(1, 50))
            odd[name] = odd_counts
        else:
            valid[name] = omitted_or(SETTING_RANGES[name])
            odd[name] = odd_floats
    return valid, odd


JACOBIAN_OPTIONS = [
    "preset",
    "gain",
    "dt",
    "position_tolerance",
    "rotation_tolerance",
    "max_steps",
    "max_joint_speed",
    "max_joint_acceleration",
    "max_joint_jerk",
    "singularity_threshold",
    "floor_margin",
]
MOTION_OPTIONS = [
    "dt",
    "max_steps",
    "max_joint_speed",
    "max_joint_acceleration",
    "max_joint_jerk",
    "floor_margin",
]
PRESETS = ["precise", "course"]
CONTROLLERS = {
    "ResolvedRate": settings_options(JACOBIAN_OPTIONS, {"preset": PRESETS}),
    "TransposeJacobian": settings_options(
        JACOBIAN_OPTIONS + ["step"], {"preset": PRESETS, "step": ["fixed", "adaptive"]}
    ),
    "DampedLeastSquares": settings_options(
        [o for o in JACOBIAN_OPTIONS if o != "singularity_threshold"]
        + ["damping_band", "damping_max"],
        {"preset": PRESETS},
    ),
    "JointMove": settings_options(MOTION_OPTIONS),
    "CartesianLine": settings_options(MOTION_OPTIONS + ["speed", "angular_speed"]),
    "JacobianController": settings_options(
        JACOBIAN_OPTIONS + ["aborts_near_singularity"],
        {"preset": PRESETS, "aborts_near_singularity": [True, False]},
    ),
}


def returning(values):
    """Callables of any arguments that return a value drawn from `values` (fixed per callable)."""
    return values.map(lambda v: (lambda *args: v))


# Moving references: sampled poses at random times, waypoints, functions returning poses or
# anything else (a function that raises propagates its own exception, by design).
trajectories = st.tuples(
    st.lists(st.floats(0.001, 0.2), min_size=1, max_size=4).map(np.cumsum),
    st.lists(reachable_poses, min_size=4, max_size=4),
).map(lambda tp: (tp[0], np.array(tp[1][: len(tp[0])])))
references = st.one_of(
    trajectories.map(lambda tp: ur5.Trajectory(*tp)),
    st.tuples(float_arrays((3, 3), -1.0, 1.0), st.floats(0.01, 1.0)).map(
        lambda pv: ur5.Waypoints(pv[0], pv[1])
    ),
    st.tuples(returning(st.one_of(poses, pose_like)), st.floats(0.0, 0.1)).map(
        lambda fd: ur5.PoseFunction(*fd)
    ),
)
# Rules: resolved rate, or a callable returning anything.
rules = st.one_of(
    st.just(lambda q, J, xi, ff: np.linalg.lstsq(J, ff - 0.016 * xi, rcond=None)[0]),
    returning(st.one_of(plausible_q, q_like, anything)),
)
CONTROLLER_ARGUMENTS = {
    # name -> (valid, odd) strategies of robot, q0 and the goal (q1 of JointMove)
    "robot": (robots, st.one_of(robots, anything)),
    "q0": (plausible_q, q_like),
    "goal": (st.one_of(poses, noisy(poses), references), st.one_of(pose_like, references)),
    "q1": (plausible_q, q_like),
    "rule": (rules, st.one_of(rules, anything)),
}


def _targets(name):
    """The positional arguments of a controller after robot and q0."""
    return {"JointMove": ["q1"], "JacobianController": ["goal", "rule"]}.get(name, ["goal"])


def _controller_kwargs(name):
    names = ["robot", "q0", *_targets(name)]
    valid, odd = CONTROLLERS[name]
    valid = {**valid, **{k: CONTROLLER_ARGUMENTS[k][0] for k in names}}
    odd = {**odd, **{k: CONTROLLER_ARGUMENTS[k][1] for k in names}}
    return one_odd(valid, odd)


CONTROLLER_KWARGS = {name: _controller_kwargs(name) for name in CONTROLLERS}  # built once


def check_outcome(outcome):
    assert isinstance(outcome, ur5.Outcome)
    assert outcome.kind in ("converged", "aborted", "step_budget")
    assert isinstance(outcome.details, dict)
    assert isinstance(outcome.message, str)
    assert isinstance(outcome.converged, bool)
    assert isinstance(outcome.steps, int)
    for value in (outcome.d_so3, outcome.d_r3):
        assert isinstance(value, float)
    (outcome.reason, repr(outcome))


def check_step(step):
    assert isinstance(step, ur5.Step)
    assert isinstance(step.t, float)
    check_array(step.q, (6,))
    check_array(step.qd, (6,))
    check_array(step.qdd, (6,))
    check_array(step.pose, (4, 4))
    check_array(step.xi, (6,))
    for value in (step.d_so3, step.d_r3, step.sigma_min, step.inverse_condition, step.det):
        assert isinstance(value, float)
    repr(step)


@pytest.mark.parametrize("name", CONTROLLERS)
@SETTINGS
@given(data=st.data())
@seeded
def test_controller(name, data):
    kwargs = data.draw(CONTROLLER_KWARGS[name], label="arguments")
    args = [kwargs.pop(k) for k in ("robot", "q0", *_targets(name))]
    controller = call(getattr(ur5, name), *args, **kwargs)
    if controller is REFUSED:
        return
    assert controller.outcome is None
    check_array(controller.q, (6,))
    assert isinstance(controller.settings, dict)
    if name in ("JointMove", "CartesianLine"):
        assert isinstance(controller.duration, float)
    assert iter(controller) is controller
    steps = call(lambda: list(itertools.islice(controller, 3)))
    for step in [] if steps is REFUSED else steps:
        check_step(step)
    if controller.outcome is not None:
        check_outcome(controller.outcome)
    check_array(controller.q, (6,))
    repr(controller)


@SETTINGS
@given(
    kind=st.sampled_from(["Trajectory", "Waypoints", "PoseFunction"]),
    args=st.lists(st.one_of(anything, poses, pose_batch_like, returning(anything)), max_size=3),
    t=st.one_of(floats, scalars),
)
@seeded
def test_reference_constructors(kind, args, t):
    reference = call(getattr(ur5, kind), *args)
    if reference is REFUSED:
        return
    assert isinstance(reference.duration, float)
    out = call(reference.pose, t)
    if out is not REFUSED:
        check_array(out, (4, 4))
    repr(reference)


PICKLED = ["Robot", "IkSolution", "Step", "Outcome", "Trajectory", "Waypoints", "SegmentReport",
           "MovePlaceResult", "TraceSegment", "TraceResult", "SweepResult"]


@pytest.mark.parametrize("kind", PICKLED)
@SETTINGS
@given(state=st.one_of(st.binary(max_size=64), st.binary(max_size=8).map(lambda b: b"\x050.1.0" + b), anything))
@seeded
def test_unpickling_any_state(kind, state):
    call(getattr(ur5, kind)._from_state, state)


@SETTINGS
@given(robot=robots)
@seeded
def test_pickling_robots(robot):
    import pickle

    assert pickle.loads(pickle.dumps(robot)) == robot


# ----------------------------------------------------------------------------------------------
# Tasks: move_place, trace and sweep

# A task is refused before it starts when estimated to take more ticks than max_task_steps, and
# stops when it reaches them: valid values keep every run short.
def index_above(value, limit):
    """Whether value reads as a whole number (operator.index) above limit: a valid count too
    large for a short run."""
    try:
        return operator.index(value) > limit
    except TypeError:
        return False


TASK_STEPS = (
    st.integers(1, 20000),
    st.one_of(st.integers(-3, 20000), odd_counts.filter(lambda v: not index_above(v, 20000))),
)
TASK_OPTIONS = JACOBIAN_OPTIONS + ["max_task_steps"]
METHOD_ARGUMENT = (st.sampled_from(METHODS), st.one_of(st.sampled_from(METHODS), odd_words))

MOVE_PLACE_VALID, MOVE_PLACE_ODD = settings_options(
    TASK_OPTIONS + ["approach_height", "line_speed", "home", "free_motion"],
    {
        "preset": PRESETS,
        "home": ["average", "upright", "best"],
        "free_motion": ["joint-path", "direct"],
    },
)
# Gripper goals: the poses the sweep draws (feasible ones mostly), their positions (pointing
# down), positions in the workspace, rigid poses, anything.
sweep_poses = st.tuples(st.integers(0, 2**64 - 1), st.integers(0, 10**6), st.integers(0, 1)).map(
    lambda s: ur5.sweep_pair(s[0], s[1])[s[2]]
)
workspace_points = st.one_of(
    sweep_poses.map(lambda g: g[:3, 3].tolist()),
    st.tuples(st.floats(-0.8, 0.8), st.floats(-0.8, 0.8), st.floats(-0.1, 0.6)).map(list),
)
gripper_goals = st.one_of(
    st.none(),
    workspace_points,
    sweep_poses,
    noisy(sweep_poses),
    rigid_poses((-0.8, 0.8)),
    pose_like,
    point_like,
    with_one_extreme(workspace_points),
)
MOVE_PLACE_VALID.update(
    start=st.one_of(st.none(), sweep_poses, sweep_poses.map(lambda g: g[:3, 3])),
    target=st.one_of(st.none(), sweep_poses, sweep_poses.map(lambda g: g[:3, 3])),
    method=METHOD_ARGUMENT[0],
    max_task_steps=TASK_STEPS[0],
)
MOVE_PLACE_ODD.update(
    start=gripper_goals,
    target=gripper_goals,
    method=METHOD_ARGUMENT[1],
    max_task_steps=TASK_STEPS[1],
)


def check_move_place(result):
    assert isinstance(result, ur5.MovePlaceResult)
    n = len(result)
    assert n == result.steps
    check_array(result.t, (n,))
    check_array(result.q, (n, 6))
    check_array(result.d_so3, (n,))
    check_array(result.d_r3, (n,))
    assert result.segment.shape == (n,) and result.segment.dtype == np.int64
    assert isinstance(result.errors, dict)
    for segment in result.segments:
        assert isinstance(segment, ur5.SegmentReport)
        check_outcome(segment.outcome)
        (segment.index, segment.name, segment.steps, segment.sim_time)
        (segment.gripper_error, segment.max_vertical_deviation, segment.min_manipulability)
        repr(segment)
    assert isinstance(result.converged, bool)
    (result.failure, result.method, result.preset, result.home_rule, result.free_motion)
    assert isinstance(result.settings, dict)
    check_array(result.home, (6,))
    (result.sim_time, result.max_vertical_deviation, result.min_manipulability)
    repr(result)


@TASK_SETTINGS
@given(kwargs=one_odd(MOVE_PLACE_VALID, MOVE_PLACE_ODD), positional=st.booleans())
@seeded
def test_move_place(kwargs, positional):
    args = []
    if positional:  # start, target and method are positional-or-keyword
        for name in ("start", "target", "method"):
            if name not in kwargs:
                break
            args.append(kwargs.pop(name))
    result = call(ur5.move_place, *args, **kwargs)
    if result is not REFUSED:
        check_move_place(result)


csv_lines = st.one_of(
    st.tuples(small_floats, small_floats).map(lambda p: f"{p[0] / 10!r},{p[1] / 10!r}"),
    st.tuples(small_floats, st.floats(-0.6, -0.3), small_floats).map(
        lambda p: f"{p[0] / 5!r},{p[1]!r},{p[2] / 5 + 0.2!r}"
    ),
    st.lists(st.one_of(floats.map(repr), texts), max_size=4).map(",".join),
    st.sampled_from(["", "# comment", "nan,0", "1e999,0", " 0 , 0 ", "0,0,", ",", "\ufeff0,0"]),
)
csv_files = st.one_of(
    st.lists(csv_lines, max_size=8).map(
        lambda lines: "\n".join(lines).encode("utf-8", "surrogatepass")
    ),
    st.binary(max_size=64),
)


csv_outlines = st.lists(
    st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1)), min_size=2, max_size=6
).map(lambda points: "".join(f"{x!r},{y!r}\n" for x, y in points).encode())
csv_valid = st.builds(File, csv_outlines, st.sampled_from(["str", "path"]), st.none())
csv_paths = st.builds(File, csv_files, path_kinds, st.one_of(st.none(), names))
planar_points = float_arrays(st.sampled_from([(2, 2), (3, 2), (5, 2)]), -0.1, 0.1)
base_points = st.lists(
    st.tuples(st.floats(-0.3, 0.3), st.floats(-0.6, -0.3), st.floats(0.0, 0.4)),
    min_size=2,
    max_size=5,
).map(np.array)
TRACE_VALID, TRACE_ODD = settings_options(
    TASK_OPTIONS + ["plane", "scale", "speed", "approach_distance"],
    {"preset": PRESETS, "plane": ["xz", "yz", "xy"]},
)
TRACE_VALID["plane"] = omitted_or(st.just("xz"))  # the others are odd for the tree's placement
odd_points = st.one_of(
    float_arrays(st.sampled_from([(2, 2), (3, 2), (4, 3), (1, 2), (0, 3), (5, 3)])),
    with_one_extreme(base_points),
    noisy(base_points),
    anything,
)
TRACE_VALID.update(
    # The outline, one keyword or none: the tree, a CSV file or points.
    outline=st.one_of(
        st.just({}),
        st.just({}),
        st.just({"shape": "tree"}),
        csv_valid.map(lambda p: {"path": p}),
        planar_points.map(lambda p: {"points": p}),
        base_points.map(lambda p: {"points": p}),
    ),
    closed=omitted_or(st.booleans()),
    origin=omitted_or(
        st.tuples(st.floats(-0.05, 0.05), st.floats(-0.5, -0.4), st.floats(0.1, 0.2)).map(list)
    ),
    method=METHOD_ARGUMENT[0],
    max_task_steps=TASK_STEPS[0],
)
TRACE_ODD.update(
    outline=st.one_of(
        st.one_of(csv_paths, anything).map(lambda p: {"path": p}),
        odd_points.map(lambda p: {"points": p}),
        st.one_of(st.just("tree"), odd_words).map(lambda w: {"shape": w}),
        st.fixed_dictionaries(
            {}, optional={"path": csv_paths, "points": base_points, "shape": st.just("tree")}
        ),
    ),
    closed=st.one_of(st.booleans(), scalars),
    origin=point_like,
    method=METHOD_ARGUMENT[1],
    max_task_steps=TASK_STEPS[1],
)


reference_lines = st.one_of(
    st.tuples(st.floats(0, 10), *[small_floats] * 6).map(
        lambda v: f"{v[0]!r},{','.join(repr(x) for x in v[1:])}"
    ),
    st.tuples(st.floats(0, 10), *[small_floats] * 6).map(
        lambda v: f"{v[0]!r}, p[{', '.join(repr(x) for x in v[1:])}]"
    ),
    csv_lines,
    st.sampled_from(["0,p[", "p[]", "0,1,2,3,4,5,6]", "0,1e308,0,0,1e308,1e308,0"]),
)
reference_files = st.one_of(
    st.builds(
        File,
        st.lists(reference_lines, max_size=8).map(
            lambda lines: "\n".join(lines).encode("utf-8", "surrogatepass")
        ),
        path_kinds,
        st.one_of(st.none(), names),
    ),
    csv_paths,
    anything,
)


@SETTINGS
@given(path=reference_files)
@seeded
def test_trajectory_read_csv(scratch, path):
    if isinstance(path, File):
        path = path.path(scratch / "in", "reference.csv")
    result = call(ur5.Trajectory.read_csv, path)
    if result is not REFUSED:
        assert isinstance(result, ur5.Trajectory)
        n = len(result.times)
        check_array(result.times, (n,))
        check_array(result.poses, (n, 4, 4))
        assert np.all(np.diff(result.times) > 0)


def check_trace(result):
    assert isinstance(result, ur5.TraceResult)
    n = len(result)
    assert n == result.steps
    check_array(result.t, (n,))
    check_array(result.q, (n, 6))
    check_array(result.tip, (n, 3))
    check_array(result.outline, (result.points, 3))
    assert result.segment.shape == (n,) and result.segment.dtype == np.int64
    for segment in result.segments:
        assert isinstance(segment, ur5.TraceSegment)
        check_outcome(segment.outcome)
        (segment.index, segment.name, segment.steps, segment.sim_time)
        repr(segment)
    assert isinstance(result.converged, bool)
    (result.failure, result.max_deviation, result.rms_deviation, result.max_rot_error)
    (result.method, result.preset, result.plane, result.closed, result.sim_time)
    assert isinstance(result.settings, dict)
    check_array(result.home, (6,))
    assert isinstance(result.to_dict(), dict)
    repr(result)


@TASK_SETTINGS
@given(kwargs=one_odd(TRACE_VALID, TRACE_ODD), positional=st.booleans())
@seeded
def test_trace(scratch, kwargs, positional):
    kwargs.update(kwargs.pop("outline"))
    if isinstance(kwargs.get("path"), File):
        kwargs["path"] = kwargs["path"].path(scratch / "in", "outline.csv")
    args = [kwargs.pop("path")] if positional and "path" in kwargs else []
    result = call(ur5.trace, *args, **kwargs)
    if result is not REFUSED:
        check_trace(result)


# An executor for the sweep's chunks (ur5.sweep(executor=...)).
THREAD_POOL = concurrent.futures.ThreadPoolExecutor(2)
SWEEP_VALID = {
    "n": st.integers(1, 2),
    "seed": omitted_or(st.integers(0, 2**64 - 1)),
    "methods": omitted_or(st.lists(st.sampled_from(METHODS), min_size=1, max_size=4, unique=True)),
    "preset": omitted_or(st.sampled_from(PRESETS)),
    "home": omitted_or(st.sampled_from(["average", "upright", "best"])),
    "free_motion": omitted_or(st.sampled_from(["joint-path", "direct"])),
    "max_joint_acceleration": omitted_or(SETTING_RANGES["max_joint_acceleration"]),
    "max_joint_jerk": omitted_or(SETTING_RANGES["max_joint_jerk"]),
    "threads": omitted_or(st.sampled_from([None, 1, 2])),
    "executor": omitted_or(st.sampled_from([None, THREAD_POOL])),
    "chunk_size": omitted_or(st.integers(1, 3)),
}
SWEEP_ODD = {
    # No valid n above 2: a sweep runs n tasks by each method.
    "n": st.one_of(
        st.integers(-3, 2),
        st.sampled_from([2**64, 2**70, -(2**63) - 1]),
        st.one_of(floats, texts, st.none(), st.binary(max_size=4), any_arrays).filter(
            lambda v: not index_above(v, 2)
        ),
    ),
    "seed": st.one_of(ints, scalars, any_arrays),
    "methods": st.one_of(
        st.lists(st.one_of(st.sampled_from(METHODS), texts, scalars), max_size=5),
        st.lists(st.sampled_from(METHODS), max_size=5).map(tuple),
        st.sets(st.sampled_from(METHODS), min_size=1),
        st.dictionaries(st.sampled_from(METHODS), scalars, min_size=1),
        st.lists(st.sampled_from(METHODS), min_size=1).map(lambda m: np.array(m)),
        texts,
        scalars,
        any_arrays,
    ),
    "preset": st.one_of(st.sampled_from(PRESETS), odd_words),
    "home": st.one_of(st.sampled_from(["average", "upright", "best"]), odd_words),
    "free_motion": st.one_of(st.sampled_from(["joint-path", "direct"]), odd_words),
    "max_joint_acceleration": odd_floats,
    "max_joint_jerk": odd_floats,
    "threads": st.one_of(ints, scalars, anything),
    "executor": anything,
    "chunk_size": st.one_of(ints, scalars, anything),
}


@SWEEP_SETTINGS
@given(kwargs=one_odd(SWEEP_VALID, SWEEP_ODD), args=st.lists(anything, max_size=1))
@seeded
def test_sweep(kwargs, args):
    result = call(ur5.sweep, *args, **kwargs)
    if result is REFUSED:
        return
    assert isinstance(result, ur5.SweepResult)
    summary = result.summary
    assert isinstance(summary, dict) and result.to_dict().keys() == summary.keys()
    (result.n, result.seed, result.feasible, result.infeasible, result.methods)
    assert all(isinstance(task, dict) for task in result.tasks)
    repr(result)


# ----------------------------------------------------------------------------------------------
# Files of the results: write_mcap, plot, to_csv and to_urscript


@pytest.fixture(scope="module")
def results():
    """Runs of both tasks: stopped ones (cheap to write) and a whole one by IK."""
    return {
        "move_place stopped": ur5.move_place(method="rr", max_steps=10, free_motion="direct"),
        "trace stopped": ur5.trace(method="ik", max_steps=10),
        "move_place": ur5.move_place(method="ik"),
        "move_place limited": ur5.move_place(
            method="ik", max_joint_acceleration=5.0, max_joint_jerk=50.0
        ),
    }


def _empty(directory):
    for entry in os.scandir(directory):
        if entry.is_dir(follow_symlinks=False):
            shutil.rmtree(entry.path)
        else:
            os.remove(entry.path)


@pytest.mark.parametrize("method", ["write_mcap", "plot", "to_csv", "to_urscript"])
@pytest.mark.parametrize(
    "which", ["move_place stopped", "trace stopped", "move_place", "move_place limited"]
)
@FILE_SETTINGS
@given(kind=path_kinds, name=names, odd=st.integers(0, 3), other=anything)
@seeded
def test_result_files(results, scratch, method, which, kind, name, odd, other):
    path = other if odd == 3 else path_in(scratch / "out", kind, name)
    try:
        assert call(getattr(results[which], method), path) in (None, REFUSED)
    finally:
        _empty(scratch / "out")


URSCRIPT_VALID = {
    "lookahead_time": omitted_or(st.floats(0.03, 0.2)),
    "gain": omitted_or(st.floats(100.0, 2000.0)),
}
URSCRIPT_ODD = {"lookahead_time": odd_floats, "gain": odd_floats}


@FILE_SETTINGS
@given(kwargs=one_odd(URSCRIPT_VALID, URSCRIPT_ODD))
@seeded
def test_urscript_options(results, scratch, kwargs):
    path = scratch / "out" / "run.script"
    try:
        assert call(results["move_place limited"].to_urscript, path, **kwargs) in (None, REFUSED)
    finally:
        _empty(scratch / "out")
