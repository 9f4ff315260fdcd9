"""Property-based tests (issue 22): the config loader, ``--set``, the sweep specs, the env
arguments, reset options and actions give a correct result or a clear one-line error (a
``ValueError`` or ``TypeError`` with a short message on one line), never another exception,
a hang or unbounded memory. Derandomized (the same examples on every run, so CI is
stable); each property has a small example budget and a deadline.
"""

from __future__ import annotations

import copy
import math
import string

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from ride_env.config import (
    ConfigError,
    VehicleConfig,
    _load_raw,
    _parse_vehicle,
    load_config,
    load_tire_catalogue,
    parse_set_option,
    read_yaml_file,
    yaml_load,
)
from ride_env.envs.tasks import RideTask, make_task
from ride_env.studies.core import (
    MAX_POINTS,
    check_study_size,
    parse_bounds,
    parse_link,
    parse_range,
    parse_weights,
)

#: the longest error message allowed (characters): one line a person reads at a glance
MAX_MESSAGE = 400

FAST = settings(max_examples=250, deadline=2000, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
SLOW = settings(max_examples=40, deadline=5000, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def clear_error(exc: BaseException) -> None:
    """The error is a ValueError/TypeError with a short message on one line."""
    assert isinstance(exc, ValueError | TypeError), repr(exc)
    msg = str(exc)
    assert msg and "\n" not in msg and len(msg) < MAX_MESSAGE, msg
    assert "Traceback" not in msg and "dictionary update sequence" not in msg, msg


def outcome(fn, *args, **kwargs):
    """fn's result, or None after checking that its exception is a clear error."""
    try:
        return fn(*args, **kwargs)
    except (KeyboardInterrupt, SystemExit):  # pragma: no cover
        raise
    except BaseException as exc:
        clear_error(exc)
        return None


# --------------------------------------------------------------------------- values

_scalars = st.one_of(
    st.none(), st.booleans(), st.integers(min_value=-10**30, max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=30),
    st.sampled_from(["nominal", "full", "rear", "loaded", "inf", "-1e400", "1e308", "", "~",
                     "thesis", "N/m"]))
_values = st.recursive(_scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=10), inner, max_size=4)),
    max_leaves=12)

_YAML_ALPHABET = string.ascii_letters + string.digits + " :-[]{},&*!|>'\"#%@`\t\n.=~?"


@FAST
@given(st.text(alphabet=_YAML_ALPHABET, max_size=200))
def test_yaml_text_parses_or_gives_a_clear_error(text):
    outcome(yaml_load, text)


@FAST
@given(st.integers(1, 6), st.integers(1, 8), st.sampled_from(["[", "{a: ", "- "]))
def test_aliases_and_deep_nesting_are_refused(depth, fan, opener):
    # a bomb of any shape: refused before it expands
    lines = ["l0: &l0 [x]"] + [f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * fan) + "]"
                               for i in range(1, depth + 1)]
    with pytest.raises(ConfigError, match="anchors and aliases") as e:
        yaml_load("\n".join(lines))
    clear_error(e.value)
    deep = opener * 70 + "1"
    closers = {"[": "]", "{a: ": "}", "- ": ""}[opener] * 70
    assert outcome(yaml_load, deep + closers) is None


@FAST
@given(st.binary(max_size=300))
def test_any_bytes_as_a_config_file(tmp_path_factory, data):
    p = tmp_path_factory.mktemp("bytes") / "x.yaml"
    p.write_bytes(data)
    outcome(read_yaml_file, p)


_NOMINAL_RAW: dict = {}


def _nominal_raw() -> dict:
    if not _NOMINAL_RAW:
        _NOMINAL_RAW.update(_load_raw("nominal"))
    return copy.deepcopy(_NOMINAL_RAW)


def _paths(raw: dict, prefix: str = "") -> list[str]:
    out = []
    for k, v in raw.items():
        out.append(prefix + k)
        if isinstance(v, dict):
            out += _paths(v, prefix + k + ".")
    return out


_PATHS = _paths(_nominal_raw())


@FAST
@given(st.lists(st.tuples(st.sampled_from(_PATHS), _values), min_size=1, max_size=3),
       st.lists(st.tuples(st.text(max_size=12), _values), max_size=2))
@example(changes=[("name", None)], extra=[("\n", None)])  # an unknown key "\n": one line
def test_mutated_configs_load_or_give_a_clear_error(changes, extra):
    raw = _nominal_raw()
    for path, value in changes:
        node = raw
        *head, last = path.split(".")
        for part in head:  # an earlier change may have replaced a section
            node = node.get(part) if isinstance(node, dict) else None
        if isinstance(node, dict):
            node[last] = value
    for key, value in extra:
        raw[key] = value
    cfg = outcome(_parse_vehicle, raw, load_tire_catalogue())
    assert cfg is None or isinstance(cfg, VehicleConfig)


@SLOW
@given(st.one_of(_values, st.text(alphabet=_YAML_ALPHABET, max_size=40)),
       st.dictionaries(st.text(max_size=20), _values, max_size=2))
def test_derived_config_files_load_or_give_a_clear_error(tmp_path_factory, base, overrides):
    import yaml

    p = tmp_path_factory.mktemp("derived") / "d.yaml"
    try:
        text = yaml.safe_dump({"base": base, "overrides": overrides})
    except (yaml.YAMLError, ValueError):
        return
    p.write_text(text)
    outcome(load_config, p)


# --------------------------------------------------------------------------- --set

_NOMINAL = load_config()
_NUMERIC_KEYS = [k for k in VehicleConfig.params(_NOMINAL) if "." in k]


@FAST
@given(st.text(max_size=60))
def test_any_set_text_parses_or_gives_a_clear_error(text):
    outcome(parse_set_option, text)


@FAST
@given(st.sampled_from([*_NUMERIC_KEYS, "options.cab_suspension", "operating.road",
                        "tires.steer.pressure_psi", "frames.n_modes", "mass", "nope.x"]),
       st.one_of(st.text(alphabet=_YAML_ALPHABET, max_size=30),
                 st.floats().map(repr), st.integers(-10**400, 10**400).map(str)))
def test_set_values_apply_or_give_a_clear_error(key, text):
    kv = outcome(parse_set_option, f"{key}={text}")
    if kv is None:
        return
    cfg = outcome(_NOMINAL.replace, {kv[0]: kv[1]})
    if cfg is not None and key in _NUMERIC_KEYS:
        v = cfg.get(key)
        assert isinstance(v, float) and math.isfinite(v)


# --------------------------------------------------------------------------- sweep specs

_SPEC_ALPHABET = string.digits + "=:,.-+eE*%log" + "abcxyz_"


@FAST
@given(st.text(alphabet=_SPEC_ALPHABET, max_size=40))
def test_sweep_and_optimize_specs_parse_or_give_a_clear_error(text):
    r = outcome(parse_range, text)
    if r is not None and isinstance(r[1], np.ndarray):
        assert 2 <= r[1].size <= 10_000 and np.isfinite(r[1]).all()
    b = outcome(parse_bounds, text)
    if b is not None:
        assert b[1] < b[2]
    outcome(parse_link, text)
    w = outcome(parse_weights, text)
    if w is not None:
        assert abs(sum(w) - 1.0) < 1e-9 and min(w) >= 0


@FAST
@given(st.integers(0, 10**12), st.sampled_from(["thesis_bands", "exact"]),
       st.integers(10, 20_000))
def test_study_sizes_are_bounded(n, method, n_exact):
    outcome(check_study_size, "--x", n, method, n_exact)
    if n <= 1000 and method == "thesis_bands":
        check_study_size("--x", n, method, n_exact)  # small studies always pass
    if n > MAX_POINTS:
        with pytest.raises(ValueError, match="--x"):
            check_study_size("--x", n, method, n_exact)


@SLOW
@given(st.integers(2, 4), st.floats(5.0, 40.0), st.floats(0.1, 20.0))
def test_small_sweeps_give_finite_results(n, lo, width):
    from ride_env.studies import sweep

    res = outcome(sweep, _NOMINAL, x=f"frames.tractor_beaming_hz={lo}:{lo + width}:{n}",
                  progress=False)
    if res is not None:
        assert res.J.shape == (1, n) and np.isfinite(res.J).all()


# --------------------------------------------------------------------------- env arguments

_FIELDS = ["config", "dampers", "overrides", "control_hz", "physics_hz", "episode_s",
           "warmup_s", "roads", "speed_range_m_s", "loads", "reward_reference_m_s2",
           "reward_weights", "stroke_penalty_weight", "stroke_penalty_start", "sensor_noise",
           "full_state", "observation_version", "preview_s", "preview_step_s",
           "preview_noise_m", "events", "target_metric", "exact_road", "nonsense"]
_env_values = st.one_of(
    _values, st.sampled_from(["seat", "engine", ("engine",), ("seat", "seat"), ("seat",),
                              ["cab_front", "cab_rear"], 1e9, -1e9, 1e-9, 0, 10**20,
                              ("iso_c",), ("loaded", "x"), (1.0, 2.0), (1e6, 2e6),
                              {"options.cab_suspension": "full"}, [("mass.cab_kg", 1e99)],
                              ["a"], "abc"]))


@FAST
@given(st.dictionaries(st.sampled_from(_FIELDS), _env_values, min_size=1, max_size=3),
       st.sampled_from(["SeatDamper", "AllDampers", "Nope", 5, None]))
def test_env_arguments_make_a_task_or_give_a_clear_error(changes, task):
    t = outcome(make_task, task, **changes)
    if t is not None:
        assert isinstance(t, RideTask)
        assert 1 <= t.episode_steps <= 3600 * t.control_hz
        assert all(d.element in ("seat", "cab_front", "cab_rear", "fifth_wheel")
                   for d in t.dampers)


@SLOW
@given(st.dictionaries(st.sampled_from(["episode_s", "dampers", "overrides", "config",
                                        "speed_range_m_s", "roads"]), _env_values,
                       min_size=1, max_size=2))
def test_env_construction_works_or_gives_a_clear_error(changes):
    from ride_env.envs import RideEnv

    changes.setdefault("episode_s", 0.05)
    env = outcome(RideEnv, "SeatDamper", **changes)
    if env is not None:
        obs, _ = env.reset(seed=0)
        assert np.isfinite(obs).all()


@pytest.fixture(scope="module")
def env():
    from ride_env.envs import RideEnv

    e = RideEnv("AllDampers", episode_s=0.05)
    e.reset(seed=0)
    return e


_option_values = st.one_of(_values, st.floats(-1e9, 1e9), st.sampled_from(
    ["iso_c", "smooth_highway", "loaded", "unloaded", 20.0, 0.1, 100.0, 100.1, 1e6, True]))


@FAST
@given(st.one_of(st.dictionaries(st.sampled_from(["road", "speed_m_s", "trailer_load",
                                                  "reset_mask", "x"]),
                                 _option_values, max_size=3),
                 _values))
def test_reset_options_work_or_give_a_clear_error(env, options):
    r = outcome(env.reset, seed=1, options=options)
    if r is not None:
        obs, _info = r
        assert np.isfinite(obs).all()
        assert 0.1 <= env.core.scenario[0]["speed_m_s"] <= 100.0


_actions = st.one_of(
    st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), max_size=6),
    st.lists(st.lists(st.floats(-2, 2), min_size=4, max_size=4), max_size=3),
    _scalars, st.sampled_from([np.zeros(4, np.float32), np.full(4, 1e30), np.ones((1, 4)),
                               np.zeros(4, np.int64), np.array(["a"] * 4), np.zeros((2, 2))]))


@FAST
@given(_actions)
def test_actions_step_or_give_a_clear_error(env, action):
    r = outcome(env.step, action)
    if r is not None:
        obs, rew, term, trunc, _info = r
        assert np.isfinite(obs).all() and np.isfinite(rew)
        if term or trunc:
            env.reset(seed=0)
