"""The analysis settings have one home: their schema gives every default, range and choice."""
import math
import re
from pathlib import Path

import pytest

from analysis import bands, cg, fields, scaling
from analysis.settings import FIELD_SETTING_KEYS, analysis_schema, compare_defaults, compare_schema, defaults

ROOT = Path(__file__).resolve().parents[2]


def test_field_settings_defaults_are_the_schemas():
    st = fields.FieldSettings()
    assert {key: getattr(st, key) for key in FIELD_SETTING_KEYS} == {key: defaults()[key] for key in FIELD_SETTING_KEYS}
    assert set(FIELD_SETTING_KEYS) == set(analysis_schema()["properties"]) - {"bands", "scaling", "convergence"}


def test_fit_defaults_are_the_schemas():
    assert (bands.FLAT_THRESHOLD, bands.SIGMA_FLOOR) == (defaults("bands")["flat_threshold"],
                                                         defaults("bands")["sigma_floor"])
    assert scaling.MAX_H_OVER_R_S == defaults("scaling")["max_H_over_R_s"]


def test_the_schemas_choices_are_the_codes():
    props = analysis_schema()["properties"]
    assert tuple(props["method"]["enum"]) == cg.KERNELS
    assert tuple(props["weighting"]["enum"]) == cg.WEIGHTINGS
    assert tuple(props["stress_integration"]["enum"]) == fields.STRESS_INTEGRATIONS


@pytest.mark.parametrize("bad, says", [({"dr": -1.0}, "dr = -1.0"), ({"kernel_width": 2.0}, "kernel_width = 2.0"),
                                       ({"line_points": 0}, "line_points = 0"), ({"dz": math.nan}, "dz = nan"),
                                       ({"method": "lucy"}, "one of ['bins', 'gauss']")])
def test_field_settings_refuse_what_the_schema_refuses(bad, says):
    with pytest.raises(ValueError, match=re.escape(says)):
        fields.FieldSettings(**bad)


def test_the_workflow_configs_analysis_section_is_this_schema():
    import ringshear_workflow as rw

    assert rw.load_schema()["properties"]["analysis"] == analysis_schema()
    assert rw.validate_config({"grid": {"fill_height": [0.01], "mu": [0.0]}}, check_scenes=False)["analysis"] == \
        defaults()


def test_config_readme_states_the_schemas_defaults():
    """config/README.md's table of the analysis keys gives each key's default as the schema does."""
    readme = (ROOT / "config" / "README.md").read_text()
    rows = re.findall(r"^\| `analysis\.([A-Za-z_.]+)` \| [^|]+ \| `?([^|`]+)`? \|", readme, re.M)
    assert len(rows) == 13
    for key, text in rows:
        *section, name = key.split(".")
        want = defaults(*section)[name]
        assert (text.strip() == want) if isinstance(want, str) else float(text) == pytest.approx(want), key


def test_the_study_compare_defaults_are_its_schemas():
    from analysis.study.compare import DEFAULTS

    assert DEFAULTS == compare_defaults() and set(DEFAULTS) == set(compare_schema()["properties"])
    readme = (ROOT / "config" / "README.md").read_text()
    stated = {}
    row = r"^\| (`accuracy_cost\.compare\.[^|]+) \|.*\(default ([0-9.]+)\) \|$"
    for keys, default in re.findall(row, readme, re.M):
        for key in re.findall(r"`(?:accuracy_cost\.compare)?\.(\w+)`", keys):
            stated[key] = float(default)
    assert stated == pytest.approx(DEFAULTS)


def test_a_removed_key_is_refused_with_its_reason():
    import ringshear_workflow as rw

    cfg = {"grid": {"fill_height": [0.01], "mu": [0.0]},
           "accuracy_cost": {"reference": {"fill_height": 0.01, "mu": 0.4, "dt_fraction": 10},
                             "compare": {"gamma_dot_fraction": 0.5}}}
    with pytest.raises(rw.ConfigError, match="accuracy_cost.compare.gamma_dot_fraction = 0.5: removed"):
        rw.validate_config(cfg, check_scenes=False)
