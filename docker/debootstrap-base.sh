#!/usr/bin/env bash
# The base images of `make image` where no image registry can be reached (docker/README.md):
# debootstrap's minbase of SUITE from MIRROR (the Debian archive apt uses), imported into
# buildah's storage as the two bases of docker/Dockerfile:
#   localhost/vicinity-base:SUITE-DATE-build  for the build stage (debian:12's place): minbase,
#                                             apt's lists and downloads removed, plus this host's
#                                             CA bundle for npm (see below)
#   localhost/vicinity-base:SUITE-DATE-slim   for the runtime stage (debian:12-slim's place): minbase
#                                             without documentation, man pages and locales, dpkg
#                                             told not to install them and apt to keep no
#                                             downloads (docker-clean); nothing of this host
# DATE (YYYYMMDD) is the Date: of the archive's Release file, so the root tarballs cached in DIR
# are reused until the archive moves on. Prints the two names, one a line.
# The build stage's `npm ci` reaches registry.npmjs.org over TLS; where the network's TLS passes an
# inspecting proxy (as on the CI machines), only this host's CA bundle trusts it. So the build base
# carries /etc/ssl/certs/ca-certificates.crt as /etc/ssl/build-host-ca.crt and an /etc/npmrc
# naming it, re-imported when the host's bundle changes (label vicinity.build-host-ca). The build
# stage is thrown away; the runtime image is built on the slim base only.
# A failed download says so on one line (stderr) and exits 1; debootstrap's log stays in DIR.
# Needs root (debootstrap), and buildah's CONTAINERS_CONF / CONTAINERS_STORAGE_CONF from the caller.
# Usage: docker/debootstrap-base.sh DIR [SUITE [MIRROR]]
set -euo pipefail
dir=${1:?usage: debootstrap-base.sh DIR [SUITE [MIRROR]]}
suite=${2:-bookworm}
mirror=${3:-http://deb.debian.org/debian}
mkdir -p "$dir"

fail() { echo "make image: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || fail "needs root (debootstrap, and buildah's chroot isolation as used here)"

release=$(wget -q -T 30 -t 2 -O - "$mirror/dists/$suite/Release") \
  || fail "debootstrap's download failed: cannot fetch $mirror/dists/$suite/Release (no network?)"
date_line=$(grep -m1 '^Date:' <<<"$release") || fail "$mirror/dists/$suite/Release has no Date: field"
date=$(date -u -d "${date_line#Date: }" +%Y%m%d)
key=$suite-$date
image=localhost/vicinity-base:$key

if [ ! -f "$dir/$key.tar" ] || [ ! -f "$dir/$key-slim.tar" ]; then
  rootfs=$dir/rootfs-$key
  rm -rf "$rootfs"
  echo "make image: debootstrap --variant=minbase $suite from $mirror (archive of $date)" >&2
  nice debootstrap --variant=minbase "$suite" "$rootfs" "$mirror" > "$dir/debootstrap-$key.log" 2>&1 \
    || fail "debootstrap's download failed ($suite from $mirror): see $dir/debootstrap-$key.log"
  # As Debian's images: no package lists or downloads, no build host's hostname or resolver
  # (the container runtime provides both), sources for the suite, its updates and security.
  rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/lib/apt/lists/* "$rootfs"/etc/apt/sources.list
  : > "$rootfs/etc/hostname"
  : > "$rootfs/etc/resolv.conf"
  cat > "$rootfs/etc/apt/sources.list.d/debian.sources" <<EOF
Types: deb
URIs: $mirror
Suites: $suite $suite-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb
URIs: ${mirror%/debian}/debian-security
Suites: $suite-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
  tar --numeric-owner -C "$rootfs" -cf "$dir/$key.tar.tmp" . && mv "$dir/$key.tar.tmp" "$dir/$key.tar"
  # slim: what debian:12-slim leaves out, and the dpkg configuration that keeps it out.
  cat > "$rootfs/etc/dpkg/dpkg.cfg.d/docker-slim" <<'EOF'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/info/*
path-exclude /usr/share/locale/*
path-include /usr/share/locale/locale.alias
path-exclude /usr/share/lintian/*
EOF
  # ... and apt keeps no downloaded packages or caches after an install (Debian's images' docker-clean).
  cat > "$rootfs/etc/apt/apt.conf.d/docker-clean" <<'EOF'
DPkg::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
APT::Update::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
Dir::Cache::pkgcache "";
Dir::Cache::srcpkgcache "";
EOF
  find "$rootfs/usr/share/doc" -mindepth 1 -not -name copyright -not -type d -delete
  find "$rootfs/usr/share/locale" -mindepth 1 -not -name locale.alias -not -type d -delete
  rm -rf "$rootfs"/usr/share/man/* "$rootfs"/usr/share/info/* "$rootfs"/usr/share/lintian/*
  find "$rootfs/usr/share/doc" "$rootfs/usr/share/locale" -mindepth 1 -type d -empty -delete
  tar --numeric-owner -C "$rootfs" -cf "$dir/$key-slim.tar.tmp" . && mv "$dir/$key-slim.tar.tmp" "$dir/$key-slim.tar"
  rm -rf "$rootfs"
fi

# Import a tarball as an image (what `podman import` does), once per storage; with the host's CA
# bundle for the build base.
host_ca=/etc/ssl/certs/ca-certificates.crt
host_ca_sum=$(sha256sum "$host_ca" | cut -c1-16)
import() {  # import TARBALL NAME [with-host-ca]
  local ctr label
  if label=$(buildah inspect --type image --format '{{index .OCIv1.Config.Labels "vicinity.build-host-ca"}}' "$2" 2> /dev/null); then
    [ -z "${3:-}" ] || [ "$label" = "$host_ca_sum" ] && return 0
    buildah rmi "$2" > /dev/null
  fi
  ctr=$(buildah from scratch)
  buildah add --quiet "$ctr" "$1" / > /dev/null
  buildah config --cmd bash --label "org.opencontainers.image.source=debootstrap --variant=minbase $suite $mirror ($date)" "$ctr"
  if [ -n "${3:-}" ]; then
    buildah copy --quiet "$ctr" "$host_ca" /etc/ssl/build-host-ca.crt > /dev/null
    buildah run --isolation chroot "$ctr" -- sh -c 'echo cafile=/etc/ssl/build-host-ca.crt > /etc/npmrc'
    buildah config --label "vicinity.build-host-ca=$host_ca_sum" "$ctr"
  fi
  buildah commit --quiet --rm "$ctr" "$2" > /dev/null
}
import "$dir/$key.tar" "$image-build" with-host-ca
import "$dir/$key-slim.tar" "$image-slim"
echo "$image-build"
echo "$image-slim"
