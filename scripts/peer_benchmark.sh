#!/usr/bin/env bash
# The peer benchmark of issue 19: the K-O dam break (4,050 particles) by SPlisHSPlasH 2.19
# (IISPH and DFSPH, each at its default maxError 0.01 % and at its 2-D scene's 0.1 %; the PyPI
# wheel `pysplishsplash`) and by isph, one thread each, in one invocation; prints CPU seconds,
# steps, pressure iterations per step, particle-steps/s per core, mean density error and the
# front error against the SPH consensus. Settings and why: scripts/peer_benchmark.py. About 2 min.
#
#   scripts/peer_benchmark.sh            # makes runs/peer_venv on first use (5.6 MB wheel)
#   PEER_VENV=/path/to/venv scripts/peer_benchmark.sh   # a venv with pysplishsplash 2.19.0
#
# Not part of the test suite: speed is a benchmark, never a test. Needs python3 with venv and
# network access to PyPI on first use.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${PEER_VENV:-runs/peer_venv}
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet --disable-pip-version-check pysplishsplash==2.19.0
fi
cargo build --release -p isph --quiet
# the wheel bundles a libGLdispatch that crashes on import; Debian's own is preloaded instead
gl=$(ldconfig -p | awk '/libGLdispatch.so.0/ {print $NF; exit}')
export OMP_NUM_THREADS=1
LD_PRELOAD=${gl:-} "$venv/bin/python" scripts/peer_benchmark.py target/release/isph data/scenes/dambreak_water_ko.toml
