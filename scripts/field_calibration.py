"""The ``field`` sim profile against the paper's real-world Table II, its one-at-a-time ablations,
and the world-frame-IMU emulation of the authors' simulation on the coarse fixed-point grid.

    python scripts/field_calibration.py [--episodes 5] [--ablation-episodes 3] [--part all]

``--part field`` writes ``docs/field.md`` (+ ``docs/field.json``): CoNi-MPC's mean tracking error
e_est (the paper's definition, from the estimate) for the six fixed-point and six fixed-plan
configurations of Table II under ``sim_profile="field"`` beside the paper's values, and the
ablations (the field profile with one effect removed at a time). Each row is what

    coni-gym eval --task hover --agent coni-mpc --sim-profile field --r R --v V --omega W \\
        --episodes N --json

reports (seeds 0..N-1); the script calls ``coni_gym.evaluate`` with the field profile's own
sensor model passed explicitly (``noise="field"``, what ``sim_profile="field"`` brings when
``noise`` is not given) and CoNi-MPC's wall-clock time budget off, so that the numbers depend
only on the seeds. ``--part emulation`` runs ``configs/sweeps/fixed_point_coarse.yaml``'s grid
(ideal profile, one episode per cell) with the correct IMU, with ``imu_frame="world"`` and with
the ``authors-sim`` sensor preset, and writes the section "World-frame IMU: the authors'
simulation emulated" of ``docs/experiments.md`` (between markers) and its figure.
"""

from __future__ import annotations

import argparse
import copy
import json
import shlex
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

import coni_gym
from coni_gym.config import load_yaml
from coni_gym.sensors import make_noise

ROOT = Path(__file__).resolve().parents[1]
#: (r, v, omega) -> the paper's real-world mean tracking error (m), Table II
FIXED_POINT = {(1.0, 1.0, 0.31): 0.13, (1.0, 1.0, 0.71): 0.23, (1.0, 0.3, 1.0): 0.13,
               (1.0, 0.7, 1.0): 0.14, (0.3, 1.0, 1.0): 0.11, (0.7, 1.0, 1.0): 0.16}
FIXED_PLAN = {(4.0, 1.0, 0.31): 0.15, (4.0, 1.0, 0.71): 0.19, (4.0, 0.3, 1.0): 0.21,
              (4.0, 0.7, 1.0): 0.24, (3.3, 1.0, 1.0): 0.18, (3.7, 1.0, 1.0): 0.23}
OMEGA_LOW, OMEGA_HIGH = (1.0, 1.0, 0.31), (1.0, 1.0, 0.71)
#: the fit's bounds on |e_est - paper| / paper: the goal, and beyond which a row is unresolved
GOAL_DEVIATION, UNRESOLVED_DEVIATION = 0.25, 0.40
AGENT_KWARGS: dict = {}  # the MPC is deterministic by default (no wall-clock budget)
_ZERO_NOISE = dict.fromkeys(("pos", "vel", "att", "acc", "gyro"), 0.0)

#: one-at-a-time ablations: name -> (what it removes, changes to the profile, to its noise)
ABLATIONS: dict[str, tuple[str, dict[str, Any], dict[str, Any]]] = {
    "no lever arm": ("IMU at the N origin", {}, {"imu_lever_arm": [0.0, 0.0, 0.0]}),
    "no IMU bias": ("accelerometer and gyro bias 0", {}, {"acc_bias": 0.0, "gyro_bias": 0.0}),
    "no vibration": ("IMU noise independent of speed", {},
                     {"acc_per_mps": 0.0, "gyro_per_mps": 0.0}),
    "estimate at 100 Hz": ("relative estimate every control step", {}, {"est_rate": 0.0}),
    "no estimate latency": ("latency_est 0", {"latency_est": 0}, {}),
    "no range-dependent noise": ("pos_per_m, vel_per_m 0", {}, {"pos_per_m": 0.0, "vel_per_m": 0.0}),
    "no attitude bias": ("att_bias 0", {}, {"att_bias": 0.0}),
    "mocap-grade estimate": ("relative estimate exact (noise, bias, rate off; latency kept)", {},
                             {"pos": 0.0, "vel": 0.0, "att": 0.0, "pos_per_m": 0.0,
                              "vel_per_m": 0.0, "att_bias": 0.0, "est_rate": 0.0}),
    "no IMU link latency": ("latency_imu 0", {"latency_imu": 0}, {}),
    "no vehicle errors": ("the target follows (v, omega) exactly", {"vehicle": {}}, {}),
    "no lateral-slip yaw drift": ("vehicle.yaw_rate_drift_lat 0",
                                  {"vehicle": {"yaw_rate_drift_lat": 0.0}}, {}),
    "no drone-side effects": ("no lags, drag, gusts; thrust exact",
                              {"tau_rate": 0.0, "tau_thrust": 0.0, "thrust_gain": 1.0,
                               "drag": [0.0, 0.0, 0.0], "gust_sigma": 0.0}, {}),
}
#: sensitivity of the omega trend to its driver (not part of the profile)
TREND_PROBES: dict[str, tuple[str, dict[str, Any], dict[str, Any]]] = {
    "yaw_rate_drift_lat 0.5": ("the range's top: 0.36 rad/s RMS at (1, 1, 0.71)",
                               {"vehicle": {"yaw_rate_drift_lat": 0.5}}, {}),
}

#: what a 1.3x omega trend would take (not part of the profile): the paper's indoor setting (a
#: motion-capture relative estimate, NOKOV, paper IV-B) and yaw-rate drifts at or near the top of
#: their ranges, scored on the fixed-point *and* the fixed-plan rows of Table II
_MOCAP_GRADE = {"pos": 0.001, "pos_per_m": 0.002, "vel": 0.005, "vel_per_m": 0.0, "att": 0.002,
                "att_bias": 0.005, "est_rate": 100.0}
JOINT_PROBES: dict[str, tuple[str, dict[str, Any], dict[str, Any]]] = {
    "indoor": ("motion-capture estimate (1 mm, 0.1 deg, 100 Hz, 20 ms)", {"latency_est": 2},
               _MOCAP_GRADE),
    "indoor, slip drift 0.5": ("and yaw_rate_drift_lat 0.5 (its range's top)",
                               {"latency_est": 2, "vehicle": {"yaw_rate_drift_lat": 0.5}},
                               _MOCAP_GRADE),
    "indoor, slip drift 0.5, yaw drift 0.15": (
        "and yaw_rate_drift 0.15", {"latency_est": 2, "vehicle": {"yaw_rate_drift_lat": 0.5,
                                                                   "yaw_rate_drift": 0.15}},
        _MOCAP_GRADE),
    "indoor, slip drift 0.5, yaw drift 0.2": (
        "and yaw_rate_drift 0.2", {"latency_est": 2, "vehicle": {"yaw_rate_drift_lat": 0.5,
                                                                  "yaw_rate_drift": 0.2}},
        _MOCAP_GRADE),
}

#: the level's calibration: the drone side's two [fit] entries over their plausible ranges (the
#: rotor drag in x and y, 1/s; actual / commanded thrust), every Table II row at
#: ``--ablation-episodes`` episodes. The profile's values should be the grid's best: the most
#: fixed-point rows within +-40 %, then the smallest mean |deviation| over all twelve rows.
CALIBRATION_GRID = {"drag_xy": (0.3, 0.4, 0.5), "thrust_gain": (0.93, 0.9, 0.85)}


#: meaning and source of each field-profile entry, for the docs table ([P] paper, [C] CREPES,
#: [D] datasheet, [R] the realistic profile, [A] assumption, [fit] calibrated in range)
SOURCES: dict[str, tuple[str, str]] = {
    "tau_rate": ("s", "body-rate response of the low-level PID loop [R]"),
    "tau_thrust": ("s", "thrust (motor) response [R]"),
    "thrust_gain": ("-", "actual / commanded thrust (mass, thrust map, battery) [A][fit]"),
    "drag": ("1/s", "linear rotor drag per body axis [A][fit]"),
    "gust_sigma": ("m/s", "gust/propwash std per axis, indoor air [A]"),
    "latency_est": ("10 ms steps", "relative estimate: exposure, estimate, ROS transport [C][A]"),
    "latency_imu": ("10 ms steps", "target IMU over ROS multi-machine Wi-Fi [P III-D][A]"),
    "vehicle.speed_scale": ("-", "std of the per-episode speed error [A]"),
    "vehicle.yaw_rate_scale": ("-", "std of the per-episode yaw-rate error [A]"),
    "vehicle.curvature_bias": ("1/m", "std of a curvature bias (yaw-rate bias kappa v) [A]"),
    "vehicle.speed_drift": ("-", "RMS slow speed drift, fraction of v [A]"),
    "vehicle.yaw_rate_drift": ("-", "RMS slow yaw-rate drift, fraction of |omega| [A]"),
    "vehicle.yaw_rate_drift_lat": ("rad/s per m/s^2", "RMS yaw-rate drift per unit lateral "
                                   "acceleration |v omega| (slip) [A][fit]"),
    "vehicle.drift_period": ("s", "typical period of the drifts [A][fit]"),
    "noise.pos": ("m", "relative position std at zero range [C]"),
    "noise.pos_per_m": ("m/m", "added position std per m of range (CREPES-X 0.073 m RMSE) [C][fit]"),
    "noise.vel": ("m/s", "relative velocity std [C][A]"),
    "noise.vel_per_m": ("(m/s)/m", "added velocity std per m of range [C][A]"),
    "noise.att": ("rad", "relative attitude std (CREPES-X 1.8 deg RMSE) [C]"),
    "noise.acc": ("m/s^2", "accelerometer white noise (BMI088 175 ug/sqrt(Hz)) [D]"),
    "noise.gyro": ("rad/s", "gyro white noise (BMI088 0.014 deg/s/sqrt(Hz)) [D]"),
    "noise.acc_per_mps": ("(m/s^2)/(m/s)", "vibration: accelerometer std per m/s of speed [A]"),
    "noise.gyro_per_mps": ("(rad/s)/(m/s)", "vibration: gyro std per m/s of speed [A]"),
    "noise.acc_bias": ("m/s^2", "std of the per-episode accelerometer bias (calibrated) [D]"),
    "noise.gyro_bias": ("rad/s", "std of the per-episode gyro bias (calibrated) [D]"),
    "noise.att_bias": ("rad", "std of the per-episode attitude bias of the estimate [C][A]"),
    "noise.est_rate": ("Hz", "relative-estimate update rate, held in between [C][A]"),
    "noise.imu_lever_arm": ("m in N", "IMU position: inside the body, off the N origin [A]"),
}


def _stamp(argv: list[str], note: str = "") -> str:
    try:
        commit = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=ROOT,
                                capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "--no-optional-locks", "status", "--porcelain",
                                "--untracked-files=no"], cwd=ROOT, capture_output=True, text=True,
                               check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit, dirty = "unknown", ""
    cmd = "python scripts/field_calibration.py " + " ".join(shlex.quote(a) for a in argv)
    return (f"Made by `{cmd.strip()}` at commit `{commit}`{' (with local changes)' if dirty else ''}"
            f", coni-gym {coni_gym.__version__}, {time.strftime('%Y-%m-%d')}."
            + (f" {note}" if note else ""))


def _deep_update(d: dict[str, Any], u: dict[str, Any]) -> dict[str, Any]:
    for k, v in u.items():
        if isinstance(v, dict) and v and isinstance(d.get(k), dict):
            _deep_update(d[k], v)
        else:
            d[k] = copy.deepcopy(v)
    return d


def field_variant(profile_changes: dict[str, Any], noise_changes: dict[str, Any],
                  ) -> tuple[dict[str, Any], dict[str, Any]]:
    """The field profile (a dict) and its sensor model (a full dict) with changes."""
    prof = _deep_update(copy.deepcopy(load_yaml("sim/field.yaml")), profile_changes)
    noise = {**asdict(make_noise("field")), **noise_changes}
    prof["noise"] = copy.deepcopy(noise)
    return prof, noise


def evaluate_row(task: str, r: float, v: float, w: float, episodes: int, sim_profile: Any,
                 noise: Any, env_kwargs: dict[str, Any] | None = None) -> dict[str, float]:
    res = coni_gym.evaluate(task=task, agent="coni-mpc", target="circle", r=r, v=v, omega=w,
                            episodes=episodes, seed=0, noise=noise, sim_profile=sim_profile,
                            env_kwargs=env_kwargs, agent_kwargs=AGENT_KWARGS, progress=False)
    eps = res["episodes"]
    return {"e_est": res["mean_tracking_error"], "e_true": res["mean_tracking_error_true"],
            "e_est_std": float(np.std([e["mean_tracking_error"] for e in eps])),
            "failure_rate": res["failure_rate"], "success_rate": res["success_rate"]}


def run_field(args: argparse.Namespace) -> dict[str, Any]:
    t0 = time.perf_counter()
    out: dict[str, Any] = {"fixed_point": [], "fixed_plan": [], "ablations": {}}
    for (r, v, w), paper in FIXED_POINT.items():
        row = {"r": r, "v": v, "omega": w, "paper": paper}
        row["field"] = evaluate_row("hover", r, v, w, args.episodes, "field", "field")
        row["field_z1"] = evaluate_row("hover", r, v, w, args.episodes, "field", "field",
                                       {"z": 1.0})
        row["realistic"] = evaluate_row("hover", r, v, w, args.episodes, "realistic", "paper")
        row["ideal"] = evaluate_row("hover", r, v, w, args.episodes, "ideal", "paper")
        out["fixed_point"].append(row)
        print(json.dumps(row), file=sys.stderr, flush=True)
    for (r, v, w), paper in FIXED_PLAN.items():
        row = {"r": r, "v": v, "omega": w, "paper": paper,
               "field": evaluate_row("landing", r, v, w, args.episodes, "field", "field"),
               "ideal": evaluate_row("landing", r, v, w, args.episodes, "ideal", "paper")}
        out["fixed_plan"].append(row)
        print(json.dumps(row), file=sys.stderr, flush=True)
    for name, (what, pch, nch) in {**ABLATIONS, **TREND_PROBES}.items():
        prof, noise = field_variant(pch, nch)
        rows = [evaluate_row("hover", r, v, w, args.ablation_episodes, prof, noise)
                for (r, v, w) in FIXED_POINT]
        out["ablations"][name] = {"what": what, "probe": name in TREND_PROBES, "rows": rows}
        print(name, [round(x["e_est"], 3) for x in rows], file=sys.stderr, flush=True)
    for name, (what, pch, nch) in JOINT_PROBES.items():
        prof, noise = field_variant(pch, nch)
        out.setdefault("joint_probes", {})[name] = {
            "what": what,
            "fixed_point": [evaluate_row("hover", r, v, w, args.ablation_episodes, prof, noise)
                            for (r, v, w) in FIXED_POINT],
            "fixed_plan": [evaluate_row("landing", r, v, w, args.ablation_episodes, prof, noise)
                           for (r, v, w) in FIXED_PLAN]}
        print(name, [round(x["e_est"], 3) for x in out["joint_probes"][name]["fixed_point"]],
              file=sys.stderr, flush=True)
    # the full profile at the ablations' episode count, as their reference
    out["ablation_reference"] = [evaluate_row("hover", r, v, w, args.ablation_episodes, "field",
                                              "field") for (r, v, w) in FIXED_POINT]
    out["ablation_reference_plan"] = [
        evaluate_row("landing", r, v, w, args.ablation_episodes, "field", "field")
        for (r, v, w) in FIXED_PLAN]
    out["calibration"] = run_calibration(args)
    out["wall_time_s"] = time.perf_counter() - t0
    return out


def _deviation(x: float, paper: float) -> float:
    return (x - paper) / paper


def run_calibration(args: argparse.Namespace) -> list[dict[str, Any]]:
    """Every point of :data:`CALIBRATION_GRID`: the Table II rows' e_est and their fit."""
    base = load_yaml("sim/field.yaml")
    rows = []
    for drag in CALIBRATION_GRID["drag_xy"]:
        for gain in CALIBRATION_GRID["thrust_gain"]:
            prof, noise = field_variant({"drag": [drag, drag, base["drag"][2]],
                                         "thrust_gain": gain}, {})
            fp = [evaluate_row("hover", r, v, w, args.ablation_episodes, prof, noise)["e_est"]
                  for (r, v, w) in FIXED_POINT]
            plan = [evaluate_row("landing", r, v, w, args.ablation_episodes, prof,
                                 noise)["e_est"] for (r, v, w) in FIXED_PLAN]
            dev_fp = [_deviation(x, p) for x, p in zip(fp, FIXED_POINT.values(), strict=True)]
            dev_plan = [_deviation(x, p) for x, p in zip(plan, FIXED_PLAN.values(), strict=True)]
            rows.append({"drag_xy": drag, "thrust_gain": gain, "fixed_point": fp,
                         "fixed_plan": plan,
                         "fp_within_40": sum(abs(d) <= UNRESOLVED_DEVIATION for d in dev_fp),
                         "fp_within_25": sum(abs(d) <= GOAL_DEVIATION for d in dev_fp),
                         "plan_within_25": sum(abs(d) <= GOAL_DEVIATION for d in dev_plan),
                         "mean_abs_dev": float(np.mean(np.abs(dev_fp + dev_plan))),
                         "profile": (drag == base["drag"][0] and gain == base["thrust_gain"])})
            print("calibration", drag, gain, round(rows[-1]["mean_abs_dev"], 3),
                  file=sys.stderr, flush=True)
    return rows


def best_calibration(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The grid point with the most fixed-point rows within UNRESOLVED_DEVIATION, then the
    smallest mean |deviation| over all twelve rows."""
    return max(rows, key=lambda x: (x["fp_within_40"], -x["mean_abs_dev"]))


def _ratio(rows: list[dict[str, float]], key: str = "e_est") -> float:
    keys = list(FIXED_POINT)
    return rows[keys.index(OMEGA_HIGH)][key] / rows[keys.index(OMEGA_LOW)][key]


def _dev(x: float, paper: float) -> str:
    d = _deviation(x, paper)
    mark = ("" if abs(d) <= GOAL_DEVIATION else
            " (!)" if abs(d) <= UNRESOLVED_DEVIATION else " (!!)")
    return f"{100 * d:+.0f} %{mark}"


def _profile_table() -> list[str]:
    raw = load_yaml("sim/field.yaml")
    noise = asdict(make_noise("field"))
    lines = ["| parameter | value | unit | meaning and source |", "| --- | --- | --- | --- |"]
    for key, (unit, text) in SOURCES.items():
        if key.startswith("noise."):
            val = noise[key.split(".", 1)[1]]
        elif key.startswith("vehicle."):
            val = raw["vehicle"][key.split(".", 1)[1]]
        else:
            val = raw[key]
        lines.append(f"| `{key}` | {val} | {unit} | {text} |")
    return lines


def write_field_doc(res: dict[str, Any], stamp: str, path: Path, args: argparse.Namespace) -> None:
    fp = res["fixed_point"]
    field_rows = [row["field"] for row in fp]
    n_ok = sum(abs(_deviation(row["field"]["e_est"], row["paper"])) <= GOAL_DEVIATION for row in fp)
    n_40 = sum(abs(_deviation(row["field"]["e_est"], row["paper"])) <= UNRESOLVED_DEVIATION
               for row in fp)
    ratio = _ratio(field_rows)
    ref = res["ablation_reference"]
    L = [
        "# The `field` sim profile: a deployment like the paper's",
        "",
        stamp,
        "",
        "`sim_profile=\"field\"` (`configs/sim/field.yaml`) adds to the drone-side effects of "
        "`realistic` what a real UAV-UGV rig like the paper's has and the ideal simulation "
        "leaves out: the target IMU mounted away from the N origin (its specific force then "
        "contains Ω×(Ω×r) + β×r), its bias and the ground vehicle's vibration, the relative "
        "estimate's update rate, latency and range-dependent noise (a CREPES-class "
        "UWB/infrared-camera device, the paper's own [25]), the link latency of the target IMU "
        "to the drone (ROS over Wi-Fi, paper III-D), and a ground vehicle that does not follow "
        "its commanded (v, ω) exactly. It brings its own sensor model (`noise=\"field\"`), "
        "used unless the env's `noise` is given explicitly. Sources: [P] the paper, [C] "
        "CREPES (arXiv 2302.01036) and CREPES-X (arXiv 2512.24688: 0.073 m / 1.8° RMSE), [D] "
        "the Bosch BMI088 datasheet, [R] the realistic profile, [A] an assumption (no "
        "measurement of the paper's rig is published), [fit] calibrated within its plausible "
        "range against Table II.",
        "",
        *_profile_table(),
        "",
        "## Fit: Table II, fixed point (HoverPoint, z = 2 m)",
        "",
        f"CoNi-MPC, {args.episodes} episodes of 15 s per configuration (seeds 0..{args.episodes - 1}), "
        "mean e_i from the estimate (e_est, the paper's definition) and from the truth (e_true). "
        "Goal: e_est within ±25 % of the paper's real-world value ((!) beyond 25 %, (!!) beyond "
        "40 %); the ω trend: (1, 1, 0.71) at least 1.3× (1, 1, 0.31) (the paper: 1.77×). The "
        "paper flew its real experiments at z = 1 m; the z = 1 column shows how much the height "
        "matters (the estimate noise grows with range).",
        "",
        "| (r, v, ω) | paper [m] | field e_est [m] | deviation | ± std over episodes | field "
        "e_true [m] | field, z = 1 m: e_est [m] | realistic e_est [m] | ideal e_est [m] |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for row in fp:
        f, z1 = row["field"], row["field_z1"]
        L.append(f"| ({row['r']:g}, {row['v']:g}, {row['omega']:g}) | {row['paper']:.2f} | "
                 f"{f['e_est']:.3f} | {_dev(f['e_est'], row['paper'])} | {f['e_est_std']:.3f} | "
                 f"{f['e_true']:.3f} | {z1['e_est']:.3f} | {row['realistic']['e_est']:.3f} | "
                 f"{row['ideal']['e_est']:.3f} |")
    L += [
        "",
        f"Within ±25 %: {n_ok} of 6; within ±40 %: {n_40} of 6. ω trend, e_est(1, 1, 0.71) / "
        f"e_est(1, 1, 0.31): field {ratio:.2f} (z = 1 m: "
        f"{_ratio([row['field_z1'] for row in fp]):.2f}), realistic "
        f"{_ratio([row['realistic'] for row in fp]):.2f}, ideal "
        f"{_ratio([row['ideal'] for row in fp]):.2f}, paper 1.77.",
        "",
        "## Fixed plan (Landing, the paper's Table II right half)",
        "",
        f"{args.episodes} episodes per configuration; success is a landing that stayed landed "
        "through the settle window (contact, [contact.md](contact.md)).",
        "",
        "| (r, v, ω) | paper [m] | field e_est [m] | deviation | field e_true [m] | success "
        "rate | ideal e_est [m] |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for row in res["fixed_plan"]:
        f = row["field"]
        L.append(f"| ({row['r']:g}, {row['v']:g}, {row['omega']:g}) | {row['paper']:.2f} | "
                 f"{f['e_est']:.3f} | {_dev(f['e_est'], row['paper'])} | {f['e_true']:.3f} | "
                 f"{f['success_rate']:.2f} | {row['ideal']['e_est']:.3f} |")
    keys = list(FIXED_POINT)
    L += [
        "",
        "## Ablations: which effect drives the ω trend",
        "",
        f"The field profile with one effect removed at a time ({args.ablation_episodes} episodes "
        "per cell, seeds from 0; the first row is the full profile at the same count). e_est per "
        "configuration [m] and the ω trend (1, 1, 0.71) / (1, 1, 0.31). Below the line: a probe "
        "that is not part of the profile.",
        "",
        "| variant | removes | " + " | ".join(f"({r:g}, {v:g}, {w:g})" for r, v, w in keys)
        + " | ω trend |",
        "| --- | --- | " + " | ".join("---" for _ in keys) + " | --- |",
        "| field (full) | – | " + " | ".join(f"{x['e_est']:.3f}" for x in ref)
        + f" | {_ratio(ref):.2f} |",
    ]
    probes = []
    for name, ab in res["ablations"].items():
        line = (f"| {name} | {ab['what']} | " + " | ".join(f"{x['e_est']:.3f}" for x in ab["rows"])
                + f" | {_ratio(ab['rows']):.2f} |")
        (probes if ab["probe"] else L).append(line)
    L += ["| | | " + " | ".join(" " for _ in keys) + " | |", *probes]
    abl = res["ablations"]
    drops = {n: _ratio(ref) - _ratio(ab["rows"]) for n, ab in abl.items() if not ab["probe"]}
    driver = max(drops, key=drops.get)

    def delta(name: str) -> list[float]:  # e_est the effect adds, per configuration
        return [f["e_est"] - x["e_est"] for f, x in zip(ref, abl[name]["rows"], strict=True)]

    def fmt(xs: list[float], sign: bool = True) -> str:
        return ", ".join(f"{1000 * x:+.0f}" if sign else f"{1000 * x:.0f}" for x in xs)

    veh = delta("no vehicle errors")
    imu_side = ("no lever arm", "no IMU bias", "no vibration", "no IMU link latency",
                "estimate at 100 Hz", "no estimate latency")
    imu_max = max(abs(x) for n in imu_side for x in delta(n))
    probe = next(iter(TREND_PROBES))
    no_veh = [x["e_est"] for x in abl["no vehicle errors"]["rows"]]
    spread = max(no_veh) - min(no_veh)
    plan_ok = sum(abs(_deviation(x["field"]["e_est"], x["paper"])) <= GOAL_DEVIATION
                  for x in res["fixed_plan"])
    joint = res["joint_probes"]

    def counts(fp_rows: list[dict[str, Any]], plan_rows: list[dict[str, Any]]) -> str:
        dfp = [_deviation(x["e_est"], p) for x, p in zip(fp_rows, FIXED_POINT.values(),
                                                         strict=True)]
        dpl = [_deviation(x["e_est"], p) for x, p in zip(plan_rows, FIXED_PLAN.values(),
                                                         strict=True)]
        return (f"{sum(abs(d) <= GOAL_DEVIATION for d in dfp)} / "
                f"{sum(abs(d) <= UNRESOLVED_DEVIATION for d in dfp)} | "
                f"{sum(abs(d) <= GOAL_DEVIATION for d in dpl)} | "
                f"{100 * max(dpl, key=abs):+.0f} % | "
                f"{min(x['success_rate'] for x in plan_rows):.2f}")

    L += [
        "",
        "## What a 1.3× trend would take",
        "",
        "Variants that are not the profile, scored on both halves of Table II "
        f"({args.ablation_episodes} episodes per row, seeds from 0): the paper's indoor setting "
        "(its relative estimate from a NOKOV motion-capture system, IV-B: 1 mm, 0.1°, 100 Hz, "
        "20 ms, against the CREPES-class device of the profile), then yaw-rate drifts of the "
        "vehicle raised to or near the top of their ranges. Fixed point: e_est per "
        "configuration [m], the ω trend, rows within ±25 % / ±40 %; fixed plan: rows within "
        "±25 %, the worst row's deviation and the lowest success rate over the six rows.",
        "",
        "| variant | changes | " + " | ".join(f"({r:g}, {v:g}, {w:g})" for r, v, w in keys)
        + " | ω trend | fixed point ±25 % / ±40 % | fixed plan ±25 % | worst fixed-plan row | "
        "lowest landing success |",
        "| --- | --- | " + " | ".join("---" for _ in keys) + " | --- | --- | --- | --- | --- |",
        "| field | – | " + " | ".join(f"{x['e_est']:.3f}" for x in ref)
        + f" | {_ratio(ref):.2f} | {counts(ref, res['ablation_reference_plan'])} |",
    ]
    for name, jp in joint.items():
        L.append(f"| {name} | {jp['what']} | "
                 + " | ".join(f"{x['e_est']:.3f}" for x in jp["fixed_point"])
                 + f" | {_ratio(jp['fixed_point']):.2f} | "
                 f"{counts(jp['fixed_point'], jp['fixed_plan'])} |")
    reach = [n for n, jp in joint.items() if _ratio(jp["fixed_point"]) >= 1.3]
    cal = res["calibration"]
    best = best_calibration(cal)
    L += [
        "",
        "## Calibration of the level",
        "",
        f"The drone side's rotor drag (x and y) and thrust mismatch over their plausible ranges "
        f"({args.ablation_episodes} episodes per Table II row and grid point, seeds from 0): "
        "how many fixed-point rows lie within ±40 % and ±25 % of the paper, how many fixed-plan "
        "rows within ±25 %, and the mean |deviation| over all twelve rows. The best: the most "
        "fixed-point rows within ±40 %, then the smallest mean |deviation|.",
        "",
        "| drag x, y [1/s] | thrust_gain | fixed point within ±40 % | within ±25 % | fixed plan "
        "within ±25 % | mean abs deviation | |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in cal:
        tag = ", ".join(t for t, on in (("the profile", c["profile"]), ("best", c is best)) if on)
        L.append(f"| {c['drag_xy']:g} | {c['thrust_gain']:g} | {c['fp_within_40']} | "
                 f"{c['fp_within_25']} | {c['plan_within_25']} | {100 * c['mean_abs_dev']:.1f} % "
                 f"| {tag} |")
    if not best["profile"]:
        L += ["", f"(!) The profile's values are not the grid's best (drag {best['drag_xy']:g}, "
                  f"thrust_gain {best['thrust_gain']:g}): update `configs/sim/field.yaml`."]
    L += [
        "",
        "## Findings",
        "",
        f"* **The ω trend comes from the ground vehicle.** Of the one-at-a-time ablations, "
        f"'{driver}' takes the most from the trend ({_ratio(ref):.2f} → "
        f"{_ratio(abl[driver]['rows']):.2f}); without the vehicle errors every configuration "
        f"sits within {1000 * spread:.0f} mm "
        f"of the others. The vehicle adds ({fmt(veh)}) mm of e_est in the order of the "
        "table: most where v·ω is large and the drone is far out (r = 1), least at "
        "(0.3, 1, 1) and (1, 1, 0.31), as in Table II. The mechanism: a vehicle whose yaw "
        "rate wanders in proportion to its lateral acceleration v·ω (tyre or track slip) "
        "gives the frame an angular acceleration β, which CoNi-MPC does not measure (the "
        "paper sets β = 0, III-D), and a changing centripetal and lateral acceleration that "
        "the filtered, delayed IMU reports late; the drone, held at −r along the vehicle's x "
        "axis, feels β × p. Its slip-driven part is nearly all of it (the 'no lateral-slip "
        "yaw drift' row), and it hurts most where the wander's period (1.25-5 s here) meets "
        "the closed loop's.",
        f"* **The IMU-side effects are small.** Lever arm, IMU bias, vibration, the IMU link "
        f"latency, the estimate's 50 Hz rate and its latency each change e_est by at most "
        f"{1000 * imu_max:.0f} mm in any configuration. The MPC has no integral action, so a "
        "constant model error leaves an offset, but its position weight keeps it small, and "
        "an error that averages to zero mostly averages out. The lever arm's error grows "
        "with ω², so it would raise the ω = 1 rows more than (1, 1, 0.71): the opposite of "
        "the paper's pattern.",
        "* **The level is set by the estimate and the drone side, in about equal parts.** "
        "e_est measures the estimate against the reference, so random estimate noise enters "
        "it in full while the drone hardly follows it: without the range-dependent noise of "
        "the CREPES-class device (σ ≈ 0.044 m per axis at the 2.24 m of Table II, a 3-D "
        "RMSE of 0.077 m against CREPES-X's 0.073 m) e_est falls by "
        f"({fmt(delta('no range-dependent noise'), False)}) mm, without the drone-side "
        f"effects (drag, thrust mismatch, lags, gusts) by "
        f"({fmt(delta('no drone-side effects'), False)}) mm. With a motion-capture-grade "
        "estimate (the paper's indoor alternative) e_est is close to the true error and the "
        f"trend is {_ratio(abl['mocap-grade estimate']['rows']):.2f}, but the level falls "
        "further below the paper's.",
        f"* **The fit.** {n_ok} of 6 fixed-point rows are within ±25 % and {n_40} within ±40 %; "
        f"the ω trend is {ratio:.2f}× against the paper's 1.77×"
        + (" (the goal of 1.3× is met)." if ratio >= 1.3 else
           f". The 1.3× goal is not met within the plausible ranges: the vehicle effect adds "
           f"in quadrature to a floor of about 0.1 m, and even the slip-driven yaw drift at "
           f"the top of its accepted range ('{probe}') gives "
           f"{_ratio(abl[probe]['rows']):.2f}×. The paper's (1, 1, 0.71) = 0.23 m is also "
           "well above its own (1, 0.7, 1) = 0.14 m, which has the same v·ω and a larger ω; "
           "no effect modelled here separates the two, so that row stays the furthest from "
           "the paper (the paper reports no spread over runs). The level was fitted with the "
           "drone side's two [fit] entries, the rotor drag and the thrust mismatch, within "
           "their ranges (the calibration table): they raise every row alike.")
        + f" The fixed-plan rows: {plan_ok} of 6 within ±25 %.",
        "* **A 1.3× trend costs the fixed plan.** The paper flew Table II indoors, most likely "
        "on motion capture (IV-B: CREPES outdoors, NOKOV indoors); with that estimate the "
        f"level drops and the trend is {_ratio(joint['indoor']['fixed_point']):.2f} ('indoor' "
        "in the table above). "
        + ("Raising the vehicle's yaw-rate drifts on top reaches 1.3× ("
           + ", ".join(f"'{n}': {_ratio(joint[n]['fixed_point']):.2f}" for n in reach)
           + "), but the same yaw wander, seen by a drone 3-4 m out during a landing, takes "
           "the fixed-plan rows beyond the paper's ("
           + "; ".join(f"'{n}': {counts(joint[n]['fixed_point'], joint[n]['fixed_plan']).split(' | ')[1]}"
                       f" of 6 within ±25 %, landing success down to "
                       f"{min(x['success_rate'] for x in joint[n]['fixed_plan']):.2f}"
                       for n in reach)
           + "), where the paper's real landings all succeeded with errors of 0.15-0.24 m. "
           "The profile keeps the vehicle that fits both halves of Table II."
           if reach else "No variant here reaches 1.3×.")
        ,
        "",
        "Determinism: every number depends only on the seeds (the MPC's wall-clock budget is "
        "off); rerunning the command reproduces the tables exactly.",
        "",
    ]
    path.write_text("\n".join(L))
    path.with_suffix(".json").write_text(json.dumps({"stamp": stamp, **res}, indent=1))


# -- world-frame IMU emulation -------------------------------------------------------------------
EMULATION_VARIANTS = {
    "correct IMU (paper noise)": "paper",
    "world-frame IMU (paper noise)": {"imu_frame": "world"},
    "authors-sim (world IMU, σ², no gyro noise)": "authors-sim",
}
QUOTED = {(1.0, 1.0, 0.31): 0.077, (1.0, 1.0, 0.71): 0.151, (1.0, 0.3, 1.0): 0.065,
          (1.0, 0.7, 1.0): 0.137, (1.0, 2.0, 1.0): None, (1.0, 1.0, 2.01): None}
BEGIN, END = "<!-- imu-frame-emulation:begin -->", "<!-- imu-frame-emulation:end -->"


def run_emulation(args: argparse.Namespace) -> dict[str, Any]:
    from coni_gym.experiments.sweep import episode_specs, load_sweep, run_specs

    cfg = load_sweep(ROOT / "configs" / "sweeps" / "fixed_point_coarse.yaml")
    specs = episode_specs(cfg)
    out: dict[str, Any] = {"grid": cfg.grid, "variants": {}, "quoted": {}}
    for name, noise in EMULATION_VARIANTS.items():
        fixed = {**cfg.fixed, "noise": noise, "agent_kwargs": AGENT_KWARGS}
        t0 = time.perf_counter()
        rows = run_specs(specs, fixed)
        bad = [r["error"] for r in rows if r["error"]]
        if bad:
            raise RuntimeError(f"{name}: {len(bad)} episodes raised, first: {bad[0]}")
        out["variants"][name] = [{k: r[k] for k in ("r", "v", "omega", "mean_tracking_error",
                                                   "mean_tracking_error_true", "failed")}
                                 for r in rows]
        print(f"{name}: {len(rows)} episodes in {time.perf_counter() - t0:.0f} s", file=sys.stderr)
        q = []
        for (r, v, w) in QUOTED:
            q.append(evaluate_row("hover", r, v, w, 1, "ideal", noise))
        out["quoted"][name] = q
    return out


def _emulation_figure(res: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(res["variants"])
    fig, axes = plt.subplots(1, len(names) + 1, figsize=(4.4 * (len(names) + 1), 3.8),
                             gridspec_kw={"wspace": 0.3})
    for k, (ax, name) in enumerate(zip(axes[:-1], names, strict=True)):
        rows = [x for x in res["variants"][name] if x["r"] == 1.0]
        vs = sorted({x["v"] for x in rows})
        ws = sorted({x["omega"] for x in rows})
        grid = np.full((len(ws), len(vs)), np.nan)
        for x in rows:
            grid[ws.index(x["omega"]), vs.index(x["v"])] = x["mean_tracking_error_true"]
        im = ax.imshow(grid, origin="lower", cmap="viridis", vmin=0.0, vmax=0.3, aspect="auto",
                       extent=(vs[0] - 0.25, vs[-1] + 0.25, ws[0] - 0.25, ws[-1] + 0.25))
        for i, w in enumerate(ws):
            for j, v in enumerate(vs):
                val = grid[i, j]
                ax.text(v, w, "fail" if val > 0.3 else f"{val:.2f}", ha="center", va="center",
                        fontsize=7, color="w" if val < 0.2 else "k")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("v [m/s]")
        if k == 0:
            ax.set_ylabel("ω [rad/s] (cells at 0.01, 0.51, ..., 2.01)")
    fig.colorbar(im, ax=axes[:-1].tolist(), label="mean e_true [m] (r = 1 m)", shrink=0.8)
    ax = axes[-1]
    for name in names:
        rows = sorted((x for x in res["variants"][name] if x["r"] == 1.0 and x["v"] == 1.0),
                      key=lambda x: x["omega"])
        ax.plot([x["omega"] for x in rows], [x["mean_tracking_error_true"] for x in rows], "o-",
                label=name)
    ax.axhline(0.3, color="0.5", lw=0.8, ls="--")
    ax.set_xlabel("ω [rad/s]")
    ax.set_ylabel("mean e_true [m] (r = 1, v = 1)")
    ax.set_ylim(0, 0.5)
    ax.legend(fontsize=7)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def write_emulation_section(res: dict[str, Any], stamp: str, doc: Path, fig: Path) -> None:
    names = list(res["variants"])
    L = [
        BEGIN,
        "## World-frame IMU: the authors' simulation emulated",
        "",
        stamp + " Raw numbers: `docs/imu_frame_emulation.json`.",
        "",
        "On a target in steady circular motion, an IMU fixed to it measures a constant specific "
        "force in its own frame N, (0, v·ω, g): the centripetal acceleration v·ω points "
        "at the circle's centre, which in N is always to the left. The authors' public "
        "numerical simulation (their ROS node for the fixed-point study), as the reality issue "
        "reads it, hands the MPC the car's acceleration in the world frame instead, which for "
        "the same motion is (−v·ω sin ψ, v·ω cos ψ, g): a vector of the right size whose "
        "direction rotates at −ω in N. CoNi-MPC's model takes the reading as N-frame "
        "data, so it predicts a push that is correct only when the car's heading ψ is zero and "
        "wrong by up to 2·v·ω (pointing the opposite way) half a lap later. The drone, obeying "
        "that prediction, is driven round a small loop about its set point once per lap, with "
        "an amplitude that grows with v·ω. That reproduces the paper's simulated trends: the "
        "error grows with ω and with v, and fails where v·ω is large, which is what Figs. 4 and "
        "6 show and a correct IMU does not (its true errors stay at 0.01-0.05 m over the grid). Their "
        "simulation also passes variances where standard deviations are expected (σ_p = "
        "0.025² m ≈ 0.6 mm) and applies no gyro noise, which is how Fig. 6 can draw a 0.01 m "
        "error surface that σ_p = 0.025 m makes impossible for e_est (its floor is 1.6 σ_p ≈ "
        "0.04 m; the last column below): the `authors-sim` preset emulates both. This reading "
        "of their code could not be checked against the figures' own runs.",
        "",
        "The option: `noise={\"imu_frame\": \"world\"}` (or the `authors-sim` preset, or "
        "`imu_frame=\"world\"` as an env keyword once the env passes it on); it is off by "
        "default and is an emulation of that simulation, not physics. The grid is "
        "`configs/sweeps/fixed_point_coarse.yaml` (r, v ∈ {0, 0.5, …, 2}, ω ∈ {0.01, 0.51, …, "
        "2.01}, one episode per cell, ideal profile), CoNi-MPC.",
        "",
        "| variant | episodes | mean e_est [m] | mean e_true [m] | failure rate | smallest e_est "
        "in the grid [m] |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name in names:
        rows = res["variants"][name]
        L.append(f"| {name} | {len(rows)} | "
                 f"{np.mean([x['mean_tracking_error'] for x in rows]):.3f} | "
                 f"{np.mean([x['mean_tracking_error_true'] for x in rows]):.3f} | "
                 f"{np.mean([x['failed'] for x in rows]):.2f} | "
                 f"{min(x['mean_tracking_error'] for x in rows):.3f} |")
    L += [
        "",
        "The configurations the issue quotes (one episode, seed 0; e_true, with the failure "
        "rate where it is not 0):",
        "",
        "| (r, v, ω) | issue (emulation) [m] | " + " | ".join(names) + " |",
        "| --- | --- | " + " | ".join("---" for _ in names) + " |",
    ]
    for i, (key, quoted) in enumerate(QUOTED.items()):
        cells = []
        for name in names:
            x = res["quoted"][name][i]
            cells.append(f"{x['e_true']:.3f}" + (f" (fail {x['failure_rate']:.0f})"
                                                 if x["failure_rate"] > 0 else ""))
        q = "failure" if quoted is None else f"{quoted:.3f}"
        L.append(f"| ({key[0]:g}, {key[1]:g}, {key[2]:g}) | {q} | " + " | ".join(cells) + " |")
    L += ["", f"![imu_frame_emulation](img/{fig.name})", "",
          "Left: mean true error over the (v, ω) plane at r = 1 m for the three variants (fail: "
          "mean e above 0.30 m); right: the slice v = 1 m/s. The two world-frame variants "
          "nearly coincide in e_true: the noise quirk changes the estimate-based error, not the "
          "flight.", "", END]
    text = doc.read_text() if doc.exists() else "# Experiments\n"
    block = "\n".join(L)
    if BEGIN in text and END in text:
        text = text[:text.index(BEGIN)] + block + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    doc.write_text(text)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=5, help="per Table II configuration")
    ap.add_argument("--ablation-episodes", type=int, default=3, help="per ablation cell")
    ap.add_argument("--part", choices=["field", "emulation", "all"], default="all")
    ap.add_argument("--out", default=str(ROOT / "docs" / "field.md"))
    ap.add_argument("--experiments", default=str(ROOT / "docs" / "experiments.md"))
    ap.add_argument("--note", default="", help="a sentence added to the docs' stamp")
    args = ap.parse_args(argv)
    if args.episodes < 1 or args.ablation_episodes < 1:
        ap.error("--episodes and --ablation-episodes must be >= 1")
    shown, skip = [], False
    for a in argv:  # the stamp shows the command without its --note
        if skip or a.startswith("--note="):
            skip = False
            continue
        skip = a == "--note"
        if not skip:
            shown.append(a)
    stamp = _stamp(shown, args.note)
    if args.part in ("field", "all"):
        res = run_field(args)
        write_field_doc(res, stamp, Path(args.out), args)
        print(Path(args.out).read_text())
    if args.part in ("emulation", "all"):
        res = run_emulation(args)
        doc = Path(args.experiments)
        fig = doc.parent / "img" / "imu_frame_emulation.png"
        fig.parent.mkdir(parents=True, exist_ok=True)
        _emulation_figure(res, fig)
        (doc.parent / "imu_frame_emulation.json").write_text(json.dumps({"stamp": stamp, **res},
                                                                         indent=1, default=str))
        write_emulation_section(res, stamp, doc, fig)
        print(f"wrote {doc} and {fig}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
