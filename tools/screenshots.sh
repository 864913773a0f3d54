#!/usr/bin/env bash
# Writes one PNG per view of the symphoto GUI (a short acquisition on a small scene, then every
# view) into a directory, on a private Xvfb display that is stopped afterwards.
#
#   tools/screenshots.sh [DIR] [-- EXTRA_ARGS...]
#
#   DIR         where the PNGs go (default: build/screenshots)
#   EXTRA_ARGS  passed to `symphoto --screenshot DIR`, e.g. --no-lightfield
#   SYMPHOTO    environment: the GUI executable (default: build/app/gui/symphoto, then the
#               first symphoto found under build/)
#   SHRINK      environment: a width in pixels; every PNG wider is scaled down to it and all are
#               reduced to 256 colours (ImageMagick), as for the README's copies:
#               SHRINK=1100 tools/screenshots.sh docs/screenshots
#   FAKE_CAMERA environment: 1 shows the live preview and the set-up checklist on Aravis' fake
#               GigE Vision camera (arv-fake-gv-camera-0.8 on 127.0.0.1, started and stopped
#               here) with the projector on the display's second screen, instead of on the
#               hardware layer's virtual camera
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/build/screenshots}
[[ $# -gt 0 ]] && shift
[[ ${1:-} == "--" ]] && shift
extra=("$@")

bin=${SYMPHOTO:-}
if [[ -z $bin ]]; then
  if [[ -x $root/build/app/gui/symphoto ]]; then
    bin=$root/build/app/gui/symphoto
  else
    bin=$(find "$root/build" -path '*/app/gui/symphoto' -type f -perm -u+x 2>/dev/null | head -n 1 || true)
  fi
fi
if [[ -z $bin || ! -x $bin ]]; then
  echo "screenshots.sh: cannot find the symphoto executable; build it or set SYMPHOTO" >&2
  exit 2
fi
mkdir -p "$out"

# A free display from :95 up: no lock file, no socket, and Xvfb stays up on it.
xvfb_pid=""
stop_xvfb() {
  if [[ -n $xvfb_pid ]]; then
    kill "$xvfb_pid" 2>/dev/null || true
    wait "$xvfb_pid" 2>/dev/null || true
  fi
}
camera_pid=""
stop_all() {
  if [[ -n $camera_pid ]]; then
    kill "$camera_pid" 2>/dev/null || true
    wait "$camera_pid" 2>/dev/null || true
  fi
  stop_xvfb
}
trap stop_all EXIT
display=""
for n in $(seq 95 140); do
  [[ -e /tmp/.X$n-lock || -e /tmp/.X11-unix/X$n ]] && continue
  # A second screen for the projector window (no Xinerama: Qt sees two screens).
  Xvfb ":$n" -screen 0 1920x1200x24 -screen 1 1024x768x24 -nolisten tcp -noreset >"$out/.xvfb.log" 2>&1 &
  xvfb_pid=$!
  for _ in $(seq 1 100); do
    [[ -e /tmp/.X11-unix/X$n ]] && break
    kill -0 "$xvfb_pid" 2>/dev/null || break
    sleep 0.1
  done
  if kill -0 "$xvfb_pid" 2>/dev/null && [[ -e /tmp/.X11-unix/X$n ]]; then
    display=":$n"
    break
  fi
  wait "$xvfb_pid" 2>/dev/null || true
  xvfb_pid=""
done
if [[ -z $display ]]; then
  echo "screenshots.sh: no free X display between :95 and :140 (see $out/.xvfb.log)" >&2
  exit 2
fi

if [[ ${FAKE_CAMERA:-} == 1 ]]; then
  serial=SHOTS$$
  arv-fake-gv-camera-0.8 -i 127.0.0.1 -s "$serial" >/dev/null 2>&1 &
  camera_pid=$!
  sleep 1
  extra+=(--screenshot-camera "Aravis-Fake-$serial" --screenshot-projector 1)
fi

echo "screenshots.sh: Xvfb on $display (pid $xvfb_pid), writing into $out"
DISPLAY=$display QT_QPA_PLATFORM=xcb "$bin" --screenshot "$out" "${extra[@]}"
rm -f "$out/.screenshot-settings.ini" "$out/.xvfb.log"

if [[ -n ${SHRINK:-} ]]; then
  for png in "$out"/*.png; do
    convert "$png" -resize "${SHRINK}x>" -dither None -colors 256 "PNG8:$png.tmp"
    mv "$png.tmp" "$png"
  done
  echo "screenshots.sh: scaled to at most $SHRINK pixels wide, 256 colours"
fi
