#!/bin/sh
# docs/config-reference.md from every binary's --print-schema: the keys of
# every configuration file rotorguard reads, as the schemas that validate them
# declare them.
#
#   tools/config_reference.sh BIN_DIR > docs/config-reference.md   (rewrite it)
#   tools/config_reference.sh --check BIN_DIR docs/config-reference.md   (fail when stale)
#
# cmake --build build --target config_reference_update rewrites the committed
# copy; the ctest config_reference_is_current runs --check.
set -eu
check=
if [ "${1:-}" = "--check" ]; then check=1; shift; fi
[ $# -ge 1 ] || { echo "usage: $0 [--check] BIN_DIR [REFERENCE.md]" >&2; exit 2; }
bin=$1

generate() {
  cat <<'HEAD'
# Configuration reference

Generated from every binary's `--print-schema` by `tools/config_reference.sh`
(`cmake --build build --target config_reference_update`); the test
`config_reference_is_current` fails when this page is stale. Edit the schemas
in the code, not this page.

Each table lists a file's keys (a list's elements as `key[]`, a map's keys as
`key.sub`), their kind, unit, allowed range, default ("required" where there
is none) and meaning. A unit is the schema's, never part of the key's name;
`1` is a plain number. A value out of range, a wrong kind, an unknown key or a
missing required one stops the binary at start with `file:line: key: reason`.
HEAD
  for b in "$bin"/rotorguard-*; do
    [ -x "$b" ] || continue
    name=$(basename "$b")
    printf '\n## %s\n\n```\n' "$name"
    "$b" --print-schema
    printf '```\n'
  done
}

if [ -n "$check" ]; then
  [ $# -ge 2 ] || { echo "usage: $0 --check BIN_DIR REFERENCE.md" >&2; exit 2; }
  tmp=$(mktemp)
  trap 'rm -f "$tmp"' EXIT
  generate > "$tmp"
  if ! cmp -s "$tmp" "$2"; then
    echo "$2 is stale: the schemas changed. Rewrite it: cmake --build build --target config_reference_update" >&2
    diff -u "$2" "$tmp" | head -40 >&2 || true
    exit 1
  fi
  echo "$2 is current"
else
  generate
fi
