#!/usr/bin/env bash
# Builds the Debian package of stride-controller for the robot:
#   tools/package.sh [--build-dir DIR] [--out DIR]
# builds stride-controller (release preset, build/release) and writes
# OUT/stride-controller_<version>_<arch>.deb (OUT: build/package), which holds
#   /opt/stride/bin/stride-controller, /opt/stride/share/stride/{models,config}
#     (the install() rules of the top CMakeLists: the binary finds them beside itself)
#   /lib/systemd/system/stride-controller.service   (packaging/stride-controller.service)
#   /etc/default/stride-controller                   (conffile: interface, bus and controller config)
# Depends comes from dpkg-shlibdeps on the binary. Prints the path of the .deb last.
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { sed -n '2,10p' "$0"; exit 2; }
build=build/release out=build/package
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) usage ;;
    *) echo "package.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
for tool in dpkg-deb dpkg-shlibdeps; do
  command -v "$tool" > /dev/null || { echo "package.sh: $tool not found (apt-get install dpkg-dev)" >&2; exit 1; }
done
[ -f "$build/CMakeCache.txt" ] || cmake --preset release
cmake --build "$build" --target stride-controller > /dev/null
version="$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")"
[ -n "$version" ] || { echo "package.sh: no CMAKE_PROJECT_VERSION in $build/CMakeCache.txt" >&2; exit 1; }
arch="$(dpkg --print-architecture)"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
root="$out/root"
rm -rf "$root"

# the staged tree: what tools/deploy.sh --stage installs, under /opt/stride
cmake --install "$build" --prefix "$root/opt/stride" --component Unspecified > /dev/null
install -D -m 644 packaging/stride-controller.service "$root/lib/systemd/system/stride-controller.service"
install -D -m 644 packaging/stride-controller.default "$root/etc/default/stride-controller"
install -D -m 644 README.md "$root/opt/stride/share/doc/stride-controller/README.md"
install -d -m 755 "$root/DEBIAN"
install -m 755 packaging/postinst packaging/prerm packaging/postrm "$root/DEBIAN/"
echo /etc/default/stride-controller > "$root/DEBIAN/conffiles"

# Depends: the packages of the shared libraries the binary links (dpkg-shlibdeps reads
# a debian/control in its working directory; it only needs to exist)
shlib_dir="$(mktemp -d)"
trap 'rm -rf "$shlib_dir"' EXIT
mkdir "$shlib_dir/debian"
touch "$shlib_dir/debian/control"
depends="$(cd "$shlib_dir" && dpkg-shlibdeps -O "$root/opt/stride/bin/stride-controller" 2> "$shlib_dir/err" |
           sed -n 's/^shlibs:Depends=//p')" || true
if [ -z "$depends" ]; then
  echo "package.sh: dpkg-shlibdeps found no Depends for stride-controller:" >&2
  cat "$shlib_dir/err" >&2
  exit 1
fi

chmod -R u+rwX,go+rX,go-w "$root/opt" "$root/lib" "$root/etc"
cat > "$root/DEBIAN/control" <<CONTROL
Package: stride-controller
Version: $version
Architecture: $arch
Maintainer: stride developers <stride@localhost>
Section: misc
Priority: optional
Depends: $depends
Installed-Size: $(du -sk --exclude=DEBIAN "$root" | cut -f1)
Description: stride perceptive locomotion controller for ANYmal (EtherCAT)
 The stride-controller binary with its robot model and configuration under
 /opt/stride, and the systemd unit stride-controller.service that runs it on
 the EtherCAT bus (CAP_NET_RAW, SCHED_FIFO, locked memory; never restarted
 automatically; not enabled by the package). It starts with every drive
 damping; the operator's recover on its socket stands the robot up, walk walks.
CONTROL
deb="$out/stride-controller_${version}_${arch}.deb"
dpkg-deb --root-owner-group --build "$root" "$deb" > /dev/null
echo "$deb"
