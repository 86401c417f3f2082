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

# Every option each script depends on is passed explicitly: a build folder configured by one script and
# reused by the other must never keep a setting that changes what the second one builds or tests
# (scripts/run, then scripts/test, on one checkout).
release_options=(-DCMAKE_BUILD_TYPE=Release -DGLASSNAV_POLYGON_BACKEND=CGAL -DGLASSNAV_SANITIZE=OFF
  -DGLASSNAV_FUZZ=OFF -DGLASSNAV_BUILD_TOOLS=ON)
# scripts/run builds only glassnav-sim; the tests stay configured as they were (or as the default, ON).
run_options=("${release_options[@]}")
# scripts/test builds and runs everything.
test_options=("${release_options[@]}" -DGLASSNAV_BUILD_TESTS=ON -DGLASSNAV_BUILD_EXAMPLES=ON)

# configure_release [BUILD_DIR] OPTIONS... : the Release build folder (default $build).
configure_release() {
  local dir="$build"
  if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
    dir="$1"
    shift
  fi
  cmake -S "$root" -B "$dir" -DCMAKE_INSTALL_PREFIX="$dir/install" "$@"
}

build_release() {
  cmake --build "$build" -j "$jobs"
}
