#!/usr/bin/env bash
# The window's automatic decomposition against the CLI's, on the same mesh: runs
# `segment MESH` and the window's `meshseg MESH --screenshot` (which opens the mesh, runs Auto
# with the default parameters and closes) RUNS times each, alternately, and prints each
# decomposition time and the median ratio window / CLI. The CLI's time is its JSON's
# `timings.decompose`; the window's is the Auto job's, which the `--screenshot` run prints.
#
#   scripts/window-parity.sh MESH [RUNS]      (default 3 runs; release binaries from
#                                             target/release, or MESHSEG_BIN_DIR)
#
# Needs a display: without DISPLAY it starts Xvfb on :97 (`apt-get install xvfb`). Build
# first: cargo build --release -p meshseg --bins
set -euo pipefail
cd "$(dirname "$0")/.."
mesh=${1:?usage: scripts/window-parity.sh MESH [RUNS]}
runs=${2:-3}
bin=${MESHSEG_BIN_DIR:-target/release}
for b in segment meshseg; do
  [ -x "$bin/$b" ] || { echo "no $bin/$b: cargo build --release -p meshseg --bins" >&2; exit 1; }
done
scratch=$(mktemp -d)
xvfb=""
cleanup() {
  [ -n "$xvfb" ] && kill "$xvfb" 2>/dev/null || true
  rm -rf "$scratch"
}
trap cleanup EXIT
if [ -z "${DISPLAY:-}" ]; then
  Xvfb :97 -screen 0 1600x1000x24 >/dev/null 2>&1 &
  xvfb=$!
  export DISPLAY=:97
  sleep 1
fi

# The window is left alone, as someone waiting for it would: the pointer off it (no hover,
# no tooltip), where xdotool can put it.
if command -v xdotool >/dev/null; then xdotool mousemove 4000 4000 || true; fi

cli_times=()
window_times=()
for i in $(seq "$runs"); do
  rm -rf "$scratch/cli"
  "$bin/segment" "$mesh" -q -o "$scratch/cli" >/dev/null
  json="$scratch/cli/$(basename "${mesh%.*}").json"
  cli=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["timings"]["decompose"])' "$json")
  window=$("$bin/meshseg" "$mesh" --screenshot "$scratch/window.png" 2>&1 \
    | sed -n 's/^meshseg: Decomposing .* took \([0-9.]*\) s$/\1/p' | tail -1)
  [ -n "$window" ] || { echo "the window printed no Auto time" >&2; exit 1; }
  printf 'run %d: CLI %.3f s, window %.3f s\n' "$i" "$cli" "$window"
  cli_times+=("$cli")
  window_times+=("$window")
done
python3 - "${cli_times[*]}" "${window_times[*]}" <<'EOF'
import statistics, sys
cli = [float(t) for t in sys.argv[1].split()]
window = [float(t) for t in sys.argv[2].split()]
ratios = [w / c for w, c in zip(window, cli)]
print(f"median: CLI {statistics.median(cli):.3f} s, window {statistics.median(window):.3f} s, "
      f"ratio window / CLI {statistics.median(ratios):.2f} (runs {', '.join(f'{r:.2f}' for r in ratios)})")
EOF
