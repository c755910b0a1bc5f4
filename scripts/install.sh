#!/usr/bin/env bash
# Installs ocean-nav for C and C++ users, the way cargo-c would (usage: scripts/install.sh --help).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"

usage() {
  cat <<'USAGE'
Usage: scripts/install.sh --prefix DIR [--libdir lib] [--from DIR] [--extra-static-libs FLAGS] [--no-strip]

Installs ocean-nav for C and C++ users:
  PREFIX/include/ocean_nav.h
  PREFIX/LIBDIR/libocean_nav.so.X.Y.Z         the shared library, stripped
  PREFIX/LIBDIR/.debug/libocean_nav.so.X.Y.Z.debug   its debug info (found by gdb through
                                              the library's .gnu_debuglink)
  PREFIX/LIBDIR/SONAME -> libocean_nav.so.X.Y.Z,  libocean_nav.so -> SONAME
  PREFIX/LIBDIR/libocean_nav.a                the static library (debug info stripped)
  PREFIX/LIBDIR/pkgconfig/ocean_nav.pc        pkg-config --cflags --libs ocean_nav
  PREFIX/LIBDIR/cmake/ocean_nav/ocean_navConfig.cmake, ocean_navConfigVersion.cmake
                                              find_package(ocean_nav) -> ocean_nav::ocean_nav,
                                              ocean_nav::ocean_nav_static

Versioning: SONAME is libocean_nav.so.MAJOR from 1.0 on; before 1.0 every minor release may
break the ABI, so it is libocean_nav.so.0.MINOR (set by build.rs). Patch releases keep the ABI.

Options:
  --prefix DIR   where to install (required)
  --libdir DIR   library directory relative to the prefix (default: lib; e.g. lib/x86_64-linux-gnu)
  --from DIR     take the already built libocean_nav.so and libocean_nav.a from DIR instead of
                 running `cargo build --release` (the tests use this; cargo must not run inside
                 cargo test)
  --extra-static-libs FLAGS
                 more -LDIR/-lNAME flags that programs linking the static library need: for a
                 library built with non-default features whose dependencies link system
                 libraries; the built-in list is that of the default features
  --no-strip     install the libraries as built, debug info included
  -h, --help     this text

DESTDIR, when set, is prepended to every path written (staged installs); the files' contents
refer to PREFIX.
USAGE
}

prefix="" libdir="lib" from="" extra_static="" strip=1
while [ $# -gt 0 ]; do
  case "$1" in
    --prefix) prefix="${2:?--prefix needs a directory}"; shift 2 ;;
    --prefix=*) prefix="${1#*=}"; shift ;;
    --libdir) libdir="${2:?--libdir needs a directory}"; shift 2 ;;
    --libdir=*) libdir="${1#*=}"; shift ;;
    --from) from="${2:?--from needs a directory}"; shift 2 ;;
    --from=*) from="${1#*=}"; shift ;;
    --extra-static-libs) extra_static="${2?--extra-static-libs needs flags}"; shift 2 ;;
    --extra-static-libs=*) extra_static="${1#*=}"; shift ;;
    --no-strip) strip=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "install.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$prefix" ] || { echo "install.sh: --prefix DIR is required" >&2; exit 2; }
case "$prefix" in /*) ;; *) prefix="$(pwd)/$prefix" ;; esac
prefix="${prefix%/}"
case "$libdir" in /*|*..*) echo "install.sh: --libdir must be relative to the prefix, without '..'" >&2; exit 2 ;; esac
libdir="${libdir%/}"

# The version, from Cargo.toml's [package] section (the first `version =` line).
version=$(sed -n 's/^version *= *"\([0-9][0-9.]*\)".*/\1/p' "$root/Cargo.toml" | head -n 1)
[ -n "$version" ] || { echo "install.sh: no version in Cargo.toml" >&2; exit 1; }
major="${version%%.*}"
minor_patch="${version#*.}"
minor="${minor_patch%%.*}"
# The soname policy (build.rs sets it; see --help).
if [ "$major" = "0" ]; then soname="libocean_nav.so.0.$minor"; else soname="libocean_nav.so.$major"; fi

if [ -z "$from" ]; then
  # scripts/env.sh: the CMake >= 3.26 that building libnetcdf and HDF5 from source needs.
  (cd "$root" && source scripts/env.sh && cargo build --release --lib --quiet)
  from="${CARGO_TARGET_DIR:-$root/target}"
  case "$from" in /*) ;; *) from="$root/$from" ;; esac
  from="$from/release"
fi
for artefact in libocean_nav.so libocean_nav.a; do
  [ -f "$from/$artefact" ] || { echo "install.sh: $from/$artefact missing (build with cargo build --release)" >&2; exit 1; }
done
recorded=$(readelf -d "$from/libocean_nav.so" | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')
if [ "$recorded" != "$soname" ]; then
  echo "install.sh: $from/libocean_nav.so has soname '${recorded:-none}', expected '$soname' (set by build.rs)" >&2
  exit 1
fi

# Native libraries a program linking the static library also needs, as rustc reports them
# (`cargo rustc --release --lib -- --print native-static-libs`; rerun it when a dependency that
# links a system library is added): the Rust standard library's. The default build
# (feature `static-netcdf`) carries libnetcdf, HDF5 and zlib inside both libraries, built from
# source; a build with `--no-default-features` links the system's libnetcdf instead, which the
# shared library then records as NEEDED: that is how this script tells the two apart.
# tests/packaging.rs links every C example statically with this list.
native_static_libs="-lgcc_s -lutil -lrt -lpthread -lm -ldl -lc"
native_static_dirs=""
system_netcdf=0
if readelf -d "$from/libocean_nav.so" | grep -q 'NEEDED.*\[libnetcdf'; then
  system_netcdf=1
  native_static_libs="-ldl -lnetcdf -lhdf5 $native_static_libs"
  # Where the system keeps those of them that are off the linker's default path (Debian puts
  # libhdf5.so under hdf5/serial), as the system's own pkg-config files say.
  native_static_dirs=$(pkg-config --libs-only-L netcdf hdf5 2>/dev/null || true)
fi
for flag in $extra_static; do
  case "$flag" in
    -L*) native_static_dirs="$native_static_dirs $flag" ;;
    -l*) native_static_libs="$flag $native_static_libs" ;;
    *) echo "install.sh: --extra-static-libs takes -LDIR and -lNAME flags, not '$flag'" >&2; exit 2 ;;
  esac
done
native_static_dirs=$(echo $native_static_dirs)  # one space between flags
# With the system's libnetcdf the pkg-config file names it as a package (`Requires.private:
# netcdf`): the system's netcdf.pc then brings libnetcdf, HDF5 and their directories, wherever
# this system keeps them. The default build needs no other package. Libs.private lists only
# what no .pc file describes: the caller's extra -L directories and the Rust standard library's
# libraries.
extra_static_dirs=$(for flag in $extra_static; do case "$flag" in -L*) printf '%s ' "$flag" ;; esac; done)
extra_static_dirs=$(echo $extra_static_dirs)
pc_private_libs=$(for l in $native_static_libs; do case "$l" in -lnetcdf|-lhdf5) ;; *) printf '%s ' "$l" ;; esac; done)
pc_private_libs=$(echo $pc_private_libs)
pc_requires=""
[ "$system_netcdf" = 1 ] && pc_requires="Requires.private: netcdf
"

dest="${DESTDIR:-}$prefix"
install -d "$dest/include" "$dest/$libdir/pkgconfig" "$dest/$libdir/cmake/ocean_nav"
install -m 644 "$root/include/ocean_nav.h" "$dest/include/ocean_nav.h"
real="$dest/$libdir/libocean_nav.so.$version"
if [ "$strip" = 1 ]; then
  # Debug info split off (objcopy --only-keep-debug), the library stripped of it and of the
  # symbols not needed for dynamic linking, and linked to its debug file (.gnu_debuglink, which
  # gdb follows to LIBDIR/.debug/).
  command -v objcopy > /dev/null || { echo "install.sh: objcopy (binutils) is needed to strip; or use --no-strip" >&2; exit 1; }
  install -d "$dest/$libdir/.debug"
  debug="$dest/$libdir/.debug/libocean_nav.so.$version.debug"
  objcopy --only-keep-debug "$from/libocean_nav.so" "$debug"
  chmod 644 "$debug"
  objcopy --strip-debug --strip-unneeded --add-gnu-debuglink="$debug" "$from/libocean_nav.so" "$real.tmp"
  chmod 755 "$real.tmp"
  mv -f "$real.tmp" "$real"
  objcopy --strip-debug "$from/libocean_nav.a" "$dest/$libdir/libocean_nav.a.tmp"
  chmod 644 "$dest/$libdir/libocean_nav.a.tmp"
  mv -f "$dest/$libdir/libocean_nav.a.tmp" "$dest/$libdir/libocean_nav.a"
else
  install -m 755 "$from/libocean_nav.so" "$real"
  install -m 644 "$from/libocean_nav.a" "$dest/$libdir/libocean_nav.a"
fi
ln -sfn "libocean_nav.so.$version" "$dest/$libdir/$soname"
ln -sfn "$soname" "$dest/$libdir/libocean_nav.so"

cat > "$dest/$libdir/pkgconfig/ocean_nav.pc" <<EOF
prefix=$prefix
exec_prefix=\${prefix}
libdir=\${exec_prefix}/$libdir
includedir=\${prefix}/include

Name: ocean_nav
Description: Navigation of underwater gliders and slow surface vehicles through ocean currents
Version: $version
${pc_requires}Libs: -L\${libdir} -locean_nav
Libs.private: ${extra_static_dirs:+$extra_static_dirs }$pc_private_libs
Cflags: -I\${includedir}
EOF

# The CMake package finds its prefix relative to its own location, so a staged or moved install works.
up=""
IFS=/ read -r -a parts <<< "$libdir/cmake/ocean_nav"
for _ in "${parts[@]}"; do up="$up/.."; done
cmake_libs=$(for l in $native_static_libs; do printf '%s;' "${l#-l}"; done)
cmake_libs="${cmake_libs%;}"
cmake_dirs=$(for d in $native_static_dirs; do printf '%s;' "${d#-L}"; done)
cmake_dirs="${cmake_dirs%;}"

cat > "$dest/$libdir/cmake/ocean_nav/ocean_navConfig.cmake" <<EOF
# CMake package of ocean-nav $version, written by scripts/install.sh.
#   find_package(ocean_nav $major.$minor REQUIRED)
#   target_link_libraries(app PRIVATE ocean_nav::ocean_nav)         # shared library
#   target_link_libraries(app PRIVATE ocean_nav::ocean_nav_static)  # static library
get_filename_component(_ocean_nav_prefix "\${CMAKE_CURRENT_LIST_DIR}$up" ABSOLUTE)
set(ocean_nav_VERSION $version)
set(ocean_nav_INCLUDE_DIRS "\${_ocean_nav_prefix}/include")
set(ocean_nav_LIBRARIES ocean_nav::ocean_nav)

if(NOT TARGET ocean_nav::ocean_nav)
  add_library(ocean_nav::ocean_nav SHARED IMPORTED)
  set_target_properties(ocean_nav::ocean_nav PROPERTIES
    IMPORTED_LOCATION "\${_ocean_nav_prefix}/$libdir/libocean_nav.so.$version"
    IMPORTED_SONAME "$soname"
    INTERFACE_INCLUDE_DIRECTORIES "\${_ocean_nav_prefix}/include")
endif()
if(NOT TARGET ocean_nav::ocean_nav_static)
  add_library(ocean_nav::ocean_nav_static STATIC IMPORTED)
  set_target_properties(ocean_nav::ocean_nav_static PROPERTIES
    IMPORTED_LOCATION "\${_ocean_nav_prefix}/$libdir/libocean_nav.a"
    IMPORTED_LINK_INTERFACE_LANGUAGES "C"
    INTERFACE_INCLUDE_DIRECTORIES "\${_ocean_nav_prefix}/include"
    INTERFACE_LINK_DIRECTORIES "$cmake_dirs"
    INTERFACE_LINK_LIBRARIES "$cmake_libs")
endif()
unset(_ocean_nav_prefix)
EOF

cat > "$dest/$libdir/cmake/ocean_nav/ocean_navConfigVersion.cmake" <<EOF
# Version check of the ocean-nav CMake package, written by scripts/install.sh.
# Compatible when the major version matches and the installed version is not older than the one
# asked for; before 1.0, the minor version must match too (0.x minors may change the ABI).
set(PACKAGE_VERSION "$version")
if("\${PACKAGE_FIND_VERSION}" STREQUAL "")
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
elseif(PACKAGE_FIND_VERSION VERSION_GREATER PACKAGE_VERSION)
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
elseif(NOT "\${PACKAGE_FIND_VERSION_MAJOR}" STREQUAL "$major")
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
elseif("$major" STREQUAL "0" AND NOT "\${PACKAGE_FIND_VERSION_MINOR}" STREQUAL "$minor")
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
else()
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
endif()
if(PACKAGE_FIND_VERSION VERSION_EQUAL PACKAGE_VERSION)
  set(PACKAGE_VERSION_EXACT TRUE)
else()
  set(PACKAGE_VERSION_EXACT FALSE)
endif()
# The library is built for 64-bit targets.
if(NOT "\${CMAKE_SIZEOF_VOID_P}" STREQUAL "" AND NOT "\${CMAKE_SIZEOF_VOID_P}" STREQUAL "8")
  set(PACKAGE_VERSION "\${PACKAGE_VERSION} (64-bit)")
  set(PACKAGE_VERSION_UNSUITABLE TRUE)
endif()
EOF

echo "installed ocean-nav $version into ${DESTDIR:-}$prefix (include/, $libdir/, $libdir/pkgconfig/, $libdir/cmake/ocean_nav/)"
