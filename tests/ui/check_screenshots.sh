#!/usr/bin/env bash
# ui/screenshots: runs tools/screenshots.sh into a scratch directory and checks that every
# view's PNG exists and is not blank (ImageMagick: standard deviation of the pixels > 0.01).
#   check_screenshots.sh SCRIPT SYMPHOTO DIR
set -euo pipefail
script=$1
export SYMPHOTO=$2
dir=$3
rm -rf "$dir"
mkdir -p "$dir"
"$script" "$dir"

expected=(main-window relight hierarchy hierarchy-acquiring validation validation-captures acquisition acquisition-running
          levels preview preview-acquiring devices relight-3x3 relight-3x3-view5 preview-devices
          checklist)
status=0
for name in "${expected[@]}"; do
  png=$dir/$name.png
  if [[ ! -s $png ]]; then
    echo "FAIL $name.png: missing"
    status=1
    continue
  fi
  size=$(convert "$png" -format '%wx%h' info:)
  sd=$(convert "$png" -format '%[fx:standard_deviation]' info:)
  if awk -v s="$sd" 'BEGIN { exit !(s > 0.01) }'; then
    echo "ok   $name.png $size standard deviation $sd"
  else
    echo "FAIL $name.png $size is blank (standard deviation $sd)"
    status=1
  fi
done
exit $status
