#!/usr/bin/env bash
# `cmake --install` of this build, checked from outside:
#   1. --prefix /opt/myoface-check (into a DESTDIR staging, so nothing touches this machine):
#      every file lands under that prefix, the config in <prefix>/etc/myoface, the unit in
#      <prefix>/lib/systemd/system naming <prefix>/bin/myoface, whatever prefix the build
#      was configured with;
#   2. --prefix /usr: the config in /etc/myoface, the unit in /lib/systemd/system (what
#      GNUInstallDirs does for /usr), everything else under /usr;
#   3. downstream projects built against install 1, which now sits at another path than
#      its prefix (so this also proves the CMake and pkg-config files relocatable):
#      tests/packaging/consumer with find_package(myoface) and with its Makefile
#      (pkg-config), each run on a PNG of the repository: load and pose the default rig,
#      read the image through myoface::platform; and consumer_pipeline, which embeds
#      the installed frame pipeline (myoface::pipeline) and runs it on a clip.
#
#   check_install.sh BUILD_DIR SOURCE_DIR LIBDIR
# LIBDIR is CMAKE_INSTALL_LIBDIR. Needs a complete build (every installed target built).
# MYOFACE_CONSUMER_FLAGS (environment): compile and link flags the consumers need beyond
# their own, e.g. the sanitizers a sanitized build's libraries were compiled with.
set -euo pipefail
build=$1 src=$2 libdir=$3
extra=${MYOFACE_CONSUMER_FLAGS:-}
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok: $*"; }
scratch=$(mktemp -d "${TMPDIR:-/tmp}/myoface-install-test.XXXXXX")
trap 'rm -rf "$scratch"' EXIT

install_into() {  # install_into DESTDIR PREFIX
  DESTDIR=$1 cmake --install "$build" --prefix "$2" >"$scratch/install.log" 2>&1 || {
    cat "$scratch/install.log"; fail "cmake --install --prefix $2"; return 1; }
}

# 1. A prefix that is not /usr.
p=/opt/myoface-check
dest=$scratch/dest
if install_into "$dest" "$p"; then
  outside=$(cd "$dest" && find . \( -type f -o -type l \) | sed 's|^\.||' | grep -v "^$p/" || true)
  [ -z "$outside" ] && ok "--prefix $p: every file under $p" \
    || fail "--prefix $p: files outside the prefix: $outside"
  for f in "$p/etc/myoface/myoface.toml" "$p/lib/systemd/system/myoface.service" \
           "$p/bin/myoface" "$p/share/man/man1/myoface.1.gz" \
           "$p/$libdir/cmake/myoface/myofaceConfig.cmake" "$p/$libdir/pkgconfig/myoface.pc" \
           "$p/$libdir/libmyoface_rig_host.a" "$p/$libdir/pkgconfig/myoface-rig-host.pc" \
           "$p/$libdir/libmyoface_solver_host.a" "$p/$libdir/pkgconfig/myoface-solver-host.pc"; do
    [ -e "$dest$f" ] && ok "installs $f" || fail "does not install $f"
  done
  unit=$dest$p/lib/systemd/system/myoface.service
  if [ -f "$unit" ]; then
    grep -qx "ExecStart=$p/bin/myoface run --quiet --config $p/etc/myoface/myoface.toml" "$unit" \
      && ok "the unit runs $p/bin/myoface with $p/etc/myoface/myoface.toml" \
      || fail "the unit's ExecStart: $(grep '^ExecStart' "$unit")"
  fi
fi

# 2. The /usr prefix.
dest_usr=$scratch/dest-usr
if install_into "$dest_usr" /usr; then
  for f in /etc/myoface/myoface.toml /lib/systemd/system/myoface.service /usr/bin/myoface; do
    [ -e "$dest_usr$f" ] && ok "--prefix /usr installs $f" || fail "--prefix /usr does not install $f"
  done
  outside=$(cd "$dest_usr" && find . \( -type f -o -type l \) | sed 's|^\.||' \
              | grep -vE '^/usr/|^/etc/myoface/|^/lib/systemd/system/' || true)
  [ -z "$outside" ] && ok "--prefix /usr: nothing but /usr, /etc/myoface, /lib/systemd/system" \
    || fail "--prefix /usr: unexpected files: $outside"
fi

# 3. Downstream projects against install 1, moved: it lives at $dest$p, not $p.
root=$dest$p
image=$src/docs/img/expressions.png
consumer=$src/tests/packaging/consumer
if [ -d "$root" ]; then
  if cmake -S "$consumer" -B "$scratch/cmake-consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
       -DCMAKE_PREFIX_PATH="$root" -DCMAKE_CXX_FLAGS="$extra" \
       -DCMAKE_EXE_LINKER_FLAGS="$extra" >"$scratch/consumer.log" 2>&1 \
     && cmake --build "$scratch/cmake-consumer" >>"$scratch/consumer.log" 2>&1; then
    ok "CMake consumer (find_package(myoface)) builds against the moved install"
    "$scratch/cmake-consumer/consumer" "$image" && ok "CMake consumer runs" \
      || fail "CMake consumer run"
    # The installed frame pipeline in a program of its own, on a three-frame clip of a
    # real face (an image directory), single-threaded and pipelined. Needs a face photo
    # and dlib's model; without them the check is skipped and says why.
    face=/usr/lib/python3/dist-packages/skimage/data/astronaut.png
    if [ ! -f "$face" ]; then
      echo "skip: pipeline consumer: $face (python3-skimage) absent"
    elif [ ! -f /usr/share/dlib/shape_predictor_68_face_landmarks.dat ]; then
      echo "skip: pipeline consumer: dlib's 68-point model absent"
    else
      mkdir -p "$scratch/clip"
      for i in 0 1 2; do cp "$face" "$scratch/clip/frame$i.png"; done
      "$scratch/cmake-consumer/consumer_pipeline" "$scratch/clip" \
        && ok "CMake consumer runs the installed pipeline on a clip" \
        || fail "pipeline consumer run"
    fi
  else
    cat "$scratch/consumer.log"; fail "CMake consumer build"
  fi
  mkdir -p "$scratch/make-consumer"
  if PKG_CONFIG_PATH="$root/$libdir/pkgconfig" CXXFLAGS="$extra" LDFLAGS="$extra" \
       make -s -f "$consumer/Makefile" \
       O="$scratch/make-consumer" >"$scratch/make.log" 2>&1; then
    ok "Makefile consumer (pkg-config) builds against the moved install"
    "$scratch/make-consumer/consumer" "$image" && ok "Makefile consumer runs" \
      || fail "Makefile consumer run"
  else
    cat "$scratch/make.log"; fail "Makefile consumer build"
  fi
fi

if [ "$fails" -gt 0 ]; then echo "$fails check(s) failed"; exit 1; fi
echo "all install checks passed"
