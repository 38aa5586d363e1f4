#!/usr/bin/env bash
# The proof that a change leaves the labels alone: runs the `segment` CLI on every asset and
# on every model of the benchmark's development slice, automatically and with `--segments k`,
# and compares the sha256 of every .seg it writes with the baseline in tests/labels.sha256.
#
#   scripts/labels.sh            compare; exit 1 and name the inputs whose labels differ
#   scripts/labels.sh --write    regenerate tests/labels.sha256 from the current code
#
# k is the benchmark's "k by model" protocol (crates/decompose/examples/psb_eval.rs): the
# humans' most frequent segment count, `segments_mode` in models.tsv; for an asset with a
# reference NAME.seg beside it, that file's number of distinct labels (assets without one run
# automatically only).
#
# It uses the release binary (build it first: `cargo build --release --bin segment
# --no-default-features`; SEGMENT=path overrides it) and reads the slice from
# ../shared/data/psb-dev (PSB=dir overrides it). Without the slice only the assets are
# compared, and it says so. The baseline holds hashes only, never benchmark data.
#
# The labels are meant to stay byte-identical across refactors. A change that changes them on
# purpose regenerates the baseline with --write and says in its commit message why the labels
# moved (and what the benchmark scores did).
set -euo pipefail
cd "$(dirname "$0")/.."

bin="${SEGMENT:-target/release/segment}"
data="${PSB:-../shared/data/psb-dev}"
baseline=tests/labels.sha256
write=false
case "${1:-}" in
  --write) write=true ;;
  "") ;;
  *) echo "usage: scripts/labels.sh [--write]" >&2; exit 2 ;;
esac
[ -x "$bin" ] || { echo "labels.sh: $bin is missing; build it with cargo build --release --bin segment --no-default-features" >&2; exit 2; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# run GROUP ARGS... : decomposes into $work/GROUP (every input of one call shares it).
run() {
  local group="$1"; shift
  "$bin" --quiet --brief --out "$work/$group" "$@" >/dev/null
}

# The assets: automatic, and k = the reference's distinct labels where there is one.
run assets/auto assets/*.obj
for mesh in assets/*.obj; do
  ref="${mesh%.obj}.seg"
  [ -f "$ref" ] || continue
  k="$(grep -v '^\s*$' "$ref" | sort -u | wc -l)"
  run "assets/k" --segments "$k" "$mesh"
done

have_psb=false
if [ -f "$data/models.tsv" ]; then
  have_psb=true
  run psb/auto "$data"/off/*.off
  # One call per k: the models that share a segments_mode share a call.
  for k in $(awk -F'\t' 'NR > 1 { print $7 }' "$data/models.tsv" | sort -un); do
    mapfile -t meshes < <(awk -F'\t' -v k="$k" -v d="$data/off" 'NR > 1 && $7 == k { print d "/" $1 ".off" }' "$data/models.tsv")
    run psb/k --segments "$k" "${meshes[@]}"
  done
else
  echo "labels.sh: $data/models.tsv is absent: comparing the assets only" >&2
fi

# One line per .seg: its hash and GROUP/NAME.seg.
(cd "$work" && find . -name '*.seg' -not -path '*/parts/*' | sed 's|^\./||' | LC_ALL=C sort | xargs sha256sum) > "$work/now.sha256"

if $write; then
  $have_psb || { echo "labels.sh: --write needs the benchmark slice ($data)" >&2; exit 2; }
  cp "$work/now.sha256" "$baseline"
  echo "labels.sh: wrote $(wc -l < "$baseline") hashes to $baseline"
  exit 0
fi

expected="$work/expected.sha256"
if $have_psb; then cp "$baseline" "$expected"; else grep '  assets/' "$baseline" > "$expected"; fi
if diff -q "$expected" "$work/now.sha256" >/dev/null; then
  echo "labels.sh: all $(wc -l < "$expected") label files match $baseline"
  exit 0
fi
echo "labels.sh: labels differ from $baseline for:" >&2
# The names whose hash changed, went missing or are new.
diff <(sort -k2 "$expected") <(sort -k2 "$work/now.sha256") | awk '/^[<>]/ { print $3 }' | LC_ALL=C sort -u | sed 's/^/  /' >&2
exit 1
