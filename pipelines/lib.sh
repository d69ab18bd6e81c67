# Shared by the pipeline scripts (source it): printing and up-to-date checks.
#
#   run CMD ARGS...   prints the command on stderr, then runs it
#   newer OUT IN...   true when OUT exists and is newer than every IN that exists

run() { printf '+ %s\n' "$*" >&2; "$@"; }

newer() {
  local target="$1"; shift
  [[ -e "$target" ]] || return 1
  for f in "$@"; do [[ -e "$f" && "$f" -nt "$target" ]] && return 1; done
  return 0
}
