"""Sweeps: the cache (hit, miss, corrupted, interrupted), executors (in-process, pool, Dask), studies."""

import argparse
import json
import math
import os
import time

import pytest

import fem3d
from fem3d.options import MeshOptions
from comparison import paper, studies, sweep
from comparison.scene import Scene, parse_scene, scene_to_dict, scene_to_toml
from comparison.studies import STUDIES, study_points
from comparison.cli.common import add_sweep_arguments
from comparison.sweep import (SweepPoint, executor_for, point_key, point_to_dict, run_sweep,
                              scene_from_dict, solve_point)
from platetheory.errors import ParameterError
from platetheory.models import bilayer

TINY = MeshOptions(elements_per_side=2, elements_per_layer=1)
CALLS = []


def tiny_point(i, study="test", **kwargs):
    """A distinct cheap scene per ``i`` (alpha varies), on a 2-element mesh."""
    plate = bilayer(1e7, 0.5 + 0.05 * i, 0.6, 7e-4)
    return SweepPoint(study, {"i": i}, Scene(plate, mesh=TINY), **kwargs)


def fake_solver(point_dict):
    """Cheap stand-in for solve_point: records the call, answers with the point's index."""
    CALLS.append(point_dict["params"]["i"])
    return {**{k: point_dict[k] for k in ("study", "params", "scene", "options")},
            "fem": {"kappa_1": float(point_dict["params"]["i"]), "pid": os.getpid()}, "error": None}


def interrupting_solver(point_dict):
    """As fake_solver, but Ctrl-C arrives while the third point (i = 2) is being solved."""
    if point_dict["params"]["i"] == 2:
        raise KeyboardInterrupt
    return fake_solver(point_dict)


def slow_first_solver(point_dict):
    """As fake_solver, with the first points finishing last (to scramble completion order)."""
    time.sleep(0.05 * (4 - point_dict["params"]["i"]))
    return fake_solver(point_dict)


def hanging_solver(point_dict):
    """As fake_solver, but the point i = 1 takes a minute (a long FEM solve)."""
    if point_dict["params"]["i"] == 1:
        time.sleep(60)
    return fake_solver(point_dict)


def thread_counting_solver(point_dict):
    """As fake_solver, reporting the most threads any BLAS of the worker would use."""
    import threadpoolctl
    return {**fake_solver(point_dict), "blas_threads": max(i["num_threads"] for i in threadpoolctl.threadpool_info())}


@pytest.fixture(autouse=True)
def _reset_calls():
    CALLS.clear()


def entries(cache_dir):
    return sorted(os.listdir(cache_dir))


# ---------------------------------------------------------------- cache
def test_miss_then_hit_does_no_work(tmp_path):
    points = [tiny_point(i) for i in range(4)]
    first = run_sweep(points, tmp_path, jobs=1, solver=fake_solver, progress=False)
    assert CALLS == [0, 1, 2, 3]
    assert entries(tmp_path) == sorted(f"{point_key(p)}.json" for p in points)
    CALLS.clear()
    second = run_sweep(points, tmp_path, jobs=1, solver=fake_solver, progress=False)
    assert CALLS == []
    assert second == first
    assert [r["fem"]["kappa_1"] for r in second] == [0.0, 1.0, 2.0, 3.0]


def test_partial_cache_solves_only_new_points(tmp_path):
    run_sweep([tiny_point(0), tiny_point(1)], tmp_path, jobs=1, solver=fake_solver, progress=False)
    CALLS.clear()
    results = run_sweep([tiny_point(i) for i in range(3)], tmp_path, jobs=1, solver=fake_solver, progress=False)
    assert CALLS == [2]
    assert [r["params"]["i"] for r in results] == [0, 1, 2]


@pytest.mark.parametrize("corrupt", ["garbage", "truncated", "wrong_key", "old_version", "not_a_result"])
def test_corrupted_entry_is_recomputed_and_rewritten(tmp_path, corrupt):
    points = [tiny_point(0), tiny_point(1)]
    run_sweep(points, tmp_path, jobs=1, solver=fake_solver, progress=False)
    path = tmp_path / f"{point_key(points[0])}.json"
    good = json.loads(path.read_text())
    other = json.loads((tmp_path / f"{point_key(points[1])}.json").read_text())
    bad = {"garbage": "{not json at all",
           "truncated": path.read_text()[:40],
           "wrong_key": json.dumps(other),
           "old_version": json.dumps({**good, "cache_version": sweep.CACHE_VERSION - 1}),
           "not_a_result": json.dumps([1, 2, 3])}[corrupt]
    path.write_text(bad)
    CALLS.clear()
    with pytest.warns(RuntimeWarning, match="solving it again"):
        results = run_sweep(points, tmp_path, jobs=1, solver=fake_solver, progress=False)
    assert CALLS == [0]
    assert results[0]["fem"]["kappa_1"] == 0.0
    assert json.loads(path.read_text())["key"] == point_key(points[0])


def test_interrupted_run_keeps_finished_points_and_no_partial_file(tmp_path):
    points = [tiny_point(i) for i in range(5)]
    with pytest.raises(KeyboardInterrupt):
        run_sweep(points, tmp_path, jobs=1, solver=interrupting_solver, progress=False)
    assert CALLS == [0, 1]
    assert entries(tmp_path) == sorted(f"{point_key(p)}.json" for p in points[:2])
    CALLS.clear()
    results = run_sweep(points, tmp_path, jobs=1, solver=fake_solver, progress=False)
    assert CALLS == [2, 3, 4]
    assert [r["params"]["i"] for r in results] == list(range(5))


def test_interrupted_pool_run_keeps_finished_points(tmp_path):
    points = [tiny_point(i) for i in range(2)] + [tiny_point(2)]
    with pytest.raises(KeyboardInterrupt):
        run_sweep(points, tmp_path, jobs=2, solver=interrupting_solver, progress=False)
    names = entries(tmp_path)
    assert all(name.endswith(".json") for name in names)
    assert f"{point_key(points[2])}.json" not in names


def test_ctrl_c_in_the_parent_stops_busy_workers_at_once(tmp_path, monkeypatch):
    """Ctrl-C reaches the parent only (workers ignore it); the parent kills the busy workers, not waits for them."""
    def interrupted(cache_dir, key, result):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep, "_write_entry", interrupted)
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        run_sweep([tiny_point(0), tiny_point(1)], tmp_path, jobs=2, solver=hanging_solver, progress=False)
    assert time.perf_counter() - start < 30
    assert entries(tmp_path) == []


def test_interrupt_while_writing_leaves_nothing(tmp_path, monkeypatch):
    def interrupted_replace(src, dst):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep.os, "replace", interrupted_replace)
    with pytest.raises(KeyboardInterrupt):
        run_sweep([tiny_point(0)], tmp_path, jobs=1, solver=fake_solver, progress=False)
    assert entries(tmp_path) == []


def test_equal_solves_in_different_studies_are_solved_once(tmp_path):
    a = tiny_point(0, study="first")
    b = SweepPoint("second", {"label": "same scene"}, a.scene)
    results = run_sweep([a, b], tmp_path, jobs=1, solver=fake_solver, progress=False)
    assert CALLS == [0]
    assert [(r["study"], r["params"]) for r in results] == [("first", {"i": 0}), ("second", {"label": "same scene"})]
    assert results[0]["fem"] == results[1]["fem"]


def test_point_key_covers_what_is_solved():
    p = tiny_point(0)
    assert len(point_key(p)) == 64 and point_key(p) == point_key(tiny_point(0))
    assert point_key(tiny_point(0, study="other")) == point_key(p)
    assert point_key(tiny_point(0, imperfection=0.02)) != point_key(p)
    assert point_key(tiny_point(0, symmetry="full")) != point_key(p)
    assert point_key(tiny_point(1)) != point_key(p)
    # The solver's default mesh spelled out or left implicit is the same solve.
    plate = p.scene.plate
    implicit = SweepPoint("s", {}, Scene(plate))
    explicit = SweepPoint("s", {}, Scene(plate, mesh=MeshOptions(12, 1, "hex2")))
    assert point_key(implicit) == point_key(explicit)


def test_point_key_depends_on_cache_version(monkeypatch):
    before = point_key(tiny_point(0))
    monkeypatch.setattr(sweep, "CACHE_VERSION", sweep.CACHE_VERSION + 1)
    assert point_key(tiny_point(0)) != before


# ---------------------------------------------------------------- the real worker
def test_solve_point_on_a_tiny_mesh():
    p = tiny_point(4)
    result = solve_point(point_to_dict(p))
    assert result["error"] is None
    assert result["study"] == "test" and result["params"] == {"i": 4}
    assert result["options"]["imperfection"] == 0.0 and result["options"]["symmetry"] == "auto"
    fem = result["fem"]
    assert fem["symmetry"] == "quarter" and fem["element"] == "hex2"
    assert math.isfinite(fem["kappa_1"]) and fem["kappa_1"] != 0.0
    assert {"points", "volume_ratio", "shape"} <= fem["surface"].keys()
    assert scene_from_dict(result["scene"]) == p.scene
    json.dumps(result, allow_nan=False)


def test_convergence_error_is_captured_and_cached(tmp_path, monkeypatch):
    calls = []

    def failing(plate, bath, mesh, **options):
        calls.append(options)
        raise fem3d.ConvergenceError("Newton stalled", 7, [1.0, 0.5, 0.4])

    monkeypatch.setattr(fem3d, "solve_steady_state", failing)
    points = [tiny_point(0, imperfection=0.02)]
    (result,) = run_sweep(points, tmp_path, jobs=1, progress=False)
    assert calls == [{"imperfection": 0.02, **sweep.SOLVER_OPTIONS}]
    assert result["fem"] is None
    assert result["error"]["type"] == "ConvergenceError"
    assert result["error"]["iterations"] == 7 and result["error"]["residual_history"] == [1.0, 0.5, 0.4]
    assert "Newton stalled" in result["error"]["message"]
    assert run_sweep(points, tmp_path, jobs=1, progress=False) == [result]
    assert len(calls) == 1


def test_every_solver_error_is_recorded_per_point(tmp_path, monkeypatch):
    from fem3d.stability import StabilityError

    real = fem3d.solve_steady_state

    def stability_fails_for_the_first(plate, bath, mesh, **options):
        if plate.layers[1].shear_modulus == 0.5e7:
            raise StabilityError("shift-invert Lanczos did not converge")
        return real(plate, bath, mesh, **options)

    monkeypatch.setattr(fem3d, "solve_steady_state", stability_fails_for_the_first)
    failed, solved = run_sweep([tiny_point(0), tiny_point(1)], tmp_path, jobs=1, progress=False)
    assert failed["fem"] is None and failed["error"]["type"] == "StabilityError"
    assert failed["error"]["iterations"] is None and "Lanczos" in failed["error"]["message"]
    assert solved["error"] is None and solved["fem"]["kappa_1"] < 0   # the sweep went on


def test_scene_from_dict_round_trip_with_fibres():
    plate = bilayer(1e5, 0.7, 0.6, 7e-4, 6e-3, 1e-2, top_fibres=(0, 1, 0), fibre_stiffness=10.0)
    scene = Scene(plate, mesh=MeshOptions(6, 2, "hexs2"))
    assert scene_from_dict(scene_to_dict(scene)) == scene


# ---------------------------------------------------------------- executors
def test_process_pool_preserves_order(tmp_path):
    points = [tiny_point(i) for i in range(5)]
    results = run_sweep(points, tmp_path, jobs=2, solver=slow_first_solver, progress=False)
    assert [r["params"]["i"] for r in results] == list(range(5))
    assert [r["fem"]["kappa_1"] for r in results] == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert os.getpid() not in {r["fem"]["pid"] for r in results}
    assert len(entries(tmp_path)) == 5
    assert CALLS == []  # the calls happened in the workers


def test_given_executor_is_used_and_left_running(tmp_path):
    with executor_for(jobs=2) as executor:
        first = run_sweep([tiny_point(0)], tmp_path, executor=executor, solver=fake_solver, progress=False)
        second = run_sweep([tiny_point(1)], tmp_path, executor=executor, solver=fake_solver, progress=False)
    assert first[0]["fem"]["pid"] != os.getpid() and second[0]["params"] == {"i": 1}


def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed", reason='Dask is an optional extra: pip install "gelsheets[cluster]"')
    points = [tiny_point(0), tiny_point(1)]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        executor = executor_for(cluster.scheduler_address)
        try:
            results = run_sweep(points, tmp_path, executor=executor, progress=False)
        finally:
            executor.shutdown()
            del executor  # closes the client, before the cluster goes
    assert [r["params"] for r in results] == [{"i": 0}, {"i": 1}]
    assert all(r["error"] is None and math.isfinite(r["fem"]["gaussian_curvature"]) for r in results)
    assert results[0]["fem"]["kappa_1"] != results[1]["fem"]["kappa_1"]
    assert len(entries(tmp_path)) == 2


def test_executor_for_errors(monkeypatch):
    with pytest.raises(ParameterError) as err:
        executor_for("localhost:8786")
    assert err.value.name == "scheduler"
    with pytest.raises(ParameterError) as err:
        executor_for(jobs=0)
    assert err.value.name == "jobs"
    monkeypatch.setitem(__import__("sys").modules, "distributed", None)  # as if not installed
    with pytest.raises(ParameterError) as err:
        executor_for("tcp://127.0.0.1:8786")
    assert err.value.name == "scheduler" and 'pip install "gelsheets[cluster]"' in err.value.valid


def test_unreachable_scheduler(monkeypatch):
    pytest.importorskip("distributed", reason='Dask is an optional extra: pip install "gelsheets[cluster]"')
    monkeypatch.setattr(sweep, "_CONNECT_TIMEOUT", "0.5s")
    with pytest.raises(ParameterError) as err:
        executor_for("tcp://127.0.0.1:1")
    assert err.value.name == "scheduler"


# ---------------------------------------------------------------- errors and progress
def test_unwritable_cache_dir_fails_before_any_solve(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    with pytest.raises(ParameterError) as err:
        run_sweep([tiny_point(0)], blocker / "cache", jobs=1, solver=fake_solver, progress=False)
    assert err.value.name == "cache_dir"
    with pytest.raises(ParameterError):
        run_sweep([tiny_point(0)], blocker, jobs=1, solver=fake_solver, progress=False)
    assert CALLS == []


def test_bad_arguments(tmp_path):
    with pytest.raises(ParameterError, match="jobs"):
        run_sweep([tiny_point(0)], tmp_path, jobs=-1, solver=fake_solver)
    with pytest.raises(ParameterError, match=r"points\[1\]"):
        run_sweep([tiny_point(0), "fig1"], tmp_path, jobs=1, solver=fake_solver)
    with pytest.raises(ParameterError, match="imperfection"):
        tiny_point(0, imperfection=2.0)
    with pytest.raises(ParameterError, match="symmetry"):
        tiny_point(0, symmetry="quarter")
    assert CALLS == []


def test_progress_line(tmp_path, capsys):
    run_sweep([tiny_point(0)], tmp_path, jobs=1, solver=fake_solver, progress=True)
    run_sweep([tiny_point(0), tiny_point(1)], tmp_path, jobs=1, solver=fake_solver, progress=True)
    err = capsys.readouterr().err
    assert "\r" in err and "1/1 points (0 cached)" in err and "2/2 points (1 cached)" in err and "ETA" in err
    run_sweep([tiny_point(0)], tmp_path, jobs=1, solver=fake_solver, progress=False)
    assert capsys.readouterr().err == ""


def test_add_sweep_arguments():
    args = add_sweep_arguments(argparse.ArgumentParser()).parse_args(
        ["--jobs", "3", "--scheduler", "tcp://h:8786", "--cache-dir", "c"])
    assert (args.jobs, args.scheduler, args.cache_dir) == (3, "tcp://h:8786", "c")


# ---------------------------------------------------------------- studies
@pytest.mark.parametrize("quick", [True, False])
def test_studies_are_valid_scenes(quick):
    for name in STUDIES:
        points = study_points(name, quick=quick)
        assert points and all(p.study == name for p in points)
        labels = [json.dumps(p.params, sort_keys=True) + repr(p.imperfection) for p in points]
        assert len(set(labels)) == len(labels)
        for p in points:
            assert parse_scene(scene_to_toml(p.scene)) == p.scene
            n = p.scene.mesh.elements_per_side
            if quick:
                assert n in (studies.QUICK_ELEMENTS, studies.NARROW_ELEMENTS[True]) or name == "figB6"


def test_quick_studies_are_small():
    counts = {name: len(study_points(name, quick=True)) for name in STUDIES}
    assert sum(counts.values()) <= 60  # measured: the quick report stays well under 3 minutes on 2 cores
    assert len({p.params["alpha"] for p in study_points("fig1", quick=True)}) in (3, 4)


def test_fig1_parameters():
    points = study_points("fig1")
    alphas = sorted({p.params["alpha"] for p in points})
    assert alphas[0] == 0.3 and alphas[-1] == 1.0 and len(alphas) >= 8
    assert {p.params["bottom_modulus"] for p in points} == {1e5, 1e7}
    for p in points:
        bottom, top = p.scene.plate.layers
        assert bottom.shear_modulus == p.params["bottom_modulus"]
        assert top.shear_modulus == pytest.approx(p.params["alpha"] * bottom.shear_modulus, rel=1e-15)
        assert top.thickness_fraction == 0.6
        assert p.scene.plate.aspect_ratio == 1.0 and p.scene.plate.slenderness == pytest.approx(0.07)


def test_fig2_parameters():
    points = study_points("fig2", quick=True)
    assert [p.params["slenderness"] for p in points][0] == 0.05
    assert max(p.params["slenderness"] for p in points) == 0.2
    for p in points:
        assert p.scene.plate.thickness == pytest.approx(p.params["slenderness"] * 1e-2, rel=1e-12)
        assert p.scene.plate.layers[1].shear_modulus == pytest.approx(7e4)


def test_fig3_parameters():
    points = study_points("fig3")
    ratios = sorted({p.params["aspect_ratio"] for p in points})
    assert ratios[0] == 0.1 and ratios[-1] == 1.0 and len(ratios) >= 8
    for p in points:
        plate = p.scene.plate
        assert plate.width == 1e-2 and plate.thickness == 7e-4
        assert plate.length == pytest.approx(p.params["aspect_ratio"] * plate.width, rel=1e-12)
        assert plate.layers[0].shear_modulus == 1e7
        assert p.imperfection == (paper.IMPERFECTION if p.params["branch"] == "seeded" else 0.0)
    for ar in ratios:
        assert sorted(p.params["branch"] for p in points if p.params["aspect_ratio"] == ar) == ["seeded", "symmetric"]
    narrow = [p for p in points if p.params["aspect_ratio"] == 0.1]
    assert {p.scene.mesh.elements_per_side for p in narrow} == {studies.NARROW_ELEMENTS[False]}
    assert {p.scene.mesh.elements_per_side for p in points if p.params["aspect_ratio"] > 0.2} == {12}  # the default


def test_fig45_fibre_directions():
    points = study_points("fig45", quick=True)
    assert {p.params["aspect_ratio"] for p in points} == {0.1, 0.6, 1.0}
    expected = {"T": (False, True), "B": (True, False), "TB": (True, True)}
    for p in points:
        bottom, top = p.scene.plate.layers
        assert (bottom.has_fibres, top.has_fibres) == expected[p.params["architecture"]]
        for layer in (bottom, top):
            if layer.has_fibres:
                assert layer.fibre_direction == (0.0, 1.0, 0.0)
                assert layer.fibre_stiffness == paper.FIBRE_STIFFNESS
        assert bottom.shear_modulus == 1e5 and p.scene.plate.slenderness == pytest.approx(0.07)


def test_figB6_ladder():
    points = study_points("figB6")
    families = {(p.scene.mesh.element, p.scene.mesh.elements_per_layer) for p in points}
    assert families == {("hex2", 1), ("hexs2", 1), ("hex2", 2)}
    ladder = sorted({p.scene.mesh.elements_per_side for p in points})
    assert ladder[0] == 2 and len(ladder) >= 8 and all(n % 2 == 0 for n in ladder)
    assert len({p.scene.plate for p in points}) == 1


def test_unknown_study():
    with pytest.raises(ParameterError) as err:
        study_points("fig9")
    assert err.value.name == "study" and "fig1" in err.value.valid


@pytest.mark.parametrize("through", ["run_sweep", "executor_for"])
def test_pool_workers_run_their_blas_on_one_thread(tmp_path, through):
    import threadpoolctl
    # the workers are forked from a parent whose BLAS would run two threads: each must run one
    with threadpoolctl.threadpool_limits(2):
        executor = executor_for(jobs=2) if through == "executor_for" else None
        try:
            results = run_sweep([tiny_point(0), tiny_point(1)], tmp_path, jobs=2, executor=executor,
                                solver=thread_counting_solver, progress=False)
        finally:
            if executor is not None:
                executor.shutdown()
    assert [r["blas_threads"] for r in results] == [1, 1]
