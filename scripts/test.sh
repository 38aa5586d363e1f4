#!/usr/bin/env bash
# Runs every check meshseg has: installs what the tests need when it is missing (Mesa's
# lavapipe Vulkan driver and the Vulkan loader, for the render and GUI tests; Python's venv
# module), then formatting, clippy (with and without the window's `gui` feature), the whole
# Rust test suite, and the Python package's tests (crates/python: its wheel built by maturin
# into a virtual environment under target/, tested with pytest against the `segment` binary).
set -euo pipefail
cd "$(dirname "$0")/.."

need=()
[ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] || [ -e /usr/share/vulkan/icd.d/lvp_icd.json ] \
  || ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 || need+=(mesa-vulkan-drivers)
ldconfig -p 2>/dev/null | grep -q 'libvulkan.so.1' || need+=(libvulkan1)
python3 -c 'import venv, ensurepip' 2>/dev/null || need+=(python3-venv)
if [ ${#need[@]} -gt 0 ]; then
  echo "installing ${need[*]} for the render tests"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}"
fi

# Mesa's window-system code asks for a runtime folder on every device it opens and prints an
# error without one (as in containers and CI): give it a private one for this run.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  XDG_RUNTIME_DIR="$(mktemp -d)"
  export XDG_RUNTIME_DIR
  trap 'rm -rf "$XDG_RUNTIME_DIR"' EXIT
fi

cargo fmt --all --check
cargo clippy --workspace --all-targets --locked -- -D warnings
# The batch tool without the window (`--no-default-features`: no eframe, egui, winit, rfd).
cargo clippy -p meshseg --all-targets --no-default-features --locked -- -D warnings
# The tests that score the Princeton benchmark's development slice read it from
# ../shared/data/psb-dev. Without it they skip (each prints why; `cargo test -- --nocapture`
# shows it), unless CI is set, where they fail instead.
if [ ! -d ../shared/data/psb-dev ]; then
  if [ -n "${CI:-}" ]; then
    echo "CI is set but ../shared/data/psb-dev is absent: the benchmark tests will fail"
  else
    echo "../shared/data/psb-dev is absent and CI is unset: the benchmark tests skip"
  fi
fi
cargo test --workspace --locked

# Python: the meshseg wheel (crates/python) built in the dev profile (no LTO: a short build;
# the tests run the same engine code as the optimised wheel), installed into a virtual
# environment with what its tests need, and tested against the `segment` binary that
# `cargo test` has just built: the end-to-end tests' build of it, `segment-under-test`, from
# the same source (`cargo test` builds no `target/debug/segment` on a fresh clone).
py_env=target/python-venv
[ -x "$py_env/bin/python" ] || python3 -m venv "$py_env"
"$py_env/bin/python" -m pip install -q --disable-pip-version-check -r crates/python/requirements-test.txt
rm -rf target/wheels
"$py_env/bin/maturin" build -q --locked --profile dev --manifest-path crates/python/Cargo.toml \
  --interpreter "$py_env/bin/python" --out target/wheels
"$py_env/bin/python" -m pip install -q --disable-pip-version-check --force-reinstall --no-deps \
  target/wheels/meshseg-*.whl
MESHSEG_SEGMENT_BIN="$PWD/target/debug/segment-under-test" "$py_env/bin/python" -m pytest -q crates/python/tests
