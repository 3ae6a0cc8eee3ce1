"""The Koshizuka & Oka dam break (data/scenes/dambreak_water_ko.toml: column 1 m x 2 m, tank
4 m x 4 m, 4,050 particles) run by SPlisHSPlasH 2.19 (PyPI `pysplishsplash`, IISPH and DFSPH)
and by isph, one thread each, in one invocation: CPU seconds, steps, particle-steps per second
per core, and the front against the SPH consensus of compare/src/cases.rs (KO_CONSENSUS).

Run through scripts/peer_benchmark.sh, which makes the virtual environment and sets what the
wheel needs. Not part of the test suite: speed is a benchmark, never a test.

A first version (2026-12-17). Its SPlisHSPlasH settings are those of the wheel's own
DamBreakModel_2D.json (CFL factor 1, dt <= 5 ms, default solver tolerances) with Akinci et al.
(2012) boundary particles, and its fluid block holds 44 x 89 = 3,916 particles where isph has
45 x 90 = 4,050. Measured with it, 1 thread: SPlisHSPlasH IISPH 47.5 CPU-s, DFSPH 12.8, isph 16.2.
An earlier hand-made run (DEVELOPERS.md) took 9.6 CPU-s for IISPH on the same geometry, with
settings that were not recorded; until the two agree, the ratio this prints is not the issue's.
"""

import csv
import json
import os
import resource
import subprocess
import sys
import tempfile

L = 1.0  # column width [m]
G = 9.81
T_STAR = (2 * G / L) ** 0.5  # T = t sqrt(2 g / L)
# (T, Z) of PySPH IISPH and SPlisHSPlasH IISPH at about 4,000 particles (compare/src/cases.rs)
CONSENSUS = [(0.77, 1.36), (1.54, 2.08), (2.32, 3.08)]
DX = 1.0 / 45.0  # the scene's spacing [m]: 45 x 90 = 4,050 particles
T_END = CONSENSUS[-1][0] / T_STAR


def cpu_seconds(who):
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def splishsplash_scene(method):
    """The K-O geometry as a SPlisHSPlasH 2-D scene (after its DamBreakModel_2D.json)."""
    r = DX / 2
    return {
        "Configuration": {
            "pause": False,
            "sim2D": True,
            "particleRadius": r,
            "numberOfStepsPerRenderUpdate": 1,
            "simulationMethod": method,
            "gravitation": [0, -G, 0],
            "cflMethod": 1,
            "cflFactor": 1,
            "cflMaxTimeStepSize": 0.005,
            # Akinci et al. 2012 boundary particles: Bender et al. 2019 volume maps spent most of
            # a 91 CPU-s IISPH run building the map (measured), which is set-up, not stepping
            "boundaryHandlingMethod": 0,
            "stopAt": T_END,
        },
        "Materials": [{"id": "Fluid", "density0": 1000, "viscosityMethod": 1,
                       "Standard viscosity": {"viscosity": 1.0e-6}}],
        "RigidBodies": [{
            "geometryFile": os.path.join(os.path.dirname(sys.executable), "data/models/UnitBox.obj"),
            "translation": [2.0, 2.0, 0], "rotationAxis": [1, 0, 0], "rotationAngle": 0,
            "scale": [4, 4, 1], "isDynamic": False, "isWall": True, "mapInvert": True,
            "mapThickness": 0.0, "mapResolution": [60, 60, 20],
        }],
        "FluidBlocks": [{"denseMode": 0, "start": [0.0, 0.0, -1], "end": [1.0, 2.0, 1],
                         "translation": [0, 0, 0], "scale": [1, 1, 1]}],
    }


def run_splishsplash(method, name, work):
    import pysplishsplash as sph

    path = os.path.join(work, f"ko_{name}.json")
    with open(path, "w") as f:
        json.dump(splishsplash_scene(method), f)
    base = sph.Exec.SimulatorBase()
    base.init(sceneFile=path, useGui=False, useCache=False, outputDir=os.path.join(work, name),
              initialPause=False, stopAt=T_END)
    state = {"front": [], "steps": 0, "n": 0, "cpu0": None}

    def on_step():
        # called after every time step of base.run()
        sim = sph.Simulation.getCurrent()
        fluid = sim.getFluidModel(0)
        t = sph.TimeManager.getCurrent().getTime()
        state["steps"] += 1
        if state["cpu0"] is None:
            # CPU from here on: after the set-up and the first step (counted at the mean cost below)
            state["cpu0"] = cpu_seconds(resource.RUSAGE_SELF)
        state["n"] = fluid.numActiveParticles()
        k = len(state["front"])
        if k < len(CONSENSUS) and t >= CONSENSUS[k][0] / T_STAR - 1e-9:
            state["front"].append(max(fluid.getPosition(i)[0] for i in range(state["n"])))

    base.setTimeStepCB(on_step)
    base.run()
    stepping = cpu_seconds(resource.RUSAGE_SELF) - state["cpu0"]
    cpu = stepping * state["steps"] / max(state["steps"] - 1, 1)
    n, steps, front = state["n"], state["steps"], state["front"]
    return {"solver": f"SPlisHSPlasH 2.19 {name}", "particles": n, "steps": steps, "cpu_s": cpu, "front_m": front}


def run_isph(isph, scene, work):
    out = os.path.join(work, "isph")
    start = cpu_seconds(resource.RUSAGE_CHILDREN)
    subprocess.run([isph, "run", scene, "--threads", "1", "--t-end", repr(T_END), "--out", out, "--quiet"],
                   check=True, stdout=subprocess.DEVNULL)
    cpu = cpu_seconds(resource.RUSAGE_CHILDREN) - start
    summary = json.load(open(os.path.join(out, "summary.json")))
    rows = [(float(r["t_s"]), float(r["x_front_m"])) for r in csv.DictReader(open(os.path.join(out, "front.csv")))]
    front = []
    for t_c, _ in CONSENSUS:
        t = t_c / T_STAR
        # linear interpolation in the front history
        for (t0, x0), (t1, x1) in zip(rows, rows[1:]):
            if t0 <= t <= t1:
                front.append(x0 + (x1 - x0) * (t - t0) / (t1 - t0) if t1 > t0 else x1)
                break
        else:
            front.append(rows[-1][1])
    return {"solver": "isph", "particles": summary["fluid_particles"], "steps": summary["steps"], "cpu_s": cpu,
            "front_m": front}


def main():
    isph, scene = sys.argv[1], sys.argv[2]
    work = tempfile.mkdtemp(prefix="peer_benchmark_")
    rows = [run_splishsplash(3, "IISPH", work), run_splishsplash(4, "DFSPH", work), run_isph(isph, scene, work)]
    ref = rows[0]["cpu_s"]
    print(f"K-O dam break to t = {T_END:.4f} s (T = {CONSENSUS[-1][0]}), 1 thread each; front error = largest "
          f"|x - x_consensus| / x_consensus at T = {', '.join(str(c[0]) for c in CONSENSUS)}")
    print("| solver | fluid particles | steps | CPU s | particle-steps/s per core | front error | CPU / SPlisHSPlasH IISPH |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        err = max(abs(x - z * L) / (z * L) for x, (_, z) in zip(r["front_m"], CONSENSUS))
        print(f"| {r['solver']} | {r['particles']} | {r['steps']} | {r['cpu_s']:.2f} | "
              f"{r['particles'] * r['steps'] / r['cpu_s']:.3e} | {100 * err:.2f} % | {r['cpu_s'] / ref:.2f} |")


if __name__ == "__main__":
    main()
