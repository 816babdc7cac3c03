#!/usr/bin/env bash
# Installs (or, with --check, lists) the Debian packages hylivo needs.
#   scripts/install-deps.sh [ARG...]          install what is missing (needs root)
#   scripts/install-deps.sh --check [ARG...]  print the missing packages, exit 1 if any
# ARG: a package list (a file, one name a line; optional ones for a single command are in
# deps/optional/) or a package name (a heavy optional one on first use, e.g. python3-torch
# for `hylivo models fetch`). Default: deps/debian-packages.txt.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
check=0
if [[ "${1:-}" == "--check" ]]; then check=1; shift; fi
args=("$@")
((${#args[@]} > 0)) || args=("$here/deps/debian-packages.txt")
wanted=()
for a in "${args[@]}"; do
  if [[ -f "$a" ]]; then
    mapfile -t -O "${#wanted[@]}" wanted < <(grep -v -E '^\s*(#|$)' "$a")
  else
    wanted+=("$a")
  fi
done
missing=()
for p in "${wanted[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "installed" ]] || missing+=("$p")
done
if ((check)); then
  ((${#missing[@]} == 0)) && exit 0
  printf '%s\n' "${missing[@]}"
  exit 1
fi
((${#missing[@]} == 0)) && exit 0
cmd=(apt-get install -y --no-install-recommends "${missing[@]}")
if [[ $(id -u) -ne 0 ]]; then
  echo "hylivo: missing Debian packages; install them with:" >&2
  echo "  sudo apt-get update && sudo ${cmd[*]}" >&2
  exit 2
fi
echo "hylivo: installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
"${cmd[@]}"
