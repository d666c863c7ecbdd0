#!/usr/bin/env bash
# Proves the README's two commands on a fresh Debian 12 machine: a minimal bookworm chroot
# (debootstrap --variant=minbase, plus git, ca-certificates and sudo), a fresh clone of one
# commit of this repository, then `tools/bootstrap.sh demo` and/or `test` run inside as an
# ordinary user with sudo, under LANG=C.UTF-8. Needs root (debootstrap, chroot, mount) and
# network access to the Debian mirror.
#
#   tools/check_fresh_debian.sh [options] [demo] [test] [run 'COMMAND']
#     --chroot DIR   pristine base chroot, created with debootstrap when missing and never
#                    changed afterwards (default $DEIXIS_CHROOT, else ../chroot-bookworm)
#     --commit REV   what to clone (default HEAD; uncommitted changes are not included)
#     --reuse        keep the work copy of the last run (installed packages, clone, build):
#                    the clone is moved to REV and only what changed is rebuilt. Without it
#                    the work copy DIR.work is recreated from the base, so nothing is left
#                    over from an earlier run.
#   Steps run in order (default: demo). `run 'COMMAND'` runs COMMAND in the clone, e.g.
#     tools/check_fresh_debian.sh --reuse run 'build/bin/render_tests --gtest_filter=RunCommand.*'
#   Exit status 0 when every step passed. Downloaded .debs are kept in DIR.apt-cache.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
chroot_dir=${DEIXIS_CHROOT:-$(dirname "$repo")/chroot-bookworm}
mirror=${DEIXIS_DEBIAN_MIRROR:-http://deb.debian.org/debian}
rev=HEAD
reuse=0
steps=()
while (($#)); do
  case $1 in
    --chroot) chroot_dir=$2; shift 2 ;;
    --commit) rev=$2; shift 2 ;;
    --reuse) reuse=1; shift ;;
    demo | test) steps+=("$1"); shift ;;
    run) steps+=("run:$2"); shift 2 ;;
    -h | --help) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "check_fresh_debian: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
((${#steps[@]})) || steps=(demo)
if [ "$(id -u)" -ne 0 ]; then
  echo "check_fresh_debian: needs root for debootstrap, chroot and mount" >&2
  exit 2
fi
chroot_dir=$(realpath -m "$chroot_dir")
case $chroot_dir/ in "$repo"/*) echo "check_fresh_debian: the chroot must be outside the project" >&2; exit 2 ;; esac
commit=$(git -C "$repo" rev-parse --verify "$rev^{commit}")
work=$chroot_dir.work
cache=$chroot_dir.apt-cache
user=dev
log() { echo "check_fresh_debian: $*"; }

# The base: what a fresh Debian 12 machine has, before the user clones the project.
if [ ! -f "$chroot_dir/etc/debian_version" ]; then
  command -v debootstrap >/dev/null || { apt-get update -qq && apt-get install -y -qq debootstrap; }
  log "creating $chroot_dir with debootstrap (bookworm, minbase)"
  debootstrap --variant=minbase --include=git,ca-certificates,sudo bookworm "$chroot_dir" "$mirror"
fi

mounted=()
unmount_all() {
  local i
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do umount -l "${mounted[i]}" || true; done
  mounted=()
}
trap unmount_all EXIT
mount_in() {  # mount-args... target
  mount "$@"
  mounted+=("${!#}")
}

if ((reuse == 0)) || [ ! -d "$work" ]; then
  [ ! -d "$work" ] || { grep -q " $work/" /proc/mounts && { log "$work has mounts, refusing to delete it" >&2; exit 1; }; rm -rf "$work"; }
  log "copying the base to $work"
  cp -a "$chroot_dir" "$work"
  chroot "$work" useradd --create-home --shell /bin/bash "$user"
  echo "$user ALL=(ALL) NOPASSWD: ALL" >"$work/etc/sudoers.d/$user"
  chmod 0440 "$work/etc/sudoers.d/$user"
fi
cp /etc/resolv.conf "$work/etc/resolv.conf" 2>/dev/null || true
# As on an installed machine, the host name resolves (else sudo warns on every call).
grep -qw "$(hostname)" "$work/etc/hosts" 2>/dev/null || echo "127.0.1.1 $(hostname)" >>"$work/etc/hosts"
mkdir -p "$cache"
mount_in -t proc proc "$work/proc"
mount_in --bind /dev "$work/dev"
mount_in --bind /dev/pts "$work/dev/pts"
mount_in -t tmpfs -o mode=1777 tmpfs "$work/dev/shm"
mount_in --bind /sys "$work/sys"
mount_in --bind "$cache" "$work/var/cache/apt/archives"

home=$work/home/$user
clone=$home/deixis
if [ -d "$clone/.git" ] && ((reuse)); then
  log "moving the existing clone to $commit"
  git -c safe.directory="$clone" -C "$clone" fetch --quiet "$repo" "$commit"
  git -c safe.directory="$clone" -C "$clone" checkout --quiet --detach "$commit"
else
  log "cloning $repo at $commit"
  rm -rf "$clone"
  git clone --quiet --no-hardlinks "$repo" "$clone"
  git -C "$clone" checkout --quiet --detach "$commit"
fi
# Test data beside the project, as on a developer's machine (read-only; never inside the project).
if [ -d "$repo/../shared" ] && [ ! -d "$home/shared" ]; then
  cp -a "$repo/../shared" "$home/shared"
  chmod -R a-w "$home/shared"
fi
chroot "$work" chown -R "$user:$user" "/home/$user/deixis"

in_chroot() {  # command string, run by the user in the clone
  nice -n "${DEIXIS_NICE:-10}" chroot --userspec="$user:$user" "$work" /usr/bin/env -i \
    HOME="/home/$user" USER="$user" LOGNAME="$user" SHELL=/bin/bash TERM=dumb LANG=C.UTF-8 \
    PATH=/usr/local/bin:/usr/bin:/bin:/usr/sbin:/sbin \
    bash -c "cd ~/deixis && $1"
}

failed=()
for step in "${steps[@]}"; do
  case $step in
    run:*) command=${step#run:} ;;
    *) command="tools/bootstrap.sh $step" ;;
  esac
  log "[$step] $command (LANG=C.UTF-8, $work, commit ${commit:0:12})"
  start=$SECONDS
  if in_chroot "$command"; then
    log "PASS [$step] in $((SECONDS - start)) s"
  else
    log "FAIL [$step] (exit $?) after $((SECONDS - start)) s"
    failed+=("$step")
  fi
done
if ((${#failed[@]})); then
  log "FAILED: ${failed[*]} on a fresh Debian 12 chroot (commit ${commit:0:12})"
  exit 1
fi
log "PASSED: ${steps[*]} on a fresh Debian 12 chroot (commit ${commit:0:12})"
