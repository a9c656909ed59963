#!/usr/bin/env bash
# The Debian package (cpack -G DEB) against what it must hold: every program
# the systemd units start, every configuration the units and the shipped
# configurations name, the units' environment template and the postinst that
# installs it; and its binaries, unpacked into an empty root, find their
# configuration there (<prefix>/share/rotorguard) from any working directory.
#   tests/package/package_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

(cd "$build" && cpack -G DEB -B "$work/out" >"$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; fail "cpack"; }
deb=$(ls "$work"/out/rotorguard_*_amd64.deb)
root="$work/root"
dpkg-deb -x "$deb" "$root"
dpkg-deb -e "$deb" "$work/control"
depends=$(dpkg-deb -f "$deb" Depends)
for lib in libfastrtps2.9 libfastcdr1 libsundials-cvode6 libyaml-cpp0.7 libsqlite3-0 fastdds-tools; do
  grep -q "$lib" <<<"$depends" || fail "Depends lacks $lib: $depends"
done
[ -x "$work/control/postinst" ] || fail "no postinst"
grep -q /usr/share/rotorguard/rotorguard.env "$work/control/postinst" || fail "postinst does not install the env file"
[ -f "$root/usr/share/rotorguard/rotorguard.env" ] || fail "no env template"
[ -f "$root/usr/lib/sysusers.d/rotorguard.conf" ] || fail "no sysusers.d entry"

units=("$root"/usr/lib/systemd/system/rotorguard-*@.service)
[ ${#units[@]} -eq 5 ] || fail "expected 5 templated units, found ${#units[@]}"
for u in "${units[@]}"; do
  grep -q '^EnvironmentFile=-/etc/rotorguard/rotorguard.env$' "$u" || fail "$u: no EnvironmentFile"
  exec_line=$(grep '^ExecStart=' "$u")
  prog=$(grep -o 'rotorguard-[a-z-]*' <<<"$exec_line" | head -n 1)
  [ -x "$root/usr/bin/$prog" ] || fail "$u starts $prog, which the package lacks"
  # The configuration an instance names, for the instance its comment shows.
  if dir=$(grep -o 'config/[a-z]*/%i.yaml' <<<"$exec_line"); then
    example=$(grep -o "${prog#rotorguard-}@[a-z0-9-]*" "$u" | head -n 1 | cut -d@ -f2)
    [ -n "$example" ] || fail "$u: no example instance in its comment"
    f="$root/usr/share/rotorguard/${dir/\%i/$example}"
    [ -f "$f" ] || fail "$u: instance $example needs $f"
  fi
done
[ -f "$root/usr/lib/systemd/system/rotorguard.target" ] || fail "no rotorguard.target"
# DDS Security: the script, its table, and every program of a unit an identity in it.
sec="$root/usr/share/rotorguard/security"
[ -x "$sec/make_pki.sh" ] && [ -f "$sec/permissions.tsv" ] || fail "no security/make_pki.sh and permissions.tsv"
grep -q openssl <<<"$depends" || fail "Depends lacks openssl (make_pki.sh): $depends"
for u in "${units[@]}"; do
  prog=$(grep -o 'rotorguard-[a-z-]*' <<<"$(grep '^ExecStart=' "$u")" | head -n 1)
  grep -q "^${prog#rotorguard-}"$'\t' "$sec/permissions.tsv" || fail "$u: no identity ${prog#rotorguard-} in permissions.tsv"
done

# Every relative path inside the shipped configurations resolves in the package.
share="$root/usr/share/rotorguard/config"
for f in "$share"/plant/*.yaml "$share"/controller/*.yaml "$share"/campaigns/*.yaml; do
  for ref in $(grep -oE '(\.\./|\./)[A-Za-z0-9_./-]+\.(yaml|rgm)' "$f" || true); do
    [ -f "$(dirname "$f")/$ref" ] || fail "$f names $ref, which the package lacks"
  done
done
for f in dds/rotorguard.xml dds/one-host.xml dds/multi-host.xml dds/discovery-server.xml models/default.rgm models/family-commands-3.rgm demo.yaml; do
  [ -f "$share/$f" ] || fail "no config/$f"
done

# The unpacked inference service, started from an empty directory, loads the
# packaged model and profiles (DDS domain 71, stopped after it is up).
mkdir "$work/cwd"
cd "$work/cwd"
"$root/usr/bin/rotorguard-inference" --domain 71 >"$work/inference.log" 2>&1 &
pid=$!
for _ in $(seq 100); do
  grep -q "network(s)" "$work/inference.log" && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
kill -INT "$pid" 2>/dev/null || true
wait "$pid" || fail "inference exited non-zero: $(cat "$work/inference.log")"
grep -qE "$root/usr/share/rotorguard/config/models/family-commands-3.rgm: 21 classes[^;]*, [0-9]+ network\(s\)" "$work/inference.log" ||
  fail "inference did not load the packaged model: $(cat "$work/inference.log")"
"$root/usr/bin/rotorguard-launch" --check "$share/demo.yaml" >"$work/launch.log" 2>&1 ||
  fail "rotorguard-launch --check of the packaged demo: $(cat "$work/launch.log")"
echo "package_test: $(basename "$deb"), $(dpkg-deb -c "$deb" | wc -l) entries: ok"
