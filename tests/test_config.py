"""Strict configuration loading: every error names the key path, value and what is allowed."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from ride_env import ConfigError, load_config
from ride_env.config import PROVENANCES, config_dir, load_tire_catalogue


def _write(tmp_path: Path, raw: dict) -> Path:
    p = tmp_path / "v.yaml"
    p.write_text(yaml.safe_dump(raw))
    return p


@pytest.fixture()
def raw_nominal() -> dict:
    return yaml.safe_load((config_dir() / "vehicle" / "nominal.yaml").read_text())


def test_every_parameter_has_provenance_and_source(nominal):
    params = nominal.params()
    assert len(params) > 60
    for key, p in params.items():
        assert p.provenance in PROVENANCES[:4], key
        assert p.source, key
        if p.provenance in ("estimated", "calibrated"):
            assert p.range is not None and p.range[0] <= p.value <= p.range[1], key
    # exactly the parameters scripts/calibrate_nominal.py fits (round 2: points and trends);
    # the roll model's own calibration (scripts/calibrate_rollover.py,
    # tests/test_rollover.py) is counted apart
    calibrated = [k for k, p in params.items() if p.provenance == "calibrated"
                  and not k.startswith("rollover.")]
    from conftest import calibration_module

    mod = calibration_module()
    assert sorted(calibrated) == sorted(mod.CALIBRATED)
    assert set(mod.CALIBRATED_ROUND1) <= set(mod.CALIBRATED)
    for t in load_tire_catalogue().tires.values():
        assert t.k_ref_N_per_m.source and t.k_ref_N_per_m.provenance in PROVENANCES


def test_thesis_values_are_as_printed(nominal):
    assert nominal.mass.cab_kg.value == 1208.0
    assert nominal.suspension.axle1_k_N_per_m.value == 581300.0
    assert nominal.cab_mounts.rear_only_rear_c_N_s_per_m.value == 8000.0
    assert nominal.operating.speed_m_s.value == pytest.approx(60 * 0.44704)


def test_tire_law_reproduces_thesis_stiffness():
    xda = load_tire_catalogue().tires["michelin_xone_xda_445_50r22_5"]
    assert xda.stiffness_N_per_m(104.0) == pytest.approx(1194.1e3)
    # linear in pressure
    k = [xda.stiffness_N_per_m(p) for p in (60.0, 80.0, 100.0)]
    assert k[2] - k[1] == pytest.approx(k[1] - k[0])


def test_unknown_key_names_path_and_close_match(tmp_path, raw_nominal):
    raw_nominal["mass"]["cab_kgg"] = raw_nominal["mass"].pop("cab_kg")
    with pytest.raises(ConfigError, match=r"mass\.cab_kgg: unknown key.*Did you mean 'cab_kg'"):
        load_config(_write(tmp_path, raw_nominal))


@pytest.mark.parametrize("key", ["\n", " ", "a\tb", ""])
def test_unknown_unprintable_key_is_shown_quoted_on_one_line(tmp_path, raw_nominal, key):
    """A key that is blank or holds a control character is shown as its repr: the message
    stays on one line and names it (found by tests/test_properties.py's fuzzing)."""
    raw_nominal["mass"][key] = 1.0
    with pytest.raises(ConfigError) as info:
        load_config(_write(tmp_path, raw_nominal))
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(f"mass.{key!r}: unknown key")


def test_wrong_type(tmp_path, raw_nominal):
    raw_nominal["options"]["seat_suspension"] = "yes"
    with pytest.raises(ConfigError, match=r"options\.seat_suspension: expected true or false"):
        load_config(_write(tmp_path, raw_nominal))


def test_negative_mass(tmp_path, raw_nominal):
    raw_nominal["mass"]["engine_kg"]["value"] = -5.0
    with pytest.raises(ConfigError, match=r"mass\.engine_kg\.value: -5\.0 is not allowed; must "
                                          r"be > 0"):
        load_config(_write(tmp_path, raw_nominal))


def test_zero_speed_and_bad_option_and_bad_road(nominal):
    with pytest.raises(ConfigError, match=r"operating\.speed_m_s\.value: 0\.0 is not allowed"):
        load_config("nominal", {"operating.speed_m_s": 0.0})
    with pytest.raises(ConfigError, match=r"options\.cab_suspension: 'ful' is not allowed; "
                                          r"allowed: none, front, rear, full\. Did you mean "
                                          r"'full'"):
        load_config("nominal", {"options.cab_suspension": "ful"})
    with pytest.raises(ConfigError, match=r"operating\.road: 'smooth_higway'.*Did you mean "
                                          r"'smooth_highway'"):
        load_config("nominal", {"operating.road": "smooth_higway"})


def test_bad_provenance_unit_and_missing_source(tmp_path, raw_nominal):
    raw_nominal["mass"]["cab_kg"]["provenance"] = "guessed"
    with pytest.raises(ConfigError, match=r"mass\.cab_kg\.provenance: 'guessed' is not allowed"):
        load_config(_write(tmp_path, raw_nominal))
    raw_nominal["mass"]["cab_kg"]["provenance"] = "thesis"
    raw_nominal["mass"]["cab_kg"]["unit"] = "lb"
    with pytest.raises(ConfigError, match=r"mass\.cab_kg\.unit: 'lb' is not allowed; this "
                                          r"parameter is in 'kg'"):
        load_config(_write(tmp_path, raw_nominal))
    raw_nominal["mass"]["cab_kg"]["unit"] = "kg"
    raw_nominal["mass"]["axle1_kg"]["source"] = ""
    raw_nominal["mass"]["axle1_kg"]["provenance"] = "estimated"
    with pytest.raises(ConfigError, match=r"mass\.axle1_kg\.source: an estimated parameter "
                                          r"must name its source"):
        load_config(_write(tmp_path, raw_nominal))


def test_geometry_cross_checks(nominal):
    with pytest.raises(ConfigError, match=r"geometry\.b_a2_m: .* must lie behind"):
        nominal.with_values({"geometry.b_a2_m": 1.0})


def test_unknown_config_name_and_override_key():
    with pytest.raises(ConfigError, match=r"config 'nominl' not found.*Did you mean 'nominal'"):
        load_config("nominl")
    with pytest.raises(ConfigError, match=r"suspension\.axle1_k: unknown key 'axle1_k'.*Did "
                                          r"you mean 'axle1_k_N_per_m'"):
        load_config("nominal", {"suspension.axle1_k": 5e5})


def test_override_marks_user_provenance(nominal):
    c = nominal.replace({"suspension.axle1_k_N_per_m": 5e5})
    assert c.suspension.axle1_k_N_per_m.value == 5e5
    assert c.suspension.axle1_k_N_per_m.provenance == "user"
    fast = nominal.with_values({"suspension.axle1_k_N_per_m": 5e5})
    assert fast == c.replace({}) or fast.suspension.axle1_k_N_per_m.value == 5e5


def test_derived_config_file(tmp_path):
    p = tmp_path / "d.yaml"
    p.write_text("base: nominal\nname: soft\noverrides:\n  suspension.axle1_k_N_per_m: 4.0e5\n")
    c = load_config(p)
    assert c.name == "soft" and c.suspension.axle1_k_N_per_m.value == 4.0e5
    p.write_text("base: nominal\nname: x\nextra: 1\n")
    with pytest.raises(ConfigError, match="extra: unknown key in a derived config"):
        load_config(p)


def test_configs_ship_in_the_wheel(built_wheel):
    """Build the wheel and find every shipped config (and the package data) inside it."""
    import zipfile

    root = Path(__file__).parents[1]
    wheel = built_wheel
    zf = zipfile.ZipFile(wheel)
    names = set(zf.namelist())
    for cfg in [*(root / "configs").rglob("*.yaml"), *(root / "configs").rglob("*.yml")]:
        assert f"ride_env/_configs/{cfg.relative_to(root / 'configs').as_posix()}" in names
    assert "ride_env/data/iso2631_table3.csv" in names and "ride_env/py.typed" in names
    # every module of both packages; the agents/ folder as ride_env_agents, no top-level
    # "agents" package (openai-agents installs one)
    for folder, pkg in (("ride_env", "ride_env"), ("agents", "ride_env_agents")):
        for py in (root / folder).rglob("*.py"):
            assert f"{pkg}/{py.relative_to(root / folder).as_posix()}" in names, py
    assert not any(n.startswith("agents/") for n in names)
    for shipped in (root / "agents").glob("policies*/**/*"):  # sensors/<Task>/ included
        if shipped.is_file():
            assert f"ride_env_agents/{shipped.relative_to(root / 'agents').as_posix()}" in names
    # the ceilings: held-out (oracle/) and validation (oracle/validation/), every file of
    # every subfolder (a folder is no wheel entry: only files are checked)
    cached = [f for f in (root / "agents" / "oracle").rglob("*") if f.is_file()]
    assert any(f.parent.name == "validation" for f in cached), "no validation ceiling"
    for f in cached:
        assert f"ride_env_agents/{f.relative_to(root / 'agents').as_posix()}" in names, f
    entry = next(n for n in names if n.endswith("entry_points.txt"))
    assert "ride_env_agents.commands.train:register" in zf.read(entry).decode()


def test_reconstruction_doc_is_in_sync_with_the_config():
    import subprocess
    import sys

    root = Path(__file__).parents[1]
    r = subprocess.run([sys.executable, str(root / "scripts" / "render_parameter_table.py"),
                        "--check"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
