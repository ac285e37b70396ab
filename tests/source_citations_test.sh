#!/usr/bin/env bash
# The citation rule (docs/reference/README.md): users of neuromod have the repository only, so the
# code, configs, docs and tools cite upstream sources (repository, commit, file) and the project's
# own docs/reference/, never a path on the maintainers' machines or their private notes. This test
# fails, listing file:line, if any file under src/, configs/, docs/, tools/, python/, examples/,
# benchmarks/, scripts/, README.md or BENCHMARKS.md contains
# one of the forbidden strings below.
# Usage: source_citations_test.sh <source dir>
set -u
src="${1:?usage: source_citations_test.sh <source dir>}"
# The strings are assembled from pieces so that this file never contains them itself.
s='/'
forbidden=("shared${s}reference" "${s}work${s}" "..${s}shared")

args=()
for p in "${forbidden[@]}"; do args+=(-e "$p"); done
targets=()
for t in src configs docs tools python examples benchmarks scripts README.md BENCHMARKS.md; do
  [[ -e "$src/$t" ]] && targets+=("$src/$t")
done
if [[ ${#targets[@]} -lt 10 ]]; then
  echo "source_citations_test: expected src/, configs/, docs/, tools/, python/, examples/, benchmarks/, scripts/, README.md and BENCHMARKS.md under $src" >&2
  exit 1
fi

# -F fixed strings, -I skip binary files, -n line numbers.
hits="$(grep -rnIF --exclude-dir=__pycache__ "${args[@]}" "${targets[@]}")"
status=$?
if [[ $status -eq 0 ]]; then
  echo "Files cite paths users do not have (cite the upstream repository/commit/file and"
  echo "docs/reference/ instead):"
  echo "$hits"
  exit 1
elif [[ $status -ne 1 ]]; then
  echo "source_citations_test: grep failed with status $status" >&2
  exit 1
fi
echo "source_citations_test: no forbidden citation in ${#targets[@]} trees (${forbidden[*]})"
