"""The environment the workflow gives its jobs: the project on PYTHONPATH, numba's cache, the engine's threads."""
import os

import ringshear_workflow as rw


def test_jobs_get_the_engines_thread_environment_and_the_project(monkeypatch, tmp_path):
    monkeypatch.delenv("OMP_WAIT_POLICY", raising=False)
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("PYTHONPATH", "")
    rw.set_job_environment(tmp_path)
    assert os.environ["OMP_WAIT_POLICY"] == "passive"
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path.resolve() / ".numba_cache")
    assert os.environ["PYTHONPATH"].split(os.pathsep)[:2] == [str(tmp_path.resolve()),
                                                              str(tmp_path.resolve() / "workflow" / "lib")]
