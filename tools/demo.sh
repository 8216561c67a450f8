#!/usr/bin/env bash
# Installs what is missing, builds, and evaluates the demo scene: the paper's Table sphere.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh >/dev/null
./build/vesicle energy -options_file input/table_sphere.opts "$@"
