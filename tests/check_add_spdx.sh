#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# scripts/add-spdx.sh on a throwaway copy of the tracked files (ctest: SpdxScript), from which the line is first
# taken out of one file of each comment style: afterwards cmake/check_spdx.cmake passes, a second run changes
# nothing, a #!, <?xml or <!DOCTYPE line stays first, and the C++ still has its code after the line. The tree
# itself is never touched.
#   tests/check_add_spdx.sh SOURCE_DIR
set -euo pipefail
source_dir=$(cd "$1" && pwd)
copy=$(mktemp -d /tmp/pilqr-spdx.XXXXXX)
trap 'rm -rf "$copy"' EXIT
(cd "$source_dir" && git ls-files -z | tar --null -T - -cf -) | tar -xf - -C "$copy"
cd "$copy"
# One file per comment style (//, #, <!-- -->, /* */) and per placement (first line, after #!, <?xml, <!DOCTYPE).
for file in src/core/version.cpp CMakeLists.txt scripts/add-spdx.sh ros/package.xml ros/launch/pilqr.launch \
            viewer/src/template.html viewer/src/style.css; do
  sed -i '1,2{/SPDX-License-Identifier: BSD-3-Clause/d}' "$file"
done
git init -q . && git add -A
# The check must fail before, naming a file that lacks the line.
if report=$(cmake -DROOT="$copy" -P "$source_dir/cmake/check_spdx.cmake" 2>&1); then
  echo "check_add_spdx: check_spdx.cmake passed on files without the line" >&2
  exit 1
fi
lacking=$("$source_dir/scripts/add-spdx.sh" --dry-run . 2>/dev/null)
for file in ros/package.xml viewer/src/template.html viewer/src/style.css ros/launch/pilqr.launch; do
  grep -qxF "$file" <<<"$lacking" || { echo "check_add_spdx: add-spdx.sh --dry-run does not list $file" >&2; exit 1; }
  grep -qF "$file" <<<"$report" || { echo "check_add_spdx: the check does not name $file" >&2; exit 1; }
done
"$source_dir/scripts/add-spdx.sh" . 2>/dev/null
cmake -DROOT="$copy" -P "$source_dir/cmake/check_spdx.cmake"
# The copy's index holds the originals: the diff is what the script did.
first_run=$(git diff | sha1sum)
"$source_dir/scripts/add-spdx.sh" . 2>/dev/null
[ "$first_run" = "$(git diff | sha1sum)" ] || { echo "check_add_spdx: a second run changed files" >&2; exit 1; }
# Nothing but the line was added: one added line per file, no line removed, each the licence line.
if git diff --numstat | grep -v '^1	0	'; then
  echo "check_add_spdx: the files above changed beyond one added line" >&2
  exit 1
fi
if git diff -U0 | grep '^+[^+]' |
   grep -vx -e '+\(//\|#\) SPDX-License-Identifier: BSD-3-Clause' -e '+<!-- SPDX-License-Identifier: BSD-3-Clause -->' \
     -e '+/\* SPDX-License-Identifier: BSD-3-Clause \*/'; then
  echo "check_add_spdx: the script added the lines above" >&2
  exit 1
fi
# A script keeps its #! line first, with the licence line under it; C++ and CMake start with theirs.
[ "$(head -n 1 scripts/add-spdx.sh)" = "#!/usr/bin/env bash" ]
[ "$(sed -n 2p scripts/add-spdx.sh)" = "# SPDX-License-Identifier: BSD-3-Clause" ]
[ "$(head -n 1 src/core/version.cpp)" = "// SPDX-License-Identifier: BSD-3-Clause" ]
[ "$(head -n 1 CMakeLists.txt)" = "# SPDX-License-Identifier: BSD-3-Clause" ]
# XML and HTML keep their declaration first (a comment may not precede <?xml); CSS and a launch file start with it.
[ "$(head -n 1 ros/package.xml)" = '<?xml version="1.0"?>' ]
[ "$(sed -n 2p ros/package.xml)" = "<!-- SPDX-License-Identifier: BSD-3-Clause -->" ]
[ "$(head -n 1 viewer/src/template.html)" = "<!DOCTYPE html>" ]
[ "$(sed -n 2p viewer/src/template.html)" = "<!-- SPDX-License-Identifier: BSD-3-Clause -->" ]
[ "$(head -n 1 viewer/src/style.css)" = "/* SPDX-License-Identifier: BSD-3-Clause */" ]
[ "$(head -n 1 ros/launch/pilqr.launch)" = "<!-- SPDX-License-Identifier: BSD-3-Clause -->" ]
[ -x scripts/add-spdx.sh ]
echo "check_add_spdx: the script adds the line once, and the check then passes"
