#!/usr/bin/env bash
# Installs the packages of deps/apt-packages.txt that are missing, and nothing else.
# Idempotent, and a single dpkg-query (well under a second) when everything is installed.
set -euo pipefail
list="$(cd "$(dirname "$0")" && pwd)/apt-packages.txt"
mapfile -t wanted < <(sed -e 's/#.*//' "$list" | awk 'NF {print $1}')

mapfile -t installed < <(dpkg-query -W -f='${Package} ${db:Status-Status}\n' "${wanted[@]}" 2>/dev/null \
                           | awk '$2 == "installed" {print $1}' | sed 's/:.*//')
missing=()
for p in "${wanted[@]}"; do
  printf '%s\n' "${installed[@]}" | grep -qxF "$p" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
echo "deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
