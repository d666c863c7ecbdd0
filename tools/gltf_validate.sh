#!/usr/bin/env bash
# Validates glTF/GLB files with the Khronos glTF Validator (npm package gltf-validator, pinned).
#   tools/gltf_validate.sh [--dir DIR] [--install] FILE...   validate (install first with --install)
#   tools/gltf_validate.sh [--dir DIR] --install-only        install when missing, validate nothing
#   tools/gltf_validate.sh [--dir DIR] --check               exit 0 when installed, 77 when not
# DIR (default $DEIXIS_GLTF_VALIDATOR_DIR, else build/tools/gltf-validator) holds the package
# and its npm cache, so the user's global npm folders are never written.
# Exit: 0 every file clean (no error, no warning), 1 issues found (printed with code and JSON
# pointer), 2 bad usage, 77 validator unavailable (no node/npm, or the install failed).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
version=2.0.0-dev.3.10
dir="${DEIXIS_GLTF_VALIDATOR_DIR:-$root/build/tools/gltf-validator}"
install=0 validate=1
files=()
while (($#)); do
  case "$1" in
    --dir) [ $# -ge 2 ] || { echo "gltf_validate: --dir needs a folder" >&2; exit 2; }; dir=$2; shift 2 ;;
    --install) install=1; shift ;;
    --install-only) install=1 validate=0; shift ;;
    --check) install=0 validate=0; shift ;;
    -h|--help) awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "$0"; exit 0 ;;
    -*) echo "gltf_validate: unknown option '$1' (try --help)" >&2; exit 2 ;;
    *) files+=("$1"); shift ;;
  esac
done
if ((validate)) && ((${#files[@]} == 0)); then echo "gltf_validate: no file given (try --help)" >&2; exit 2; fi

unavailable() { echo "gltf_validate: validator unavailable: $*" >&2; exit 77; }
installed() { [ -f "$dir/node_modules/gltf-validator/package.json" ] &&
  grep -q "\"version\": \"$version\"" "$dir/node_modules/gltf-validator/package.json"; }

command -v node >/dev/null || unavailable "no 'node' (Debian package nodejs)"
if ! installed; then
  ((install)) || unavailable "gltf-validator@$version is not in $dir (run: tools/gltf_validate.sh --dir $dir --install-only)"
  command -v npm >/dev/null || unavailable "no 'npm' (Debian package npm)"
  mkdir -p "$dir"
  echo "gltf_validate: installing gltf-validator@$version into $dir" >&2
  # A local prefix and cache: nothing goes to the global node_modules or ~/.npm. Short network
  # timeouts, so an offline machine gives up in about a minute instead of retrying for many.
  npm install --prefix "$dir" --cache "$dir/npm-cache" --no-save --no-audit --no-fund --no-update-notifier \
      --fetch-timeout=30000 --fetch-retries=1 --loglevel=error "gltf-validator@$version" >&2 ||
    unavailable "npm install gltf-validator@$version failed"
  installed || unavailable "npm did not install gltf-validator@$version into $dir"
fi
((validate)) || exit 0
exec node "$root/tools/gltf_validate.js" "$dir" "${files[@]}"
