"""Scene, ensemble and group names, the grid with its seeds, targets and code hashes (ringshear_workflow)."""
import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

import ringshear_workflow as rw
from conftest import ROOT, load_yaml


def test_zero_and_float_noise_have_one_spelling():
    assert rw.format_number(0) == rw.format_number(0.0) == "0"
    assert rw.format_number(0.1 + 0.2) == "0.3"
    assert rw.format_number(1.0) == rw.format_number(1) == "1"
    assert rw.scene_name(0.037, 0.4, 2) == "H0.037_mu0.4_s2"
    assert rw.ensemble_name(0.03, 0) == "H0.03_mu0"
    assert rw.ensemble_of("H0.03_mu0_s12") == "H0.03_mu0"
    assert rw.mu_group(0.40) == "mu0.4"


@pytest.mark.parametrize("bad", [-0.1, "1e-3", True, None, 0.1234567])
def test_format_number_refuses(bad):
    with pytest.raises(rw.ConfigError):
        rw.format_number(bad)


decimal = st.integers(min_value=0, max_value=10**7).map(lambda i: i / 10**6)


@given(decimal, decimal, st.integers(min_value=0, max_value=2**32 - 1))
def test_names_match_wildcards_and_round_trip(h, mu, seed):
    name = rw.scene_name(h, mu, seed)
    m = re.fullmatch(rf"H({rw.NUMBER_RE})_mu({rw.NUMBER_RE})_s([0-9]+)", name)
    assert m and re.fullmatch(rw.SCENE_RE, name) and not re.fullmatch(rw.ENSEMBLE_RE, name)
    assert float(m.group(1)) == pytest.approx(h, abs=1e-12)
    assert float(m.group(2)) == pytest.approx(mu, abs=1e-12)
    assert int(m.group(3)) == seed
    ens = rw.ensemble_of(name)
    assert ens == rw.ensemble_name(h, mu) and re.fullmatch(rw.ENSEMBLE_RE, ens) and not re.fullmatch(rw.SCENE_RE, ens)
    assert re.fullmatch(rw.GROUP_RE, rw.mu_group(mu))


@pytest.mark.parametrize("bad", [-1, 1.5, True, "2"])
def test_scene_name_refuses_bad_seeds(bad):
    with pytest.raises(rw.ConfigError, match="seed"):
        rw.scene_name(0.01, 0.4, bad)


@given(st.lists(decimal, min_size=1, max_size=6, unique=True))
def test_distinct_values_give_distinct_names(values):
    assert len({rw.format_number(v) for v in values}) == len(values)


def test_grid_groups_and_targets():
    cfg = rw.validate_config(load_yaml(ROOT / "config" / "smoke.yaml"), ROOT / "workflow/schemas/config.schema.yaml",
                             check_scenes=False)
    names = rw.scene_names(cfg)
    blocks = rw.grid_blocks(cfg)
    assert len(names) == sum(len(b["fill_height"]) * len(b["mu"]) * len(b.get("seeds", [1])) for b in blocks)
    ensembles = rw.ensembles(cfg)
    assert sorted(n for members in ensembles.values() for n in members) == sorted(names)
    assert all(rw.ensemble_of(n) == e for e, members in ensembles.items() for n in members)
    assert max(len(m) for m in ensembles.values()) == 2  # the smoke runs a second seed at one (H, mu)
    groups = rw.groups(cfg)
    assert sorted(e for g in groups.values() for e in g) == sorted(ensembles)
    for g, members in groups.items():
        hs = rw.group_fill_heights(cfg, g)
        assert hs == sorted(hs) and all(e.endswith("_" + g) for e in members)
    cfg["run_until"] = "shear"
    assert all(t.endswith(("packing.nc", "shear.nc")) for t in rw.targets(cfg))
    cfg["run_until"] = "report"
    full = rw.targets(cfg)
    assert "reports/report.md" in full
    assert len(full) == 4 * len(names) + len(ensembles) + len(groups) + len(rw.FIGURES) + 2


def test_seeds_default_to_one_and_blocks_unite():
    one = {"grid": {"fill_height": [0.01, 0.02], "mu": [0.0, 0.4]}}
    assert list(rw.grid(one)) == ["H0.01_mu0_s1", "H0.02_mu0_s1", "H0.01_mu0.4_s1", "H0.02_mu0.4_s1"]
    two = {"grid": [{"fill_height": [0.02], "mu": [0.4], "seeds": [3, 2]},
                    {"fill_height": [0.01, 0.02], "mu": [0.4], "seeds": [2]}]}
    assert rw.grid(two) == {"H0.01_mu0.4_s2": (0.01, 0.4, 2), "H0.02_mu0.4_s2": (0.02, 0.4, 2),
                            "H0.02_mu0.4_s3": (0.02, 0.4, 3)}
    assert rw.ensembles(two) == {"H0.01_mu0.4": ["H0.01_mu0.4_s2"], "H0.02_mu0.4": ["H0.02_mu0.4_s2", "H0.02_mu0.4_s3"]}
    assert rw.seeds_of(two, "H0.02_mu0.4") == [2, 3] and rw.first_scene(two, "H0.02_mu0.4") == "H0.02_mu0.4_s2"


def test_duplicate_names_refused():
    with pytest.raises(rw.ConfigError, match="both give the name"):
        rw.grid({"grid": {"fill_height": [0.01, 0.0100000000001], "mu": [0.4]}})


def test_source_hash_depends_on_contents_only(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "a.py").write_text("x = 1\n")
    (pkg / "s.yaml").write_text("k: 1\n")
    h0 = rw.source_hash(tmp_path, "pkg")
    (pkg / "a.py").touch()
    (pkg / "__pycache__").mkdir()
    (pkg / "__pycache__" / "a.cpython-311.pyc").write_bytes(b"junk")
    assert rw.source_hash(tmp_path, "pkg") == h0
    (pkg / "s.yaml").write_text("k: 2\n")
    assert rw.source_hash(tmp_path, "pkg") != h0
    assert rw.source_hash(tmp_path, "missing") == rw.source_hash(tmp_path, "missing2")
    assert rw.source_hash(tmp_path, "pkg", "pkg/a.py") == rw.source_hash(tmp_path, "pkg")
    assert rw.source_hash(tmp_path, "pkg/a.py") != rw.source_hash(tmp_path, "pkg")


def test_source_hash_ignores_docstrings_and_comments_but_not_code(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    module = pkg / "law.py"
    module.write_text('"""A law."""\n\n\ndef f(x):\n    """Twice x."""\n    return 2 * x  # doubled\n')
    (pkg / "s.yaml").write_text("k: 1  # one\n")
    h0 = rw.source_hash(tmp_path, "pkg")
    module.write_text('"""A law, reworded."""\ndef f(x):\n    # no docstring now\n    return 2 * x\n')
    (pkg / "s.yaml").write_text("# header\nk: 1\n")
    assert rw.source_hash(tmp_path, "pkg") == h0
    for edit in ("def f(x):\n    return 3 * x\n", "def f(y):\n    return 2 * y\n",
                 "def f(x):\n    return 2 * x\nNAME = 'doc'\n"):
        module.write_text(edit)
        assert rw.source_hash(tmp_path, "pkg") != h0, edit
    module.write_text("def f(x):\n    return 2 * x\n")
    (pkg / "s.yaml").write_text("k: 2\n")
    assert rw.source_hash(tmp_path, "pkg") != h0
    module.write_text("def f(x:\n")  # does not parse: hashed raw, still a change
    assert rw.source_hash(tmp_path, "pkg") != h0


def test_code_digest_cache_serves_unchanged_files_and_cannot_go_stale(tmp_path):
    """The digests are kept by the hash of a file's bytes: an edit is always seen, a broken cache only costs time."""
    import json

    from ringshear_workflow import code

    pkg = tmp_path / "simcore"
    pkg.mkdir()
    (pkg / "a.py").write_text("from simcore import b\nX = 1\n")
    (pkg / "b.py").write_text("Y = 2\n")
    h0 = rw.source_hash(tmp_path, "simcore")
    assert rw.module_closure(tmp_path, "simcore.a") == ["simcore/a.py", "simcore/b.py"]
    cache = tmp_path / code.DIGEST_CACHE
    entries = json.loads(cache.read_text())["entries"]
    assert len(entries) == 2 and all(e["digest"] for e in entries.values())
    code._Digests._by_root.clear()  # a new process: reads the cache file
    assert rw.source_hash(tmp_path, "simcore") == h0
    (pkg / "b.py").write_text("Y = 3\n")
    assert rw.source_hash(tmp_path, "simcore") != h0
    cache.write_text("{not json")
    code._Digests._by_root.clear()
    (pkg / "b.py").write_text("Y = 2\n")
    assert rw.source_hash(tmp_path, "simcore") == h0


def test_deep_merge_keeps_siblings():
    assert rw.deep_merge({"a": {"x": 1, "y": 2}, "b": [1]}, {"a": {"y": 3}, "b": [2]}) == {"a": {"x": 1, "y": 3},
                                                                                         "b": [2]}


def test_rule_code_is_the_import_closure_of_the_module_it_calls():
    fields = rw.module_closure(ROOT, "analysis.fields")
    assert {"analysis/fields.py", "analysis/cg.py", "analysis/continuum.py", "simcore/ncio.py"} <= set(fields)
    assert "analysis/study/__init__.py" not in fields and "analysis/figures.py" not in fields
    shear = rw.module_closure(ROOT, "simcore.shear")
    assert {"simcore/kernels/forces.py", "simcore/kernels/integration.py", "simcore/kernels/measurement.py",
            "simcore/contact.py", "simcore/scene.schema.yaml"} <= set(shear)
    assert "simcore/cli.py" not in shear and not any(f.startswith("analysis/") for f in shear)


def test_a_corrupt_input_is_removed_so_that_its_stage_reruns(tmp_path):
    """A truncated NetCDF input fails the job with the file named, and is removed (its producer reruns)."""
    import pytest

    from simcore.ncio import NetCDFSchemaError, check_file

    bad = tmp_path / "shear.nc"
    bad.write_bytes(b"CDF\x01 truncated")
    log = tmp_path / "job.log"
    with pytest.raises(RuntimeError) as err:
        with rw.job_log(log):
            check_file(bad, "shear")
    assert str(bad) in str(err.value) and "run snakemake again" in str(err.value)
    assert not bad.exists()
    assert "removed the corrupt input" in log.read_text()
    # a missing file is only reported, nothing is removed
    keep = tmp_path / "other.nc"
    keep.write_text("x")
    with pytest.raises(NetCDFSchemaError, match="file not found"):
        with rw.job_log(log):
            check_file(tmp_path / "missing.nc", "shear")
    assert keep.exists()
