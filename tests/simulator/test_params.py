"""Parameter files: bundled ones load; bad values give errors that name the key path."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from simulator import ObjectSpec, ParameterError, SimulationError, load_gripper, load_params


def test_bundled_files_load() -> None:
    two = load_params("two-finger")
    assert two.joints == ("thumb", "forefinger")
    five = load_params("five-finger")
    assert five.n_joints == 15
    assert len(five.fingers) == 5
    assert five.joints[0].startswith("thumb")
    # the five-finger hand runs too (a few samples, finite)
    g = load_gripper("five-finger", obj=ObjectSpec.from_cm(1.5, 0.0, 4.75))
    s = g.reset()
    for _ in range(20):
        s = g.step(np.full(15, 0.3), np.zeros(15))
    assert all(math.isfinite(v) for v in s.phi_rad)


def test_known_facts_in_file() -> None:
    p = load_params("two-finger")
    assert p.pump.max_pressure_Pa == 6.0e5  # up to 6 bar
    assert p.joint.min_angle_rad.tolist() == [0.0, 0.0]
    assert p.joint.max_angle_rad == pytest.approx([math.pi / 2] * 2)  # joints bend 90 degrees
    assert p.fingers[0].base_xy_m[0] < 0 < p.fingers[1].base_xy_m[0]  # thumb -x, forefinger +x


def test_json_file(tmp_path, params_dict) -> None:
    f = tmp_path / "hand.json"
    f.write_text(json.dumps(params_dict))
    assert load_params(f).joints == ("thumb", "forefinger")


def _set(*path):
    """A mutation setting d[path[0]]...[path[-2]] = path[-1]."""

    def mutate(d):
        for key in path[:-2]:
            d = d[key]
        d[path[-2]] = path[-1]

    return mutate


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (
            _set("fingers", 0, "joints", 0, "link_length_m", "6.5cm"),
            "fingers[0].joints[0].link_length_m: expected a positive number, got '6.5cm'",
        ),
        (lambda d: d["pump"].pop("max_flow_m3_per_s"), "pump.max_flow_m3_per_s: missing"),
        (_set("pump", "max_flow", 1.0), "pump.max_flow: unknown key (did you mean max_flow_m3_per_s?)"),
        (_set("valves", "mode", "analog"), "valves.mode: expected one of binary, pwm"),
        (_set("joint_defaults", "inertia_kg_m2", -1.0), "joint_defaults.inertia_kg_m2: expected a positive"),
        (_set("fingers", 1, "closing_direction", 0), "fingers[1].closing_direction: expected 1 or -1"),
        (_set("contact", "mu_dynamic", 0.9), "contact.mu_dynamic: 0.9 exceeds mu_static"),
        (_set("fingers", 1, "joints", 0, "name", "thumb"), "fingers[1].joints[0].name: duplicate"),
        (_set("sample_time_s", True), "sample_time_s: expected a positive number, got True"),
    ],
)
def test_bad_values_name_the_key_path(params_dict, mutate, message) -> None:
    mutate(params_dict)
    with pytest.raises(ParameterError) as e:
        load_params(params_dict)
    assert message in str(e.value)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_parameter_is_a_simulation_error_naming_it(params_dict, bad) -> None:
    params_dict["valve_block"]["compliance_m3_per_Pa"] = bad
    with pytest.raises(SimulationError, match=r"valve_block\.compliance_m3_per_Pa: expected a finite number"):
        load_params(params_dict)


def test_non_finite_object_parameter() -> None:
    with pytest.raises(SimulationError, match=r"object\.k_F_N_per_m"):
        load_gripper("two-finger", obj=ObjectSpec(0.015, 0.0, 0.0475, k_F_N_per_m=float("nan")))


def test_bad_files(tmp_path) -> None:
    f = tmp_path / "broken.yaml"
    f.write_text("pump: [1, 2\n")
    with pytest.raises(ParameterError, match=r"broken\.yaml: not valid YAML"):
        load_params(f)
    with pytest.raises(ParameterError, match="cannot read parameter file"):
        load_params(tmp_path / "missing.yaml")
    f.write_text("- 1\n- 2\n")
    with pytest.raises(ParameterError, match="expected a mapping at the top level"):
        load_params(f)


@pytest.mark.parametrize("spelling", ["2e-06", "2.0e-6", "0.2e-5"])
def test_yaml_floats_in_every_spelling(tmp_path, params_dict, spelling: str) -> None:
    # YAML 1.1 (PyYAML) reads a float only with a dot and a signed exponent: '2e-06' (as json.dumps
    # writes it) is a string there; the loader reads YAML 1.2 floats
    import yaml

    if "." not in spelling:
        assert isinstance(yaml.safe_load(f"x: {spelling}")["x"], str)  # what plain PyYAML does
    text = json.dumps(params_dict)
    assert '"max_flow_m3_per_s": 2e-06' in text
    f = tmp_path / "hand.yaml"
    f.write_text(text.replace('"max_flow_m3_per_s": 2e-06', f'"max_flow_m3_per_s": {spelling}'))
    assert load_params(f).pump.max_flow_m3_per_s == 2.0e-6


def test_a_file_is_parsed_once_per_version(tmp_path, params_dict) -> None:
    # a sweep loads the same parameter file for every run; an edited file must be read again
    path = tmp_path / "g.json"
    path.write_text(json.dumps(params_dict))
    first = load_params(path)
    assert load_params(path) is first
    params_dict["pump"]["max_flow_m3_per_s"] = 2.5 * first.pump.max_flow_m3_per_s
    path.write_text(json.dumps(params_dict))
    edited = load_params(path)
    assert edited.pump.max_flow_m3_per_s == pytest.approx(2.5 * first.pump.max_flow_m3_per_s)


def test_the_old_support_spring_keys_are_named(params_dict) -> None:
    params_dict["support"]["stiffness_N_per_m"] = 1000.0  # the presliding spring the support no longer has
    with pytest.raises(ParameterError, match=r"support\.stiffness_N_per_m: not a parameter"):
        load_params(params_dict)
