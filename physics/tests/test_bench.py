"""The physics suite's plans and its report: what each table runs, independent of the outcomes."""

import dataclasses
import math

import pytest

from physics import bench, report, trial, world


def test_belt_speed_follows_pauses_and_the_profile():
    p = trial.TrialParams(speed_m_min=6.0, pauses=((1.0, 0.5),))
    assert world.belt_speed_m_s(p, 0.9) == pytest.approx(0.1)
    assert world.belt_speed_m_s(p, 1.2) == 0.0
    assert world.belt_speed_m_s(p, 1.5) == pytest.approx(0.1)
    q = trial.TrialParams(speed_profile=((0.0, 3.0), (1.0, 3.0), (1.5, 9.0)))
    assert world.belt_speed_m_s(q, 0.5) == pytest.approx(0.05)
    assert world.belt_speed_m_s(q, 1.25) == pytest.approx(0.1)
    assert world.belt_speed_m_s(q, 9.0) == pytest.approx(0.15)


def test_plans_have_their_counts_and_shared_objects():
    ours = ("ours",)
    sweep = bench.plan("conveyor-sweep", 30, 1, ours)
    assert len(sweep) == 30 * (len(bench.SWEEP_SPEEDS_M_MIN) + len(bench.SWEEP_SMALL_SPEEDS_M_MIN))
    assert all(0.1 <= p.mass_kg <= 0.5 and abs(p.lateral_offset_m) <= 0.1 for _, p in sweep)
    # The grasp yaw is drawn over the cube's distinct grasps, independently of the belt's direction.
    yaws = [p.object_yaw_rad for _, p in sweep]
    assert all(abs(y) <= math.pi / 4 for y in yaws) and min(yaws) < -0.5 and max(yaws) > 0.5
    t3 = bench.plan("table3", 20, 1, ours)
    assert len(t3) == 3 * 4 * 20
    # The rates of one speed see the same objects (seed, mass), with latency = one period.
    first = [p for c, p in t3 if c["speed_m_min"] == 5.0 and p.seed == t3[80][1].seed]
    assert len(first) == 4 and len({p.mass_kg for p in first}) == 1
    assert all(math.isclose(p.latency_s, 1.0 / p.perception_hz) for _, p in t3)
    t1 = bench.plan("table1", 30, 1, ours)
    assert [sum(c["condition"] == r[0] for c, _ in t1) for r in bench.TABLE1_ROWS] == [30] * 5
    pert = [p for c, p in t1 if c["condition"] == "task1 perturbations"]
    assert sum(bool(p.pauses) for p in pert) == 10 and sum(p.start_offset_m != 0 for p in pert) == 10
    # The turned third: the paper's yaw on top of the drawn placement yaw (within ±45 deg).
    for k, p in enumerate(pert[2::3]):
        assert abs(p.object_yaw_rad - math.radians(bench.TABLE1_YAWS_DEG[k % 5])) <= math.pi / 4
    vel = [p for c, p in t1 if c["condition"] == "task1 velocities"]
    assert sum(bool(p.speed_profile) for p in vel) == 10
    t2 = bench.plan("table2", 5, 1, ours)
    assert len(t2) == 5 * (len(bench.TABLE2_SPEEDS_M_MIN) + 1)  # the linear rows and the curve
    assert all(p.latency_s == 0.0 and p.position_noise_m == 0.0 and p.exact_sensing for _, p in t2)
    assert sum(p.task == "curve" for _, p in t2) == 5
    mo = bench.plan("motions", 6, 1, ours)
    assert [sum(c["condition"] == r[0] for c, _ in mo) for r in bench.MOTION_ROWS] == [6] * len(bench.MOTION_ROWS)
    for c, p in mo:
        kind = c["condition"].split()[0]
        assert bool(p.pauses) == (kind in ("belt", "slide")) and (p.nudge is not None) == (kind == "nudge")
        assert (p.belt_friction is not None) == (kind == "slide")
        assert all(0.5 <= t0 <= 4.0 and 0.3 <= dur <= 2.5 for t0, dur in p.pauses)
    ob = bench.plan("obstacle", 3, 1, ours)
    assert all(p.obstacle_perceived and p.obstacle_window_s == (0.3, 2.5) for _, p in ob)
    # The defaults are the sensor models (Table 2 alone has perfect sensing, as the paper's comparison).
    assert not any(p.exact_sensing for _, p in sweep + t1 + t3 + ob + mo)
    seeds = [p.seed for _, p in sweep + t1 + t3 + t2 + ob]
    assert len(set(p.seed for _, p in sweep)) == len(sweep) and len(set(p.seed for _, p in t1)) == len(t1)
    assert len(seeds) == len(sweep) + len(t1) + len(t3) + len(t2) + len(ob)


def test_every_method_runs_the_same_trials_with_its_law():
    items = bench.plan("table2", 2, 1)
    assert [c["method"] for c, _ in items[:4]] == ["ours", "pij", "vs", "pick"]
    for k in range(0, len(items), 4):
        group = [p for _, p in items[k : k + 4]]
        assert [p.config[:2] for p in group] == [
            (("law", 0), ("pick_enabled", 0)), (("law", 1), ("pick_enabled", 0)),
            (("law", 2), ("pick_enabled", 0)), (("law", 0), ("pick_enabled", 1))]
        assert all(dataclasses.replace(p, config=()) == dataclasses.replace(group[0], config=()) for p in group)


def fake_results(items, causes):
    results = []
    for (cell, p), cause in zip(items, causes):
        r = trial.TrialResult(
            success=not cause, cause=cause, detail="approach: force 30 N" if cause == "reflex" else "",
            time_s=3.0, grasp_event_s=2.0 if not cause else math.nan, lift_start_s=math.nan,
            closure_width_m=math.nan, pre_closure_contact=cause == "reflex", peak_force_approach_n=30.0,
            peak_force_closure_n=5.0, peak_force_lift_n=2.0, peak_force_raw_n=40.0, peak_tau_fraction=0.5,
            limit_violations=0, rejected_targets=0, effort_rad=1.0, reach_s=1.5 if not cause else math.nan, law=0,
            obstacle_clearance_m=math.nan,
            wall_s=0.1, params=dataclasses.asdict(p),
        )
        results.append(dataclasses.asdict(r))
    return results


def test_the_report_counts_every_cause(tmp_path):
    items = bench.plan("ci", 1, 1)
    results = fake_results(items, ["", "reflex", "deadline"])
    path = tmp_path / "ci_trials.csv"
    bench.write_csv(path, items, results)
    items2, results2 = bench.load_csv(path)
    md = bench.markdown("ci", items2, results2, "cmd")
    assert "reflex 1 (approach 1)" in md and "deadline 1" in md
    assert md.count("| 100 |") == 1 and md.count("| 0 |") >= 2


def test_the_seed_report_puts_each_seed_beside_the_others(tmp_path):
    for seed, causes in ((1, ["", "", ""]), (3, ["", "reflex", "reflex"])):
        items = bench.plan("table2", 1, seed, ("pick",))[:3]
        d = tmp_path / f"seed{seed}"
        d.mkdir()
        bench.write_csv(d / "table2_trials.csv", items, fake_results(items, causes))
    md = report.markdown(report.load([str(tmp_path / "seed1"), str(tmp_path / "seed3")]))
    assert "### table2 (seeds 1, 3)" in md
    assert "| OURS+PICK | linear 2 m/min | 1/1 | 100 / 100 | 100 |" in md
    # (every fake trial has a 30 N approach peak)
    assert "| OURS+PICK | linear 5 m/min | 1/1 | 100 / 0 | 50 | 50 | 0 | 0 | reflex 1 (approach 1) |" in md
