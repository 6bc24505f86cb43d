#!/usr/bin/env bash
# Build docker/Dockerfile with podman and run `make test` and `make demo` in the image, offline:
# the debian:bookworm base is made from Debian's own packages (debootstrap + podman import), so
# no image registry is needed. Installs what it needs itself (podman, debootstrap, runc), once.
#
#   sudo scripts/container_test.sh             # base image (once), image, make test, make demo
#   sudo scripts/container_test.sh --no-demo   # image and make test only
#   sudo scripts/container_test.sh --new-base  # debootstrap the base again
#   sudo scripts/container_test.sh --base-only # only the offline base (and whether podman runs)
#
# Heavy (about 1 GB of packages, a full test run): it runs under `nice -n 15`. The image's runs
# have no network at all (--network none); the build uses the host's, for Debian and PyPI.
# Logs and figures: build/container/ (each run's build/ folder copied out: test results, logs).
# Exit 0 only when the build, make test and make demo passed.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CACHE="$ROOT/build/container"
BASE=localhost/debian:bookworm IMAGE=localhost/iiwa-teleop
DEMO=1 NEW_BASE=0 BASE_ONLY=0
for arg in "$@"; do
  case "$arg" in
    --no-demo) DEMO=0 ;;
    --new-base) NEW_BASE=1 ;;
    --base-only) BASE_ONLY=1 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "container_test: unknown argument $arg (see --help)" >&2; exit 2 ;;
  esac
done
say() { echo "container_test: $*"; }
die() { echo "container_test: FAILED: $*" >&2; exit 1; }
[[ $EUID -eq 0 ]] || die "run as root (apt-get, debootstrap and rootful podman need it)"
mkdir -p "$CACHE"
NICE=(nice -n 15)

# --- tools (Debian packages, installed only when missing) --------------------------------
tools=(podman debootstrap runc uidmap)
missing=()
for p in "${tools[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  say "installing ${missing[*]}"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >"$CACHE/apt.log" 2>&1 || die "apt-get install ${missing[*]} (see $CACHE/apt.log)"
fi
say "$(podman --version), $(debootstrap --version 2>/dev/null | head -n 1)"

# --- the base image, offline: debootstrap from Debian's packages, then podman import -------
if ((NEW_BASE)) || ! podman image exists "$BASE"; then
  rm -rf "$CACHE/rootfs"
  start=$SECONDS
  say "debootstrap --variant=minbase bookworm ${DEBIAN_MIRROR:-from the default Debian mirror}"
  "${NICE[@]}" debootstrap --variant=minbase bookworm "$CACHE/rootfs" ${DEBIAN_MIRROR:+"$DEBIAN_MIRROR"} \
    >"$CACHE/debootstrap.log" 2>&1 || die "debootstrap (see $CACHE/debootstrap.log)"
  tar -C "$CACHE/rootfs" -c . | "${NICE[@]}" podman import --change 'CMD ["/bin/bash"]' - "$BASE" \
    >"$CACHE/import.log" 2>&1 || die "podman import (see $CACHE/import.log)"
  rm -rf "$CACHE/rootfs"
  say "base image $BASE made in $((SECONDS - start)) s"
else
  say "base image $BASE present (--new-base makes it again)"
fi

# --- can a container run here? -----------------------------------------------------------
# A plain `podman run` first; then what a sandboxed host needs: the container's resource
# limits no higher than this process's own (podman's defaults raise them, which needs
# CAP_SYS_RESOURCE), and runc where crun refuses a hybrid cgroup v1/v2 layout.
GLOBAL=() RUNFLAGS=()
probe() { podman "${GLOBAL[@]}" run --rm --network none "${RUNFLAGS[@]}" "$BASE" true 2>&1; }
if ! err=$(probe); then
  say "plain podman run fails here: $err"
  GLOBAL=(--runtime runc)
  RUNFLAGS=(--ulimit "nofile=$(ulimit -Hn):$(ulimit -Hn)" --ulimit nproc=4096:4096)
  err2=$(probe) || die "podman run fails also with ${GLOBAL[*]} ${RUNFLAGS[*]}: $err2"
  say "podman runs with: ${GLOBAL[*]} ${RUNFLAGS[*]}"
fi
((BASE_ONLY)) && { say "base image $BASE runs: PASSED"; exit 0; }

# --- the image -------------------------------------------------------------------------
# A host whose https goes through an inspecting proxy has its CA in PIP_CERT: pass it in for
# the build only.
build_extra=()
if [[ -n "${PIP_CERT:-}" && -r "${PIP_CERT}" ]]; then
  build_extra=(-v "$PIP_CERT:/run/host-ca.crt:ro" --build-arg PIP_CERT=/run/host-ca.crt)
fi
start=$SECONDS
say "podman build -f docker/Dockerfile -t $IMAGE (log: build/container/image_build.log)"
"${NICE[@]}" podman "${GLOBAL[@]}" build --pull=never --network host "${RUNFLAGS[@]}" \
  "${build_extra[@]}" --build-arg BASE="$BASE" -f "$ROOT/docker/Dockerfile" -t "$IMAGE" "$ROOT" \
  >"$CACHE/image_build.log" 2>&1 || { tail -n 20 "$CACHE/image_build.log"; die "podman build"; }
build_s=$((SECONDS - start))
size_mb=$(($(podman image inspect --format '{{.Size}}' "$IMAGE") / 1000000))
say "image $IMAGE: ${size_mb} MB, built in ${build_s} s"

# --- make test and make demo inside, with no network ------------------------------------
run_in() {  # name, command...: output in build/container/NAME.log, the container's build/
  local name="$1" rc; shift  # (test results, logs) copied to build/container/NAME/
  podman rm -f "iiwa-$name" >/dev/null 2>&1
  "${NICE[@]}" podman "${GLOBAL[@]}" run --name "iiwa-$name" --network none "${RUNFLAGS[@]}" "$IMAGE" \
    "$@" >"$CACHE/$name.log" 2>&1
  rc=$?
  rm -rf "${CACHE:?}/$name" && podman cp "iiwa-$name:/ws/build" "$CACHE/$name" >/dev/null 2>&1
  podman rm -f "iiwa-$name" >/dev/null 2>&1
  return $rc
}
status=0
start=$SECONDS
run_in make_test make test; test_rc=$?
test_s=$((SECONDS - start))
summary=$(grep -E '[0-9]+ passed' "$CACHE/make_test.log" | tail -n 1)
say "make test in the container: exit $test_rc in ${test_s} s: ${summary:-no summary line}"
((test_rc == 0)) || { tail -n 30 "$CACHE/make_test.log"; status=1; }
if ((DEMO)); then
  start=$SECONDS
  run_in make_demo make demo; demo_rc=$?
  demo_s=$((SECONDS - start))
  say "make demo in the container: exit $demo_rc in ${demo_s} s"
  sed -n '/== drilling task report/,$p' "$CACHE/make_demo.log" | sed 's/^/    /'
  ((demo_rc == 0)) || { tail -n 30 "$CACHE/make_demo.log"; status=1; }
fi
{
  echo "image $IMAGE ${size_mb} MB, build ${build_s} s, make test ${test_s} s (exit $test_rc): $summary"
  ((DEMO)) && echo "make demo ${demo_s} s (exit $demo_rc)"
  echo "podman flags: ${GLOBAL[*]} ${RUNFLAGS[*]}; load average $(cut -d' ' -f1-3 /proc/loadavg)"
} >"$CACHE/figures.txt"
say "load average $(cut -d' ' -f1-3 /proc/loadavg)"
((status == 0)) && say "PASSED" || say "FAILED"
exit $status
