#!/usr/bin/env bash
# deps/tsan-tbb.sh DIR: builds oneTBB with ThreadSanitizer into DIR/lib (libtbb.so.12), from the
# Debian source package of the libtbb-dev that is installed (bookworm: onetbb 2021.8.0), for
# `make test-tsan`. Cached: does nothing when DIR/stamp names that same source version.
#
# Why: Debian's libtbb is not instrumented, so TSan does not see the happens-before that
# tbb::parallel_for, task_group and the like give between the thread that spawns tasks and the
# task bodies, and it reports every plain write before a parallel_for that a task reads (the
# Camera in Renderer::trace, for one) as a race: hundreds per suite, all in our own task bodies,
# which a suppression would hide along with any real race there. Built with TBB_SANITIZE=thread,
# TBB's own synchronisation is visible to TSan. The test binaries load it in place of Debian's
# (same soname; the Makefile sets their RUNPATH and checks what they load), and so does
# libembree3, whose own code stays uninstrumented (its internal accesses are invisible to TSan).
#
# The source comes through apt from the Debian archive that /etc/apt/sources.list.d/debian.sources
# names, with deb-src entries and apt lists of its own under DIR/apt (the system's apt
# configuration and lists are not touched). Only the tbb library is built: no tests, no
# tbbmalloc (Vicinity does not use it; without one beside it TBB allocates with malloc, which TSan
# intercepts: `TBB_VERSION=1` prints "ALLOCATOR malloc"), at the sanitizer build's -O1 -g1 (about
# 25 s of CPU).
set -euo pipefail
dir=$(mkdir -p "$1" && cd "$1" && pwd)
version=$(dpkg-query -W -f='${source:Version}' libtbb-dev)
package=$(dpkg-query -W -f='${source:Package}' libtbb-dev)
stamp="$package $version TBB_SANITIZE=thread"
if [ -f "$dir/stamp" ] && [ "$(cat "$dir/stamp")" = "$stamp" ] && [ -e "$dir/lib/libtbb.so.12" ]; then exit 0; fi
echo "tsan-tbb: building $package $version with -fsanitize=thread into $dir"
rm -rf "$dir/apt" "$dir/src" "$dir/build" "$dir/lib" "$dir/stamp"

# apt-get source with a sources list of deb-src entries only (the same archives as the system's
# deb entries: Debian 12's deb822 debian.sources), its own lists and cache, nothing else changed.
apt="$dir/apt"
mkdir -p "$apt/sources.list.d" "$apt/lists/partial" "$apt/cache/archives/partial" "$dir/src"
system_sources=/etc/apt/sources.list.d/debian.sources
if [ -f "$system_sources" ]; then
  sed -e 's/^Types:.*/Types: deb-src/' "$system_sources" > "$apt/sources.list.d/debian-src.sources"
else
  echo "deb-src http://deb.debian.org/debian bookworm main" > "$apt/sources.list.d/debian-src.list"
fi
apt_options=(-o Dir::Etc::SourceList=/dev/null -o Dir::Etc::SourceParts="$apt/sources.list.d"
             -o Dir::State::Lists="$apt/lists" -o Dir::Cache="$apt/cache" -qq)
# As root apt downloads as the _apt user, who cannot write under build/: download as root.
[ "$(id -u)" -eq 0 ] && apt_options+=(-o APT::Sandbox::User=root)
apt-get "${apt_options[@]}" update
(cd "$dir/src" && apt-get "${apt_options[@]}" source --download-only "$package=$version" >/dev/null)
# dpkg-source (dpkg-dev) unpacks the upstream tarball and applies Debian's patches. apt has
# checked the files against the archive's signed Sources index; --no-check skips the .dsc's own
# signature, whose keys (debian-keyring) are not installed.
(cd "$dir/src" && dpkg-source --no-check -x ./*.dsc tree >/dev/null)

# Same compiler as the test binaries; TBB_STRICT off: its -Werror is for TBB's developers.
cmake -S "$dir/src/tree" -B "$dir/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1 -DNDEBUG" -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF \
  -DTBBMALLOC_BUILD=OFF -DTBB4PY_BUILD=OFF -DTBB_STRICT=OFF -DTBB_ENABLE_IPO=OFF >"$dir/configure.log"
cmake --build "$dir/build" -j "${JOBS:-$(nproc)}" --target tbb >"$dir/build.log"
mkdir -p "$dir/lib"
cp -P "$dir"/build/*_release/libtbb.so* "$dir/lib/"
# The source stays: the file:line of TBB frames in a TSan report point into it.
rm -rf "$dir/apt" "$dir/build"
echo "$stamp" > "$dir/stamp"
