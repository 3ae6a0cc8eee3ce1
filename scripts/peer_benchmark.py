"""The Koshizuka & Oka dam break (data/scenes/dambreak_water_ko.toml: column 1 m x 2 m, tank
4 m x 4 m, dx = 1/45 m, 4,050 particles) run by SPlisHSPlasH 2.19 (PyPI `pysplishsplash`, IISPH
and DFSPH) and by isph, one thread each, in one invocation, to T = 2.32 (t = 0.524 s): CPU seconds,
steps, pressure iterations per step, particle-steps per second per core, mean density error and
the front against the SPH consensus of compare/src/cases.rs (KO_CONSENSUS).

Run through scripts/peer_benchmark.sh, which makes the virtual environment and sets what the
wheel needs. Not part of the test suite: speed is a benchmark, never a test.

SPlisHSPlasH settings, and why (second version, 2026-12-17)
-----------------------------------------------------------
* Time stepping as the wheel's own 2-D dam break (data/Scenes/DamBreakModel_2D.json): CFL method
  1, CFL factor 1, dt <= 5 ms. Water viscosity (standard, nu = 1e-6 m^2/s) as isph's scene, not
  the scene's 0.01 and vorticity model.
* Solver tolerance: SPlisHSPlasH stops its pressure iterations when the predicted average
  density deviation is below maxError per cent of the rest density (at least 2, at most 100
  iterations). Its default maxError is 0.01 % for IISPH and for
  DFSPH; its 2-D dam break scene sets 0.1 % (DFSPH block; divergence solver 0.1 % as default).
  The tolerance sets the peer's time (IISPH 51 vs 10 CPU-s), so both are printed: each method at
  the default 0.01 % and at the 2-D scene's 0.1 %. isph's tolerance is of another kind: each
  step's pressure Poisson equation is solved to a relative residual of 1e-8; its density is not
  iterated on, and its mean density error (Eq. 28, particles off the free surface) is what its
  density_error.csv records. The density error column holds, for SPlisHSPlasH, the step mean of
  max(rho - rho0, 0) / rho0 over all particles (the compression its criterion bounds; it flags
  no free surface), and for isph that Eq. 28 error; both are averaged over the run.
* Boundary: Akinci et al. (2012) boundary particles, one layer, sampled by SPlisHSPlasH on the
  tank's outline. The tank outline is put half a spacing inside the solid (x = -dx/2 and
  4 + dx/2, floor y = -dx/2), where isph has its first wall-particle layer, so that the fluid
  block is isph's lattice exactly: 45 x 90 = 4,050 particles at ((i + 1/2) dx, (j + 1/2) dx),
  filling x in [0, 1], y in [0, 2]. (FluidBlocks with denseMode 0 puts particles at start + 2r
  + k 2r, round((end - start) / 2r) - 1 of them per axis; the block runs from -dx/2 to
  45.5 dx and 90.5 dx.) With the outline at x = 0 instead, the particles half a spacing from
  the boundary layer blow the column apart (measured: DFSPH front at 380 m at T = 0.77, IISPH
  25 % off). The first version's block (start 0, end 1 x 2, outline at 0) gave particles at 1
  to 44 dx, 44 x 89 = 3,916 of them in a 0.978 m x 1.978 m column.
  Bender et al. (2019) volume maps, the 2-D scene's boundary, with this block and maxError
  0.1 % put the front 15 % (IISPH, map 60 x 60 cells), 36 % and 190 % (DFSPH, 180 x 180 and
  60 x 60) off the consensus (measured), and the first version measured 91 CPU-s for an IISPH
  run with them, most of it building the map; so they are not used.
* Each SPlisHSPlasH case runs in its own process. Its CPU time counts from the end of the first
  step (set-up excluded), the first step at the mean cost; the time this script's per-step
  callback takes (iteration counts, density error, front) is measured and subtracted.
* The front is taken the same way for all solvers: the largest x of a fluid particle with at
  least three fluid neighbours, plus dx/2, interpolated linearly in time to the consensus times.
  (The first version took SPlisHSPlasH's largest particle x at the first step past each time.)

Measured 2026-12-17 with this script (1 thread; isph built from that day's working tree, which
another engineer was changing), the last of four runs that day and, in brackets, the CPU range
over the four:

| solver | tolerance | particles | steps | pressure iterations / step | CPU s | particle-steps/s | mean density error | front error |
|---|---|---:|---:|---:|---:|---:|---:|---:|
| SPlisHSPlasH IISPH | maxError 0.01 % (default) | 4050 | 259 | 57.8 | 51.4 (46.8-51.7) | 2.0e4 | 0.11 % | 1.27 % |
| SPlisHSPlasH IISPH | maxError 0.1 % (2-D scene) | 4050 | 272 | 8.3 | 9.9 (9.3-10.4) | 1.1e5 | 0.27 % | 1.92 % |
| SPlisHSPlasH DFSPH | maxError 0.01 % (default) | 4050 | 255 | 92.9 + 1.2 | 12.9 (11.7-13.9) | 8.0e4 | 0.04 % | 0.86 % |
| SPlisHSPlasH DFSPH | maxError 0.1 % (2-D scene) | 4050 | 254 | 16.8 + 1.2 | 3.4 (3.2-3.8) | 3.0e5 | 0.12 % | 0.51 % |
| isph | Poisson residual 1e-8 | 4050 | 376 | 27.2 | 15.9 (15.9-17.0) | 9.6e4 | 0.31 % | 1.82 % |

DFSPH iterations are density + divergence solver. DFSPH at the default tolerance ends 152 of its
255 steps at the 100-iteration cap: 0.01 % is below what it reaches in 100 iterations. IISPH
costs about 3.4 ms per iteration at 4,050 particles, DFSPH 0.5 ms. The peer's steps, iterations,
density errors and fronts were the same in every run; isph's earlier runs that day, of an
earlier working tree, took 379 steps at 26.1 iterations (front 1.83 %).

Why the first version's IISPH took 46.8 CPU-s where an earlier hand-made run took 9.6: the
first version set no IISPH block, so IISPH ran at its default maxError of 0.01 %, 57.8
iterations per step (15 steps at the cap). The same first-version scene (3,916 particles,
outline at x = 0) with maxError 0.1 % ran 9.15 CPU-s, 8.9 iterations per step, 260 steps
(measured 2026-12-17); so the hand-made run was most likely at 0.1 %, the value of the 2-D
scene's DFSPH block. Its settings were not recorded, so this is a reproduction, not a proof.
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
# (simulationMethod, name, maxError [%], where the value comes from)
PEER_CASES = [
    (3, "IISPH", 0.01, "default"),
    (3, "IISPH", 0.1, "2-D scene"),
    (4, "DFSPH", 0.01, "default"),
    (4, "DFSPH", 0.1, "2-D scene"),
]
MARK = "PEER_RESULT "


def cpu_seconds(who):
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def splishsplash_scene(method, max_error):
    """The K-O geometry as a SPlisHSPlasH 2-D scene (after its DamBreakModel_2D.json)."""
    r = DX / 2
    solver = {"minIterations": 2, "maxIterations": 100, "maxError": max_error}
    if method == 4:
        solver.update({"maxIterationsV": 100, "maxErrorV": 0.1, "enableDivergenceSolver": True})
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
            # Akinci et al. 2012 boundary particles (see the module docstring)
            "boundaryHandlingMethod": 0,
            "stopAt": T_END,
            {3: "IISPH", 4: "DFSPH"}[method]: solver,
        },
        "Materials": [{"id": "Fluid", "density0": 1000, "viscosityMethod": 1,
                       "Standard viscosity": {"viscosity": 1.0e-6}}],
        # the unit box scaled to the 4 m tank plus dx: its outline, where the boundary particles
        # sit, runs half a spacing inside the solid, like isph's first wall-particle layer
        "RigidBodies": [{
            "geometryFile": os.path.join(os.path.dirname(sys.executable), "data/models/UnitBox.obj"),
            "translation": [2.0, 2.0, 0], "rotationAxis": [1, 0, 0], "rotationAngle": 0,
            "scale": [4 + DX, 4 + DX, 1], "isDynamic": False, "isWall": True, "mapInvert": True,
            "mapThickness": 0.0, "mapResolution": [60, 60, 20],
        }],
        # denseMode 0 places round((end - start) / dx) - 1 particles per axis from start + dx:
        # 45 x 90 at ((i + 1/2) dx, (j + 1/2) dx)
        "FluidBlocks": [{"denseMode": 0, "start": [-0.5 * DX, -0.5 * DX, -1], "end": [45.5 * DX, 90.5 * DX, 1],
                         "translation": [0, 0, 0], "scale": [1, 1, 1]}],
    }


def run_splishsplash(method, max_error, work):
    """One SPlisHSPlasH run in this process; returns the measured row as a dict."""
    import numpy as np
    import pysplishsplash as sph

    name = {3: "IISPH", 4: "DFSPH"}[method]
    path = os.path.join(work, f"ko_{name}_{max_error}.json")
    with open(path, "w") as f:
        json.dump(splishsplash_scene(method, max_error), f)
    base = sph.Exec.SimulatorBase()
    base.init(sceneFile=path, useGui=False, useCache=False, outputDir=os.path.join(work, f"{name}_{max_error}"),
              initialPause=False, stopAt=T_END)
    st = {"steps": 0, "cpu0": None, "callback": 0.0, "front": [], "prev": None, "it": 0, "itv": 0, "derr": 0.0}

    def front(sim, fluid, n):
        x = np.array(fluid.getFieldBuffer("position"), copy=False)[:n, 0]
        nbrs = np.array([sim.numberOfNeighbors(0, 0, i) for i in range(n)])
        return float(x[nbrs >= 3].max()) + DX / 2

    def on_step():
        # called after every time step of base.run(); its own CPU time is subtracted
        c = cpu_seconds(resource.RUSAGE_SELF)
        sim = sph.Simulation.getCurrent()
        fluid = sim.getFluidModel(0)
        ts = sim.getTimeStep()
        t = sph.TimeManager.getCurrent().getTime()
        st["steps"] += 1
        if st["cpu0"] is None:
            # CPU from here on: after the set-up and the first step (counted at the mean cost below)
            st["cpu0"] = c
            st["max_error"] = ts.getValueFloat(type(ts).MAX_ERROR)
        n = st["n"] = fluid.numActiveParticles()
        st["it"] += ts.getValueInt(type(ts).SOLVER_ITERATIONS)
        if method == 4:
            st["itv"] += ts.getValueInt(sph.TimeStepDFSPH.SOLVER_ITERATIONS_V)
        rho = np.array(fluid.getFieldBuffer("density"), copy=False)[:n].astype(float)
        rho0 = fluid.getDensity0()
        st["derr"] += float(np.maximum(rho - rho0, 0).mean()) / rho0
        k = len(st["front"])
        if k < len(CONSENSUS):
            tc = CONSENSUS[k][0] / T_STAR
            if t >= tc - 1e-12:
                x = front(sim, fluid, n)
                t0, x0 = st["prev"] if st["prev"] else (t, x)
                st["front"].append(x0 + (x - x0) * (tc - t0) / (t - t0) if t > t0 else x)
                st["prev"] = None
            elif t >= tc - 0.02:
                st["prev"] = (t, front(sim, fluid, n))
        st["callback"] += cpu_seconds(resource.RUSAGE_SELF) - c

    base.setTimeStepCB(on_step)
    base.run()
    stepping = cpu_seconds(resource.RUSAGE_SELF) - st["cpu0"] - st["callback"]
    steps = st["steps"]
    if abs(st["max_error"] - max_error) > 1e-6 * max_error:
        raise RuntimeError(f"{name}: maxError {st['max_error']} was read back, {max_error} was set")
    iterations = f"{st['it'] / steps:.1f}" + (f" + {st['itv'] / steps:.1f}" if method == 4 else "")
    return {"solver": f"SPlisHSPlasH 2.19 {name}", "particles": st["n"], "steps": steps,
            "cpu_s": stepping * steps / max(steps - 1, 1), "iterations": iterations,
            "density_error": st["derr"] / steps, "front_m": st["front"]}


def run_peer_case(method, max_error, source, work):
    """A SPlisHSPlasH case in a child process of its own (this script with --peer)."""
    # SPlisHSPlasH logs every step to stderr: kept, and shown only if the case fails
    p = subprocess.run([sys.executable, os.path.abspath(__file__), "--peer", str(method), repr(max_error), work],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.stderr.write(p.stderr[-4000:])
        raise RuntimeError(f"SPlisHSPlasH method {method}, maxError {max_error}: exit status {p.returncode}")
    row = json.loads(next(line for line in p.stdout.splitlines() if line.startswith(MARK))[len(MARK):])
    row["tolerance"] = f"maxError {max_error:g} % ({source})"
    return row


def run_isph(isph, scene, work):
    out = os.path.join(work, "isph")
    start = cpu_seconds(resource.RUSAGE_CHILDREN)
    p = subprocess.run([isph, "run", scene, "--threads", "1", "--t-end", repr(T_END), "--out", out, "--quiet"],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.stderr.write(p.stderr[-4000:])
        raise RuntimeError(f"isph: exit status {p.returncode}")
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
    errors = [float(r["density_error"]) for r in csv.DictReader(open(os.path.join(out, "density_error.csv")))]
    return {"solver": "isph", "tolerance": f"Poisson residual {summary['poisson_tolerance']:g}",
            "particles": summary["fluid_particles"], "steps": summary["steps"], "cpu_s": cpu,
            "iterations": f"{summary['mean_poisson_iterations']:.1f}", "density_error": sum(errors) / len(errors),
            "front_m": front}


def main():
    if sys.argv[1] == "--peer":
        row = run_splishsplash(int(sys.argv[2]), float(sys.argv[3]), sys.argv[4])
        print(MARK + json.dumps(row), flush=True)
        return
    isph, scene = sys.argv[1], sys.argv[2]
    work = tempfile.mkdtemp(prefix="peer_benchmark_")
    rows = [run_peer_case(m, e, s, work) for m, _, e, s in PEER_CASES] + [run_isph(isph, scene, work)]
    ref = rows[-1]["cpu_s"]
    print(f"K-O dam break to t = {T_END:.4f} s (T = {CONSENSUS[-1][0]}), 1 thread each; front error = largest "
          f"|x - x_consensus| / x_consensus at T = {', '.join(str(c[0]) for c in CONSENSUS)}; DFSPH iterations are "
          "density + divergence solver; density error: SPlisHSPlasH mean max(rho - rho0, 0) / rho0 over all "
          "particles, isph Eq. 28 off the free surface, both averaged over the run")
    print("| solver | tolerance | fluid particles | steps | pressure iterations / step | CPU s "
          "| particle-steps/s per core | mean density error | front error | CPU / isph |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        err = max(abs(x - z * L) / (z * L) for x, (_, z) in zip(r["front_m"], CONSENSUS))
        print(f"| {r['solver']} | {r['tolerance']} | {r['particles']} | {r['steps']} | {r['iterations']} | "
              f"{r['cpu_s']:.2f} | {r['particles'] * r['steps'] / r['cpu_s']:.2e} | "
              f"{100 * r['density_error']:.2f} % | {100 * err:.2f} % | {r['cpu_s'] / ref:.2f} |")


if __name__ == "__main__":
    main()
