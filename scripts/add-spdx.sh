#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Puts the licence line `SPDX-License-Identifier: BSD-3-Clause` (LICENSE) at the top of every tracked source file
# that lacks it: the first line, or the second after a line that must stay first (`#!`, `<?xml`, `<!DOCTYPE`); the
# comment (`//`, `#`, `<!-- ... -->`, `/* ... */`) as cmake/spdx_files.txt says for the file's name. Idempotent:
# a file with the line in its place is left alone, so a second run changes nothing.
# ctest's SpdxLines (cmake/check_spdx.cmake, configured with -DPILQR_CHECK_SPDX=ON) lists the files without it.
#   scripts/add-spdx.sh [--dry-run] [ROOT]    (ROOT: a git checkout, default this repository)
set -euo pipefail
dry_run=0
if [ "${1:-}" = "--dry-run" ]; then
  dry_run=1
  shift
fi
here=$(cd "$(dirname "$0")/.." && pwd)
cd "${1:-$here}"
rules=$here/cmake/spdx_files.txt
line='SPDX-License-Identifier: BSD-3-Clause'

patterns=()
markers=()
closings=()
while read -r pattern marker closing; do
  case $pattern in '' | '#'*) continue ;; esac
  patterns+=("$pattern")
  markers+=("$marker")
  closings+=("$closing")
done <"$rules"

changed=0
while IFS= read -r -d '' file; do
  if [ ! -f "$file" ] || [ -L "$file" ]; then continue; fi
  name=${file##*/}
  marker="" closing=""
  for i in "${!patterns[@]}"; do
    # shellcheck disable=SC2254  # the rules' patterns are globs on purpose
    case $name in ${patterns[i]}) marker=${markers[i]} closing=${closings[i]}; break ;; esac
  done
  [ -n "$marker" ] || continue
  comment="$marker $line${closing:+ $closing}"
  first="" second=""
  { IFS= read -r first || true; IFS= read -r second || true; } <"$file"
  if [[ $first == '#!'* || $first == '<?xml'* || $first == '<!DOCTYPE'* ]]; then
    [ "$second" = "$comment" ] && continue
    at=2
  else
    [ "$first" = "$comment" ] && continue
    at=1
  fi
  changed=$((changed + 1))
  if [ "$dry_run" = 1 ]; then
    echo "$file"
    continue
  fi
  if [ "$at" = 1 ]; then
    { printf '%s\n' "$comment"; cat "$file"; } >"$file.spdx-tmp"
  else
    { head -n 1 "$file"; printf '%s\n' "$comment"; tail -n +2 "$file"; } >"$file.spdx-tmp"
  fi
  chmod --reference="$file" "$file.spdx-tmp"
  mv "$file.spdx-tmp" "$file"
done < <(git ls-files -z)
if [ "$dry_run" = 1 ]; then
  echo "add-spdx: $changed files lack the line" >&2
else
  echo "add-spdx: added the line to $changed files" >&2
fi
