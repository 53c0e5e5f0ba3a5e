#!/usr/bin/env bash
# First run on a bare machine: builds a Debian 12 (bookworm) minbase system with debootstrap,
# clones this repository into it (the committed HEAD, or GIV_REF) and runs the README's two
# commands there, `bash scripts/demo.sh` then `bash scripts/test.sh`, as a new user would.
# Needs root and network access to a Debian mirror; slow (a full package install and build):
# run by hand, or in CI where root and debootstrap exist.
# Environment: GIV_CHROOT (default /tmp/giv-minbase: removed and made afresh unless
# GIV_CHROOT_KEEP=1 and it exists), GIV_MIRROR (default http://deb.debian.org/debian),
# GIV_REF (default HEAD), GIV_JOBS (passed to the scripts), GIV_MINBASE_STEPS (default
# "demo test"; "demo" runs only the first command).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=${GIV_CHROOT:-/tmp/giv-minbase}
MIRROR=${GIV_MIRROR:-http://deb.debian.org/debian}
REF=${GIV_REF:-HEAD}
STEPS=${GIV_MINBASE_STEPS:-demo test}
[ "$(id -u)" -eq 0 ] || { echo "minbase_test: needs root (debootstrap, chroot)" >&2; exit 2; }
if ! command -v debootstrap >/dev/null; then
  echo "minbase_test: installing debootstrap"
  apt-get -o DPkg::Lock::Timeout=600 update -qq && DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y -qq debootstrap >/dev/null
fi

cleanup() {
  for m in dev/pts dev proc; do
    mountpoint -q "$ROOT/$m" 2>/dev/null && umount -l "$ROOT/$m" || true
  done
}
trap cleanup EXIT

if [ "${GIV_CHROOT_KEEP:-0}" = 1 ] && [ -x "$ROOT/bin/bash" ]; then
  echo "minbase_test: reusing $ROOT"
else
  cleanup
  rm -rf "$ROOT"
  echo "minbase_test: debootstrap --variant=minbase bookworm $ROOT ($MIRROR)"
  start=$(date +%s)
  debootstrap --variant=minbase bookworm "$ROOT" "$MIRROR" >"$ROOT.debootstrap.log" 2>&1 || {
    tail -20 "$ROOT.debootstrap.log" >&2
    exit 1
  }
  echo "minbase_test: debootstrap took $(($(date +%s) - start)) s"
fi
cp /etc/resolv.conf "$ROOT/etc/resolv.conf"
mount -t proc proc "$ROOT/proc"
mount --bind /dev "$ROOT/dev"
mount --bind /dev/pts "$ROOT/dev/pts"

# The repository as committed (no build dirs, no local changes), without the data sets.
rm -rf "$ROOT/root/giv"
git archive --format=tar --prefix=giv/ "$REF" | tar -x -C "$ROOT/root"
echo "minbase_test: $(git rev-parse --short "$REF") copied to $ROOT/root/giv"

status=0
for step in $STEPS; do
  echo "minbase_test: == bash scripts/$step.sh =="
  start=$(date +%s)
  if chroot "$ROOT" /usr/bin/env -i HOME=/root PATH=/usr/sbin:/usr/bin:/sbin:/bin \
    ${GIV_JOBS:+GIV_JOBS=$GIV_JOBS} /bin/bash -c "cd /root/giv && bash scripts/$step.sh"; then
    echo "minbase_test: $step.sh passed in $(($(date +%s) - start)) s"
  else
    status=$?
    echo "minbase_test: $step.sh FAILED (status $status) after $(($(date +%s) - start)) s" >&2
    break
  fi
done
exit $status
