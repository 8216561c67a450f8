#!/usr/bin/env bash
# Installs what is missing, builds, evaluates the paper's Table sphere (a second), then runs the
# program's main job on a small scene: the minimal energy path of the fusion of two spheres R* = 10
# into a dumbbell (input/fusion_demo.opts, about a minute on 2 cores), prints its saddle,
# barriers and protein force, and draws the paper's figures into its folder (figures/*.png).
# Extra arguments go to the string run (e.g. -images 16).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh >/dev/null
./build/vesicle energy -options_file input/table_sphere.opts
out="runs/demo-fusion-$(date +%Y%m%d-%H%M%S)"
ranks=$(( $(nproc) >= 2 ? 2 : 1 ))
mpi=(mpiexec -n "$ranks" --oversubscribe)
[ "$(id -u)" = 0 ] && mpi+=(--allow-run-as-root)
echo "vesicle string on $ranks rank(s): the fusion of two spheres R* = 10 (input/fusion_demo.opts) into $out"
"${mpi[@]}" ./build/vesicle string -options_file input/fusion_demo.opts -progress 10 -out "$out" "$@"
/usr/bin/python3 tools/plot_string.py "$out"
