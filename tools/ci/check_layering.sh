#!/usr/bin/env bash
# Checks the layering of DESIGN.md by grepping #include lines:
#   mpc/ includes no OMPL, FCL or planning/; planning/ includes nothing of mpc/;
#   geometry/ includes no OMPL, mpc/ or planning/, and FCL only in .cc files;
#   OMPL appears in planning/ only under planning/internal/ headers and planning/*.cc;
#   inside mpc/, the solvers sit below the problem builders: mpc/qp/ includes nothing else of
#   mpc/, mpc/miqp/ nothing but mpc/qp/ and itself; mpc/internal/ and mpc/qp/internal/ are
#   included from mpc/ alone, scenarios/internal/ from scenarios/ alone;
#   the house reads bottom-up: the libraries include nothing of tools/, and tools/query/ (the
#   planning query) nothing of the rest of tools/ (the CLI and the writers);
#   no public header includes an internal/ one (those are not installed); the project's headers
#   are included with their hmpc/ prefix, as from an install.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
status=0
violation() { echo "layering: $1"; status=1; }

check() {  # check <description> <grep -E pattern> <files...>
  local what=$1 pattern=$2
  shift 2
  local hits
  hits=$(grep -HnE "^\s*#\s*include\s*[<\"](hmpc/)?($pattern)" "$@" 2>/dev/null || true)
  [ -z "$hits" ] || violation "$what"$'\n'"$hits"
}

mapfile -t mpc_files < <(find mpc -name '*.h' -o -name '*.cc')
mapfile -t planning_files < <(find planning -name '*.h' -o -name '*.cc')
mapfile -t planning_public_headers < <(find planning -name '*.h' -not -path 'planning/internal/*')
mapfile -t geometry_files < <(find geometry -name '*.h' -o -name '*.cc')
mapfile -t geometry_headers < <(find geometry -name '*.h')
mapfile -t scenario_files < <(find scenarios -name '*.h' -o -name '*.cc')
mapfile -t qp_files < <(find mpc/qp -name '*.h' -o -name '*.cc')
mapfile -t miqp_files < <(find mpc/miqp -name '*.h' -o -name '*.cc')
mapfile -t outside_mpc_files < <(find geometry planning scenarios tools tests \( -name '*.h' -o -name '*.cc' \))
mapfile -t library_files < <(find geometry planning mpc scenarios \( -name '*.h' -o -name '*.cc' \))
mapfile -t query_files < <(find tools/query -name '*.h' -o -name '*.cc')
mapfile -t outside_scenarios_files < <(find geometry planning mpc tools tests \( -name '*.h' -o -name '*.cc' \))

check "mpc/ must not include OMPL, FCL or planning/" 'ompl/|fcl/|planning/' "${mpc_files[@]}"
check "planning/ must not include mpc/" 'mpc/' "${planning_files[@]}"
check "planning/ public headers must not include OMPL or FCL" 'ompl/|fcl/' \
  "${planning_public_headers[@]}"
check "geometry/ must not include OMPL, mpc/, planning/ or scenarios/" \
  'ompl/|mpc/|planning/|scenarios/' "${geometry_files[@]}"
check "geometry/ headers must not include FCL" 'fcl/' "${geometry_headers[@]}"
check "scenarios/ must not include OMPL or FCL" 'ompl/|fcl/' "${scenario_files[@]}"
check "mpc/qp/ must not include the rest of mpc/" 'mpc/(miqp|mld|internal|models)/|mpc/[a-z_]+\.h' \
  "${qp_files[@]}"
check "mpc/miqp/ must not include mpc/ above it (builders, MLD, loop)" \
  'mpc/(mld|internal|models)/|mpc/[a-z_]+\.h' "${miqp_files[@]}"
check "mpc/'s internal builders and the QP's workspace are for mpc/ alone" \
  'mpc/internal/|mpc/qp/internal/' "${outside_mpc_files[@]}"
check "the loader's internal rules are for scenarios/ alone" 'scenarios/internal/' \
  "${outside_scenarios_files[@]}"
check "geometry/, planning/, mpc/ and scenarios/ must not include tools/" 'tools/' \
  "${library_files[@]}"
mapfile -t public_headers < <(find geometry planning mpc scenarios tools -name '*.h' -not -path '*/internal/*')
check "a public header must not include an internal one (internal/ is not installed)" \
  '[a-z_/]+/internal/' "${public_headers[@]}"

mapfile -t all_files < <(find geometry planning mpc scenarios tools tests \( -name '*.h' -o -name '*.cc' -o -name '*.cpp' -o -name '*.in' \))
unprefixed=$(grep -HnE '^\s*#\s*include\s*"(geometry|planning|mpc|scenarios|tools)/' "${all_files[@]}" || true)
[ -z "$unprefixed" ] || violation "the project's headers are included as \"hmpc/...\""$'\n'"$unprefixed"

check "tools/query/ must not include the CLI or the writers" 'tools/(\w+\.h|python|benchmarks)' \
  "${query_files[@]}"

[ "$status" -eq 0 ] && echo "layering: ok"
exit "$status"
