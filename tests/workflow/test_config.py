"""Config validation: a typo, a YAML string number or a value out of range is an error naming the key."""
import copy

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ringshear_workflow as rw
from conftest import ROOT, SCHEMA, job_counts, load_yaml, snakemake

SMOKE = load_yaml(ROOT / "config" / "smoke.yaml")
CONFIG_SCHEMA = load_yaml(SCHEMA)


def invalid(mutate):
    cfg = copy.deepcopy(SMOKE)
    mutate(cfg)
    with pytest.raises(rw.ConfigError) as info:
        rw.validate_config(cfg, SCHEMA)
    return str(info.value)


def test_unknown_key_is_named():
    msg = invalid(lambda c: c.update(anaylsis={}))
    assert "anaylsis" in msg and "known keys" in msg
    msg = invalid(lambda c: c["analysis"].update(t_stop=1.0))
    assert "t_stop" in msg


def test_yaml_1e_minus_3_string_is_caught():
    cfg = yaml.safe_load("grid: {fill_height: [1e-3], mu: [0.4]}")
    assert cfg["grid"]["fill_height"] == ["1e-3"]  # the YAML pitfall itself
    with pytest.raises(rw.ConfigError, match=r"grid\.fill_height\.0 = '1e-3'.*1\.0e-3"):
        rw.validate_config(cfg, SCHEMA)


def test_negative_mu_is_named():
    msg = invalid(lambda c: c["grid"][0].update(mu=[-0.1]))
    assert "grid.0.mu.0 = -0.1" in msg and ">= 0" in msg


def test_seeds_are_checked_and_reserved():
    msg = invalid(lambda c: c["grid"][1].update(seeds=[-2]))
    assert "grid.1.seeds.0 = -2" in msg and ">= 0" in msg
    assert "'seed' was unexpected" in invalid(lambda c: c["grid"][0].update(seed=[1]))  # a typo of seeds
    msg = invalid(lambda c: c["scene_defaults"].update(filling={"seed": 5}))
    assert "filling.seed = 5" in msg and "set by grid:" in msg


def test_overrides_address_an_ensemble_or_one_seed():
    cfg = copy.deepcopy(SMOKE)
    cfg["scene_overrides"] = {"H0.008_mu0.4": {"shear": {"f_o": 0.5}}, "H0.008_mu0.4_s2": {"shear": {"f_o": 0.25}}}
    cfg = rw.validate_config(cfg, SCHEMA)
    f_o = {n: rw.full_scene(cfg, n).shear.f_o for n in rw.scene_names(cfg)}
    assert f_o["H0.008_mu0.4_s1"] == 0.5 and f_o["H0.008_mu0.4_s2"] == 0.25  # the seed's own override last
    assert f_o["H0.005_mu0.4_s1"] == SMOKE["scene_defaults"]["shear"]["f_o"]
    assert rw.full_scene(cfg, "H0.008_mu0.4_s2").filling.seed == 2
    assert "H0.008_mu0.4_s7" in invalid(lambda c: c.update(scene_overrides={"H0.008_mu0.4_s7": {}}))


def test_module_entry_validates_config_files(tmp_path, capsys):
    from ringshear_workflow.__main__ import main

    (tmp_path / "empty.yaml").write_text("")
    (tmp_path / "nogrid.yaml").write_text("scene_defaults: {}\nrun_until: report\n")
    (tmp_path / "scene.yaml").write_text("geometry: {R_i: 0.03}\n")
    for name, expected in (("empty.yaml", "empty; expected a workflow config"), ("nogrid.yaml", "'grid' is a required"),
                           ("scene.yaml", "a scene, not a workflow config")):
        assert main(["validate", str(tmp_path / name)]) == 1
        assert expected in capsys.readouterr().err
    assert main(["validate", str(ROOT / "config" / "smoke.yaml")]) == 0
    assert "valid workflow config: 5 scenes in 4 ensembles" in capsys.readouterr().out


def test_method_enum():
    assert "analysis.method = 'lucy'" in invalid(lambda c: c["analysis"].update(method="lucy"))


def test_stress_integration_reaches_the_field_settings_and_is_checked():
    cfg = rw.validate_config(copy.deepcopy(SMOKE), SCHEMA, check_scenes=False)
    assert rw.field_settings(cfg)["stress_integration"] == "point"  # the paper's eq. (4)
    cfg = copy.deepcopy(SMOKE)
    cfg["analysis"].update(stress_integration="line", line_points=6)
    cfg = rw.validate_config(cfg, SCHEMA, check_scenes=False)
    from analysis.fields import FieldSettings

    fs = FieldSettings(**rw.field_settings(cfg))
    assert (fs.stress_integration, fs.line_points) == ("line", 6)
    msg = invalid(lambda c: c["analysis"].update(stress_integration="branch"))
    assert "analysis.stress_integration" in msg and "point" in msg and "line" in msg
    msg = invalid(lambda c: c["analysis"].update(line_points=0))
    assert "analysis.line_points = 0" in msg


def test_an_interval_that_is_not_a_whole_number_of_steps_is_refused_before_any_job():
    def mutate(c):
        c.setdefault("scene_defaults", {}).setdefault("shear", {})["snapshot_interval"] = 0.0123457
    msg = invalid(mutate)
    assert "shear.snapshot_interval" in msg and "0.0123457" in msg and "numerics.dt" in msg
    assert "config scene H" in msg


def test_scene_defaults_checked_by_simcore_schema():
    msg = invalid(lambda c: c["scene_defaults"]["shear"].update(f_0=0.1))
    assert "scene_defaults" in msg and "f_0" in msg
    msg = invalid(lambda c: c["scene_defaults"].setdefault("material", {}).update(density="2e3"))
    assert "material.density" in msg


@pytest.mark.parametrize("key,value", [("filling", {"fill_height": 0.01}), ("material", {"mu": 0.2}),
                                       ("numerics", {"threads": 4})])
def test_reserved_keys_refused(key, value):
    msg = invalid(lambda c: c["scene_defaults"].update({key: value}))
    assert f"{key}.{next(iter(value))}" in msg and "not set here" in msg


def test_override_of_unknown_scene():
    assert "H0.9_mu0.4" in invalid(lambda c: c.update(scene_overrides={"H0.9_mu0.4": {"shear": {"f_o": 0.5}}}))


def test_override_bad_name_pattern():
    assert "scene_overrides" in invalid(lambda c: c.update(scene_overrides={"H0.005_mu0.40.": {}}))
    assert "scene_overrides" in invalid(lambda c: c.update(scene_overrides={"H0.005_mu0.4_s": {}}))


def test_cross_scene_checks():
    assert "t_end" in invalid(lambda c: c["analysis"].update(t_end=5.0))
    assert "t_start < t_end" in invalid(lambda c: c["analysis"].update(t_start=0.15, t_end=0.1))
    msg = invalid(lambda c: c["scene_defaults"]["numerics"].update(dt=1.0e-3))
    assert "numerics.dt" in msg


# --- property test: any one leaf of a valid config broken against its schema is named


def _leaves(schema, path=()):
    """(path, leaf schema) of the number/string/integer leaves of the config schema."""
    for key, sub in schema.get("properties", {}).items():
        if sub.get("type") == "object" and "properties" in sub:
            yield from _leaves(sub, path + (key,))
        elif sub.get("type") in ("number", "integer", "string"):
            yield path + (key,), sub
        elif sub.get("type") == "array":
            yield path + (key, 0), sub["items"]


def _present(cfg, path):
    """Whether every parent of the leaf exists in cfg (optional sections such as accuracy_cost may be absent)."""
    node = cfg
    for part in path[:-1]:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            node = node[part]
        else:
            return False
    return True


LEAVES = [leaf for leaf in _leaves(CONFIG_SCHEMA) if _present(SMOKE, leaf[0])]


def _bad_values(leaf):
    """Strategies of values that the leaf schema refuses."""
    opts = [st.sampled_from(["1e-3", "x", None, [1], {"a": 1}])] if leaf["type"] != "string" else \
        [st.sampled_from([1, 2.5, None, [1]])]
    if "minimum" in leaf:
        opts.append(st.floats(max_value=leaf["minimum"], exclude_max=True, allow_nan=False, allow_infinity=False,
                              min_value=-1e6))
    if "exclusiveMinimum" in leaf:
        opts.append(st.floats(max_value=leaf["exclusiveMinimum"], allow_nan=False, min_value=-1e6))
    if "maximum" in leaf:
        opts.append(st.floats(min_value=leaf["maximum"], exclude_min=True, allow_nan=False, allow_infinity=False,
                              max_value=1e9))
    if "enum" in leaf:
        opts.append(st.text(min_size=1, max_size=8).filter(lambda s: s not in leaf["enum"]))
    if leaf["type"] == "integer":
        opts.append(st.just(1.5))
    return st.one_of(opts)


@st.composite
def broken_config(draw):
    path, leaf = draw(st.sampled_from(LEAVES))
    value = draw(_bad_values(leaf))
    cfg = copy.deepcopy(SMOKE)
    node = cfg
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value
    return ".".join(map(str, path)), cfg


@settings(max_examples=150, suppress_health_check=[HealthCheck.too_slow], deadline=None)
@given(broken_config())
def test_any_broken_leaf_is_named(case):
    dotted, cfg = case
    with pytest.raises(rw.ConfigError) as info:
        rw.validate_config(cfg, SCHEMA, check_scenes=False)
    assert f"config: {dotted} = " in str(info.value)


def test_snakemake_refuses_invalid_config(project):
    cfg = copy.deepcopy(SMOKE)
    cfg["grid"][0]["mu"] = [-1.0]
    (project / "config" / "bad.yaml").write_text(yaml.safe_dump(cfg))
    proc = snakemake(project, "-n", "--configfile", "config/bad.yaml", "--replace-workflow-config", check=False)
    assert proc.returncode != 0
    assert "grid.0.mu.0 = -1.0" in proc.stdout + proc.stderr
    assert job_counts(proc) == {}


def test_snakemake_config_strings_are_caught(project):
    proc = snakemake(project, "-n", "--config", "grid={'fill_height': [0.01], 'mu': [0.4]}", check=False)
    assert proc.returncode != 0
    assert "grid.fill_height.0 = '0.01'" in proc.stdout + proc.stderr
