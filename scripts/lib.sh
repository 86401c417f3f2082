# Shared by scripts/run and scripts/test: stage timing and the Release build.
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${GLASSNAV_BUILD_DIR:-$root/build}"
jobs="${GLASSNAV_JOBS:-2}"
stage_names=()
stage_secs=()

# stage NAME COMMAND... : runs the command, prints and records how long it took.
stage() {
  local name="$1"
  shift
  local t0
  t0=$(date +%s)
  echo "==> [$name] $*"
  "$@"
  local dt=$(($(date +%s) - t0))
  stage_names+=("$name")
  stage_secs+=("$dt")
  echo "<== [$name] ${dt} s"
}

stage_summary() {
  echo
  echo "Stage times:"
  local total=0
  for i in "${!stage_names[@]}"; do
    printf '  %-28s %5d s\n' "${stage_names[$i]}" "${stage_secs[$i]}"
    total=$((total + stage_secs[$i]))
  done
  printf '  %-28s %5d s\n' "total" "$total"
}

configure_release() {
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$build/install" "$@"
}

build_release() {
  cmake --build "$build" -j "$jobs"
}
