"""Scene validation: every bad value is refused with the key, the value and the allowed range."""
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from simcore.scene import SceneError, load_scene, scene_schema, shortest_contact_time


def test_defaults_are_the_papers():
    sc = load_scene({})
    assert (sc.geometry.R_i, sc.geometry.R_s, sc.geometry.R_o) == (0.0147, 0.085, 0.110)
    assert sc.geometry.wedge_angle == pytest.approx(math.pi / 2)
    assert sc.shear.omega_o == pytest.approx(2 * math.pi * 0.01)
    assert (sc.material.k_n, sc.material.gamma_n, sc.material.k_t, sc.material.gamma_t) == (100.0, 2e-3, 12.0, 5e-4)
    assert sc.numerics.dt == 5e-6
    # dt = 5e-6 s is t_c/46 of two 0.5 mm particles (shared/PHYSICS.md: 2.30e-4 s)
    assert shortest_contact_time(sc) == pytest.approx(2.27e-4, rel=0.02)


@pytest.mark.parametrize("data,key", [
    ({"material": {"mu": -0.1}}, "material.mu"),
    ({"material": {"radius_min": -1e-3}}, "material.radius_min"),
    ({"geometry": {"R_i": 0.09}}, "R_i"),
    ({"geometry": {"R_s": 0.2}}, "R_s"),
    ({"geometry": {"wedge_angle_deg": 70.0}}, "wedge_angle_deg"),
    ({"numerics": {"dt": 0.0}}, "numerics.dt"),
    ({"numerics": {"dt": 1.0e-4}}, "numerics.dt"),
    ({"filling": {"fill_height": 3.0}}, "fill_height"),
    ({"material": {"mu": "0.4"}}, "material.mu"),
    ({"materail": {"mu": 0.4}}, "materail"),
    ({"material": {"k": 100.0}}, "'k' was unexpected"),
    ({"geometry": {"wedge_angle_deg": 10.0}}, "too narrow"),
])
def test_bad_values_are_refused_naming_the_key(data, key):
    with pytest.raises(SceneError) as err:
        load_scene(data)
    msg = str(err.value)
    assert key in msg
    assert "allowed" in msg


def test_unstable_time_step_message_names_dt_tc_and_ratio():
    with pytest.raises(SceneError) as err:
        load_scene({"numerics": {"dt": 5.0e-5}})
    msg = str(err.value)
    assert "t_c,min" in msg and "dt/t_c,min = 0.22" in msg
    # an explicit override allows it
    assert load_scene({"numerics": {"dt": 5.0e-5, "allow_unstable_dt": True}}).numerics.dt == 5e-5


def test_vanishing_parameters_switch_effects_off():
    sc = load_scene({"material": {"mu": 0.0}, "shear": {"f_o": 0.0}})
    assert not sc.effects.friction and not sc.effects.rotation and not sc.effects.rotating_walls
    assert load_scene({}).effects.friction


def test_scene_hash_is_stable_and_changes_with_values():
    assert load_scene({}).hash == load_scene({}).hash
    assert load_scene({}).hash != load_scene({"material": {"mu": 0.3}}).hash


def _numeric_fields():
    schema = scene_schema()
    out = []
    for section, sub in schema["properties"].items():
        for key, spec in sub.get("properties", {}).items():
            if spec.get("type") in ("number", "integer") or spec.get("type") == ["integer", "null"]:
                out.append((section, key, spec))
    return out


FIELDS = _numeric_fields()


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(FIELDS), st.floats(min_value=1e-3, max_value=1e6, allow_nan=False), st.booleans())
def test_any_value_outside_its_schema_range_is_refused(field, excess, below):
    section, key, spec = field
    if below:
        bound = spec.get("minimum", spec.get("exclusiveMinimum"))
        if bound is None:
            return
        value = bound - excess if "minimum" in spec else bound - excess * 0  # exclusive: the bound itself
    else:
        bound = spec.get("maximum")
        if bound is None:
            return
        value = bound + excess
    if spec.get("type") != "number":
        value = int(math.floor(value)) if below else int(math.ceil(value))
        if below and "minimum" in spec and value >= spec["minimum"]:
            value = spec["minimum"] - 1
    with pytest.raises(SceneError) as err:
        load_scene({section: {key: value}})
    assert f"{section}.{key}" in str(err.value) or key in str(err.value)


# ---------------------------------------------------------------- the shear run's interval rule

def test_intervals_that_are_not_whole_steps_are_refused_naming_field_value_and_allowed():
    with pytest.raises(SceneError) as err:
        load_scene({"shear": {"energy_interval": 0.0100001}})  # dt = 5e-6 s: 2000.02 steps
    msg = str(err.value)
    assert "shear.energy_interval = 0.0100001 s must be a whole multiple of numerics.dt = 5e-06 s" in msg
    assert "2000.02 steps" in msg and "allowed" in msg and "0.01 s or 0.010005 s" in msg
    with pytest.raises(SceneError, match="shear.snapshot_interval = 0.1 s"):
        load_scene({"numerics": {"dt": 3.0e-6}})
    with pytest.raises(SceneError, match="shear.energy_interval = 1e-06 s"):  # shorter than one step
        load_scene({"shear": {"energy_interval": 1.0e-6}})


def test_shear_steps_give_the_runs_step_counts_and_round_the_checkpoint_to_snapshots():
    from simcore.scene import ShearSteps, shear_steps, steps_for

    sc = load_scene({"shear": {"duration": 0.1, "snapshot_interval": 0.005, "energy_interval": 0.001,
                               "checkpoint_interval": 0.013}, "numerics": {"dt": 1.0e-5}})
    assert shear_steps(sc) == ShearSteps(total=10000, snapshot=500, energy=100, checkpoint=1000)
    # a checkpoint interval shorter than one snapshot interval: every snapshot
    assert shear_steps(sc.replace(shear={"checkpoint_interval": 0.001})).checkpoint == 500
    assert steps_for(0.3, 0.1) == 3 and steps_for(0.36, 0.1) == 4  # nearest, not floor (0.3 / 0.1 < 3)


def test_a_probe_scene_may_have_unfitted_intervals_but_cannot_be_sheared(tmp_path):
    from simcore.scene import interval_errors, shear_steps
    from simcore.shear import run_shear

    probe = load_scene({"numerics": {"dt": 3.0e-6}}, unfitted_intervals=True)
    assert probe.unfitted_intervals and len(interval_errors(probe)) == 2
    # how it was loaded is not what it computes: not in the JSON, the hash or ==
    fitted = load_scene({"numerics": {"dt": 3.0e-6}, "shear": {"snapshot_interval": 0.099999,
                                                               "energy_interval": 0.009999}})
    assert "unfitted" not in probe.to_json() and not fitted.unfitted_intervals
    assert probe.replace(shear={"snapshot_interval": 0.099999, "energy_interval": 0.009999}) == fitted
    assert probe.replace(material={"mu": 0.3}).unfitted_intervals  # replace keeps the permission
    with pytest.raises(SceneError, match="unfitted_intervals=True"):
        shear_steps(probe)
    # run_shear refuses it before it reads the packing or writes anything
    with pytest.raises(SceneError, match="shear.snapshot_interval = 0.1 s must be a whole multiple"):
        run_shear(probe, tmp_path / "no_packing.nc", tmp_path / "out.nc", log=lambda *_: None)
    assert list(tmp_path.iterdir()) == []
    # a fitted scene loaded strictly is refused when a replace unfits it
    with pytest.raises(SceneError, match="energy_interval"):
        fitted.replace(numerics={"dt": 4.0e-6})


def test_the_wedge_rule_names_the_skin_and_the_smallest_inner_radius():
    from simcore.scene import smallest_inner_radius

    r_min = smallest_inner_radius(15.0, 1.5e-3, 0.3)  # numerics.skin 0.3, a_max 1.5 mm
    assert r_min == pytest.approx(2 * 1.5e-3 * 1.3 / math.sin(math.radians(7.5)))
    geometry = {"wedge_angle_deg": 15.0, "R_s": 0.085, "R_o": 0.110}
    settle = {"skin": 0.3}  # the settling list is held to the same rule: here no wider than the shearing one
    load_scene({"geometry": {**geometry, "R_i": 1.001 * r_min}, "preparation": settle})
    with pytest.raises(SceneError) as err:
        load_scene({"geometry": {**geometry, "R_i": 0.999 * r_min}, "preparation": settle})
    msg = str(err.value)
    assert "too narrow" in msg and "numerics.skin = 0.3" in msg and f"R_i >= {r_min:.4g} m" in msg


def test_the_wedge_rule_holds_for_the_settling_skin_too():
    from simcore.scene import smallest_inner_radius

    geometry = {"wedge_angle_deg": 15.0, "R_s": 0.085, "R_o": 0.110}
    r_settle = smallest_inner_radius(15.0, 1.5e-3, 1.0)  # the default preparation.skin, 1 a_max
    load_scene({"geometry": {**geometry, "R_i": 1.001 * r_settle}})
    with pytest.raises(SceneError) as err:  # wide enough for the shearing skin 0.3, not for the settling 1.0
        load_scene({"geometry": {**geometry, "R_i": 0.999 * r_settle}})
    assert "preparation.skin = 1" in str(err.value) and "preparation.skin <=" in str(err.value)
    load_scene({"geometry": {**geometry, "R_i": 0.999 * r_settle}, "preparation": {"skin": 0.9}})


def test_a_settling_step_past_its_stability_margin_is_refused_naming_the_limit():
    """The settling step is checked against the step at which its damped contacts grow (simcore.stability),
    not against the collision's accuracy: 2 x 2e-5 s with 10x damping is 85 % of that step."""
    from simcore.stability import settling_step_limit

    ok = load_scene({"numerics": {"dt": 2.0e-5}, "preparation": {"dt_factor": 1.0}})
    assert settling_step_limit(ok) == pytest.approx(4.69e-5, rel=0.01)
    with pytest.raises(SceneError, match=r"preparation.dt_factor \* numerics.dt = 4e-05 s is too large for settling"):
        load_scene({"numerics": {"dt": 2.0e-5}, "preparation": {"dt_factor": 2.0}})
    load_scene({"numerics": {"dt": 2.0e-5}, "preparation": {"dt_factor": 2.0, "damping_factor": 4.0}})  # less damped
