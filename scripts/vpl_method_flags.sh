# The `ir render` flags of a study's method name, sourced by scripts/two-rooms-study and
# scripts/cornell-study. A name is a --vpl-sampling value, optionally followed by settings of
# the bidirectional selection, each a letter and a value: `-kK` (--candidates K), `-gN`
# (--camera-grid N), `-uF` (--uniform-share F); e.g. `bidirectional-k8-g16`. The name
# `bidirectional-reverse` adds --reverse-vpls with the path count.
#
#   method_flags NAME PATHS   (sets the array `flags`; exits non-zero on an unknown setting)
method_flags() {
  local name=$1 paths=$2 part
  local -a parts
  if [ "$name" = bidirectional-reverse ]; then
    flags=(--vpl-sampling bidirectional --reverse-vpls "$paths")
    return
  fi
  IFS=- read -r -a parts <<<"$name"
  flags=(--vpl-sampling "${parts[0]}")
  for part in "${parts[@]:1}"; do
    case $part in
      k*) flags+=(--candidates "${part#k}") ;;
      g*) flags+=(--camera-grid "${part#g}") ;;
      u*) flags+=(--uniform-share "${part#u}") ;;
      *) echo "unknown setting '$part' in method '$name' (expected kK, gN or uF)" >&2; return 1 ;;
    esac
  done
}
