#!/usr/bin/env bash
# The Debian package, as a lab gets it: builds the .deb from this build tree with CPack, checks
# its control fields and Depends, unpacks it into a scratch root and runs the installed programs
# from there (versions, help, a tiny acquisition and a relighting on the virtual lab), validates
# the desktop entry, the AppStream metainfo, the icon and the man pages.
#
#   test_package.sh CPACK BUILD_DIR
#
# Everything happens in one temporary directory, removed at the end: the package is unpacked
# with dpkg-deb -x (the dpkg database and the system are not touched) and HOME, XDG_* and
# TMPDIR point inside it.
set -euo pipefail

cpack=$1
build=$2

tmp=$(mktemp -d "${TMPDIR:-/tmp}/symphoto-package.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
export HOME=$tmp/home XDG_CONFIG_HOME=$tmp/home/.config XDG_CACHE_HOME=$tmp/home/.cache \
  XDG_DATA_HOME=$tmp/home/.local/share XDG_RUNTIME_DIR=$tmp/run TMPDIR=$tmp/tmp
mkdir -p "$HOME" "$XDG_RUNTIME_DIR" "$TMPDIR" "$tmp/work"
chmod 700 "$XDG_RUNTIME_DIR"
export LC_ALL=C.UTF-8 LANG=C.UTF-8

failures=0
fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}
die() {
  echo "FAIL: $*" >&2
  exit 1
}
step() { echo "-- $*"; }
need() { command -v "$1" >/dev/null || die "$1 is not installed (package $2; ./symphoto installs it)"; }
need dpkg-deb dpkg
need dpkg-parsechangelog dpkg-dev
need desktop-file-validate desktop-file-utils
need appstreamcli appstream
need man man-db
need xmllint libxml2-utils
need readelf binutils
need file file

version=$(sed -n 's/^#define SP_VERSION "\(.*\)"$/\1/p' "$build/app/include/app/version.h")
[[ -n $version ]] || die "no SP_VERSION in $build/app/include/app/version.h"
arch=$(dpkg --print-architecture)

# ---- the package -------------------------------------------------------------------------
step "cpack: building the package into $tmp/out"
if ! "$cpack" --config "$build/CPackConfig.cmake" -B "$tmp/out" >"$tmp/cpack.log" 2>&1; then
  cat "$tmp/cpack.log" >&2
  die "cpack failed"
fi
shopt -s nullglob
debs=("$tmp"/out/*.deb)
shopt -u nullglob
[[ ${#debs[@]} -eq 1 ]] || die "expected one .deb in $tmp/out, found ${#debs[@]}"
deb=${debs[0]}
[[ $(basename "$deb") == "symphoto_${version}_${arch}.deb" ]] ||
  fail "package file is $(basename "$deb"), expected symphoto_${version}_${arch}.deb"
echo "$(basename "$deb"): $(du -h "$deb" | cut -f1)"

field() { dpkg-deb -f "$deb" "$1"; }
[[ $(field Package) == symphoto ]] || fail "Package: $(field Package)"
[[ $(field Version) == "$version" ]] || fail "Version: $(field Version), expected $version"
[[ $(field Architecture) == "$arch" ]] || fail "Architecture: $(field Architecture)"
[[ $(field Section) == science ]] || fail "Section: $(field Section)"
[[ $(field Maintainer) == *"<"*"@"*">" ]] || fail "Maintainer: $(field Maintainer)"
[[ -n $(field Description) ]] || fail "no Description"
[[ $(field Description | wc -l) -ge 2 ]] || fail "Description has no extended text"
depends=$(field Depends)
echo "Depends: $depends"
[[ -n $depends ]] || die "the package has no Depends"

# Package names in Depends, alternatives included.
dep_names=$(tr ',|' '\n\n' <<<"$depends" | sed 's/(.*)//; s/:any//; s/^ *//; s/ *$//' | sort -u)
has_dep() { grep -qxF "$1" <<<"$dep_names"; }

# Every Depends clause can be met from the packages installed here (the build's own runtime
# libraries), so the names and versions are real Debian 12 ones.
relation='\((>=|<=|>>|<<|=) *([^)]+)\)'
IFS=',' read -r -a clauses <<<"$depends"
for clause in "${clauses[@]}"; do
  met=0
  IFS='|' read -r -a alts <<<"$clause"
  for alt in "${alts[@]}"; do
    alt=$(sed 's/^ *//; s/ *$//' <<<"$alt")
    name=${alt%% *}
    installed=$(dpkg-query -W -f='${Version}' "$name" 2>/dev/null || true)
    [[ -n $installed ]] || continue
    if [[ $alt =~ $relation ]]; then
      op=${BASH_REMATCH[1]}
      want=${BASH_REMATCH[2]}
      case $op in '>=') op=ge ;; '<=') op=le ;; '>>') op=gt ;; '<<') op=lt ;; '=') op=eq ;; esac
      dpkg --compare-versions "$installed" "$op" "$want" && met=1
    else
      met=1
    fi
  done
  [[ $met -eq 1 ]] || fail "Depends clause '$clause' is not met by any installed package"
done

# The platform plugins the GUI and `loopback` load (xcb on a desktop, offscreen headless) come
# from a package in Depends.
for plugin in libqxcb.so libqoffscreen.so; do
  owner=$(dpkg -S "*/qt6/plugins/platforms/$plugin" 2>/dev/null | head -n 1 | cut -d: -f1)
  [[ -n $owner ]] || { fail "no installed package ships the Qt 6 platform plugin $plugin"; continue; }
  has_dep "$owner" || fail "$owner (ships $plugin) is not in Depends"
done

# ---- the files ---------------------------------------------------------------------------
root=$tmp/root
step "dpkg-deb -x into $root"
dpkg-deb -x "$deb" "$root"
dpkg-deb -c "$deb" >"$tmp/contents.txt"
if awk '$2 != "root/root"' "$tmp/contents.txt" | grep -q .; then
  fail "files not owned by root/root: $(awk '$2 != "root/root" {print $6}' "$tmp/contents.txt" | head -n 3)"
fi
outside=$(awk '{print $6}' "$tmp/contents.txt" | grep -vE '^\./$|^\./usr/$|^\./usr/(bin|share)/' || true)
[[ -z $outside ]] || fail "files outside usr/bin and usr/share: $outside"
if grep -qE '\.(a|h|cmake)$' "$tmp/contents.txt"; then fail "development files in the package"; fi

desktops=("$root"/usr/share/applications/*.desktop)
[[ ${#desktops[@]} -eq 1 && -f ${desktops[0]} ]] || die "expected one desktop file in usr/share/applications"
desktop=${desktops[0]}
app_id=$(basename "$desktop" .desktop)
expected=(
  usr/bin/symphoto
  usr/bin/symphoto-cli
  "usr/share/applications/$app_id.desktop"
  "usr/share/icons/hicolor/scalable/apps/$app_id.svg"
  "usr/share/metainfo/$app_id.metainfo.xml"
  usr/share/man/man1/symphoto-cli.1.gz
  usr/share/man/man1/symphoto.1.gz
  usr/share/doc/symphoto/copyright
  usr/share/doc/symphoto/changelog.gz
  usr/share/doc/symphoto/README.md
  usr/share/doc/symphoto/USER_GUIDE.md
  usr/share/doc/symphoto/ENGINE.md
  usr/share/doc/symphoto/TENSOR_FORMAT.md
  usr/share/doc/symphoto/RESULTS.md
  usr/share/doc/symphoto/CALIBRATION.md
  usr/share/doc/symphoto/ERROR_BY_CLASS.md
)
for f in "${expected[@]}"; do
  [[ -f $root/$f ]] || fail "missing $f"
done

for exe in symphoto symphoto-cli; do
  bin=$root/usr/bin/$exe
  [[ -x $bin ]] || { fail "$exe is not executable"; continue; }
  desc=$(file -b "$bin")
  [[ $desc == ELF* ]] || fail "$exe is not an ELF executable: $desc"
  [[ $desc == *", stripped"* ]] || fail "$exe is not stripped: $desc"
  if readelf -d "$bin" | grep -qE '\((RPATH|RUNPATH)\)'; then
    fail "$exe carries an RPATH/RUNPATH: $(readelf -d "$bin" | grep -E 'RPATH|RUNPATH')"
  fi
  # Every shared library the executable needs belongs to a package in Depends.
  ldd_out=$(ldd "$bin")
  if grep -q "not found" <<<"$ldd_out"; then fail "$exe: libraries not found: $(grep 'not found' <<<"$ldd_out")"; fi
  while read -r lib; do
    # "libfoo.so.1 => /path/libfoo.so.1 (0x...)", or "/lib64/ld-linux-x86-64.so.2 (0x...)".
    path=$(awk -v l="$lib" '$1 == l && $2 == "=>" {print $3; exit} $1 ~ ("/" l "$") {print $1; exit}' <<<"$ldd_out")
    [[ -n $path ]] || { fail "$exe: ldd does not resolve $lib"; continue; }
    owner=""
    for p in "$path" "$(readlink -f "$path")" "${path/#\/lib\//\/usr\/lib\/}" "${path/#\/usr\/lib\//\/lib\/}"; do
      owner=$(dpkg -S "$p" 2>/dev/null | head -n 1 | cut -d: -f1) && [[ -n $owner ]] && break
    done
    [[ -n $owner ]] || { fail "$exe: no package owns $path ($lib)"; continue; }
    has_dep "$owner" || fail "$exe needs $lib from $owner, which is not in Depends"
  done < <(readelf -d "$bin" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
done

# The changelog's top entry is this version.
changelog=$root/usr/share/doc/symphoto/changelog.gz
if [[ -f $changelog ]]; then
  zcat "$changelog" >"$tmp/changelog"
  top=$(dpkg-parsechangelog -l "$tmp/changelog" -S Version 2>&1) || fail "changelog.gz does not parse: $top"
  [[ $top == "$version" ]] || fail "changelog.gz's top entry is $top, not $version (packaging/changelog)"
fi

# Every file the installed guides link to (images, other guides) is installed beside them.
doc=$root/usr/share/doc/symphoto
for guide in "$doc"/*.md; do
  while read -r link; do
    [[ -e $doc/$link ]] || fail "$(basename "$guide") links $link, which is not installed"
  done < <(grep -oE '\]\([^)# ]+(#[^) ]*)?\)' "$guide" | sed 's/^](//; s/)$//; s/#.*//' | grep -vE '^[a-z]+:' | sort -u)
done

# ---- running the installed programs ------------------------------------------------------
cli=$root/usr/bin/symphoto-cli
gui=$root/usr/bin/symphoto
cd "$tmp/work"
step "installed symphoto-cli --version / --help"
out=$("$cli" --version) || fail "symphoto-cli --version failed"
[[ $out == "symphoto-cli $version" ]] || fail "symphoto-cli --version printed '$out'"
"$cli" --help >"$tmp/cli-help.txt" || fail "symphoto-cli --help failed"
subcommands=$(sed -n '/^Subcommands:/,$p' "$tmp/cli-help.txt" | awk 'NR > 1 && /^  [a-z]/ {print $1}')
[[ -n $subcommands ]] || fail "symphoto-cli --help lists no subcommands"
grep -qx acquire <<<"$subcommands" || fail "symphoto-cli --help does not list acquire"

step "installed symphoto-cli: a tiny acquisition on the virtual lab"
"$cli" acquire --scene plane --size 8x8 --channels 1 --session session --tensor plane.h5 \
  --json plane.json >acquire.log 2>&1 || { cat acquire.log >&2; fail "acquire failed"; }
cat acquire.log
[[ -s plane.h5 ]] || fail "acquire wrote no tensor"
[[ -s session/journal.jsonl ]] || fail "acquire journaled no capture"
grep -qE '"rays": 64,' plane.json || fail "the report does not say 64 rays"
grep -qE '"complete": true' plane.json || fail "the acquisition did not complete"
patterns=$(sed -n 's/^  "patterns": \([0-9]*\),\{0,1\}$/\1/p' plane.json)
[[ $patterns =~ ^[0-9]+$ && $patterns -gt 1 ]] || fail "patterns in the report: '$patterns'"
err=$(sed -n 's/^  "relit_error": \([^,]*\),\{0,1\}$/\1/p' plane.json)
awk -v e="$err" 'BEGIN { exit !(e != "" && e + 0 >= 0 && e + 0 < 0.05) }' ||
  fail "relit error of the 8x8 plane is '$err' (expected below 5%)"

step "installed symphoto-cli: relighting the tensor"
"$cli" make-pattern --kind bar --size 8x8 --out bar.png || fail "make-pattern failed"
"$cli" relight --tensor plane.h5 --pattern bar.png --out relit.png || fail "relight failed"
[[ $(file -b relit.png) == "PNG image data, 8 x 8,"* ]] || fail "relit.png: $(file -b relit.png 2>&1)"

step "installed symphoto --version / --help (offscreen platform plugin)"
out=$(QT_QPA_PLATFORM=offscreen "$gui" --version 2>"$tmp/gui.err") || { cat "$tmp/gui.err" >&2; fail "symphoto --version failed"; }
[[ $out == "symphoto $version" ]] || fail "symphoto --version printed '$out'"
QT_QPA_PLATFORM=offscreen "$gui" --help >"$tmp/gui-help.txt" 2>"$tmp/gui.err" || fail "symphoto --help failed"

# ---- desktop entry, metainfo, icon -------------------------------------------------------
step "desktop-file-validate, appstreamcli validate, the icon"
if ! desktop-file-validate "$desktop" >"$tmp/dfv.txt" 2>&1 || grep -qE 'error:|warning:' "$tmp/dfv.txt"; then
  cat "$tmp/dfv.txt" >&2
  fail "desktop-file-validate rejects $app_id.desktop"
fi
exec_cmd=$(sed -n 's/^Exec=\([^ ]*\).*/\1/p' "$desktop")
[[ -x $root/usr/bin/$exec_cmd ]] || fail "Exec=$exec_cmd is not an installed executable"
[[ $(sed -n 's/^Icon=//p' "$desktop") == "$app_id" ]] || fail "Icon= is not $app_id"
metainfo=$root/usr/share/metainfo/$app_id.metainfo.xml
if ! appstreamcli validate --no-net "$metainfo" >"$tmp/as.txt" 2>&1; then
  cat "$tmp/as.txt" >&2
  fail "appstreamcli validate rejects $app_id.metainfo.xml"
fi
[[ $(xmllint --xpath 'string(/component/id)' "$metainfo") == "$app_id" ]] || fail "metainfo id is not $app_id"
[[ $(xmllint --xpath 'string(/component/launchable[@type="desktop-id"])' "$metainfo") == "$app_id.desktop" ]] ||
  fail "metainfo launchable is not $app_id.desktop"
for b in $(xmllint --xpath '/component/provides/binary/text()' "$metainfo"); do
  [[ -x $root/usr/bin/$b ]] || fail "metainfo provides binary $b, which is not installed"
done
icon=$root/usr/share/icons/hicolor/scalable/apps/$app_id.svg
xmllint --noout "$icon" || fail "the icon is not well-formed XML"
[[ $(xmllint --xpath 'local-name(/*)' "$icon") == svg ]] || fail "the icon is not an SVG document"

# ---- man pages ---------------------------------------------------------------------------
step "man pages"
man_source() { zcat "$root/usr/share/man/man1/$1.1.gz" | sed 's/\\-/-/g; s/\\f[BIRP]//g'; }
for page in symphoto-cli symphoto; do
  gz=$root/usr/share/man/man1/$page.1.gz
  [[ -f $gz ]] || continue
  MANWIDTH=80 man --warnings -l "$gz" >"$tmp/$page.txt" 2>"$tmp/$page.warn" || fail "man -l $page.1.gz failed"
  if [[ -s $tmp/$page.warn ]]; then
    cat "$tmp/$page.warn" >&2
    fail "man reports warnings for $page.1"
  fi
  grep -q '^NAME' "$tmp/$page.txt" && grep -q '^SYNOPSIS' "$tmp/$page.txt" || fail "$page.1 renders without NAME/SYNOPSIS"
done
# The page describes every command and option the installed symphoto-cli has.
man_source symphoto-cli >"$tmp/cli.1"
for sub in $subcommands; do
  section=$(awk -v s="$sub" '$1 == ".SS" {on = ($2 == s); next} /^\.SH/ {on = 0} on' "$tmp/cli.1")
  [[ -n $section ]] || { fail "symphoto-cli.1 has no section for the command '$sub'"; continue; }
  for opt in $("$cli" "$sub" --help | grep -oE '^ +(-[a-zA-Z],)?--[a-z0-9-]+' | grep -oE -- '--[a-z0-9-]+' | sort -u); do
    [[ $opt == --help ]] && continue
    grep -qE -- "(^|[^a-z0-9-])$opt([^a-z0-9-]|$)" <<<"$section" || fail "symphoto-cli.1 does not describe '$sub $opt'"
  done
done
man_source symphoto >"$tmp/gui.1"
for opt in $(grep -oE '^ +(-[a-zA-Z], )?--[a-z0-9-]+' "$tmp/gui-help.txt" | grep -oE -- '--[a-z0-9-]+' | sort -u); do
  grep -qE -- "(^|[^a-z0-9-])$opt([^a-z0-9-]|$)" "$tmp/gui.1" || fail "symphoto.1 does not describe '$opt'"
done

if [[ $failures -gt 0 ]]; then
  echo "$failures check(s) failed" >&2
  exit 1
fi
echo "package $(basename "$deb") passes"
