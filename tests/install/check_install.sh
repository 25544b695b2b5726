#!/usr/bin/env bash
# tests/install/check_install.sh BUILD_DIR [PACKAGE_ROOT]
#
# Without PACKAGE_ROOT: installs BUILD_DIR with scripts/install.sh into a
# temporary prefix. With it: checks an unpacked .deb (dpkg-deb -x), whose
# files are under PACKAGE_ROOT/usr. Then, from a folder far from the source
# tree: the layout is there, both --version agree, the installed CLI reads
# an installed mesh, the installed viewer renders its default mesh and
# config offscreen (OSMesa), a missing data folder (one line naming it and
# TEXTR3MESH_DATA_DIR, which then works) and an unwritable prefix
# are one line and exit 2. Prints what failed and exits 1 on the first failure.
set -uo pipefail
build=$(realpath "$1")
source_dir=$(realpath "$(dirname "$0")/../..")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

if [ $# -ge 2 ]; then
  prefix=$(realpath "$2")/usr
else
  prefix=$work/root/usr
  R3M_BUILD_DIR=$build "$source_dir/scripts/install.sh" "$prefix" > "$work/install.log" 2>&1 ||
    fail "scripts/install.sh: $(tail -3 "$work/install.log")"
fi

for f in bin/textr3mesh bin/textr3mesh-cli share/applications/textr3mesh.desktop \
         share/icons/hicolor/scalable/apps/textr3mesh.svg share/textr3mesh/default_config.json \
         share/textr3mesh/meshes/cylinder.obj share/textr3mesh/meshes/cube.obj; do
  [ -f "$prefix/$f" ] || fail "missing $f under $prefix"
done
if [ -d "$build/man" ]; then
  for f in share/man/man1/textr3mesh.1.gz share/man/man1/textr3mesh-cli.1.gz; do
    [ -s "$prefix/$f" ] || fail "missing man page $f"
  done
  zcat "$prefix/share/man/man1/textr3mesh-cli.1.gz" | grep -q "stylize" || fail "textr3mesh-cli.1 lacks the subcommands"
fi
grep -qx "Exec=textr3mesh %f" "$prefix/share/applications/textr3mesh.desktop" || fail "desktop entry Exec"
grep -qx "Icon=textr3mesh" "$prefix/share/applications/textr3mesh.desktop" || fail "desktop entry Icon"

cd "$work"
cli_version=$("$prefix/bin/textr3mesh-cli" --version) || fail "textr3mesh-cli --version exited $?"
viewer_version=$("$prefix/bin/textr3mesh" --version) || fail "textr3mesh --version exited $?"
[[ "$cli_version" =~ ^textr3mesh-cli\ [0-9]+\.[0-9]+\.[0-9]+ ]] || fail "textr3mesh-cli --version: '$cli_version'"
[ "${cli_version#textr3mesh-cli }" = "${viewer_version#textr3mesh }" ] ||
  fail "versions differ: '$cli_version' vs '$viewer_version'"

"$prefix/bin/textr3mesh-cli" info "$prefix/share/textr3mesh/meshes/cylinder.obj" --json > info.json ||
  fail "installed textr3mesh-cli info exited $?"
grep -q '"vertices"' info.json || fail "info --json has no vertex count: $(head -c 200 info.json)"

"$prefix/bin/textr3mesh" --screenshot shot.png --frames 2 --settings-dir "$work/settings" > shot.log 2>&1 ||
  fail "installed textr3mesh --screenshot exited $?: $(tail -2 shot.log)"
[ "$(stat -c %s shot.png)" -gt 10000 ] || fail "screenshot is only $(stat -c %s shot.png) bytes"

mv "$prefix/share/textr3mesh" "$prefix/share/textr3mesh.away"
"$prefix/bin/textr3mesh" --screenshot none.png --settings-dir "$work/settings" > /dev/null 2> missing.err
rc=$?
mv "$prefix/share/textr3mesh.away" "$prefix/share/textr3mesh"
[ $rc -eq 2 ] || fail "missing data folder: exit $rc, want 2"
[ "$(wc -l < missing.err)" -eq 1 ] || fail "missing data folder: $(wc -l < missing.err) lines on stderr"
grep -q "data folder '$prefix/share/textr3mesh'" missing.err || fail "missing data folder: '$(cat missing.err)'"
grep -q "TEXTR3MESH_DATA_DIR" missing.err || fail "missing data folder: no way out named: '$(cat missing.err)'"
# A copied binary finds its data through the variable.
cp -r "$prefix/share/textr3mesh" "$work/data-copy"
mv "$prefix/share/textr3mesh" "$prefix/share/textr3mesh.away"
TEXTR3MESH_DATA_DIR="$work/data-copy" "$prefix/bin/textr3mesh" --screenshot copy.png --frames 2 \
  --settings-dir "$work/settings" > copy.log 2>&1
rc=$?
mv "$prefix/share/textr3mesh.away" "$prefix/share/textr3mesh"
[ $rc -eq 0 ] || fail "TEXTR3MESH_DATA_DIR: exit $rc: $(tail -2 copy.log)"

if [ $# -lt 2 ]; then
  touch "$work/a-file"
  R3M_BUILD_DIR=$build "$source_dir/scripts/install.sh" "$work/a-file/usr" > /dev/null 2> unwritable.err
  rc=$?
  [ $rc -eq 2 ] || fail "unwritable prefix: exit $rc, want 2"
  [ "$(wc -l < unwritable.err)" -eq 1 ] || fail "unwritable prefix: $(wc -l < unwritable.err) lines on stderr"
  grep -q "not writable" unwritable.err || fail "unwritable prefix: '$(cat unwritable.err)'"
fi
echo "installed copy at $prefix: layout, --version ($cli_version), info, screenshot, missing data$([ $# -lt 2 ] && echo ', unwritable prefix') ok"
